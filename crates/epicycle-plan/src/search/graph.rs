//! The explicit part of the knowledge-state graph that the search has built so far.
//!
//! Memory: the states' words are packed in one vector with a fixed stride ([`StateArena`]) and
//! interned through a table of indices, so each state is stored once, with no allocation of its
//! own; readers get a borrowed [`Knowledge`]. The graph keeps its own accounting of what it
//! holds ([`SearchGraph::memory`]), updated as it grows rather than recomputed, because the
//! search asks for it every few hundred expansions.

use super::compact::{outcome_heap_bytes, Interner};
pub use super::compact::{Outcomes, Step, StepList, Succ};
use epicycle_task::{ActionId, Knowledge, KnowledgeState, StepOutcome};
use hashbrown::hash_table::{Entry, HashTable};
use std::hash::BuildHasher;
use std::mem::size_of;
use std::sync::Arc;

/// Index of a state in the [`SearchGraph`].
pub type StateIndex = u32;

/// One applicable step of an expanded state. Fifty-six bytes and, for a step of one action
/// with at most [`compact::INLINE_SUCC`](super::compact::INLINE_SUCC) outcomes, no allocation
/// of its own.
#[derive(Clone, Debug)]
pub struct Transition {
    /// The actions, or empty for the free *forget* transition that drops stale knowledge of
    /// non-inertial fluents.
    pub step: Step,
    /// One successor per outcome.
    pub succ: Succ,
    /// The outcome labels, parallel to `succ`: one shared list for all the transitions with
    /// the same labels (see [`SearchGraph::share_outcomes`]; few lists are distinct, and a
    /// list of its own cost a transition more than everything else in it).
    pub outcomes: Outcomes,
    /// Whether the step's branching is fair (see `epicycle_task::Successors::fair`).
    pub fair: bool,
}

impl Transition {
    /// Returns whether this is the free forget transition.
    pub fn is_forget(&self) -> bool {
        self.step.is_empty()
    }

    /// The bytes its steps and successors hold on the heap beyond the struct (the struct
    /// itself is counted by the slice it is in, the shared outcome list by the graph).
    fn heap_bytes(&self) -> usize {
        self.step.heap_bytes() + self.succ.heap_bytes()
    }
}

/// What the search knows about a state (forty bytes).
#[derive(Clone, Debug, Default)]
pub struct StateInfo {
    /// Whether the goal is known to hold.
    pub goal: bool,
    /// Whether its transitions have been generated.
    pub expanded: bool,
    /// Whether it is a proven dead end (the relaxation cannot reach the goal).
    pub dead: bool,
    /// Heuristic value.
    pub h: u32,
    /// Depth at which it was first generated.
    pub g: u32,
    /// Its transitions, once expanded (add them with [`SearchGraph::push_transition`], which
    /// keeps the accounting). A boxed slice of exactly their number: a state gets its
    /// transitions one at a time, and a vector's spare capacity (four at its first push) was
    /// the largest part of their memory on lazily expanded states.
    pub transitions: Box<[Transition]>,
    /// The steps found applicable and not all turned into transitions yet (lazy expansion; set
    /// and dropped with [`SearchGraph::set_lazy`] and [`SearchGraph::drop_lazy`]).
    pub lazy: Option<Box<LazySteps>>,
}

/// The applicable steps of a lazily expanded state. A step becomes a transition when a search
/// first follows it; the state counts as expanded once all have.
#[derive(Clone, Debug)]
pub struct LazySteps {
    /// The steps, shared with the other states that have the same (see
    /// [`SearchGraph::share_steps`]).
    pub steps: Arc<StepList>,
    /// The transition of each step: [`PENDING`] until materialised, [`USELESS`] when the step
    /// changes nothing or cannot be applied.
    pub transition: Box<[u32]>,
    /// Steps not materialised yet.
    pub pending: u32,
}

/// A lazy step not yet turned into a transition.
pub const PENDING: u32 = u32::MAX;
/// A lazy step that gives no transition.
pub const USELESS: u32 = u32::MAX - 1;

impl LazySteps {
    /// All of `steps`, pending.
    pub fn new(steps: Arc<StepList>) -> Self {
        let n = steps.len();
        LazySteps {
            steps,
            transition: vec![PENDING; n].into_boxed_slice(),
            pending: n as u32,
        }
    }

