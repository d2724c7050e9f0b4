//! Planner and verifier on the hand-built examples. The verifier is the oracle: every plan is
//! re-checked against the guarantee it claims.

use epicycle_plan::examples::{goalkeeper, locked_door, slippery, tireworld, two_doors};
use epicycle_plan::{
    solve, verify, Guarantee, NodeId, Plan, Request, SearchConfig, SolveOutcome, Violation,
};
use epicycle_task::Task;

fn plan_for(task: &Task, request: Request) -> Result<Plan, SolveOutcome> {
    let config = SearchConfig {
        request,
        ..Default::default()
    };
    match solve(task, &config).outcome {
        SolveOutcome::Solved(plan) => Ok(plan),
        other => Err(other),
    }
}

#[test]
fn goalkeeper_plan_is_strong_cyclic_with_a_loop_on_sensing() {
    let task = goalkeeper();
    let plan = plan_for(&task, Request::Auto).expect("a plan");
    assert_eq!(plan.guarantee, Guarantee::StrongCyclic);
    let verdict = verify(&task, &plan).expect("verifies");
    assert_eq!(verdict.strongest, Guarantee::StrongCyclic);
    // The loop: the sensing node's negative edge points back at the sensing node itself.
    let sense = task.action_by_name("(sense-free-area)").unwrap();
    let (id, node) = plan
        .nodes
        .iter()
        .enumerate()
        .find(|(_, n)| n.step == vec![sense])
        .expect("senses");
    assert_eq!(node.edges.len(), 2);
    let back = node
        .edges
        .iter()
        .find(|e| !e.outcome.observed[0].positive)
        .expect("negative branch");
    assert_eq!(back.to, NodeId(id as u32));
    let text = plan.to_text(&task);
    assert!(text.contains("(sense-free-area)"), "{text}");
}

#[test]
fn goalkeeper_has_no_strong_plan() {
    assert!(matches!(
        plan_for(&goalkeeper(), Request::Exactly(Guarantee::Strong)),
        Err(SolveOutcome::Unsolvable)
    ));
}

#[test]
fn sensing_a_static_fluent_gives_no_loop() {
    let task = locked_door();
    assert!(matches!(
        plan_for(&task, Request::Auto),
        Err(SolveOutcome::Unsolvable)
    ));
    let weak = plan_for(&task, Request::Exactly(Guarantee::Weak)).expect("a weak plan");
    assert_eq!(verify(&task, &weak).unwrap().guarantee, Guarantee::Weak);
}

#[test]
fn two_doors_is_strong() {
    let task = two_doors();
    let plan = plan_for(&task, Request::Auto).expect("a plan");
    assert_eq!(plan.guarantee, Guarantee::Strong);
    assert!(verify(&task, &plan).is_ok());
}

#[test]
fn slippery_move_is_strong_cyclic() {
    let task = slippery();
    let plan = plan_for(&task, Request::Auto).expect("a plan");
    assert_eq!(plan.guarantee, Guarantee::StrongCyclic);
    assert!(verify(&task, &plan).is_ok());
}

#[test]
fn plan_json_round_trips() {
    let task = goalkeeper();
    let plan = plan_for(&task, Request::Auto).unwrap();
    let json = serde_json::to_string(&plan.to_json(&task)).unwrap();
    let back = Plan::from_json(&task, &json).unwrap();
    assert_eq!(back, plan);
}

// Broken plans: the verifier rejects each.

#[test]
fn verifier_rejects_a_missing_outcome() {
    let task = two_doors();
    let mut plan = plan_for(&task, Request::Auto).unwrap();
    let branching = plan.nodes.iter_mut().find(|n| n.edges.len() == 2).unwrap();
    branching.edges.pop();
    assert!(matches!(
        verify(&task, &plan),
        Err(Violation::MissingOutcome { .. })
    ));
}

#[test]
fn verifier_rejects_an_inapplicable_step() {
    let task = goalkeeper();
    let mut plan = plan_for(&task, Request::Auto).unwrap();
    let enter = task.action_by_name("(go-to-goal-pos)").unwrap();
    plan.nodes[plan.initial.index()].step = vec![enter];
    assert!(matches!(
        verify(&task, &plan),
        Err(Violation::Inapplicable { .. })
    ));
}

#[test]
fn verifier_rejects_a_false_goal() {
    let task = goalkeeper();
    let mut plan = plan_for(&task, Request::Auto).unwrap();
    let init = plan.initial.index();
    plan.nodes[init].goal = true;
    assert!(matches!(
        verify(&task, &plan),
        Err(Violation::FalseGoal { .. })
    ));
}

#[test]
fn verifier_rejects_a_cycle_claimed_strong() {
    let task = goalkeeper();
    let mut plan = plan_for(&task, Request::Auto).unwrap();
    plan.guarantee = Guarantee::Strong;
    assert!(matches!(verify(&task, &plan), Err(Violation::Cycle { .. })));
}

