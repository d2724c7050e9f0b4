//! Properties of the successor function on random small tasks.

use epicycle_task::{
    Action, ActionId, Condition, ConditionalEffect, FluentId, KnowledgeState, Literal, Outcome,
    Task, Truth,
};
use proptest::prelude::*;

const FLUENTS: u32 = 6;

fn literal() -> impl Strategy<Value = Literal> {
    (0..FLUENTS, any::<bool>()).prop_map(|(f, positive)| Literal {
        fluent: FluentId(f),
        positive,
    })
}

fn effect() -> impl Strategy<Value = ConditionalEffect> {
    (
        prop::collection::vec(literal(), 0..2),
        prop::collection::vec(literal(), 1..3),
    )
        .prop_map(|(condition, literals)| ConditionalEffect {
            condition,
            literals,
        })
}

fn action() -> impl Strategy<Value = Action> {
    (
        prop::collection::vec(literal(), 0..2),
        prop::collection::vec(prop::collection::vec(effect(), 0..3), 1..3),
        prop::collection::vec(0..FLUENTS, 0..2),
    )
        .prop_map(|(pre, outcomes, observes)| Action {
            name: "(a)".into(),
            precondition: Condition::all(pre),
            outcomes: outcomes
                .into_iter()
                .map(|effects| Outcome { effects })
                .collect(),
            observes: observes.into_iter().map(FluentId).collect(),
            resources: vec![],
        })
}

/// A random task (no rules or clauses, so the frame and sensing are seen plainly) and a random
/// consistent state.
fn task_and_state() -> impl Strategy<Value = (Task, KnowledgeState)> {
    (
        prop::collection::vec(action(), 1..4),
        prop::collection::vec(0..FLUENTS, 0..3),
        prop::collection::vec(prop::option::of(any::<bool>()), FLUENTS as usize),
    )
        .prop_map(|(actions, non_inertial, values)| {
            let mut task = Task::new("random", (0..FLUENTS).map(|i| format!("(f{i})")).collect());
            task.actions = actions;
            task.non_inertial = non_inertial.into_iter().map(FluentId).collect();
            task.finalize().expect("no rules, no clauses: consistent");
            let mut state = KnowledgeState::unknown(FLUENTS as usize);
            for (i, v) in values.iter().enumerate() {
                if let Some(v) = v {
                    state.set(Literal {
                        fluent: FluentId(i as u32),
                        positive: *v,
                    });
                }
            }
            (task, state)
        })
}

fn touched(task: &Task, a: ActionId) -> Vec<FluentId> {
    task.action(a)
        .outcomes
        .iter()
        .flat_map(|o| {
            o.effects
                .iter()
                .flat_map(|e| e.literals.iter().map(|l| l.fluent))
        })
        .collect()
}