    /// Returns the number of steps.
    pub fn len(&self) -> usize {
        self.transition.len()
    }

    /// Returns whether there are no steps.
    pub fn is_empty(&self) -> bool {
        self.transition.is_empty()
    }

    /// Returns the actions of step `k`.
    #[inline]
    pub fn step(&self, k: usize) -> &[ActionId] {
        self.steps.step(k)
    }

    /// The bytes it holds of its own: the box, the transition slots, and the step list when
    /// it is not shared (an interned list, counted once by the graph, is also held by its
    /// table, so its count never falls to one).
    fn bytes(&self) -> usize {
        let own = if Arc::strong_count(&self.steps) == 1 {
            2 * size_of::<usize>() + size_of::<StepList>() + self.steps.heap_bytes()
        } else {
            0
        };
        size_of::<LazySteps>() + self.transition.len() * size_of::<u32>() + own
    }
}

/// The states' words, packed one after another with a fixed stride (every state of a task has
/// the same number of words).
#[derive(Default)]
pub struct StateArena {
    words: Vec<u64>,
    stride: usize,
    len: usize,
}

impl StateArena {
    /// Returns state `i`.
    #[inline]
    pub fn get(&self, i: StateIndex) -> Knowledge<'_> {
        let at = i as usize * self.stride;
        Knowledge::from_words(&self.words[at..at + self.stride])
    }

    /// Returns the number of states.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Returns whether there are no states.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Iterates over the states in index order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = Knowledge<'_>> + '_ {
        (0..self.len as StateIndex).map(|i| self.get(i))
    }

    fn push(&mut self, state: Knowledge<'_>) -> StateIndex {
        let words = state.words();
        if self.len == 0 {
            self.stride = words.len();
        }
        // Mixed sizes would make every later index read the wrong words.
        assert_eq!(words.len(), self.stride, "states of one task have one size");
        self.words.extend_from_slice(words);
        self.len += 1;
        (self.len - 1) as StateIndex
    }

    /// The bytes its vector holds.
    fn bytes(&self) -> usize {
        self.words.capacity() * size_of::<u64>()
    }
}

/// What the graph holds, in bytes, by part (its own accounting: the capacities of its vectors
/// and tables, not what the allocator adds).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GraphMemory {
    /// The packed states.
    pub states: usize,
    /// The interning table.
    pub index: usize,
    /// The transitions: the per-state slices, what their long steps and successor lists
    /// hold, and the shared outcome lists.
    pub transitions: usize,
    /// The per-state [`StateInfo`] records.
    pub info: usize,
    /// Lazy steps not dropped yet, and the shared step lists.
    pub lazy: usize,
}

impl GraphMemory {
    /// The sum of the parts.
    pub fn total(&self) -> usize {
        self.states + self.index + self.transitions + self.info + self.lazy
    }
}

/// Interned states and their transitions.
#[derive(Default)]
pub struct SearchGraph {
    /// The states, by index (see also [`SearchGraph::state`]).
    pub states: StateArena,
    /// Per-state search data, parallel to `states`.
    pub info: Vec<StateInfo>,
    index: HashTable<StateIndex>,
    /// Number of transitions stored.
    pub transition_count: usize,
    transition_bytes: usize,
    lazy_bytes: usize,
    /// The distinct outcome lists of the transitions.
    outcome_lists: Interner<Vec<StepOutcome>>,
    /// The distinct step lists of the lazy steps.
    step_lists: Interner<StepList>,
}

fn hash(state: Knowledge<'_>) -> u64 {
    rustc_hash::FxBuildHasher.hash_one(state.words())
}

impl SearchGraph {
    /// Returns the index of `state`, inserting it if new (the flag says whether it was new).
    pub fn intern(&mut self, state: KnowledgeState) -> (StateIndex, bool) {
        self.intern_view(state.view())
    }

    /// As [`intern`](Self::intern), copying a borrowed state's words.
    pub fn intern_view(&mut self, state: Knowledge<'_>) -> (StateIndex, bool) {
        let states = &self.states;
        let entry = self.index.entry(
            hash(state),
            |&i| states.get(i) == state,
            |&i| hash(states.get(i)),
        );
        match entry {
            Entry::Occupied(e) => (*e.get(), false),
            Entry::Vacant(e) => {
                let i = self.states.len() as StateIndex;
                e.insert(i);
                self.states.push(state);
                self.info.push(StateInfo::default());
                (i, true)
            }
        }
    }

