//! Planning by cases: tasks the knowledge level cannot solve, the verifier's simulation of every
//! initial world (it must accept the plans found and reject mutated ones), world enumeration,
//! and which tasks go to the by-cases search.

use epicycle_plan::examples::{diagnosis, goalkeeper, locked_door, two_doors};
use epicycle_plan::search::cases::{
    initial_worlds, knowledge_is_exact, qualify, Unfit, MAX_WORLDS,
};
use epicycle_plan::{
    solve, verify, Guarantee, Plan, Reasoning, SearchConfig, SolveOutcome, SolveResult, Violation,
};
use epicycle_task::{Clause, ClauseKind, FluentId, Literal, Outcome, Task};

fn solved(task: &Task) -> (Plan, SolveResult) {
    let result = solve(task, &SearchConfig::default());
    match &result.outcome {
        SolveOutcome::Solved(plan) => (plan.clone(), result),
        other => panic!("no plan: {other:?}"),
    }
}

const MEDPKS3_DOMAIN: &str = "
(define (domain medpks3)
  (:constants i0 i1 i2 i3 s0 s1 s2 s3)
  (:predicates (ndead) (stain ?s) (ill ?i))
  (:action inspect-stain :parameters (?s) :precondition (ndead) :observe (stain ?s))
  (:action medicate1 :precondition (and (ndead) (ill i1)) :effect (when (ill i1) (ill i0)))
  (:action medicate2 :precondition (and (ndead) (ill i2)) :effect (when (ill i2) (ill i0)))
  (:action medicate3 :precondition (and (ndead) (ill i3)) :effect (when (ill i3) (ill i0)))
  (:action do-stain :precondition (ndead)
    :effect (and (when (ill i1) (stain s1)) (when (ill i2) (stain s2))
                 (when (ill i3) (stain s3)) (when (ill i0) (stain s0)))))";

const MEDPKS3_PROBLEM: &str = "
(define (problem medpks3) (:domain medpks3)
  (:init (stain s0) (ndead) (oneof (ill i0) (ill i1) (ill i2) (ill i3)))
  (:goal (and (ill i0) (ndead))))";

#[test]
fn medpks_in_pddl_is_solved_by_cases_and_verified() {
    let loaded =
        epicycle_lang::load_str(MEDPKS3_DOMAIN, "d.pddl", MEDPKS3_PROBLEM, "p.pddl").unwrap();
    let task = &loaded.task;
    let (plan, result) = solved(task);
    assert_eq!(plan.reasoning, Reasoning::Cases);
    assert_eq!(plan.guarantee, Guarantee::Strong);
    let stats = result.stats.cases.expect("the by-cases search ran");
    assert_eq!(stats.worlds, 4);
    let verdict = verify(task, &plan).expect("the plan verifies in every world");
    assert_eq!(verdict.strongest, Guarantee::Strong);
    // Every illness is medicated somewhere in the plan.
    for k in 1..=3 {
        let a = task.action_by_name(&format!("(medicate{k})")).unwrap();
        assert!(plan.nodes.iter().any(|n| n.step == [a]), "medicate{k}");
    }
}

#[test]
fn the_knowledge_level_verifier_rejects_a_plan_by_cases() {
    let task = diagnosis(3);
    let (mut plan, _) = solved(&task);
    assert_eq!(plan.reasoning, Reasoning::Cases);
    verify(&task, &plan).expect("valid by cases");
    // Read as knowledge states, the labels do not follow from the 3-valued successors.
    plan.reasoning = Reasoning::Knowledge;
    assert!(verify(&task, &plan).is_err());
}

/// The node that senses and has two edges, nearest the initial node.
fn first_branch(plan: &Plan) -> usize {
    (0..plan.nodes.len())
        .find(|&i| plan.nodes[i].edges.len() == 2)
        .expect("the plan branches")
}

#[test]
fn swapped_edges_fail_in_some_world() {
    let task = diagnosis(3);
    let (mut plan, _) = solved(&task);
    let i = first_branch(&plan);
    let edges = &mut plan.nodes[i].edges;
    let (a, b) = (edges[0].to, edges[1].to);
    edges[0].to = b;
    edges[1].to = a;
    match verify(&task, &plan) {
        Err(Violation::WorldFails { .. }) => {}
        other => panic!("expected a failing world, got {other:?}"),
    }
}

