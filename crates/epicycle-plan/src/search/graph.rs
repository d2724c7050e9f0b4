//! The explicit part of the knowledge-state graph that the search has built so far.
//!
//! Memory: the states' words are packed in one vector with a fixed stride ([`StateArena`]) and
//! interned through a table of indices, so each state is stored once, with no allocation of its
//! own; readers get a borrowed [`Knowledge`]. The graph keeps its own accounting of what it
//! holds ([`SearchGraph::memory`]), updated as it grows rather than recomputed, because the
//! search asks for it every few hundred expansions.

use epicycle_task::{ActionId, Knowledge, KnowledgeState, Literal, StepOutcome};
use hashbrown::hash_table::{Entry, HashTable};
use std::hash::BuildHasher;
use std::mem::size_of;
use std::sync::Arc;

/// Index of a state in the [`SearchGraph`].
pub type StateIndex = u32;

/// One applicable step of an expanded state.
#[derive(Clone, Debug)]
pub struct Transition {
    /// The actions, or empty for the free *forget* transition that drops stale knowledge of
    /// non-inertial fluents.
    pub step: Box<[ActionId]>,
    /// One successor per outcome.
    pub succ: Box<[StateIndex]>,
    /// The outcome labels, parallel to `succ`: one shared list for all the transitions with
    /// the same labels (see [`SearchGraph::share_outcomes`]; few lists are distinct, and a
    /// list of its own cost a transition more than everything else in it).
    pub outcomes: Arc<[StepOutcome]>,
    /// Whether the step's branching is fair (see `epicycle_task::Successors::fair`).
    pub fair: bool,
}

impl Transition {
    /// Returns whether this is the free forget transition.
    pub fn is_forget(&self) -> bool {
        self.step.is_empty()
    }

    /// The bytes its boxed slices hold on the heap (the struct itself is counted by the
    /// vector it is in, the shared outcome list by the graph).
    fn heap_bytes(&self) -> usize {
        self.step.len() * size_of::<ActionId>() + self.succ.len() * size_of::<StateIndex>()
    }
}

/// What the search knows about a state.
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
    /// keeps the accounting).
    pub transitions: Vec<Transition>,
    /// The steps found applicable and not all turned into transitions yet (lazy expansion; set
    /// and dropped with [`SearchGraph::set_lazy`] and [`SearchGraph::drop_lazy`]).
    pub lazy: Option<Box<LazySteps>>,
}

/// The applicable steps of a lazily expanded state. A step becomes a transition when a search
/// first follows it; the state counts as expanded once all have.
#[derive(Clone, Debug, Default)]
pub struct LazySteps {
    /// The actions of step `k`: `actions[starts[k]..starts[k + 1]]`.
    pub actions: Vec<ActionId>,
    /// Where each step's actions start, with a final end marker.
    pub starts: Vec<u32>,
    /// The transition of each step: [`PENDING`] until materialised, [`USELESS`] when the step
    /// changes nothing or cannot be applied.
    pub transition: Vec<u32>,
    /// Steps not materialised yet.
    pub pending: usize,
}

/// A lazy step not yet turned into a transition.
pub const PENDING: u32 = u32::MAX;
/// A lazy step that gives no transition.
pub const USELESS: u32 = u32::MAX - 1;

impl LazySteps {
    /// Returns the number of steps.
    pub fn len(&self) -> usize {
        self.transition.len()
    }

    /// Returns whether there are no steps.
    pub fn is_empty(&self) -> bool {
        self.transition.is_empty()
    }

    /// Returns the actions of step `k`.
    pub fn step(&self, k: usize) -> &[ActionId] {
        &self.actions[self.starts[k] as usize..self.starts[k + 1] as usize]
    }

    /// The bytes it holds: the box and its vectors' capacities.
    fn bytes(&self) -> usize {
        size_of::<LazySteps>()
            + self.actions.capacity() * size_of::<ActionId>()
            + self.starts.capacity() * size_of::<u32>()
            + self.transition.capacity() * size_of::<u32>()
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
    /// The transitions: the per-state vectors and what their boxed slices hold.
    pub transitions: usize,
    /// The per-state [`StateInfo`] records.
    pub info: usize,
    /// Lazy steps not dropped yet.
    pub lazy: usize,
}

impl GraphMemory {
    /// The sum of the parts.
    pub fn total(&self) -> usize {
        self.states + self.index + self.transitions + self.info + self.lazy
    }
}

/// The bytes one shared outcome list holds: the `Arc`'s two counters and the labels with
/// what their vectors hold.
fn outcome_list_bytes(list: &[StepOutcome]) -> usize {
    let heap: usize = list
        .iter()
        .map(|o| {
            o.choices.capacity() * size_of::<u16>() + o.observed.capacity() * size_of::<Literal>()
        })
        .sum();
    2 * size_of::<usize>() + std::mem::size_of_val(list) + heap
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
    outcome_lists: HashTable<Arc<[StepOutcome]>>,
    outcome_list_bytes: usize,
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
    pub fn share_outcomes(&mut self, outcomes: Vec<StepOutcome>) -> Arc<[StepOutcome]> {
        let hash_of = |list: &[StepOutcome]| rustc_hash::FxBuildHasher.hash_one(list);
        let entry = self.outcome_lists.entry(
            hash_of(&outcomes),
            |list| **list == *outcomes,
            |list| hash_of(list),
        );
        match entry {
            Entry::Occupied(e) => e.get().clone(),
            Entry::Vacant(e) => {
                let list: Arc<[StepOutcome]> = outcomes.into();
                self.outcome_list_bytes += outcome_list_bytes(&list);
                e.insert(list.clone());
                list
            }
        }
    }

    /// Appends a transition to state `s`; returns its index among `s`'s transitions.
    pub fn push_transition(&mut self, s: StateIndex, transition: Transition) -> u32 {
        let list = &mut self.info[s as usize].transitions;
        let before = list.capacity();
        self.transition_bytes += transition.heap_bytes();
        list.push(transition);
        self.transition_bytes += (list.capacity() - before) * size_of::<Transition>();
        self.transition_count += 1;
        (list.len() - 1) as u32
    }

    /// Gives the transitions of a fully expanded state `s` back their spare capacity (a
    /// vector grows to four transitions at its first push; most states have fewer).
    pub fn shrink_transitions(&mut self, s: StateIndex) {
        let list = &mut self.info[s as usize].transitions;
        let before = list.capacity();
        list.shrink_to_fit();
        self.transition_bytes -= (before - list.capacity()) * size_of::<Transition>();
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
            transitions: self.transition_bytes
                + self.outcome_list_bytes
                + self.outcome_lists.allocation_size(),
            info: self.info.capacity() * size_of::<StateInfo>(),
            lazy: self.lazy_bytes,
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
            transitions += info.transitions.capacity() * size_of::<Transition>();
            transitions += info
                .transitions
                .iter()
                .map(Transition::heap_bytes)
                .sum::<usize>();
            lazy += info.lazy.as_ref().map_or(0, |l| l.bytes());
        }
        transitions += self.outcome_lists.allocation_size();
        transitions += self
            .outcome_lists
            .iter()
            .map(|l| outcome_list_bytes(l))
            .sum::<usize>();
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
