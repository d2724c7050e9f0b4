//! The explicit part of the knowledge-state graph that the search has built so far.

use epicycle_task::{ActionId, KnowledgeState, StepOutcome};
use rustc_hash::FxHashMap;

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
    /// The outcome labels, parallel to `succ`.
    pub outcomes: Box<[StepOutcome]>,
    /// Whether the step's branching is fair (see `epicycle_task::Successors::fair`).
    pub fair: bool,
}

impl Transition {
    /// Returns whether this is the free forget transition.
    pub fn is_forget(&self) -> bool {
        self.step.is_empty()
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
    /// Its transitions, once expanded.
    pub transitions: Vec<Transition>,
    /// The steps found applicable and not all turned into transitions yet (lazy expansion).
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
}

/// Interned states and their transitions.
#[derive(Default)]
pub struct SearchGraph {
    /// The states, by index.
    pub states: Vec<KnowledgeState>,
    /// Per-state search data, parallel to `states`.
    pub info: Vec<StateInfo>,
    index: FxHashMap<KnowledgeState, StateIndex>,
    /// Number of transitions stored.
    pub transition_count: usize,
    /// Bytes held by lazy steps.
    pub lazy_bytes: usize,
}

impl SearchGraph {
    /// Returns the index of `state`, inserting it if new (the flag says whether it was new).
    pub fn intern(&mut self, state: KnowledgeState) -> (StateIndex, bool) {
        if let Some(&i) = self.index.get(&state) {
            return (i, false);
        }
        let i = self.states.len() as StateIndex;
        self.index.insert(state.clone(), i);
        self.states.push(state);
        self.info.push(StateInfo::default());
        (i, true)
    }

    /// Returns the index of `state` if it is interned.
    pub fn find(&self, state: &KnowledgeState) -> Option<StateIndex> {
        self.index.get(state).copied()
    }

    /// Returns the number of states.
    pub fn len(&self) -> usize {
        self.states.len()
    }

    /// Returns whether the graph is empty.
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// Returns an estimate of the memory the graph holds, in bytes.
    pub fn approximate_bytes(&self) -> usize {
        let state_bytes = self.states.first().map_or(0, |s| s.byte_size());
        self.states.len() * (2 * state_bytes + 2 * 16 + 8 + std::mem::size_of::<StateInfo>())
            + self.transition_count * (std::mem::size_of::<Transition>() + 24)
            + self.lazy_bytes
    }
}
