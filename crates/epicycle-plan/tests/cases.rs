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
    let config = SearchConfig::default();
    let zero = Some(std::time::Duration::ZERO);
    let (outcome, _) = epicycle_plan::search::cases::solve(&task, &config, worlds.clone(), zero);
    assert!(matches!(outcome, SolveOutcome::Timeout), "{outcome:?}");
    let (outcome, stats) = epicycle_plan::search::cases::solve(&task, &config, worlds, None);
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
