//! Learning from dead ends: a relaxed dead end met by the policy search is generalised to a
//! partial state, regressed through the outcome that reached it, and the action is forbidden in
//! every state that knows the regression (PRP's generalised forbidden state–action pairs). The
//! same dead end is then regressed through every other action that reaches it from anywhere,
//! so one drowning forbids every swim (`benchmarks/families/shortcut.py`).

use super::graph::StateIndex;
use super::policy::PolicySearch;
use super::Search;
use crate::heuristics::INFINITE;
use epicycle_task::{ActionId, KnowledgeState, Literal};
use rustc_hash::FxHashMap;

impl Search<'_> {
    /// Learns from the relaxed dead end `succ[k]` of transition `t` of `x`: generalises the dead
    /// end, regresses it through the step's outcome and forbids the action in every state that
    /// knows the regressed partial state. Does nothing when the successor is not a dead end of
    /// the relaxation or the step does not regress simply (several actions, sensing, rules,
    /// conditional effects on the dead end's fluents, non-inertial fluents).
    pub(super) fn learn_forbidden(
        &mut self,
        x: StateIndex,
        t: u32,
        k: usize,
        ps: &mut PolicySearch,
    ) {
        if !ps.regressable {
            return;
        }
        let tr = &self.graph.info[x as usize].transitions[t as usize];
        let c = tr.succ[k];
        let [a] = *tr.step else { return };
        if self.graph.info[c as usize].h != INFINITE {
            return;
        }
        let action = self.task.action(a);
        if action.is_sensing() || (self.task.partial_observability && action.outcomes.len() > 1) {
            return;
        }
        let o = tr.outcomes[k].choices.first().map_or(0, |&o| o as usize);
        let state = self.graph.state(c).to_state();
        let budget = self.meter.budget();
        let Some(dead) =
            self.heuristic
                .generalize_dead_end_within(&state, self.mutex.as_ref(), budget)
        else {
            return;
        };
        let Some(regressed) = self.regress_dead_end(a, o, &dead) else {
            return;
        };
        let mut learned = self.forbid(a, regressed, ps);
        // The dead end is a property of the state, not of the action that reached it: every
        // other action with an outcome through which it regresses to the empty partial state
        // leads to it from anywhere, and is forbidden everywhere (and dropped from the
        // relaxation, which gets cheaper). Learning them one dead end at a time cost a search
        // and a relaxation rebuild each (quadratic on `benchmarks/families/shortcut.py`). Only
        // empty regressions: the partial-state ones add an operator to every later evaluation,
        // and measured on the tireworlds (same expansions, 2-3 times the time) they did not pay
        // for themselves; those pairs are still learned when the search meets them.
        for (b, ob) in self.dead_end_adders(&dead, ps) {
            if b == a {
                continue;
            }
            let action = self.task.action(b);
            if action.is_sensing() || (self.task.partial_observability && action.outcomes.len() > 1)
            {
                continue;
            }
            match self.regress_dead_end(b, ob, &dead) {
                Some(regressed) if regressed.literals().next().is_none() => {
                    learned |= self.forbid(b, regressed, ps);
                }
                _ => {}
            }
        }
        if learned && self.compile_forbidden {
            self.heuristic.learn_forbidden(self.task, &self.required);
        }
    }

    /// The actions with an outcome that makes a literal of `dead` true unconditionally, each
    /// with that outcome: those through which `dead` may regress to the empty partial state
    /// (the others of its literals being ones the action's precondition implies). Looked up in
    /// an index built on first use.
    fn dead_end_adders(
        &self,
        dead: &KnowledgeState,
        ps: &mut PolicySearch,
    ) -> Vec<(ActionId, usize)> {
        let task = self.task;
        let adders = ps.adders.get_or_insert_with(|| {
            let mut index: FxHashMap<Literal, Vec<(ActionId, usize)>> = FxHashMap::default();
            for (bi, b) in task.actions.iter().enumerate() {
                for (oi, out) in b.outcomes.iter().enumerate() {
                    for e in out.effects.iter().filter(|e| e.condition.is_empty()) {
                        for &l in &e.literals {
                            index.entry(l).or_default().push((ActionId(bi as u32), oi));
                        }
                    }
                }
            }
            index
        });
        let mut found: Vec<_> = dead
            .literals()
            .flat_map(|l| adders.get(&l).into_iter().flatten().copied())
            .collect();
        found.sort_unstable();
        found.dedup();
        found
    }

    /// Regresses the dead end `dead` through outcome `o` of action `a`: the partial state in
    /// which `a` may lead to it. `None` when the outcome does not regress simply (a conditional
    /// effect on a dead-end fluent, an effect that makes a dead-end literal false, a
    /// non-inertial fluent).
    fn regress_dead_end(
        &self,
        a: ActionId,
        o: usize,
        dead: &KnowledgeState,
    ) -> Option<KnowledgeState> {
        let effects = &self.task.action(a).outcomes[o].effects;
        let mut regressed = KnowledgeState::unknown(self.task.fluent_count());
        for l in dead.literals() {
            let touched = |conditional: bool| {
                effects.iter().any(|e| {
                    e.condition.is_empty() != conditional
                        && e.literals.iter().any(|m| m.fluent == l.fluent)
                })
            };
            if touched(true) {
                return None; // a conditional effect may change it: no simple regression
            }
            if touched(false) {
                if effects
                    .iter()
                    .any(|e| e.condition.is_empty() && e.literals.contains(&l))
                {
                    continue; // the outcome makes it true
                }
                return None; // the outcome makes it false: not how the dead end was reached
            }
            if self.task.is_non_inertial(l.fluent) {
                return None;
            }
            if self.precondition_implies(a, l) {
                continue; // wherever `a` applies, `l` holds: it adds no condition
            }
            regressed.set(l);
        }
        Some(regressed)
    }

    /// Whether every state in which `a` applies knows `l`: `l` is in its precondition, or `l`
    /// is `(not f)` for a member `f` of an at-most-one group another member of which the
    /// precondition requires. A swim from one place to the goal requires being at that place,
    /// so "not at the goal" adds nothing to the states where it drowns the robot, and the
    /// swim is forbidden everywhere (islands' swims, `shortcut.py --vanish`). The groups are
    /// invariants of the reachable states, which are fully known here.
    fn precondition_implies(&self, a: ActionId, l: Literal) -> bool {
        let [pre] = self.task.action(a).precondition.disjuncts.as_slice() else {
            return false;
        };
        if pre.literals.contains(&l) {
            return true;
        }
        let Some(mutex) = self.mutex.as_ref().filter(|_| !l.positive) else {
            return false;
        };
        let Some(g) = mutex.group(l.fluent) else {
            return false;
        };
        pre.literals
            .iter()
            .any(|p| p.positive && p.fluent != l.fluent && mutex.group(p.fluent) == Some(g))
    }

    /// Forbids `a` in every state that knows `regressed`; returns whether that was new. The
    /// relaxation learns it too (when [`AdditiveHeuristic::restricted`] is rebuilt), so that
    /// heuristic values route around it: the action needs the complement of one of the literals
    /// (a state that does not know all of them knows such a complement, as every state is fully
    /// known here).
    fn forbid(&mut self, a: ActionId, regressed: KnowledgeState, ps: &mut PolicySearch) -> bool {
        let known = ps.generalized.entry(a).or_default();
        if known.iter().any(|p| p.is_entailed_by(&regressed)) {
            return false;
        }
        known.retain(|p| !regressed.is_entailed_by(p));
        let alternatives: Vec<_> = regressed.literals().map(|l| l.negated()).collect();
        known.push(regressed);
        self.stats.forbidden_pairs += 1;
        if self.compile_forbidden {
            self.required.push((a, alternatives));
        }
        true
    }
}
