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

/// How many of a node's rarest literals besides its key are kept in its bucket entry.
const GUARDS: usize = 2;

/// A node as filed in a bucket: its distance to the goal and a few of its literals that few
/// states know, tested against the looked-up state before the node's own words are read. The
/// test is exact (a state that misses one cannot know all of the node) and reads only the
/// looked-up state, already in cache, where the full check reads the node from the arena.
#[derive(Clone, Copy, Debug)]
struct Entry {
    r: StateIndex,
    dist: u32,
    guards: [Option<Literal>; GUARDS],
}

/// The live nodes of a partial-state policy, filed by one literal each so that finding the
/// nodes a state knows all of looks only at the nodes whose literal the state knows. A node is
/// filed under a true literal when it knows one: a state knows few fluents true, so a lookup
/// visits few buckets.
#[derive(Default)]
pub(super) struct Nodes {
    pub(super) info: FxHashMap<StateIndex, NodeInfo>,
    /// Nodes by the fluent of their positive key literal, with their distance to the goal.
    by_true: Vec<Vec<Entry>>,
    /// Nodes that know no fluent true, by their negative key literal.
    by_false: FxHashMap<Literal, Vec<Entry>>,
    /// The keys of non-empty `by_false` buckets.
    false_keys: Vec<Literal>,
    /// Nodes that know nothing (they handle every state).
    anywhere: Vec<Entry>,
    /// Full entailment checks `find` made (for the tests of the guards).
    #[cfg(test)]
    checks: std::sync::atomic::AtomicUsize,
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
        let mut consider = |candidates: &[Entry]| {
            for e in candidates {
                if best.is_some_and(|(bd, _)| bd <= e.dist) {
                    continue;
                }
                if !e.guards.iter().flatten().all(|&l| state.knows(l)) {
                    continue;
                }
                #[cfg(test)]
                self.checks
                    .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                if graph.state(e.r).is_entailed_by(state) {
                    best = Some((e.dist, e.r));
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

    fn bucket(&mut self, key: Option<Literal>) -> &mut Vec<Entry> {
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
        // By index: stepping the arena's iterator reads every state it skips, which made each
        // insertion linear in the graph (a tenth of colorballs-04-4's time).
        let sample: Vec<Knowledge<'_>> = (0..graph.len())
            .step_by(stride)
            .map(|i| graph.state(i as StateIndex))
            .collect();
        let mut ranked: Vec<(usize, Literal)> = state
            .literals()
            .map(|l| (sample.iter().filter(|s| s.knows(l)).count(), l))
            .collect();
        info.key = ranked
            .iter()
            .min_by_key(|&&(common, l)| (!l.positive, common, self.bucket_len(l)))
            .map(|&(_, l)| l);
        ranked.retain(|&(_, l)| Some(l) != info.key);
        ranked.sort_unstable_by_key(|&(common, l)| (common, l.fluent.index(), l.positive));
        let mut guards = [None; GUARDS];
        for (g, &(_, l)) in guards.iter_mut().zip(ranked.iter()) {
            *g = Some(l);
        }
        if let Some(l) = info.key.filter(|l| !l.positive) {
            if self.bucket_len(l) == 0 {
                self.false_keys.push(l);
            }
        }
        self.bucket(info.key).push(Entry {
            r,
            dist: info.dist,
            guards,
        });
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
        bucket.retain(|e| e.r != r);
        let now_empty = bucket.is_empty();
        if let Some(l) = info.key.filter(|l| !l.positive && now_empty) {
            self.false_keys.retain(|&k| k != l);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use epicycle_task::{FluentId, KnowledgeState};
    use std::sync::atomic::Ordering;

    /// Node `i` knows `p` and not `q_i`, as in colorballs, where every node knows where the
    /// robot is and the nodes differ in which cells they know empty: all of them are filed
    /// under `p`, and a state that knows every `q_i` true matches none of them.
    fn graph_and_nodes(n: u32) -> (SearchGraph, Nodes, Vec<StateIndex>) {
        let fluents = n as usize + 1;
        let p = Literal::pos(FluentId(0));
        let mut graph = SearchGraph::default();
        let mut nodes = Nodes::default();
        let mut rs = Vec::new();
        for i in 0..n {
            let mut s = KnowledgeState::unknown(fluents);
            s.set(p);
            s.set(Literal::neg(FluentId(1 + i)));
            let (r, _) = graph.intern(s);
            rs.push(r);
        }
        for (i, &r) in rs.iter().enumerate() {
            nodes.add(&graph, r, i as u32);
        }
        (graph, nodes, rs)
    }

    #[test]
    fn guards_spare_the_full_check_of_nodes_a_state_cannot_know() {
        let (graph, nodes, _) = graph_and_nodes(40);
        let mut s = KnowledgeState::unknown(41);
        s.set(Literal::pos(FluentId(0)));
        for i in 1..=40 {
            s.set(Literal::pos(FluentId(i)));
        }
        assert_eq!(nodes.find(&graph, &s, None), None);
        // Without the guards every node filed under `p` was read from the arena: 40 checks.
        assert_eq!(nodes.checks.load(Ordering::Relaxed), 0);
    }

    #[test]
    fn guards_keep_the_answer() {
        let (graph, nodes, rs) = graph_and_nodes(40);
        let mut s = KnowledgeState::unknown(41);
        s.set(Literal::pos(FluentId(0)));
        for i in 1..=40 {
            // Knows q_7 and q_20 false: nodes 6 and 19; 6 is nearer the goal.
            s.set(if i == 7 || i == 20 {
                Literal::neg(FluentId(i))
            } else {
                Literal::pos(FluentId(i))
            });
        }
        assert_eq!(nodes.find(&graph, &s, None), Some(rs[6]));
        assert_eq!(nodes.find(&graph, &s, Some(6)), None);
        assert_eq!(nodes.find(&graph, &s, Some(20)), Some(rs[6]));
        assert_eq!(nodes.checks.load(Ordering::Relaxed), 2);
    }
}
