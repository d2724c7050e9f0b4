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

/// How many of a node's rarest literals besides its key are tested before its own words are
/// read: the first picks its bucket's part, the others are kept in its entry.
const GUARDS: usize = 2;

/// A node as filed: its distance to the goal, its place in the order of filing (which breaks
/// ties between equally near nodes, so that the first filed wins, as when buckets were scanned
/// in filing order) and its rarest literal after the ones its bucket and part are keyed on.
/// The guard test is exact (a state that misses one cannot know all of the node) and reads only
/// the looked-up state, already in cache, where the full check reads the node from the arena.
#[derive(Clone, Copy, Debug)]
struct Entry {
    r: StateIndex,
    dist: u32,
    seq: u32,
    guard: Option<Literal>,
}

/// The nodes filed under one literal, in parts by their rarest other literal: a lookup skips
/// a part whose literal the state does not know without reading its entries (on colorballs-07-4
/// a bucket holds about ten times as many nodes as parts). The entries stay in one vector,
/// part after part (each part's filing order kept), so that a bucket of one-node parts reads
/// as the flat list did (triangle-tireworld: a vector per part was 8 % slower there).
#[derive(Default)]
struct Bucket {
    entries: Vec<Entry>,
    /// Each part's literal and the end of its entries (it starts where the one before ends).
    parts: Vec<(Option<Literal>, u32)>,
    len: usize,
}

impl Bucket {
    fn push(&mut self, guard: Option<Literal>, entry: Entry) {
        self.len += 1;
        match self.parts.iter().position(|&(g, _)| g == guard) {
            Some(p) => {
                self.entries.insert(self.parts[p].1 as usize, entry);
                for part in &mut self.parts[p..] {
                    part.1 += 1;
                }
            }
            None => {
                self.entries.push(entry);
                self.parts.push((guard, self.entries.len() as u32));
            }
        }
    }

    fn remove(&mut self, r: StateIndex) {
        let Some(i) = self.entries.iter().position(|e| e.r == r) else {
            return;
        };
        self.entries.remove(i);
        self.len -= 1;
        let mut start = 0;
        for part in &mut self.parts {
            if part.1 as usize > i {
                part.1 -= 1;
            }
        }
        self.parts.retain(|&(_, end)| {
            let empty = end == start;
            start = end;
            !empty
        });
    }
}

/// The live nodes of a partial-state policy, filed by one literal each so that finding the
/// nodes a state knows all of looks only at the nodes whose literal the state knows. A node is
/// filed under a true literal when it knows one: a state knows few fluents true, so a lookup
/// visits few buckets.
#[derive(Default)]
pub(super) struct Nodes {
    pub(super) info: FxHashMap<StateIndex, NodeInfo>,
    /// Nodes by the fluent of their positive key literal, with their distance to the goal.
    by_true: Vec<Bucket>,
    /// Nodes that know no fluent true, by their negative key literal.
    by_false: FxHashMap<Literal, Bucket>,
    /// The keys of non-empty `by_false` buckets.
    false_keys: Vec<Literal>,
    /// Nodes that know nothing (they handle every state).
    anywhere: Bucket,
    /// Nodes filed so far (the next one's `seq`).
    filed: u32,
    /// Full entailment checks `find` made, and entries whose guard it tested (for the tests).
    #[cfg(test)]
    checks: std::sync::atomic::AtomicUsize,
    #[cfg(test)]
    tested: std::sync::atomic::AtomicUsize,
    /// Retired nodes and the nodes that replaced them.
    pub(super) replaced: FxHashMap<StateIndex, StateIndex>,
    /// The node each (node, outcome) leads to: the one its witness's outcome is handled by.
    pub(super) edges: FxHashMap<(StateIndex, u32), StateIndex>,
}