    /// Returns the index of `state` if it is interned.
    pub fn find<'s>(&self, state: impl Into<Knowledge<'s>>) -> Option<StateIndex> {
        let state = state.into();
        self.index
            .find(hash(state), |&i| self.states.get(i) == state)
            .copied()
    }

    /// Returns state `i`.
    #[inline]
    pub fn state(&self, i: StateIndex) -> Knowledge<'_> {
        self.states.get(i)
    }

    /// Returns the number of states.
    pub fn len(&self) -> usize {
        self.states.len()
    }

    /// Returns whether the graph is empty.
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// Returns the shared copy of the outcome list `outcomes`, adding it if new.
    pub fn share_outcomes(&mut self, outcomes: Vec<StepOutcome>) -> Outcomes {
        self.outcome_lists
            .share(&outcomes, |o| Arc::new(o.clone()), outcome_heap_bytes)
    }

    /// Returns the shared copy of the step list `steps`, adding it if new.
    pub fn share_steps(&mut self, steps: StepList) -> Arc<StepList> {
        self.step_lists
            .share(&steps, |s| Arc::new(s.clone()), StepList::heap_bytes)
    }

    /// Appends a transition to state `s`; returns its index among `s`'s transitions.
    pub fn push_transition(&mut self, s: StateIndex, transition: Transition) -> u32 {
        let list = &mut self.info[s as usize].transitions;
        // One allocation of the new size and a move: states have few transitions.
        let mut grown = Vec::with_capacity(list.len() + 1);
        grown.extend(std::mem::take(list).into_vec());
        self.transition_bytes += transition.heap_bytes() + size_of::<Transition>();
        grown.push(transition);
        *list = grown.into_boxed_slice();
        self.transition_count += 1;
        (list.len() - 1) as u32
    }

    /// Sets the lazy steps of `s` (replacing any).
    pub fn set_lazy(&mut self, s: StateIndex, lazy: LazySteps) {
        self.drop_lazy(s);
        self.lazy_bytes += lazy.bytes();
        self.info[s as usize].lazy = Some(Box::new(lazy));
    }

    /// Drops the lazy steps of `s`, if any.
    pub fn drop_lazy(&mut self, s: StateIndex) {
        if let Some(old) = self.info[s as usize].lazy.take() {
            self.lazy_bytes -= old.bytes();
        }
    }

    /// Returns what the graph holds, by part.
    pub fn memory(&self) -> GraphMemory {
        GraphMemory {
            states: self.states.bytes(),
            index: self.index.allocation_size(),
            transitions: self.transition_bytes + self.outcome_lists.bytes(),
            info: self.info.capacity() * size_of::<StateInfo>(),
            lazy: self.lazy_bytes + self.step_lists.bytes(),
        }
    }

    /// Returns the memory the graph holds, in bytes ([`memory`](Self::memory)'s total).
    pub fn approximate_bytes(&self) -> usize {
        self.memory().total()
    }

    /// Recounts [`memory`](Self::memory) from every vector's capacity (linear in the graph's
    /// size; for checking the running accounting).
    pub fn recount_memory(&self) -> GraphMemory {
        let mut transitions = 0;
        let mut lazy = 0;
        for info in &self.info {
            transitions += info.transitions.len() * size_of::<Transition>();
            transitions += info
                .transitions
                .iter()
                .map(Transition::heap_bytes)
                .sum::<usize>();
            lazy += info.lazy.as_ref().map_or(0, |l| l.bytes());
        }
        transitions += self.outcome_lists.recount(outcome_heap_bytes);
        lazy += self.step_lists.recount(StepList::heap_bytes);
        GraphMemory {
            states: self.states.words.capacity() * size_of::<u64>(),
            index: self.index.allocation_size(),
            transitions,
            info: self.info.capacity() * size_of::<StateInfo>(),
            lazy,
        }
    }
}

#[cfg(test)]
#[path = "graph_tests.rs"]
mod tests;
