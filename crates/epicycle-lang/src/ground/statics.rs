//! Stage 1: which predicates are static. A predicate no effect, rule, event, `:non-inertial`,
//! state variable or initial uncertainty touches never changes: its atoms (and equality) are
//! evaluated while grounding and vanish from the task.

use crate::model::{MEffect, MInit, Model};

/// Returns, per predicate, whether it is static.
pub(super) fn static_predicates(model: &Model) -> Vec<bool> {
    let mut non_static = vec![false; model.predicates.len()];
    for s in model.actions.iter().chain(&model.events) {
        mark_effect(&s.effect, &mut non_static);
    }
    for r in &model.rules {
        r.literals
            .iter()
            .for_each(|(a, _)| non_static[a.predicate as usize] = true);
    }
    for (_, a) in &model.non_inertial {
        non_static[a.predicate as usize] = true;
    }
    for v in model.variables.iter().filter(|v| !v.observation) {
        mark_effect(&v.values, &mut non_static);
    }
    for i in &model.init {
        match i {
            MInit::Unknown(a) => non_static[a.0 as usize] = true,
            MInit::OneOf(alts) | MInit::Or(alts) => alts
                .iter()
                .flatten()
                .for_each(|(a, _)| non_static[a.0 as usize] = true),
            MInit::Known(..) => {}
        }
    }
    non_static.iter().map(|n| !n).collect()
}

fn mark_effect(e: &MEffect, non_static: &mut [bool]) {
    match e {
        MEffect::Literal(a, _) => non_static[a.predicate as usize] = true,
        MEffect::And(es) | MEffect::OneOf(es) => es.iter().for_each(|e| mark_effect(e, non_static)),
        MEffect::When(_, b) | MEffect::Forall(_, b) => mark_effect(b, non_static),
    }
}
