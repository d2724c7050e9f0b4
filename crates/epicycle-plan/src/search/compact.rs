//! Compact storage for the search graph's per-transition and per-state lists (issue #16 item 3).
//!
//! A transition's step is almost always one action and its successors a few states: stored in
//! boxed slices, each of those was an allocation of its own (32 bytes of the allocator's for 4
//! or 8 bytes of data), so inline storage for the common sizes, with a boxed slice beyond them,
//! keeps most transitions free of allocations. Lists that many states share (the outcome
//! labels, the applicable steps) are interned once in an [`Interner`]; the helpful actions are
//! a slot per state naming a distinct list ([`HelpfulActions`]).

use epicycle_task::{ActionId, StepOutcome};
use hashbrown::hash_table::{Entry, HashTable};
use std::hash::{BuildHasher, Hash};
use std::mem::{size_of, size_of_val};
use std::ops::Deref;
use std::sync::Arc;

use super::graph::StateIndex;

/// The actions of a transition's step: one action inline, more (or none, for the forget
/// transition) in a boxed slice. Sixteen bytes, like the boxed slice alone (the box's non-null
/// pointer is the variant's tag).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Step {
    /// A single action.
    One(ActionId),
    /// Any other number of actions.
    Many(Box<[ActionId]>),
}

impl Step {
    /// The bytes it holds on the heap.
    pub fn heap_bytes(&self) -> usize {
        match self {
            Step::One(_) => 0,
            Step::Many(b) => b.len() * size_of::<ActionId>(),
        }
    }
}

impl Deref for Step {
    type Target = [ActionId];
    #[inline]
    fn deref(&self) -> &[ActionId] {
        match self {
            Step::One(a) => std::slice::from_ref(a),
            Step::Many(b) => b,
        }
    }
}

impl From<Vec<ActionId>> for Step {
    fn from(v: Vec<ActionId>) -> Self {
        match *v {
            [a] => Step::One(a),
            _ => Step::Many(v.into_boxed_slice()),
        }
    }
}

impl From<&[ActionId]> for Step {
    fn from(v: &[ActionId]) -> Self {
        match *v {
            [a] => Step::One(a),
            _ => Step::Many(v.into()),
        }
    }
}

/// How many successors a [`Succ`] holds without an allocation.
pub const INLINE_SUCC: usize = 4;

/// A transition's successors, one per outcome: up to [`INLINE_SUCC`] inline, more in a boxed
/// slice. Twenty-four bytes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Succ {
    /// The first `len` entries are the successors.
    Inline(u8, [StateIndex; INLINE_SUCC]),
    /// More than [`INLINE_SUCC`] successors.
    Heap(Box<[StateIndex]>),
}

impl Succ {
    /// The bytes it holds on the heap.
    pub fn heap_bytes(&self) -> usize {
        match self {
            Succ::Inline(..) => 0,
            Succ::Heap(b) => b.len() * size_of::<StateIndex>(),
        }
    }
}

impl Deref for Succ {
    type Target = [StateIndex];
    #[inline]
    fn deref(&self) -> &[StateIndex] {
        match self {
            Succ::Inline(len, ids) => &ids[..*len as usize],
            Succ::Heap(b) => b,
        }
    }
}

impl From<&[StateIndex]> for Succ {
    fn from(v: &[StateIndex]) -> Self {
        if v.len() <= INLINE_SUCC {
            let mut ids = [0; INLINE_SUCC];
            ids[..v.len()].copy_from_slice(v);
            Succ::Inline(v.len() as u8, ids)
        } else {
            Succ::Heap(v.into())
        }
    }
}

impl From<Vec<StateIndex>> for Succ {
    fn from(v: Vec<StateIndex>) -> Self {
        if v.len() <= INLINE_SUCC {
            Succ::from(v.as_slice())
        } else {
            Succ::Heap(v.into_boxed_slice())
        }
    }
}

/// A transition's outcome labels, parallel to its successors: one list shared by all the
/// transitions with the same labels (a thin pointer, eight bytes).
pub type Outcomes = Arc<Vec<StepOutcome>>;

/// The applicable steps of a state, shared by the states with the same ones (most states of a
/// task have one of few sets of applicable actions).
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct StepList {
    actions: Box<[ActionId]>,
    /// Where each step's actions start, with a final end marker; empty when every step is a
    /// single action (then step `k` is `actions[k]`).
    starts: Box<[u32]>,
}

impl StepList {
    /// The list of `steps`, in order.
    pub fn new(steps: &[Vec<ActionId>]) -> Self {
        let mut actions = Vec::with_capacity(steps.len());
        let mut starts = Vec::new();
        if steps.iter().all(|s| s.len() == 1) {
            actions.extend(steps.iter().map(|s| s[0]));
        } else {
            starts.reserve(steps.len() + 1);
            starts.push(0);
            for step in steps {
                actions.extend_from_slice(step);
                starts.push(actions.len() as u32);
            }
        }
        StepList {
            actions: actions.into_boxed_slice(),
            starts: starts.into_boxed_slice(),
        }
    }

