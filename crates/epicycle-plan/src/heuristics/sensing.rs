//! Sensing in the relaxation: a sensed fluent becomes known only as a value it may have.
//!
//! The all-outcomes determinisation gives a sensing action both values of its fluent. Where the
//! state already knows the fluent false, that makes it known *true* for the price of one
//! sensing step, which no run can do: in clog a truck standing at a package's goal could
//! "sense the package there", so on cloghuge with two of its five packages h-FF of the initial
//! state was 4 (13 with the gate), and the weak searches crossed plateaus of hundreds of
//! thousands of states (`benchmarks/results/contingent-clog.md`).
//!
//! So each value `v` of a *gated* fluent gets an auxiliary fact "`v` is possible", and sensing
//! gives `v` only with it. It holds initially where the state does not know the fluent (a known
//! value needs no sensing, and the dead-end generalisation starts from every value not
//! excluded as known), and any action with an effect making `v` true (conditional or not, any
//! outcome) makes it possible, under the action's precondition.
//!
//! Why this keeps the dead ends real: in a run, a fluent known `¬v` becomes not known `¬v`
//! only through an effect with literal `v` that may fire (`successor.rs` makes it unknown or
//! sets it), the forgetting of non-inertial fluents, or a causal rule that overrides a
//! persisted literal. Gated fluents are the inertial ones no rule writes, so only the first
//! applies, and it is an achiever here; sensing returns `v` only in a world where `v` holds, so
//! only where the state did not know `¬v`. Every fact a run reaches is thus reachable in the
//! relaxation, and an unreachable goal is still a proof.

use super::relaxation::{fact, Operator, NO_ACTION};
use epicycle_task::{FluentId, KnowledgeState, Literal, Task};

/// The gated fluents and where their "possible" facts start: fact `base + 2i` is "the `i`th
/// gated fluent may be true", `base + 2i + 1` "may be false".
#[derive(Clone, Debug, Default)]
pub(super) struct Possible {
    fluents: Vec<FluentId>,
    base: u32,
}

impl Possible {
    /// The "possible" facts `state` starts with: both values of each gated fluent it does not
    /// know.
    pub(super) fn seeds<'a>(&'a self, state: &'a KnowledgeState) -> impl Iterator<Item = u32> + 'a {
        self.fluents
            .iter()
            .enumerate()
            .filter(|&(_, &f)| state.is_unknown(f))
            .flat_map(move |(i, _)| {
                let at = self.base + 2 * i as u32;
                [at, at + 1]
            })
    }
}

/// The fluents sensing is gated for: observed by some action, inertial, written by no rule,
/// and by no effect of an action that observes it (so that a relaxed operator of such an action
/// gives a value of it only by sensing).
fn gated(task: &Task) -> Vec<FluentId> {
    let mut ruled = vec![false; task.fluent_count()];
    for r in &task.rules {
        for l in &r.literals {
            ruled[l.fluent.index()] = true;
        }
    }
    let mut observed = vec![false; task.fluent_count()];
    for a in &task.actions {
        for &f in &a.observes {
            observed[f.index()] = true;
        }
        for l in a
            .outcomes
            .iter()
            .flat_map(|o| o.effects.iter().flat_map(|e| &e.literals))
        {
            if a.observes.contains(&l.fluent) {
                ruled[l.fluent.index()] = true;
            }
        }
    }
    (0..task.fluent_count())
        .map(|i| FluentId(i as u32))
        .filter(|&f| observed[f.index()] && !ruled[f.index()] && !task.is_non_inertial(f))
        .collect()
}

/// Gates the sensing of `ops` (built by `relaxation::operators`, `facts` facts so far): the
/// operator of a sensing action loses the sensed values of gated fluents, and each value gets
/// an operator of its own that needs it possible. Adds the "possible" facts and their
/// achievers; returns the new number of facts and the gated fluents.
pub(super) fn gate(task: &Task, ops: &mut Vec<Operator>, facts: usize) -> (usize, Possible) {
    let fluents = gated(task);
    if fluents.is_empty() {
        return (facts, Possible::default());
    }
    let base = facts as u32;
    let mut index: Vec<Option<u32>> = vec![None; task.fluent_count()];
    for (i, &f) in fluents.iter().enumerate() {
        index[f.index()] = Some(i as u32);
    }
    // The "possible" fact of a literal of a gated fluent.
    let possible =
        |l: Literal| index[l.fluent.index()].map(|i| base + 2 * i + u32::from(!l.positive));
    let mut added: Vec<Operator> = Vec::new();
    for op in ops.iter_mut() {
        if op.action == NO_ACTION {
            continue;
        }
        let observes = &task.actions[op.action as usize].observes;
        let mut sensed: Vec<(u32, u32)> = Vec::new();
        for &f in observes {
            for l in [Literal::pos(f), Literal::neg(f)] {
                if let Some(p) = possible(l) {
                    if op.eff.contains(&fact(l)) {
                        sensed.push((fact(l), p));
                    }
                }
            }
        }
        if sensed.is_empty() {
            continue;
        }
        // Every other effect of the operator is unconditional: it gives them all at once.
        op.eff.retain(|e| sensed.iter().all(|&(s, _)| s != *e));
        for (value, p) in sensed {
            let mut gated_op = op.clone();
            gated_op.pre.push(p);
            gated_op.eff = vec![value];
            added.push(gated_op);
        }
    }
    ops.retain(|op| !op.eff.is_empty());
    if added.is_empty() {
        return (facts, Possible::default());
    }
    ops.extend(added);
    // An action that may make a value true makes it possible, whatever its effect's condition.
    for (ai, a) in task.actions.iter().enumerate() {
        let mut eff: Vec<u32> = a
            .outcomes
            .iter()
            .flat_map(|o| o.effects.iter().flat_map(|e| e.literals.iter()))
            .filter_map(|&l| possible(l))
            .collect();
        if eff.is_empty() {
            continue;
        }
        eff.sort_unstable();
        eff.dedup();
        for conj in &a.precondition.disjuncts {
            ops.push(Operator {
                pre: conj.literals.iter().map(|&l| fact(l)).collect(),
                eff: eff.clone(),
                cost: 1,
                action: ai as u32,
                group: None,
                eff_group: None,
            });
        }
    }
    let facts = facts + 2 * fluents.len();
    (facts, Possible { fluents, base })
}
