//! Observing many fluents at once: outcomes are split one fluent at a time, with the state
//! constraints propagated in between.

use epicycle_task::{
    Action, Clause, ClauseKind, Condition, FluentId, KnowledgeState, Literal, Outcome, Task,
};

/// A robot in one of `k` places (`oneof`), and an action that observes every place at once.
fn localize(k: usize) -> Task {
    let mut task = Task::new("localize", (0..k).map(|i| format!("(at p{i})")).collect());
    task.clauses.push(Clause {
        literals: (0..k as u32).map(|i| Literal::pos(FluentId(i))).collect(),
        kind: ClauseKind::ExactlyOne,
        validity: None,
    });
    task.actions.push(Action {
        name: "(look)".into(),
        precondition: Condition::always(),
        outcomes: vec![Outcome::default()],
        observes: (0..k as u32).map(FluentId).collect(),
        resources: vec![],
    });
    task.initial = KnowledgeState::unknown(k);
    task.finalize().expect("consistent");
    task
}

#[test]
fn observing_which_of_k_places_gives_k_outcomes() {
    // 2^70 value combinations, 70 of which the `oneof` allows.
    for k in [3, 70] {
        let task = localize(k);
        let a = task.action_by_name("(look)").expect("the action");
        let succ = task.successors(&task.initial, &[a]).expect("applicable");
        assert_eq!(succ.items.len(), k);
        for (i, item) in succ.items.iter().enumerate() {
            // Every outcome knows every place, exactly one of them true, and names the values
            // of all the observed fluents.
            assert_eq!(item.state.known_count(), k);
            let here: Vec<usize> = (0..k)
                .filter(|&j| item.state.knows(Literal::pos(FluentId(j as u32))))
                .collect();
            assert_eq!(here.len(), 1, "outcome {i}");
            assert_eq!(item.outcome.observed.len(), k);
            assert!(item.outcome.observed.iter().all(|&l| item.state.knows(l)));
        }
    }
}

#[test]
fn outcomes_come_in_binary_counting_order() {
    // Two independent fluents: (false, false), (true, false), (false, true), (true, true), the
    // first fluent being the lowest bit.
    let mut task = Task::new("two", vec!["(f0)".into(), "(f1)".into()]);
    task.actions.push(Action {
        name: "(look)".into(),
        precondition: Condition::always(),
        outcomes: vec![Outcome::default()],
        observes: vec![FluentId(0), FluentId(1)],
        resources: vec![],
    });
    task.initial = KnowledgeState::unknown(2);
    task.finalize().expect("consistent");
    let succ = task
        .successors(&task.initial, &[epicycle_task::ActionId(0)])
        .expect("applicable");
    let values: Vec<(bool, bool)> = succ
        .items
        .iter()
        .map(|i| {
            (
                i.outcome.observed[0].positive,
                i.outcome.observed[1].positive,
            )
        })
        .collect();
    assert_eq!(
        values,
        vec![(false, false), (true, false), (false, true), (true, true)]
    );
}
