//! The step check of a declared state constraint `(always ψ)` (`Task::step_respects_constraints`):
//! a step is taken only where ψ is known after it on the state its own effects and the rules
//! give (non-inertial fluents kept), or where nothing ψ reads changes.

use epicycle_task::{
    Action, Condition, ConditionalEffect, Conjunction, ConstraintRejection, FluentId,
    KnowledgeState, Literal, NotApplicable, Outcome, Rule, StateConstraint, Task,
};

const AT_GOAL: FluentId = FluentId(0);
const IN: FluentId = FluentId(1);
const FREE: FluentId = FluentId(2);

fn action(name: &str, pre: Vec<Literal>, effect: Vec<Literal>) -> Action {
    Action {
        name: name.into(),
        precondition: Condition::all(pre),
        outcomes: vec![Outcome {
            effects: vec![ConditionalEffect {
                condition: vec![],
                literals: effect,
            }],
        }],
        observes: vec![],
        resources: vec![],
    }
}

/// The goalkeeper: `(free)` is non-inertial; a rule puts the robot in the area at the goal
/// position; ψ = `(imply (in) (free))`.
fn keeper() -> Task {
    let names = ["(at-goal)", "(in)", "(free)"];
    let mut t = Task::new("keeper", names.iter().map(|s| s.to_string()).collect());
    t.non_inertial.push(FREE);
    t.rules.push(Rule {
        name: "at-goal-is-in".into(),
        condition: vec![Literal::pos(AT_GOAL)],
        literals: vec![Literal::pos(IN)],
    });
    t.actions
        .push(action("(enter)", vec![], vec![Literal::pos(IN)]));
    t.actions.push(action(
        "(to-goal)",
        vec![Literal::pos(IN)],
        vec![Literal::pos(AT_GOAL)],
    ));
    t.actions.push(action("(wait)", vec![], vec![]));
    t.constraints.push(StateConstraint {
        name: "(or (not (in)) (free))".into(),
        condition: Condition {
            disjuncts: vec![
                Conjunction {
                    literals: vec![Literal::neg(IN)],
                },
                Conjunction {
                    literals: vec![Literal::pos(FREE)],
                },
            ],
        },
    });
    t.initial = KnowledgeState::unknown(3);
    t.initial.set(Literal::neg(AT_GOAL));
    t.initial.set(Literal::neg(IN));
    t.finalize().expect("consistent");
    t
}

fn state(known: &[Literal]) -> KnowledgeState {
    let mut s = KnowledgeState::unknown(3);
    for &l in known {
        s.set(l);
    }
    s
}

fn rejection(t: &Task, s: &KnowledgeState, a: &str) -> Option<ConstraintRejection> {
    let a = t.action_by_name(a).expect("an action");
    match t.successors(s, &[a]) {
        Err(NotApplicable::Constraint(r)) => Some(r),
        Err(other) => panic!("{other:?}"),
        Ok(_) => None,
    }
}

#[test]
fn entering_needs_the_area_known_free() {
    let t = keeper();
    let unknown = state(&[Literal::neg(AT_GOAL), Literal::neg(IN)]);
    assert_eq!(
        rejection(&t, &unknown, "(enter)"),
        Some(ConstraintRejection {
            constraint: 0,
            known_false: false
        })
    );
    let occupied = state(&[Literal::neg(AT_GOAL), Literal::neg(IN), Literal::neg(FREE)]);
    assert_eq!(
        rejection(&t, &occupied, "(enter)"),
        Some(ConstraintRejection {
            constraint: 0,
            known_false: true
        })
    );
    // Sensed free: the step's own effect keeps (free) (its drift is not the robot's doing).
    let free = state(&[Literal::neg(AT_GOAL), Literal::neg(IN), Literal::pos(FREE)]);
    assert_eq!(rejection(&t, &free, "(enter)"), None);
}

#[test]
fn a_step_that_changes_nothing_the_constraint_reads_keeps_it() {
    let t = keeper();
    // In the area, (free) forgotten since: ψ is unknown, but neither step changes (in) or
    // (free): `wait` writes nothing, `to-goal` makes (in) true through the rule, and it was
    // known true already.
    let inside = state(&[Literal::neg(AT_GOAL), Literal::pos(IN)]);
    assert_eq!(rejection(&t, &inside, "(wait)"), None);
    assert_eq!(rejection(&t, &inside, "(to-goal)"), None);
    // Where (in) is unknown, the rule may change it: to-goal is not known to respect ψ.
    let unsure = state(&[Literal::neg(AT_GOAL)]);
    let mut t2 = keeper();
    t2.actions[1].precondition = Condition::always();
    assert_eq!(
        rejection(&t2, &unsure, "(to-goal)"),
        Some(ConstraintRejection {
            constraint: 0,
            known_false: false
        })
    );
}

#[test]
fn the_initial_state_is_checked_over_its_worlds() {
    let t = keeper();
    assert_eq!(t.initial_respects_constraints(), epicycle_task::Truth::True);
    let mut inside = keeper();
    inside.initial = state(&[Literal::pos(IN), Literal::neg(FREE)]);
    assert_eq!(
        inside.initial_respects_constraints(),
        epicycle_task::Truth::False
    );
    let mut unsure = keeper();
    unsure.initial = state(&[]);
    assert_eq!(
        unsure.initial_respects_constraints(),
        epicycle_task::Truth::Unknown
    );
}