#[test]
fn a_missing_branch_fails_in_the_worlds_that_take_it() {
    let task = diagnosis(3);
    let (mut plan, _) = solved(&task);
    let i = first_branch(&plan);
    plan.nodes[i].edges.pop();
    match verify(&task, &plan) {
        Err(Violation::WorldFails { node, reason, .. }) => {
            assert_eq!(node.index(), i);
            assert!(reason.contains("no edge"), "{reason}");
        }
        other => panic!("expected a failing world, got {other:?}"),
    }
}

#[test]
fn a_goal_node_that_is_not_a_goal_in_some_world_is_rejected() {
    let task = diagnosis(3);
    let (mut plan, _) = solved(&task);
    let i = first_branch(&plan);
    // The branch node holds several worlds, not all healthy.
    let node = &mut plan.nodes[i];
    node.goal = true;
    node.step.clear();
    node.edges.clear();
    match verify(&task, &plan) {
        Err(Violation::WorldFails { reason, .. }) => {
            assert!(reason.contains("goal"), "{reason}")
        }
        other => panic!("expected a failing world, got {other:?}"),
    }
}

#[test]
fn the_wrong_medicine_is_inapplicable_in_its_world() {
    let task = diagnosis(3);
    let (mut plan, _) = solved(&task);
    let m1 = task.action_by_name("(medicate 1)").unwrap();
    let m2 = task.action_by_name("(medicate 2)").unwrap();
    let i = plan.nodes.iter().position(|n| n.step == [m1]).unwrap();
    plan.nodes[i].step = vec![m2];
    match verify(&task, &plan) {
        Err(Violation::WorldFails { reason, .. }) => {
            assert!(reason.contains("precondition"), "{reason}")
        }
        other => panic!("expected a failing world, got {other:?}"),
    }
}

#[test]
fn the_verifier_refuses_plans_by_cases_for_nondeterministic_tasks() {
    let task = diagnosis(2);
    let (plan, _) = solved(&task);
    let mut other = task.clone();
    other.actions[0].outcomes.push(Outcome::default());
    assert!(matches!(
        verify(&other, &plan),
        Err(Violation::CasesNotApplicable { .. })
    ));
}

#[test]
fn plans_by_cases_round_trip_through_json_and_old_files_read_as_knowledge() {
    let task = diagnosis(2);
    let (plan, _) = solved(&task);
    let json = plan.to_json(&task);
    assert_eq!(json["reasoning"], "cases");
    let back = Plan::from_json(&task, &json.to_string()).unwrap();
    assert_eq!(back, plan);
    let knowledge = solved(&two_doors()).0;
    let json = knowledge.to_json(&two_doors());
    assert!(json.get("reasoning").is_none(), "absent means knowledge");
    let back = Plan::from_json(&two_doors(), &json.to_string()).unwrap();
    assert_eq!(back.reasoning, Reasoning::Knowledge);
}

#[test]
fn without_sensing_the_by_cases_search_proves_there_is_no_plan() {
    let mut task = diagnosis(2);
    for a in &mut task.actions {
        a.observes.clear();
    }
    let result = solve(&task, &SearchConfig::default());
    assert!(
        matches!(result.outcome, SolveOutcome::Unsolvable),
        "{:?}",
        result.outcome
    );
    assert!(result.stats.strong_impossible);
    assert_eq!(result.stats.cases.expect("it ran").worlds, 3);
    // With parallel steps allowed the search of single steps proves nothing.
    let parallel = SearchConfig {
        max_parallel: 2,
        ..SearchConfig::default()
    };
    let result = solve(&task, &parallel);
    assert!(
        matches!(result.outcome, SolveOutcome::Incomplete),
        "{:?}",
        result.outcome
    );
}

/// A task over `n` fluents, all unknown, with `clauses` over fluent indexes.
fn uncertain(n: usize, clauses: &[(&[u32], ClauseKind)]) -> Task {
    let mut task = Task::new("worlds", (0..n).map(|i| format!("(f{i})")).collect());
    for &(lits, kind) in clauses {
        task.clauses.push(Clause {
            literals: lits.iter().map(|&f| Literal::pos(FluentId(f))).collect(),
            kind,
            validity: None,
        });
    }
    task.finalize().unwrap();
    task
}

