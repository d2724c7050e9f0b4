//! Stage 2: the initial facts. Known facts, unknown atoms and `:init` constraints, the
//! exactly-one constraints of multi-valued state variables, and the non-inertial atoms (which
//! start unknown and may always be true) become fluents before reachability starts from them.

use super::expand::{bound_args, for_each_assignment};
use super::reach::UNBOUND;
use super::Grounder;
use crate::model::{GroundAtom, MInit, Model};
use epicycle_task::{Clause, ClauseKind, FluentId, InitialConstraint, Literal};
use rustc_hash::FxHashSet;

/// What `:init`, the state variables and `:non-inertial` say about the initial state.
#[derive(Default)]
pub(super) struct InitialFacts {
    /// Fluents known true.
    pub(super) known_true: FxHashSet<FluentId>,
    /// Atoms known false (`(not p)` in `:init`).
    pub(super) known_false: FxHashSet<GroundAtom>,
    /// Fluents that may be true or false.
    pub(super) uncertain: FxHashSet<FluentId>,
    /// Constraints to propagate knowledge with.
    pub(super) clauses: Vec<Clause>,
    /// Constraints on the initial worlds that are not clauses.
    pub(super) initial_constraints: Vec<InitialConstraint>,
    /// The non-inertial fluents.
    pub(super) non_inertial: Vec<FluentId>,
}

/// Reads the initial facts of `model`, interning their fluents in this order: `:init`, the
/// state variables, `:non-inertial`.
pub(super) fn initial_facts(g: &mut Grounder, model: &Model) -> InitialFacts {
    let mut facts = InitialFacts::default();
    for i in &model.init {
        read_init(g, i, &mut facts);
    }
    state_variables(g, model, &mut facts);
    non_inertial_atoms(g, model, &mut facts);
    facts
}

/// One `:init` element.
fn read_init(g: &mut Grounder, i: &MInit, facts: &mut InitialFacts) {
    match i {
        MInit::Known(a, true) if g.is_static[a.0 as usize] => {
            if g.static_true.insert(a.clone()) {
                g.add_fact(a);
            }
        }
        MInit::Known(a, true) => {
            let id = g.intern(a.clone());
            facts.known_true.insert(id);
        }
        MInit::Known(a, false) => {
            facts.known_false.insert(a.clone());
        }
        MInit::Unknown(a) => {
            let id = g.intern(a.clone());
            facts.uncertain.insert(id);
        }
        MInit::OneOf(alts) | MInit::Or(alts) => {
            let mut literals = Vec::new();
            let mut conjunctions = Vec::new();
            for alt in alts {
                let mut conjunction = Vec::new();
                for (a, positive) in alt {
                    let id = g.intern(a.clone());
                    facts.uncertain.insert(id);
                    conjunction.push(Literal {
                        fluent: id,
                        positive: *positive,
                    });
                }
                literals.extend(conjunction.iter().copied());
                conjunctions.push(conjunction);
            }
            // Not a clause, but it still says which initial worlds exist.
            if matches!(i, MInit::OneOf(_)) && alts.iter().any(|a| a.len() != 1) {
                facts
                    .initial_constraints
                    .push(InitialConstraint::ExactlyOne(conjunctions));
            }
            if alts.iter().all(|a| a.len() == 1) {
                let kind = if matches!(i, MInit::OneOf(_)) {
                    ClauseKind::ExactlyOne
                } else {
                    ClauseKind::AtLeastOne
                };
                facts.clauses.push(Clause {
                    literals,
                    kind,
                    validity: None,
                });
            }
        }
    }
}

/// Multi-valued state variables: exactly one value holds.
fn state_variables(g: &mut Grounder, model: &Model, facts: &mut InitialFacts) {
    for v in model.variables.iter().filter(|v| !v.observation) {
        let params: Vec<u32> = (0..v.scope.params as u32).collect();
        let mut binding = vec![UNBOUND; v.scope.vars.len()];
        let mut groups: Vec<Vec<GroundAtom>> = Vec::new();
        let _ = for_each_assignment::<()>(&params, &v.scope, &mut binding, &mut |b| {
            let mut atoms = Vec::new();
            g.atoms_of(&v.values, &v.scope, b, &mut atoms);
            groups.push(atoms);
            Ok(())
        });
        for atoms in groups {
            let ids: Vec<FluentId> = atoms.into_iter().map(|a| g.intern(a)).collect();
            let unknown: Vec<FluentId> = ids
                .iter()
                .copied()
                .filter(|id| !facts.known_true.contains(id))
                .collect();
            facts.uncertain.extend(unknown);
            if ids.len() > 1 {
                facts.clauses.push(Clause {
                    literals: ids.into_iter().map(Literal::pos).collect(),
                    kind: ClauseKind::ExactlyOne,
                    validity: None,
                });
            }
        }
    }
}

/// Non-inertial atoms start unknown and may always be true.
fn non_inertial_atoms(g: &mut Grounder, model: &Model, facts: &mut InitialFacts) {
    for (scope, atom) in &model.non_inertial {
        let vars: Vec<u32> = (0..scope.vars.len() as u32).collect();
        let mut binding = vec![UNBOUND; scope.vars.len()];
        let mut atoms = Vec::new();
        let _ = for_each_assignment::<()>(&vars, scope, &mut binding, &mut |b| {
            let mut args = Vec::new();
            bound_args(atom, b, &mut args);
            atoms.push((atom.predicate, args));
            Ok(())
        });
        facts
            .non_inertial
            .extend(atoms.into_iter().map(|a| g.intern(a)));
    }
}