    /// Returns the number of steps.
    pub fn len(&self) -> usize {
        if self.starts.is_empty() {
            self.actions.len()
        } else {
            self.starts.len() - 1
        }
    }

    /// Returns whether there are no steps.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Returns the actions of step `k`.
    #[inline]
    pub fn step(&self, k: usize) -> &[ActionId] {
        if self.starts.is_empty() {
            std::slice::from_ref(&self.actions[k])
        } else {
            &self.actions[self.starts[k] as usize..self.starts[k + 1] as usize]
        }
    }

    /// The bytes its slices hold.
    pub fn heap_bytes(&self) -> usize {
        self.actions.len() * size_of::<ActionId>() + self.starts.len() * size_of::<u32>()
    }
}

/// Interns shared lists: equal values get one `Arc`. Keeps its own byte count (`bytes` gives
/// the size of each new value's heap part).
pub struct Interner<T: ?Sized> {
    table: HashTable<Arc<T>>,
    held: usize,
}

impl<T: ?Sized> Default for Interner<T> {
    fn default() -> Self {
        Interner {
            table: HashTable::new(),
            held: 0,
        }
    }
}

impl<T: ?Sized + Hash + Eq> Interner<T> {
    /// Returns the shared copy of `value`, adding it (made by `make`, sized by `bytes`) if new.
    pub fn share(
        &mut self,
        value: &T,
        make: impl FnOnce(&T) -> Arc<T>,
        bytes: impl FnOnce(&T) -> usize,
    ) -> Arc<T> {
        let hash_of = |v: &T| rustc_hash::FxBuildHasher.hash_one(v);
        let entry = self.table.entry(
            hash_of(value),
            |held| *value == **held,
            |held| rustc_hash::FxBuildHasher.hash_one(&**held),
        );
        match entry {
            Entry::Occupied(e) => e.get().clone(),
            Entry::Vacant(e) => {
                let shared = make(value);
                // The `Arc`'s two counters and the value itself, with its heap part.
                self.held += 2 * size_of::<usize>() + size_of_val(&*shared) + bytes(&shared);
                e.insert(shared.clone());
                shared
            }
        }
    }

    /// The bytes it holds: the table and the values.
    pub fn bytes(&self) -> usize {
        self.table.allocation_size() + self.held
    }

    /// Recounts [`bytes`](Self::bytes) from the values (for checking the running count).
    pub fn recount(&self, bytes: impl Fn(&T) -> usize) -> usize {
        self.table.allocation_size()
            + self
                .table
                .iter()
                .map(|v| 2 * size_of::<usize>() + size_of_val(&**v) + bytes(v))
                .sum::<usize>()
    }

    /// Returns the number of distinct values.
    pub fn len(&self) -> usize {
        self.table.len()
    }

    /// Returns whether it holds no value.
    pub fn is_empty(&self) -> bool {
        self.table.is_empty()
    }
}

/// The bytes an outcome list's labels hold on the heap (the vector's slots and each label's).
pub fn outcome_heap_bytes(list: &Vec<StepOutcome>) -> usize {
    list.capacity() * size_of::<StepOutcome>()
        + list
            .iter()
            .map(|o| {
                o.choices.capacity() * size_of::<u16>()
                    + o.observed.capacity() * size_of::<epicycle_task::Literal>()
            })
            .sum::<usize>()
}

/// The helpful actions of the evaluated states, by state: a slot per state (four bytes) naming
/// one of the distinct lists, each stored once. Replaces a hash map from state to boxed list,
/// which cost some 50 bytes per evaluated state in table and allocation; states with the same
/// relaxed plan share the list.
#[derive(Default)]
pub struct HelpfulActions {
    slot: Vec<u32>,
    lists: Vec<Arc<[ActionId]>>,
    index: HashTable<u32>,
}

/// The slot of a state with no helpful actions recorded.
const NO_LIST: u32 = u32::MAX;

impl HelpfulActions {
    /// The helpful actions recorded for `s`.
    #[inline]
    pub fn get(&self, s: &StateIndex) -> Option<&Arc<[ActionId]>> {
        match self.slot.get(*s as usize) {
            Some(&k) if k != NO_LIST => Some(&self.lists[k as usize]),
            _ => None,
        }
    }

    /// Records `actions` as the helpful actions of `s` (replacing any).
    pub fn insert(&mut self, s: StateIndex, actions: &[ActionId]) {
        let hash_of = |v: &[ActionId]| rustc_hash::FxBuildHasher.hash_one(v);
        let lists = &self.lists;
        let entry = self.index.entry(
            hash_of(actions),
            |&k| *lists[k as usize] == *actions,
            |&k| hash_of(&lists[k as usize]),
        );
        let k = match entry {
            Entry::Occupied(e) => *e.get(),
            Entry::Vacant(e) => {
                let k = self.lists.len() as u32;
                e.insert(k);
                self.lists.push(actions.into());
                k
            }
        };
        let s = s as usize;
        if self.slot.len() <= s {
            self.slot.resize(s + 1, NO_LIST);
        }
        self.slot[s] = k;
    }

    /// Returns the number of distinct lists.
    pub fn distinct(&self) -> usize {
        self.lists.len()
    }
}
