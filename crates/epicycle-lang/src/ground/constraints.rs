//! The declared state constraints `(always ψ)`: each ψ ground to one [`StateConstraint`] per
//! instance of its top-level conjunctions and universal quantifiers (`always` distributes over
//! them, and small instances keep the DNFs small), each instance a DNF over the fluents.

use super::expand::{for_each_assignment, Dnf, MAX_ALTERNATIVES};
use super::operators::too_large;
use super::reach::UNBOUND;
use super::Grounder;
use crate::diagnostic::Diagnostic;
use crate::model::{MFormula, Model, Scope};
use epicycle_task::StateConstraint;

/// The ground constraints; `None` (with a diagnostic) when one has too many alternatives or
/// instances. An instance that always holds (its atoms are static) is dropped; one that never
/// holds is kept: no state satisfies it, so the task has no plan.
pub(super) fn constraints(
    g: &mut Grounder,
    model: &Model,
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<Vec<StateConstraint>> {
    let mut out = Vec::new();
    for (scope, psi) in &model.constraints {
        let mut binding = vec![UNBOUND; scope.vars.len()];
        if split(g, model, psi, scope, &mut binding, &mut out).is_err() {
            diagnostics.push(too_large(model, "a state constraint"));
            return None;
        }
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    out.dedup();
    Some(out)
}

/// Too many alternatives or instances.
struct TooLarge;

fn split(
    g: &mut Grounder,
    model: &Model,
    f: &MFormula,
    scope: &Scope,
    binding: &mut Vec<u32>,
    out: &mut Vec<StateConstraint>,
) -> Result<(), TooLarge> {
    match f {
        MFormula::And(parts) => {
            for p in parts {
                split(g, model, p, scope, binding, out)?;
            }
            Ok(())
        }
        MFormula::Forall(vars, body) => for_each_assignment(vars, scope, binding, &mut |b| {
            split(g, model, body, scope, b, out)
        }),
        _ => {
            let dnf = g.dnf(f, scope, binding, true).map_err(|_| TooLarge)?;
            if dnf.iter().any(Vec::is_empty) {
                return Ok(()); // Holds in every state.
            }
            if out.len() >= MAX_ALTERNATIVES {
                return Err(TooLarge);
            }
            out.push(StateConstraint {
                name: describe(g, model, &dnf),
                condition: Grounder::condition(dnf),
            });
            Ok(())
        }
    }
}

/// A DNF printed as PDDL: `(or (and l1 l2) l3)`, a single disjunct or literal without its
/// `or`/`and`, and `(or)` for the DNF that never holds.
fn describe(g: &Grounder, model: &Model, dnf: &Dnf) -> String {
    let literal = |l: &epicycle_task::Literal| {
        let (p, args) = &g.fluent_atoms[l.fluent.index()];
        let atom = model.atom_name(*p, args);
        if l.positive {
            atom
        } else {
            format!("(not {atom})")
        }
    };
    let conj = |c: &Vec<epicycle_task::Literal>| match c.as_slice() {
        [one] => literal(one),
        _ => format!(
            "(and {})",
            c.iter().map(literal).collect::<Vec<_>>().join(" ")
        ),
    };
    match dnf.as_slice() {
        [one] => conj(one),
        _ => format!(
            "(or {})",
            dnf.iter().map(conj).collect::<Vec<_>>().join(" ")
        ),
    }
}