#[test]
fn initial_worlds_follow_the_init_constraints() {
    let count = |t: &Task| initial_worlds(t, MAX_WORLDS).map(|w| w.len());
    assert_eq!(
        count(&uncertain(3, &[(&[0, 1, 2], ClauseKind::ExactlyOne)])),
        Ok(3)
    );
    assert_eq!(
        count(&uncertain(2, &[(&[0, 1], ClauseKind::AtLeastOne)])),
        Ok(3)
    );
    assert_eq!(count(&uncertain(1, &[])), Ok(2));
    // A oneof of 3 and an unconstrained fluent: 3 × 2.
    assert_eq!(
        count(&uncertain(4, &[(&[0, 1, 2], ClauseKind::ExactlyOne)])),
        Ok(6)
    );
    // Two overlapping oneofs: f1 alone, or f0 and f2 together.
    assert_eq!(
        count(&uncertain(
            3,
            &[
                (&[0, 1], ClauseKind::ExactlyOne),
                (&[1, 2], ClauseKind::ExactlyOne)
            ]
        )),
        Ok(2)
    );
    // Thirteen unconstrained fluents: 8 192 worlds, too many.
    assert_eq!(count(&uncertain(13, &[])), Err(Unfit::TooManyWorlds));
    // What the initial state knows is kept: with f0 known true the oneof has one world.
    let mut known = uncertain(3, &[(&[0, 1, 2], ClauseKind::ExactlyOne)]);
    known.initial.set(Literal::pos(FluentId(0)));
    known.initial.set(Literal::neg(FluentId(1)));
    known.initial.set(Literal::neg(FluentId(2)));
    assert_eq!(count(&known), Err(Unfit::NoUncertainty));
}

#[test]
fn nondeterministic_tasks_are_not_searched_by_cases_and_get_no_false_proof() {
    let mut task = diagnosis(2);
    // A `oneof` action: a world may have two successors.
    let mut coin = task.actions[0].clone();
    coin.name = "(coin)".into();
    coin.outcomes = vec![Outcome::default(), Outcome::default()];
    task.actions.push(coin);
    assert_eq!(qualify(&task).err(), Some(Unfit::NotDeterministic));
    let result = solve(&task, &SearchConfig::default());
    assert!(result.stats.cases.is_none());
    // The knowledge level finds nothing, but that is no proof when cases could matter.
    assert!(
        matches!(result.outcome, SolveOutcome::Incomplete),
        "{:?}",
        result.outcome
    );
}

#[test]
fn tasks_the_knowledge_level_solves_never_reach_the_by_cases_search() {
    let (plan, result) = solved(&two_doors());
    assert_eq!(plan.reasoning, Reasoning::Knowledge);
    assert!(result.stats.cases.is_none());
}

#[test]
fn no_time_left_stops_the_by_cases_search() {
    let task = diagnosis(3);
    let worlds = qualify(&task).unwrap();
    let zero = SearchConfig {
        budget: epicycle_task::Budget::unlimited().with_time_limit(std::time::Duration::ZERO),
        ..SearchConfig::default()
    };
    let (outcome, _) = epicycle_plan::search::cases::solve(&task, &zero, worlds.clone());
    assert!(matches!(outcome, SolveOutcome::Timeout), "{outcome:?}");
    let cancelled = SearchConfig::default();
    cancelled.budget.cancel();
    let (outcome, _) = epicycle_plan::search::cases::solve(&task, &cancelled, worlds.clone());
    assert!(matches!(outcome, SolveOutcome::Cancelled), "{outcome:?}");
    let config = SearchConfig::default();
    let (outcome, stats) = epicycle_plan::search::cases::solve(&task, &config, worlds);
    assert!(matches!(outcome, SolveOutcome::Solved(_)), "{outcome:?}");
    assert!(stats.expanded > 0 && stats.beliefs > stats.expanded);
}

