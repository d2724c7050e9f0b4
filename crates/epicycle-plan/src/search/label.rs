//! Fixpoint labelling of the explicit graph: which states are solved for each guarantee, and
//! the transition to take there.

use super::graph::{SearchGraph, StateIndex};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};

/// Solved states and the transition chosen at each.
pub struct Labels {
    /// Whether each state is solved.
    pub solved: Vec<bool>,
    /// The chosen transition (index into the state's transitions) at each solved non-goal state.
    pub policy: Vec<Option<u32>>,
    /// A progress measure of each solved state: worst-case steps (strong) or the layer in which
    /// it was solved (strong cyclic, weak). Replacing a successor by a solved state of no higher
    /// rank keeps a plan valid.
    pub rank: Vec<u32>,
}

struct Preds {
    /// For each state, the (state, transition, flat transition id) pairs with it as a successor.
    of: Vec<Vec<(StateIndex, u32, u32)>>,
    /// Flat transition id of the first transition of each state.
    offset: Vec<u32>,
    count: usize,
}

fn preds(graph: &SearchGraph) -> Preds {
    let n = graph.len();
    let mut of = vec![Vec::new(); n];
    let mut offset = Vec::with_capacity(n);
    let mut flat = 0u32;
    for (s, info) in graph.info.iter().enumerate() {
        offset.push(flat);
        if info.goal {
            flat += info.transitions.len() as u32;
            continue;
        }
        for (t, tr) in info.transitions.iter().enumerate() {
            for &c in tr.succ.iter() {
                of[c as usize].push((s as StateIndex, t as u32, flat));
            }
            flat += 1;
        }
    }
    Preds {
        of,
        offset,
        count: flat as usize,
    }
}

/// Labels states from which an acyclic plan reaches the goal, choosing at each the transition
/// with the fewest worst-case steps (Knuth's generalisation of Dijkstra's algorithm).
pub fn strong(graph: &SearchGraph) -> Labels {
    let n = graph.len();
    let p = preds(graph);
    let mut remaining = vec![0u32; p.count];
    for (s, info) in graph.info.iter().enumerate() {
        for (t, tr) in info.transitions.iter().enumerate() {
            remaining[(p.offset[s] + t as u32) as usize] = tr.succ.len() as u32;
        }
    }
    let mut solved = vec![false; n];
    let mut policy = vec![None; n];
    let mut best = vec![u32::MAX; n];
    let mut rank = vec![u32::MAX; n];
    let mut heap = BinaryHeap::new();
    for (s, info) in graph.info.iter().enumerate() {
        if info.goal {
            best[s] = 0;
            heap.push(Reverse((0u32, s as StateIndex, u32::MAX)));
        }
    }
    while let Some(Reverse((r, s, t))) = heap.pop() {
        let su = s as usize;
        if solved[su] || r > best[su] {
            continue;
        }
        solved[su] = true;
        rank[su] = r;
        if t != u32::MAX {
            policy[su] = Some(t);
        }
        for &(q, qt, flat) in &p.of[su] {
            let qu = q as usize;
            if solved[qu] {
                continue;
            }
            remaining[flat as usize] -= 1;
            if remaining[flat as usize] == 0 {
                let cost = u32::from(!graph.info[qu].transitions[qt as usize].is_forget());
                let v = r + cost;
                if v < best[qu] {
                    best[qu] = v;
                    heap.push(Reverse((v, q, qt)));
                }
            }
        }
    }
    Labels {
        solved,
        policy,
        rank,
    }
}

