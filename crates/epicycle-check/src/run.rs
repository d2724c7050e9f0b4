//! Running a plan: the graph of (plan node, world) configurations reachable from the initial
//! worlds, and the guarantee read off it.

use crate::plan::{Claim, Node, Plan};
use crate::world::{
    alternatives, atom_name, binding, effect_atoms, formula_atoms, holds, lit_name, product, Lit,
    Rules, Unsupported, World,
};
use epicycle_lang::model::{GroundAtom, Model};
use rustc_hash::FxHashMap as HashMap;
use std::collections::{BTreeSet, VecDeque};

/// One configuration's expansion.
pub struct Expanded {
    /// The node is a goal node and the goal holds in the world.
    pub goal: bool,
    /// What is wrong here, if anything.
    pub fail: Option<String>,
    /// Per successor world of the step (an alternative), the configurations of the edges that
    /// fit it: the executor, which knows the outcome, takes one of them.
    pub alts: Vec<Vec<usize>>,
}

/// The configuration graph.
pub struct Graph<'a> {
    model: &'a Model,
    plan: &'a Plan,
    rules: &'a Rules<'a>,
    non_inertial: Vec<GroundAtom>,
    /// Interned worlds.
    pub worlds: Vec<World>,
    world_ids: HashMap<World, usize>,
    /// Configurations: (node, world id).
    pub configs: Vec<(usize, usize)>,
    config_ids: HashMap<(usize, usize), usize>,
    /// Expansions, parallel to `configs`.
    pub expanded: Vec<Expanded>,
    /// The configuration each one was first reached from (for printing runs).
    pub parent: Vec<Option<usize>>,
    sensed: HashMap<usize, BTreeSet<GroundAtom>>,
}

impl<'a> Graph<'a> {
    /// An empty graph.
    pub fn new(
        model: &'a Model,
        plan: &'a Plan,
        rules: &'a Rules<'a>,
        non_inertial: Vec<GroundAtom>,
    ) -> Self {
        Graph {
            model,
            plan,
            rules,
            non_inertial,
            worlds: Vec::new(),
            world_ids: HashMap::default(),
            configs: Vec::new(),
            config_ids: HashMap::default(),
            expanded: Vec::new(),
            parent: Vec::new(),
            sensed: HashMap::default(),
        }
    }

    fn intern(&mut self, node: usize, w: World, parent: Option<usize>) -> (usize, bool) {
        let wid = match self.world_ids.get(&w) {
            Some(&id) => id,
            None => {
                self.worlds.push(w.clone());
                self.world_ids.insert(w, self.worlds.len() - 1);
                self.worlds.len() - 1
            }
        };
        if let Some(&c) = self.config_ids.get(&(node, wid)) {
            return (c, false);
        }
        self.configs.push((node, wid));
        self.parent.push(parent);
        self.config_ids.insert((node, wid), self.configs.len() - 1);
        (self.configs.len() - 1, true)
    }

    /// Adds the initial configuration of world `w` and everything reachable from it.
    pub fn explore(&mut self, w: World, limit: usize) -> Result<usize, Unsupported> {
        let (start, new) = self.intern(self.plan.initial, w, None);
        let mut queue = VecDeque::new();
        if new {
            queue.push_back(start);
        }
        while let Some(c) = queue.pop_front() {
            let (node, wid) = self.configs[c];
            let w = self.worlds[wid].clone();
            let (mut ex, next) = self.expand(node, &w)?;
            for alt in next {
                let mut ids = Vec::with_capacity(alt.len());
                for (to, w2) in alt {
                    let (id, new) = self.intern(to, w2, Some(c));
                    if new {
                        if self.configs.len() > limit {
                            return Err(Unsupported(format!(
                                "more than {limit} (plan node, world) configurations"
                            )));
                        }
                        queue.push_back(id);
                    }
                    ids.push(id);
                }
                ids.sort_unstable();
                ids.dedup();
                ex.alts.push(ids);
            }
            debug_assert_eq!(self.expanded.len(), c);
            self.expanded.push(ex);
        }
        Ok(start)
    }

    fn sensed(&mut self, node: usize) -> &BTreeSet<GroundAtom> {
        let (model, plan) = (self.model, self.plan);
        self.sensed.entry(node).or_insert_with(|| {
            let mut out = BTreeSet::new();
            for (_, a) in &plan.nodes[node].actions {
                let Ok((i, args)) = a else { continue };
                let s = &model.actions[*i];
                let mut b = binding(&s.scope);
                b[..args.len()].copy_from_slice(args);
                for f in &s.observe {
                    formula_atoms(f, &s.scope, &mut b, &mut out);
                }
                match (&s.sensing_model, &model.default_sensing_model) {
                    (Some(e), _) => effect_atoms(e, &s.scope, &mut b, &mut out),
                    (None, Some((scope, e))) => {
                        effect_atoms(e, scope, &mut binding(scope), &mut out)
                    }
                    (None, None) => {}
                }
            }
            out
        })
    }