#[test]
fn the_knowledge_level_is_exact_only_without_correlations() {
    // Independent unknowns: a sensed static door, a non-inertial area.
    assert!(knowledge_is_exact(&locked_door()));
    assert!(knowledge_is_exact(&goalkeeper()));
    // A oneof, conditional effects: cases matter.
    assert!(!knowledge_is_exact(&diagnosis(2)));
    assert!(!knowledge_is_exact(&two_doors()));
    // The PDDL goalkeeper: two events flip the area either way, so it stays independent.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/goalkeeper");
    let loaded = epicycle_lang::load(&dir.join("domain.pddl"), &dir.join("problem.pddl")).unwrap();
    let mut task = loaded.task;
    assert_eq!(task.events.len(), 2);
    assert!(knowledge_is_exact(&task));
    // With only the event that frees the area, a free area stays free: knowing it would
    // persist in every world, which forgetting it does not capture.
    task.events.retain(|e| e.name.contains("leaves"));
    assert_eq!(task.events.len(), 1);
    assert!(!knowledge_is_exact(&task));
}

/// Random deterministic tasks over 5 fluents: a oneof over f0–f2, f3 and f4 false initially;
/// actions with conditional effects and sensing; a goal of one or two literals.
mod random {
    use super::*;
    use epicycle_task::{Action, Condition, ConditionalEffect};
    use proptest::prelude::*;

    const N: usize = 5;

    fn literal() -> impl Strategy<Value = Literal> {
        (0..N as u32, any::<bool>()).prop_map(|(f, positive)| Literal {
            fluent: FluentId(f),
            positive,
        })
    }

    /// A literal over `fluents`, mostly positive.
    fn literal_in(fluents: std::ops::Range<u32>) -> impl Strategy<Value = Literal> {
        (fluents, prop::bool::weighted(0.8)).prop_map(|(f, positive)| Literal {
            fluent: FluentId(f),
            positive,
        })
    }

    fn action() -> impl Strategy<Value = Action> {
        // Conditions mostly on the oneof's fluents, effects mostly on f3 and f4: the pattern
        // that needs reasoning by cases.
        let condition = prop_oneof![3 => literal_in(0..3), 1 => literal()];
        let effect_literal = prop_oneof![3 => literal_in(3..N as u32), 1 => literal()];
        let effect = (
            prop::collection::vec(condition, 0..2),
            prop::collection::vec(effect_literal, 1..2),
        )
            .prop_map(|(condition, literals)| ConditionalEffect {
                condition,
                literals,
            });
        (
            prop::collection::vec(literal(), 0..3),
            prop::collection::vec(effect, 0..5),
            prop::option::weighted(0.5, 0..N as u32),
        )
            .prop_map(|(pre, effects, sensed)| Action {
                name: String::new(),
                precondition: Condition::all(pre),
                outcomes: vec![Outcome { effects }],
                observes: sensed.map(FluentId).into_iter().collect(),
                resources: vec![],
            })
    }

    pub fn task() -> impl Strategy<Value = Task> {
        // Goals on f3 and f4, false initially, so that most tasks need steps.
        let goal = (3..N as u32, prop::bool::weighted(0.8)).prop_map(|(f, positive)| Literal {
            fluent: FluentId(f),
            positive,
        });
        (
            prop::collection::vec(action(), 1..7),
            prop::collection::vec(goal, 1..3),
        )
            .prop_map(|(actions, goal)| {
                let mut task = Task::new("random", (0..N).map(|i| format!("(f{i})")).collect());
                task.initial.set(Literal::neg(FluentId(3)));
                task.initial.set(Literal::neg(FluentId(4)));
                task.clauses.push(Clause {
                    literals: (0..3).map(|f| Literal::pos(FluentId(f))).collect(),
                    kind: ClauseKind::ExactlyOne,
                    validity: None,
                });
                for (k, mut a) in actions.into_iter().enumerate() {
                    a.name = format!("(a{k})");
                    task.actions.push(a);
                }
                task.goal = Condition::all(goal);
                task
            })
            .prop_filter_map("consistent", |mut task| task.finalize().ok().map(|_| task))
    }