proptest! {
    /// Sensing never changes a known fluent: a pure sensing step keeps every known inertial
    /// literal, and an observed fluent that was known keeps its value.
    #[test]
    fn sensing_never_changes_a_known_fluent((task, state) in task_and_state(), f in 0..FLUENTS) {
        let mut task = task;
        task.actions.push(Action {
            name: "(sense)".into(),
            precondition: Condition::always(),
            outcomes: vec![Outcome::default()],
            observes: vec![FluentId(f)],
            resources: vec![],
        });
        let a = ActionId(task.actions.len() as u32 - 1);
        let succ = task.successors(&state, &[a]).expect("always applicable");
        for s in &succ.items {
            for l in state.literals() {
                if !task.is_non_inertial(l.fluent) {
                    prop_assert!(s.state.knows(l), "lost {:?}", l);
                }
            }
        }
        // A known non-inertial value is stale after the step, so it is observed afresh.
        let fresh = state.is_unknown(FluentId(f)) || task.is_non_inertial(FluentId(f));
        let expected = if fresh { 2 } else { 1 };
        prop_assert_eq!(succ.items.len(), expected);
    }

    /// An inertial known literal that no effect of the step can touch persists.
    #[test]
    fn untouched_inertial_literals_persist((task, state) in task_and_state(), which in 0usize..4) {
        let a = ActionId((which % task.actions.len()) as u32);
        let Ok(succ) = task.successors(&state, &[a]) else { return Ok(()) };
        let touched = touched(&task, a);
        for s in &succ.items {
            for l in state.literals() {
                if !task.is_non_inertial(l.fluent) && !touched.contains(&l.fluent) {
                    prop_assert!(s.state.knows(l));
                }
            }
        }
    }

    /// Non-inertial fluents are unknown after a step unless the step sets or senses them.
    #[test]
    fn non_inertial_knowledge_does_not_persist((task, state) in task_and_state(), which in 0usize..4) {
        let a = ActionId((which % task.actions.len()) as u32);
        let Ok(succ) = task.successors(&state, &[a]) else { return Ok(()) };
        let touched = touched(&task, a);
        for s in &succ.items {
            for f in 0..FLUENTS {
                let f = FluentId(f);
                let sensed = task.action(a).observes.contains(&f);
                if task.is_non_inertial(f) && !touched.contains(&f) && !sensed {
                    prop_assert_eq!(s.state.truth(f), Truth::Unknown);
                }
            }
        }
    }

    /// Knowing more never leads to knowing less (monotonicity, which plan edges to entailed
    /// nodes rely on): every successor of a stronger state entails a successor of the weaker
    /// one with the same observations where the weaker one observed.
    #[test]
    fn more_knowledge_gives_more_knowledge((task, state) in task_and_state(), which in 0usize..4, drop in 0..FLUENTS) {
        let a = ActionId((which % task.actions.len()) as u32);
        let mut weaker = state.clone();
        weaker.forget(FluentId(drop));
        let (Ok(strong), Ok(weak)) = (task.successors(&state, &[a]), task.successors(&weaker, &[a])) else { return Ok(()) };
        for s in &strong.items {
            prop_assert!(
                weak.items.iter().any(|w| w.state.is_entailed_by(&s.state)),
                "no weaker successor entailed by {:?}", s.state
            );
        }
    }

    /// The knowledge level is sound: in every world the state allows, the world's successor
    /// knows all of a knowledge-level successor of the same outcome (PDDL's add-after-delete:
    /// an add that may fire over a delete that does leaves the fluent unknown).
    #[test]
    fn every_world_knows_what_its_knowledge_successor_knows((task, state) in task_and_state(), which in 0usize..4) {
        let a = ActionId((which % task.actions.len()) as u32);
        let Ok(succ) = task.successors(&state, &[a]) else { return Ok(()) };
        let unknown: Vec<FluentId> = (0..FLUENTS).map(FluentId).filter(|&f| state.is_unknown(f)).collect();
        for bits in 0u32..(1 << unknown.len()) {
            let mut world = state.clone();
            for (i, &f) in unknown.iter().enumerate() {
                world.set(Literal { fluent: f, positive: bits >> i & 1 == 1 });
            }
            let Ok(after) = task.successors(&world, &[a]) else {
                prop_assert!(false, "applicable in the state but not in the world {:?}", world);
                unreachable!()
            };
            for w in &after.items {
                prop_assert!(
                    succ.items.iter().any(|k| k.outcome.choices == w.outcome.choices && k.state.is_entailed_by(&w.state)),
                    "world {:?} goes to {:?}, which knows none of {:?}", world, w.state, succ.items
                );
            }
        }
    }

    /// Every successor is consistent (no fluent both known true and known false) and its
    /// observations hold in it.
    #[test]
    fn successors_are_consistent_and_know_what_they_observed((task, state) in task_and_state(), which in 0usize..4) {
        let a = ActionId((which % task.actions.len()) as u32);
        let Ok(succ) = task.successors(&state, &[a]) else { return Ok(()) };
        for s in &succ.items {
            for l in &s.outcome.observed {
                prop_assert!(s.state.knows(*l));
            }
            for f in 0..FLUENTS {
                let f = FluentId(f);
                prop_assert!(!(s.state.knows(Literal::pos(f)) && s.state.knows(Literal::neg(f))));
            }
        }
    }
}
