//! The live nodes of a partial-state policy (see `partial.rs`), indexed so that finding the
//! nodes a state knows all of is cheap.

use super::graph::{SearchGraph, StateIndex};
use epicycle_task::{Knowledge, Literal};
use rustc_hash::FxHashMap;

/// What the search keeps about a node.
#[derive(Clone, Copy, Debug)]
pub(super) struct NodeInfo {
    /// The literal it is filed under (`None`: it knows nothing).
    pub(super) key: Option<Literal>,
    /// Steps to the goal along the weak plan it was regressed from.
    pub(super) dist: u32,
    /// The full state it was regressed from, and the transition taken there.
    pub(super) witness: StateIndex,
    pub(super) witness_t: u32,
}

/// The live nodes of a partial-state policy, filed by one literal each so that finding the
/// nodes a state knows all of looks only at the nodes whose literal the state knows. A node is
/// filed under a true literal when it knows one: a state knows few fluents true, so a lookup
/// visits few buckets.
#[derive(Default)]
pub(super) struct Nodes {
    pub(super) info: FxHashMap<StateIndex, NodeInfo>,
    /// Nodes by the fluent of their positive key literal, with their distance to the goal.
    by_true: Vec<Vec<(StateIndex, u32)>>,
    /// Nodes that know no fluent true, by their negative key literal.
    by_false: FxHashMap<Literal, Vec<(StateIndex, u32)>>,
    /// The keys of non-empty `by_false` buckets.
    false_keys: Vec<Literal>,
    /// Nodes that know nothing (they handle every state).
    anywhere: Vec<(StateIndex, u32)>,
    /// Retired nodes and the nodes that replaced them.
    pub(super) replaced: FxHashMap<StateIndex, StateIndex>,
    /// The node each (node, outcome) leads to: the one its witness's outcome is handled by.
    pub(super) edges: FxHashMap<(StateIndex, u32), StateIndex>,
}

impl Nodes {
    /// Returns the node closest to the goal among those `state` knows all of, and nearer the goal
    /// than `bound` steps.
    pub(super) fn find<'s>(
        &self,
        graph: &SearchGraph,
        state: impl Into<Knowledge<'s>>,
        bound: Option<u32>,
    ) -> Option<StateIndex> {
        let state = state.into();
        let mut best: Option<(u32, StateIndex)> = bound.map(|b| (b, StateIndex::MAX));
        let mut consider = |candidates: &[(StateIndex, u32)]| {
            for &(r, d) in candidates {
                if best.is_some_and(|(bd, _)| bd <= d) {
                    continue;
                }
                if graph.state(r).is_entailed_by(state) {
                    best = Some((d, r));
                }
            }
        };
        consider(&self.anywhere);
        let words = state.words();
        for (w, &word) in words[..words.len() / 2].iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let f = w * 64 + bits.trailing_zeros() as usize;
                bits &= bits - 1;
                if let Some(bucket) = self.by_true.get(f) {
                    consider(bucket);
                }
            }
        }
        for key in &self.false_keys {
            if state.knows(*key) {
                consider(&self.by_false[key]);
            }
        }
        best.map(|(_, r)| r).filter(|&r| r != StateIndex::MAX)
    }

    /// Steps from node `r` to the goal, as filed.
    pub(super) fn dist(&self, r: StateIndex) -> u32 {
        self.info[&r].dist
    }

    /// Number of live nodes.
    pub(super) fn len(&self) -> usize {
        self.info.len()
    }

    fn bucket_len(&self, l: Literal) -> usize {
        if l.positive {
            self.by_true.get(l.fluent.index()).map_or(0, Vec::len)
        } else {
            self.by_false.get(&l).map_or(0, Vec::len)
        }
    }

    fn bucket(&mut self, key: Option<Literal>) -> &mut Vec<(StateIndex, u32)> {
        match key {
            None => &mut self.anywhere,
            Some(l) if l.positive => {
                let f = l.fluent.index();
                if self.by_true.len() <= f {
                    self.by_true.resize_with(f + 1, Vec::new);
                }
                &mut self.by_true[f]
            }
            Some(l) => self.by_false.entry(l).or_default(),
        }
    }

    pub(super) fn insert<'s>(
        &mut self,
        graph: &SearchGraph,
        state: impl Into<Knowledge<'s>>,
        r: StateIndex,
        mut info: NodeInfo,
    ) {
        let state = state.into();
        // A true literal if it has one: the one that the fewest of a sample of the states seen
        // so far know (a lookup visits its bucket only for them), then the smallest bucket.
        let stride = (graph.len() / 64).max(1);
        let sample: Vec<Knowledge<'_>> = graph.states.iter().step_by(stride).collect();
        info.key = state.literals().min_by_key(|&l| {
            let common = sample.iter().filter(|s| s.knows(l)).count();
            (!l.positive, common, self.bucket_len(l))
        });
        if let Some(l) = info.key.filter(|l| !l.positive) {
            if self.bucket_len(l) == 0 {
                self.false_keys.push(l);
            }
        }
        self.bucket(info.key).push((r, info.dist));
        self.info.insert(r, info);
    }

    /// Files node `r` (its own witness) at `dist` steps from the goal.
    pub(super) fn add(&mut self, graph: &SearchGraph, r: StateIndex, dist: u32) {
        let state = graph.state(r);
        let info = NodeInfo {
            key: None,
            dist,
            witness: r,
            witness_t: 0,
        };
        self.insert(graph, state, r, info);
    }

    pub(super) fn remove(&mut self, r: StateIndex) {
        let Some(info) = self.info.remove(&r) else {
            return;
        };
        let bucket = self.bucket(info.key);
        bucket.retain(|&(x, _)| x != r);
        let now_empty = bucket.is_empty();
        if let Some(l) = info.key.filter(|l| !l.positive && now_empty) {
            self.false_keys.retain(|&k| k != l);
        }
    }
}