    /// Expands one configuration: its status and, per successor world, the fitting (node,
    /// world) pairs.
    #[allow(clippy::type_complexity)]
    fn expand(
        &mut self,
        n: usize,
        w: &World,
    ) -> Result<(Expanded, Vec<Vec<(usize, World)>>), Unsupported> {
        let node: &Node = &self.plan.nodes[n];
        let failed = |why: String| {
            Ok((
                Expanded {
                    goal: false,
                    fail: Some(why),
                    alts: Vec::new(),
                },
                Vec::new(),
            ))
        };
        if let Some(i) = self.broken(w) {
            return failed(format!("the world breaks state constraint {i} (`always`)"));
        }
        if let Some(l) = node.known.iter().find(|l| w.contains(&l.0) != l.1) {
            return failed(format!(
                "the node claims to know {}, which is false in this world",
                lit_name(self.model, l)
            ));
        }
        if node.goal {
            let (scope, goal) = &self.model.goal;
            if holds(goal, scope, w, &mut binding(scope)) {
                let done = Expanded {
                    goal: true,
                    fail: None,
                    alts: Vec::new(),
                };
                return Ok((done, Vec::new()));
            }
            return failed("a goal node, but the goal does not hold in this world".into());
        }
        if node.actions.is_empty() {
            return failed("not a goal node, and it has no step".into());
        }
        let next = match self.successor_worlds(node, w)? {
            Ok(next) => next,
            Err(why) => return failed(why),
        };
        let sensed = self.sensed(n).clone();
        let node: &Node = &self.plan.nodes[n];
        for e in &node.edges {
            for o in &e.observed {
                match o {
                    Err(why) => return failed(format!("an edge observes {why}")),
                    Ok(l) if !sensed.contains(&l.0) => {
                        return failed(format!(
                            "an edge observes {}, which the step does not sense",
                            atom_name(self.model, &l.0)
                        ))
                    }
                    Ok(_) => {}
                }
            }
        }
        let (out, fail) = self.fitting(node, w, next);
        let ex = Expanded {
            goal: false,
            fail,
            alts: Vec::new(),
        };
        Ok((ex, out))
    }

    /// The worlds the node's step may lead to from `w` (every combination of its actions'
    /// alternatives, every value of the non-inertial fluents, closed under the rules), or why
    /// the step cannot run in `w`.
    fn successor_worlds(
        &self,
        node: &Node,
        w: &World,
    ) -> Result<Result<BTreeSet<World>, String>, Unsupported> {
        // The step: every action's alternatives in `w`, combined.
        let mut combos: Vec<Vec<Lit>> = vec![Vec::new()];
        for (name, a) in &node.actions {
            let (i, args) = match a {
                Ok(a) => a,
                Err(e) => return Ok(Err(e.clone())),
            };
            let s = &self.model.actions[*i];
            let mut b = binding(&s.scope);
            b[..args.len()].copy_from_slice(args);
            if !holds(&s.precondition, &s.scope, w, &mut b) {
                return Ok(Err(format!(
                    "{name} is not applicable: its precondition is false"
                )));
            }
            combos = product(combos, alternatives(&s.effect, &s.scope, w, &mut b)?)?;
        }
        let mut next: BTreeSet<World> = BTreeSet::new();
        let k = self.non_inertial.len();
        for combo in &combos {
            // The step alone (no non-inertial fluent drifting) must keep every constraint.
            if let Some(own) = self.apply(w, combo, None) {
                if let Some(i) = self.broken(&own) {
                    return Ok(Err(format!(
                        "the step breaks state constraint {i} (`always`): the world becomes {}",
                        diff(self.model, w, &own)
                    )));
                }
            }
            for bits in 0u64..(1u64 << k) {
                // A change the robot does not cause respects the constraints: a drift that
                // breaks one does not happen.
                if let Some(w3) = self
                    .apply(w, combo, Some(bits))
                    .filter(|x| self.broken(x).is_none())
                {
                    next.insert(w3);
                }
            }
        }
        if next.is_empty() {
            return Ok(Err(
                "every outcome of the step is impossible in this world".into()
            ));
        }
        Ok(Ok(next))
    }

    /// The world after `combo` in `w`, with the non-inertial fluents set by `bits` (kept as in
    /// `w` for `None`), closed under the rules; `None` when the rules make it impossible.
    fn apply(&self, w: &World, combo: &[Lit], bits: Option<u64>) -> Option<World> {
        let mut w2 = w.clone();
        if let Some(bits) = bits {
            for (j, a) in self.non_inertial.iter().enumerate() {
                if bits >> j & 1 == 1 {
                    w2.insert(a.clone());
                } else {
                    w2.remove(a);
                }
            }
        }
        // Deletes before adds, as within one PDDL action.
        for (a, _) in combo.iter().filter(|l| !l.1) {
            w2.remove(a);
        }
        for (a, _) in combo.iter().filter(|l| l.1) {
            w2.insert(a.clone());
        }
        let fired: Vec<Lit> = combo
            .iter()
            .map(|(a, _)| (a.clone(), w2.contains(a)))
            .collect();
        self.rules.close(w2, &fired)
    }