    /// Whether a strong plan by cases exists: the least fixpoint of "goal, or some step
    /// applicable in every world with every child solved" over the reachable beliefs, with
    /// worlds as bitmasks. Shares no code with the search or the verifier.
    pub fn solvable(task: &Task) -> bool {
        let n = task.fluent_count();
        let holds = |w: u64, l: Literal| (w >> l.fluent.0 & 1 == 1) == l.positive;
        let sat = |w: u64, c: &Condition| {
            c.disjuncts
                .iter()
                .any(|d| d.literals.iter().all(|&l| holds(w, l)))
        };
        let clause_ok = |w: u64| {
            task.clauses.iter().all(|c| {
                let yes = c.literals.iter().filter(|&&l| holds(w, l)).count();
                let valid = c.validity.is_none_or(|v| holds(w, Literal::pos(v)));
                !valid
                    || match c.kind {
                        ClauseKind::ExactlyOne => yes == 1,
                        ClauseKind::AtLeastOne => yes >= 1,
                    }
            })
        };
        let init: Vec<u64> = (0..1u64 << n)
            .filter(|&w| task.initial.literals().all(|l| holds(w, l)) && clause_ok(w))
            .collect();
        let step = |w: u64, a: &Action| -> Option<u64> {
            if !sat(w, &a.precondition) {
                return None;
            }
            let mut next = w;
            for positive in [false, true] {
                for e in &a.outcomes[0].effects {
                    if e.condition.iter().all(|&l| holds(w, l)) {
                        for l in e.literals.iter().filter(|l| l.positive == positive) {
                            next =
                                (next & !(1 << l.fluent.0)) | (u64::from(positive) << l.fluent.0);
                        }
                    }
                }
            }
            Some(next)
        };
        // Reachable beliefs and, per belief and action, its children.
        let mut beliefs: Vec<Vec<u64>> = vec![init];
        let mut edges: Vec<Vec<Vec<usize>>> = Vec::new();
        let mut k = 0;
        while k < beliefs.len() {
            let b = beliefs[k].clone();
            let mut per_action = Vec::new();
            for a in &task.actions {
                let Some(succ) = b.iter().map(|&w| step(w, a)).collect::<Option<Vec<u64>>>() else {
                    continue;
                };
                let mut parts: std::collections::BTreeMap<Vec<bool>, Vec<u64>> = Default::default();
                for &w in &succ {
                    let key = a.observes.iter().map(|f| w >> f.0 & 1 == 1).collect();
                    parts.entry(key).or_default().push(w);
                }
                let mut children = Vec::new();
                for (_, mut ws) in parts {
                    ws.sort_unstable();
                    ws.dedup();
                    let i = match beliefs.iter().position(|x| *x == ws) {
                        Some(i) => i,
                        None => {
                            beliefs.push(ws);
                            beliefs.len() - 1
                        }
                    };
                    children.push(i);
                }
                per_action.push(children);
            }
            edges.push(per_action);
            k += 1;
        }
        let mut solved: Vec<bool> = beliefs
            .iter()
            .map(|b| b.iter().all(|&w| sat(w, &task.goal)))
            .collect();
        loop {
            let mut changed = false;
            for i in 0..beliefs.len() {
                if !solved[i] && edges[i].iter().any(|c| c.iter().all(|&j| solved[j])) {
                    solved[i] = true;
                    changed = true;
                }
            }
            if !changed {
                return solved[0];
            }
        }
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(3000))]

    /// On random deterministic tasks, a plan is found exactly when one exists by cases, the
    /// verifier accepts it, and `unsolvable` is never claimed for a solvable task. (About one
    /// task in 200 needs cases; most are unsolvable, each a proof by the by-cases search.)
    #[test]
    fn by_cases_agrees_with_an_exhaustive_oracle(task in random::task()) {
        let exists = random::solvable(&task);
        let result = solve(&task, &SearchConfig::default());
        match &result.outcome {
            SolveOutcome::Solved(plan) => {
                proptest::prop_assert!(
                    exists,
                    "a plan where the oracle finds none: goal {:?}\n{}",
                    task.goal,
                    plan.to_text(&task)
                );
                let v = verify(&task, plan);
                proptest::prop_assert!(v.is_ok(), "{v:?}\n{}", plan.to_text(&task));
            }
            SolveOutcome::Unsolvable => proptest::prop_assert!(!exists, "unsolvable, but a plan exists"),
            other => proptest::prop_assert!(false, "{other:?}"),
        }
    }
}