#[test]
fn verifier_rejects_a_loop_on_a_static_fluent() {
    // Claim the weak plan of the locked door is strong cyclic by looping the closed branch back.
    let task = locked_door();
    let mut plan = plan_for(&task, Request::Exactly(Guarantee::Weak)).unwrap();
    let sense = task.action_by_name("(sense-door)").unwrap();
    let id = plan
        .nodes
        .iter()
        .position(|n| n.step == vec![sense])
        .unwrap();
    let closed = epicycle_task::StepOutcome {
        choices: vec![],
        observed: vec![epicycle_task::Literal::neg(
            task.fluent_by_name("(open)").unwrap(),
        )],
    };
    // The closed branch knows more than the sensing node, so an edge back to it is entailed.
    plan.nodes[id].edges.push(epicycle_plan::PlanEdge {
        to: NodeId(id as u32),
        outcome: closed,
    });
    plan.guarantee = Guarantee::StrongCyclic;
    assert!(
        matches!(verify(&task, &plan), Err(Violation::UnfairLoop { .. })),
        "{:?}",
        verify(&task, &plan)
    );
}

#[test]
fn verifier_rejects_an_edge_to_a_node_that_assumes_more() {
    let task = two_doors();
    let mut plan = plan_for(&task, Request::Auto).unwrap();
    // Point the initial node's edge at a goal node, which knows (inside).
    let goal = plan.nodes.iter().position(|n| n.goal).unwrap();
    let init = plan.initial.index();
    plan.nodes[init].edges[0].to = NodeId(goal as u32);
    assert!(matches!(
        verify(&task, &plan),
        Err(Violation::EdgeNotEntailed { .. })
    ));
}

#[test]
fn optimal_strong_plan_has_minimal_depth() {
    let task = two_doors();
    let config = SearchConfig {
        optimal: true,
        ..Default::default()
    };
    let SolveOutcome::Solved(plan) = solve(&task, &config).outcome else {
        panic!()
    };
    // go-a, sense-a, then enter-a, or (the clause makes (open-b) known) go-b, enter-b: 4 deep.
    let depth = longest_path(&plan);
    assert_eq!(depth, 4);
}

fn longest_path(plan: &Plan) -> usize {
    fn go(plan: &Plan, id: NodeId) -> usize {
        let n = plan.node(id);
        if n.goal {
            0
        } else {
            1 + n.edges.iter().map(|e| go(plan, e.to)).max().unwrap_or(0)
        }
    }
    go(plan, plan.initial)
}

#[test]
#[ignore]
fn show_goalkeeper() {
    let task = goalkeeper();
    let plan = plan_for(&task, Request::Auto).unwrap();
    println!("{}", plan.to_text(&task));
    println!(
        "{}",
        serde_json::to_string_pretty(&plan.to_json(&task)).unwrap()
    );
}

#[test]
fn parallel_steps_shorten_the_plan_and_respect_resources() {
    use epicycle_plan::examples::TaskBuilder;
    // Two robots each walk to their spot: with two actions per step the plan takes one step.
    let build = |shared_resource: bool| {
        let mut task = TaskBuilder::new("two-walkers", &["a-there", "b-there"])
            .init(&["-a-there", "-b-there"])
            .action("walk-a", &["-a-there"], &[&["a-there"]], &[])
            .action("walk-b", &["-b-there"], &[&["b-there"]], &[])
            .goal(&["a-there", "b-there"])
            .build();
        if shared_resource {
            for a in &mut task.actions {
                a.resources = vec![0];
            }
        }
        task
    };
    let config = SearchConfig {
        max_parallel: 2,
        request: Request::Exactly(Guarantee::Strong),
        ..Default::default()
    };
    let task = build(false);
    let SolveOutcome::Solved(plan) = solve(&task, &config).outcome else {
        panic!("no plan")
    };
    assert_eq!(plan.step_count(), 1);
    assert_eq!(plan.node(plan.initial).step.len(), 2);
    assert!(verify(&task, &plan).is_ok());
    // Sharing a resource, they cannot run together.
    let task = build(true);
    let SolveOutcome::Solved(plan) = solve(&task, &config).outcome else {
        panic!("no plan")
    };
    assert_eq!(plan.step_count(), 2);
    assert!(verify(&task, &plan).is_ok());
}

#[test]
fn dead_ends_learned_as_forbidden_pairs_leave_no_plan_without_a_spare() {
    // Without the spare at b, moving there may strand the car: the dead end is generalised and
    // the move forbidden, and nothing else reaches c.
    let task = tireworld(false);
    let result = solve(&task, &SearchConfig::default());
    assert!(
        matches!(
            result.outcome,
            SolveOutcome::Unsolvable | SolveOutcome::Incomplete
        ),
        "{:?}",
        result.outcome
    );
    assert!(result.stats.forbidden_pairs >= 1);
    // With it, the plan changes the tyre at b when it goes flat: strong.
    let task = tireworld(true);
    let plan = plan_for(&task, Request::Auto).expect("a plan");
    assert_eq!(plan.guarantee, Guarantee::Strong);
    assert_eq!(
        verify(&task, &plan).expect("verifies").strongest,
        Guarantee::Strong
    );
    let change = task.action_by_name("(change-b)").unwrap();
    assert!(plan.nodes.iter().any(|n| n.step == vec![change]));
}

#[test]
fn a_cancelled_budget_stops_the_search_with_cancelled() {
    for task in [tireworld(true), goalkeeper(), slippery()] {
        let config = SearchConfig::default();
        config.budget.cancel();
        let outcome = solve(&task, &config).outcome;
        assert!(matches!(outcome, SolveOutcome::Cancelled), "{outcome:?}");
    }
}