    /// The number (from 1, in declaration order) of the first `(always ψ)` constraint `w`
    /// breaks.
    fn broken(&self, w: &World) -> Option<usize> {
        self.model
            .constraints
            .iter()
            .position(|(scope, psi)| !holds(psi, scope, w, &mut binding(scope)))
            .map(|i| i + 1)
    }

    /// Per successor world, the (node, world) pairs of the edges that fit it: what the edge
    /// observes holds there, and so does what its target node knows. Also the first successor
    /// no edge fits, as a failure.
    #[allow(clippy::type_complexity)]
    fn fitting(
        &self,
        node: &Node,
        w: &World,
        next: BTreeSet<World>,
    ) -> (Vec<Vec<(usize, World)>>, Option<String>) {
        let mut out: Vec<Vec<(usize, World)>> = Vec::new();
        let mut fail = None;
        for w2 in next {
            let mut fitting = Vec::new();
            for e in &node.edges {
                let seen = e
                    .observed
                    .iter()
                    .flatten()
                    .all(|l| w2.contains(&l.0) == l.1);
                let fits = self.plan.nodes[e.to]
                    .known
                    .iter()
                    .all(|l| w2.contains(&l.0) == l.1);
                if seen && fits {
                    fitting.push((e.to, w2.clone()));
                }
            }
            if !fitting.is_empty() {
                out.push(fitting);
            } else if fail.is_none() {
                fail = Some(format!(
                    "no edge fits an outcome of the step: the world becomes {}",
                    diff(self.model, w, &w2)
                ));
            }
        }
        (out, fail)
    }
}

/// The change from `a` to `b`, as `+(p) -(q)` (or `unchanged`).
pub fn diff(model: &Model, a: &World, b: &World) -> String {
    let mut parts: Vec<String> = b
        .minus(a)
        .map(|x| format!("+{}", atom_name(model, x)))
        .collect();
    parts.extend(a.minus(b).map(|x| format!("-{}", atom_name(model, x))));
    if parts.is_empty() {
        "unchanged".into()
    } else {
        parts.join(" ")
    }
}

/// Which configurations the claim holds from (`solved`), and for the others the local fault,
/// if any (`fault`). The graph is an AND-OR graph: every alternative must be handled, by one
/// of its fitting edges.
///
/// * strong: μX. goal ∪ {c | no fault, every alternative has an edge into X} (no cycles, by
///   construction of the least fixpoint);
/// * strong cyclic: νY. μX. goal ∪ {c ∈ Y | no fault, every alternative has an edge into Y,
///   some edge into X};
/// * weak: some run reaches a goal configuration.
pub fn judge(g: &Graph, claim: Claim) -> Vec<bool> {
    let n = g.configs.len();
    let mut preds: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
    for (c, ex) in g.expanded.iter().enumerate() {
        for (k, alt) in ex.alts.iter().enumerate() {
            for &s in alt {
                preds[s].push((c, k));
            }
        }
    }
    let goal: Vec<usize> = (0..n).filter(|&c| g.expanded[c].goal).collect();
    let ok = |c: usize| g.expanded[c].fail.is_none();
    match claim {
        Claim::Weak => {
            let mut mark = vec![false; n];
            let mut stack = goal;
            while let Some(c) = stack.pop() {
                if !std::mem::replace(&mut mark[c], true) {
                    stack.extend(preds[c].iter().map(|&(p, _)| p));
                }
            }
            mark
        }
        Claim::Strong => {
            let mut x = vec![false; n];
            let mut done: Vec<Vec<bool>> = g
                .expanded
                .iter()
                .map(|e| vec![false; e.alts.len()])
                .collect();
            let mut missing: Vec<usize> = g.expanded.iter().map(|e| e.alts.len()).collect();
            let mut stack = goal;
            while let Some(s) = stack.pop() {
                if std::mem::replace(&mut x[s], true) {
                    continue;
                }
                for &(c, k) in &preds[s] {
                    if !std::mem::replace(&mut done[c][k], true) {
                        missing[c] -= 1;
                        if missing[c] == 0 && ok(c) && !x[c] {
                            stack.push(c);
                        }
                    }
                }
            }
            x
        }
        Claim::StrongCyclic => {
            let mut y: Vec<bool> = (0..n).map(ok).collect();
            loop {
                let covered: Vec<bool> = (0..n)
                    .map(|c| {
                        let e = &g.expanded[c];
                        y[c] && (e.goal
                            || (!e.alts.is_empty()
                                && e.alts.iter().all(|a| a.iter().any(|&s| y[s]))))
                    })
                    .collect();
                let mut x = vec![false; n];
                let mut stack: Vec<usize> = goal.iter().copied().filter(|&c| y[c]).collect();
                while let Some(c) = stack.pop() {
                    if !std::mem::replace(&mut x[c], true) {
                        stack.extend(preds[c].iter().map(|&(p, _)| p).filter(|&p| covered[p]));
                    }
                }
                if x == y {
                    return x;
                }
                y = x;
            }
        }
    }
}