/// Labels states from which a strong cyclic plan exists under fairness: the greatest fixpoint
/// of the set of states from which the goal can be forced, where a fair transition needs all
/// successors inside the set and one closer to the goal, and an unfair one needs all successors
/// closer to the goal. The chosen transition at each state makes progress in that sense.
pub fn strong_cyclic(graph: &SearchGraph) -> Labels {
    let n = graph.len();
    let p = preds(graph);
    let mut y: Vec<bool> = graph.info.iter().map(|i| i.goal || i.expanded).collect();
    loop {
        let mut x = vec![false; n];
        let mut policy = vec![None; n];
        let mut rank = vec![u32::MAX; n];
        let mut remaining = vec![0u32; p.count];
        let mut enabled = vec![false; p.count];
        for (s, info) in graph.info.iter().enumerate() {
            if info.goal || !y[s] {
                continue;
            }
            for (t, tr) in info.transitions.iter().enumerate() {
                let f = (p.offset[s] + t as u32) as usize;
                enabled[f] = tr.succ.iter().all(|&c| y[c as usize]);
                remaining[f] = tr.succ.len() as u32;
            }
        }
        let mut queue = VecDeque::new();
        for (s, info) in graph.info.iter().enumerate() {
            if info.goal {
                x[s] = true;
                rank[s] = 0;
                queue.push_back(s as StateIndex);
            }
        }
        while let Some(s) = queue.pop_front() {
            let r = rank[s as usize];
            for &(q, qt, flat) in &p.of[s as usize] {
                let (qu, f) = (q as usize, flat as usize);
                if x[qu] || !enabled[f] {
                    continue;
                }
                let tr = &graph.info[qu].transitions[qt as usize];
                let progress = if tr.fair && tr.succ.len() > 1 {
                    true
                } else {
                    remaining[f] -= 1;
                    remaining[f] == 0
                };
                if progress {
                    x[qu] = true;
                    rank[qu] = r + 1;
                    policy[qu] = Some(qt);
                    queue.push_back(q);
                }
            }
        }
        if x == y {
            return Labels {
                solved: x,
                policy,
                rank,
            };
        }
        y = x;
    }
}

/// Labels states from which some sequence of outcomes reaches the goal (backward breadth-first).
pub fn weak(graph: &SearchGraph) -> Labels {
    let n = graph.len();
    let p = preds(graph);
    let mut solved = vec![false; n];
    let mut policy = vec![None; n];
    let mut rank = vec![u32::MAX; n];
    let mut queue = VecDeque::new();
    for (s, info) in graph.info.iter().enumerate() {
        if info.goal {
            solved[s] = true;
            rank[s] = 0;
            queue.push_back(s as StateIndex);
        }
    }
    while let Some(s) = queue.pop_front() {
        for &(q, qt, _) in &p.of[s as usize] {
            if !solved[q as usize] {
                solved[q as usize] = true;
                rank[q as usize] = rank[s as usize] + 1;
                policy[q as usize] = Some(qt);
                queue.push_back(q);
            }
        }
    }
    Labels {
        solved,
        policy,
        rank,
    }
}

/// The strong cyclic fixpoint with fairness on a policy graph: `nodes` are the reachable
/// nodes (indices below `n`), `step_of` gives a node's successors and whether its branching is
/// fair. νY. μX. goal ∪ {nodes with all successors in Y and, when fair, one in X, otherwise all in
/// X}. Returns which nodes are solved and the layer each was solved in.
pub(super) fn fair_fixpoint<'g>(
    n: usize,
    nodes: &[StateIndex],
    is_goal: impl Fn(StateIndex) -> bool,
    step_of: impl Fn(StateIndex) -> Option<(&'g [StateIndex], bool)>,
) -> (Vec<bool>, Vec<u32>) {
    use rustc_hash::{FxHashMap, FxHashSet};
    let mut preds: FxHashMap<StateIndex, Vec<StateIndex>> = FxHashMap::default();
    for &s in nodes {
        if let Some((succ, _)) = step_of(s) {
            for &c in succ {
                preds.entry(c).or_default().push(s);
            }
        }
    }
    let mut y: FxHashSet<StateIndex> = nodes
        .iter()
        .copied()
        .filter(|&s| is_goal(s) || step_of(s).is_some())
        .collect();
    loop {
        let mut rank = vec![u32::MAX; n];
        let mut x: FxHashSet<StateIndex> = FxHashSet::default();
        let mut remaining: FxHashMap<StateIndex, usize> = FxHashMap::default();
        let mut queue = std::collections::VecDeque::new();
        for &s in nodes {
            if is_goal(s) {
                x.insert(s);
                rank[s as usize] = 0;
                queue.push_back(s);
            }
        }
        while let Some(s) = queue.pop_front() {
            for &q in preds.get(&s).map(Vec::as_slice).unwrap_or(&[]) {
                if x.contains(&q) || !y.contains(&q) {
                    continue;
                }
                let (succ, fair) = step_of(q).expect("policy nodes have a step");
                if !succ.iter().all(|c| y.contains(c)) {
                    continue;
                }
                let progress = if fair && succ.len() > 1 {
                    true
                } else {
                    let r = remaining.entry(q).or_insert(succ.len());
                    *r -= 1;
                    *r == 0
                };
                if progress {
                    x.insert(q);
                    rank[q as usize] = rank[s as usize] + 1;
                    queue.push_back(q);
                }
            }
        }
        if x == y {
            let mut solved = vec![false; n];
            for &s in &x {
                solved[s as usize] = true;
            }
            return (solved, rank);
        }
        y = x;
    }
}