impl Nodes {
    /// Returns the node closest to the goal among those `state` knows all of, and nearer the goal
    /// than `bound` steps; of equally near ones, the first in the order of the buckets (nodes
    /// that know nothing, then by positive key fluent, then negative keys) and of filing.
    pub(super) fn find<'s>(
        &self,
        graph: &SearchGraph,
        state: impl Into<Knowledge<'s>>,
        bound: Option<u32>,
    ) -> Option<StateIndex> {
        let state = state.into();
        // (distance, bucket rank and filing order, node); a bound is an entry no node beats at
        // its distance (ranks start at 1).
        let mut best: Option<(u32, u64, StateIndex)> = bound.map(|b| (b, 0, StateIndex::MAX));
        let mut consider = |bucket: &Bucket, rank: u64| {
            let mut start = 0;
            for &(guard, end) in &bucket.parts {
                let entries = &bucket.entries[start as usize..end as usize];
                start = end;
                if guard.is_some_and(|l| !state.knows(l)) {
                    continue;
                }
                for e in entries {
                    let order = rank << 32 | u64::from(e.seq);
                    if best.is_some_and(|(bd, bo, _)| (bd, bo) <= (e.dist, order)) {
                        continue;
                    }
                    #[cfg(test)]
                    self.tested
                        .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    if e.guard.is_some_and(|l| !state.knows(l)) {
                        continue;
                    }
                    #[cfg(test)]
                    self.checks
                        .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    if graph.state(e.r).is_entailed_by(state) {
                        best = Some((e.dist, order, e.r));
                    }
                }
            }
        };
        consider(&self.anywhere, 1);
        let words = state.words();
        for (w, &word) in words[..words.len() / 2].iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let f = w * 64 + bits.trailing_zeros() as usize;
                bits &= bits - 1;
                if let Some(bucket) = self.by_true.get(f) {
                    consider(bucket, 2 + f as u64);
                }
            }
        }
        let after_true = 2 + self.by_true.len() as u64;
        for (i, key) in self.false_keys.iter().enumerate() {
            if state.knows(*key) {
                consider(&self.by_false[key], after_true + i as u64);
            }
        }
        best.map(|(_, _, r)| r).filter(|&r| r != StateIndex::MAX)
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
            self.by_true.get(l.fluent.index()).map_or(0, |b| b.len)
        } else {
            self.by_false.get(&l).map_or(0, |b| b.len)
        }
    }

    fn bucket(&mut self, key: Option<Literal>) -> &mut Bucket {
        match key {
            None => &mut self.anywhere,
            Some(l) if l.positive => {
                let f = l.fluent.index();
                if self.by_true.len() <= f {
                    self.by_true.resize_with(f + 1, Bucket::default);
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
        let entry = Entry {
            r,
            dist: info.dist,
            seq: self.filed,
            guard: guards[1],
        };
        self.filed += 1;
        self.bucket(info.key).push(guards[0], entry);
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
        bucket.remove(r);
        let now_empty = bucket.len == 0;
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
        // Each node's first guard keys a part of the bucket, skipped as a whole: when the
        // entries of a bucket were one list, all 40 guards were tested.
        assert_eq!(nodes.tested.load(Ordering::Relaxed), 0);
    }

    #[test]
    fn equally_near_nodes_are_found_in_filing_order_across_parts() {
        // Fluents p, a, b, c. Nodes 1 and 3 share their rarest literal ¬a (one part of p's
        // bucket), node 2 has ¬b; three more states make ¬b and ¬c common.
        let lit = |f: u32, positive: bool| Literal {
            fluent: FluentId(f),
            positive,
        };
        let state = |ls: &[Literal]| {
            let mut s = KnowledgeState::unknown(4);
            for &l in ls {
                s.set(l);
            }
            s
        };
        let (p, na, nb, nc) = (lit(0, true), lit(1, false), lit(2, false), lit(3, false));
        let mut graph = SearchGraph::default();
        let n1 = graph.intern(state(&[p, na, nc])).0;
        let n2 = graph.intern(state(&[p, nb])).0;
        let n3 = graph.intern(state(&[p, na])).0;
        for _ in 0..3 {
            graph.intern(state(&[nb, nc]));
            graph.intern(state(&[lit(1, true), nb, nc]));
        }
        let mut nodes = Nodes::default();
        for r in [n1, n2, n3] {
            nodes.add(&graph, r, 5);
        }
        assert_eq!(nodes.by_true[0].parts.len(), 2, "parts of p's bucket");
        // Knows p, ¬a, ¬b and c: nodes 2 and 3 match; node 2 was filed first.
        let s = state(&[p, na, nb, lit(3, true)]);
        assert_eq!(nodes.find(&graph, &s, None), Some(n2));
        assert_eq!(nodes.find(&graph, &s, Some(5)), None);
        nodes.remove(n2);
        assert_eq!(nodes.find(&graph, &s, None), Some(n3));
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
