//! One test per lifecycle transition of the executor, on scripted worlds and behaviours.

mod common;

use common::{lit, node_running, plan_of, script, scripted, Script, Spec};
use epicycle_exec::{
    write_json_lines, BehaviourStatus, ExecConfig, ExecEventKind, ExecStatus, Executor,
    FailureReason, RecoveryCause,
};
use epicycle_plan::examples::{goalkeeper, TaskBuilder};
use epicycle_plan::Plan;
use epicycle_task::Task;

/// Robot 2 not near the area, the area free.
const START: &[&str] = &["-near-area", "-in-area", "-at-goal-pos", "area-free"];

/// Ticks until the executor stops or `max` ticks, with `now = tick / 10`.
fn run(exec: &mut Executor<'_, Script>, world: &mut Script, max: u32) -> ExecStatus {
    for t in 0..max {
        let status = exec.tick(world, f64::from(t) * 0.1);
        if status.is_terminal() {
            return status;
        }
    }
    exec.status()
}

fn recoveries(exec: &Executor<'_, Script>) -> Vec<(u32, u32, RecoveryCause)> {
    exec.events()
        .iter()
        .filter_map(|e| match e.kind {
            ExecEventKind::Recovered {
                from, to, cause, ..
            } => Some((from.0, to.0, cause)),
            _ => None,
        })
        .collect()
}

fn gk() -> (Task, Plan) {
    let task = goalkeeper();
    let plan = plan_of(&task, 1);
    (task, plan)
}

#[test]
fn first_tick_starts_the_initial_step() {
    let (task, plan) = gk();
    let mut world = script(&task, START);
    let mut exec = Executor::new(&task, &plan, scripted(&task, vec![]), ExecConfig::default());
    assert_eq!(exec.status(), ExecStatus::Idle);
    assert!(world.log.is_empty());
    assert_eq!(exec.tick(&mut world, 0.0), ExecStatus::Running);
    assert_eq!(exec.current_node(), plan.initial);
    assert_eq!(
        exec.running_actions(),
        vec![common::action(&task, "go-near-area")]
    );
    assert_eq!(world.log, ["start (go-near-area)"]);
    assert!(matches!(
        exec.events()[0].kind,
        ExecEventKind::Started { .. }
    ));
    assert!(matches!(
        exec.events()[1].kind,
        ExecEventKind::StepStarted { .. }
    ));
    assert_eq!(exec.counters().steps_started, 1);
}

#[test]
fn running_behaviour_keeps_the_executor_running_on_the_same_step() {
    let (task, plan) = gk();
    let mut world = script(&task, START);
    let factory = scripted(&task, vec![("go-near-area", vec![Spec::ok(4)])]);
    let mut exec = Executor::new(&task, &plan, factory, ExecConfig::default());
    for t in 0..4 {
        assert_eq!(exec.tick(&mut world, f64::from(t)), ExecStatus::Running);
        assert_eq!(exec.current_node(), plan.initial);
    }
    assert_eq!(exec.counters().steps_started, 1);
    // The fourth tick of the behaviour ends it; the next step starts in the same tick.
    exec.tick(&mut world, 4.0);
    assert_eq!(
        exec.current_node(),
        node_running(&task, &plan, "sense-free-area")
    );
    assert_eq!(exec.counters().steps_started, 2);
}

#[test]
fn reaching_the_goal_node_succeeds() {
    let (task, plan) = gk();
    let mut world = script(&task, START);
    let mut exec = Executor::new(&task, &plan, scripted(&task, vec![]), ExecConfig::default());
    assert_eq!(run(&mut exec, &mut world, 100), ExecStatus::Succeeded);
    assert!(plan.node(exec.current_node()).goal);
    let c = exec.counters();
    assert_eq!(
        (c.steps_started, c.steps_succeeded, c.recoveries),
        (4, 4, 0)
    );
    assert_eq!(c.inconsistent_continuations, 0);
    assert!(matches!(
        exec.events().last().unwrap().kind,
        ExecEventKind::Succeeded { .. }
    ));
    // A stopped executor ignores further ticks.
    assert_eq!(exec.tick(&mut world, 99.0), ExecStatus::Succeeded);
    assert_eq!(exec.counters().steps_started, 4);
}

#[test]
fn behaviour_failure_with_the_world_unchanged_retries_the_step() {
    let (task, plan) = gk();
    let mut world = script(&task, START);
    let factory = scripted(&task, vec![("go-near-area", vec![Spec::fail(2)])]);
    let mut exec = Executor::new(&task, &plan, factory, ExecConfig::default());
    assert_eq!(run(&mut exec, &mut world, 100), ExecStatus::Succeeded);
    let first = plan.initial.0;
    assert_eq!(
        recoveries(&exec),
        [(first, first, RecoveryCause::StepFailed)]
    );
    assert_eq!(exec.counters().steps_failed, 1);
    assert_eq!(exec.counters().loop_iterations, 0, "a retry is not a loop");
}

#[test]
fn behaviour_failing_past_the_retry_limit_reports_behaviour_failed() {
    let (task, plan) = gk();
    let mut world = script(&task, START);
    let factory = scripted(&task, vec![("go-near-area", vec![Spec::fail(1); 10])]);
    let config = ExecConfig {
        max_step_failures: 2,
        ..ExecConfig::default()
    };
    let mut exec = Executor::new(&task, &plan, factory, config);
    let status = run(&mut exec, &mut world, 100);
    assert_eq!(status, ExecStatus::Failed(FailureReason::BehaviourFailed));
    assert_eq!(exec.counters().steps_failed, 3);
    assert_eq!(exec.failure().unwrap().node, plan.initial);
}

#[test]
fn behaviour_failure_with_no_recovery_state_reports_behaviour_failed() {
    let (task, plan) = gk();
    let mut world = script(&task, START);
    // The failed move leaves the robot both near the area and in it: no node allows that.
    let broken = vec![lit(&task, "near-area"), lit(&task, "in-area")];
    let factory = scripted(
        &task,
        vec![(
            "go-near-area",
            vec![Spec::with(1, BehaviourStatus::Failure, broken)],
        )],
    );
    let mut exec = Executor::new(&task, &plan, factory, ExecConfig::default());
    assert_eq!(
        run(&mut exec, &mut world, 100),
        ExecStatus::Failed(FailureReason::BehaviourFailed)
    );
    assert_eq!(exec.counters().inconsistent_continuations, 0);
}

#[test]
fn unexpected_outcome_recovers_to_an_earlier_node() {
    let (task, plan) = gk();
    let mut world = script(&task, START);
    // Entering is aborted: robot 1 came back, the area is no longer free, robot 2 still near.
    let aborted = vec![lit(&task, "-area-free")];
    let factory = scripted(
        &task,
        vec![
            (
                "enter-area",
                vec![Spec::with(1, BehaviourStatus::Success, aborted)],
            ),
            // The second sensing finds the area free again (robot 1 left).
            (
                "sense-free-area",
                vec![
                    Spec::ok(1),
                    Spec::with(1, BehaviourStatus::Success, vec![lit(&task, "area-free")]),
                ],
            ),
        ],
    );
    let mut exec = Executor::new(&task, &plan, factory, ExecConfig::default());
    assert_eq!(run(&mut exec, &mut world, 100), ExecStatus::Succeeded);
    let (enter, sense) = (
        node_running(&task, &plan, "enter-area"),
        node_running(&task, &plan, "sense-free-area"),
    );
    assert_eq!(
        recoveries(&exec),
        [(enter.0, sense.0, RecoveryCause::UnexpectedOutcome)]
    );
    let d = plan.distances_to_goal();
    assert!(d[sense.index()] > d[enter.index()], "an earlier node");
    assert_eq!(exec.counters().inconsistent_continuations, 0);
}

#[test]
fn unexpected_progress_recovers_to_a_later_node() {
    let (task, plan) = gk();
    let mut world = script(&task, START);
    // Robot 2 is pushed into the area on its way.
    let pushed = vec![lit(&task, "in-area"), lit(&task, "-near-area")];
    let factory = scripted(
        &task,
        vec![(
            "go-near-area",
            vec![Spec::with(1, BehaviourStatus::Success, pushed)],
        )],
    );
    let mut exec = Executor::new(&task, &plan, factory, ExecConfig::default());
    assert_eq!(run(&mut exec, &mut world, 100), ExecStatus::Succeeded);
    let to_goal = node_running(&task, &plan, "go-to-goal-pos");
    assert_eq!(
        recoveries(&exec),
        [(plan.initial.0, to_goal.0, RecoveryCause::UnexpectedOutcome)]
    );
    assert_eq!(
        exec.counters().steps_started,
        2,
        "sensing and entering skipped"
    );
}

#[test]
fn world_contradicting_the_initial_node_recovers_before_any_step() {
    let (task, plan) = gk();
    // Already near the area, and the area is busy: the first node (not near) is contradicted.
    let mut world = script(
        &task,
        &["near-area", "-in-area", "-at-goal-pos", "-area-free"],
    );
    let mut exec = Executor::new(&task, &plan, scripted(&task, vec![]), ExecConfig::default());
    exec.tick(&mut world, 0.0);
    let sense = node_running(&task, &plan, "sense-free-area");
    assert_eq!(
        recoveries(&exec),
        [(plan.initial.0, sense.0, RecoveryCause::Inconsistent)]
    );
    assert_eq!(world.log, ["start (sense-free-area)"]);
    assert_eq!(exec.counters().inconsistent_continuations, 0);
}

#[test]
fn strict_recovery_does_not_assume_what_the_world_cannot_confirm() {
    let (task, plan) = gk();
    // Near the area; whether it is free the world model cannot tell.
    let near = &["near-area", "-in-area", "-at-goal-pos"];
    let (enter, sense) = (
        node_running(&task, &plan, "enter-area"),
        node_running(&task, &plan, "sense-free-area"),
    );
    for (strict, expected) in [(false, enter), (true, sense)] {
        let mut world = script(&task, near);
        let config = ExecConfig {
            strict_recovery: strict,
            ..ExecConfig::default()
        };
        let mut exec = Executor::new(&task, &plan, scripted(&task, vec![]), config);
        exec.tick(&mut world, 0.0);
        assert_eq!(exec.current_node(), expected, "strict: {strict}");
    }
}

#[test]
fn no_recovery_state_reports_failure_to_the_layer_above() {
    let (task, plan) = gk();
    let mut world = script(&task, START);
    let broken = vec![lit(&task, "near-area"), lit(&task, "in-area")];
    let factory = scripted(
        &task,
        vec![(
            "go-near-area",
            vec![Spec::with(1, BehaviourStatus::Success, broken)],
        )],
    );
    let mut exec = Executor::new(&task, &plan, factory, ExecConfig::default());
    assert_eq!(
        run(&mut exec, &mut world, 100),
        ExecStatus::Failed(FailureReason::NoRecoveryState)
    );
    let report = exec.failure().expect("a failure report");
    assert_eq!(report.reason, FailureReason::NoRecoveryState);
    assert_eq!(report.node, plan.initial);
    assert_eq!(exec.counters().steps_started, 1);
    assert!(matches!(
        exec.events().last().unwrap().kind,
        ExecEventKind::Failed {
            reason: FailureReason::NoRecoveryState,
            ..
        }
    ));
}

#[test]
fn sensing_loop_past_its_iteration_bound_reports_loop_bound() {
    let (task, plan) = gk();
    // The area never becomes free.
    let mut world = script(
        &task,
        &["-near-area", "-in-area", "-at-goal-pos", "-area-free"],
    );
    let config = ExecConfig {
        max_loop_iterations: 3,
        ..ExecConfig::default()
    };
    let mut exec = Executor::new(&task, &plan, scripted(&task, vec![]), config);
    assert_eq!(
        run(&mut exec, &mut world, 100),
        ExecStatus::Failed(FailureReason::LoopBound)
    );
    assert_eq!(exec.counters().loop_iterations, 4);
    assert_eq!(
        exec.failure().unwrap().node,
        node_running(&task, &plan, "sense-free-area")
    );
}

#[test]
fn sensing_loop_past_its_time_bound_reports_loop_bound() {
    let (task, plan) = gk();
    let mut world = script(
        &task,
        &["-near-area", "-in-area", "-at-goal-pos", "-area-free"],
    );
    let config = ExecConfig {
        max_loop_seconds: 1.0,
        ..ExecConfig::default()
    };
    // Each sensing takes 3 ticks of 0.1 s: the loop starts at the first re-sensing.
    let factory = scripted(&task, vec![("sense-free-area", vec![Spec::ok(3); 20])]);
    let mut exec = Executor::new(&task, &plan, factory, config);
    assert_eq!(
        run(&mut exec, &mut world, 1000),
        ExecStatus::Failed(FailureReason::LoopBound)
    );
    let report = exec.failure().unwrap();
    assert!(exec.counters().loop_iterations < 50);
    assert!(report.at > 1.0 && report.at < 2.0, "{report:?}");
    // The running sensing behaviour was halted.
    assert_eq!(world.log.last().unwrap(), "halt (sense-free-area)");
}

#[test]
fn unknown_sensor_reading_senses_again() {
    let (task, plan) = gk();
    // The world model cannot tell whether the area is free.
    let mut world = script(&task, &["-near-area", "-in-area", "-at-goal-pos"]);
    let config = ExecConfig {
        max_loop_iterations: 2,
        ..ExecConfig::default()
    };
    let mut exec = Executor::new(&task, &plan, scripted(&task, vec![]), config);
    assert_eq!(
        run(&mut exec, &mut world, 100),
        ExecStatus::Failed(FailureReason::LoopBound)
    );
    let sensed: Vec<Option<bool>> = exec
        .events()
        .iter()
        .filter_map(|e| match e.kind {
            ExecEventKind::Sensed { value, .. } => Some(value),
            _ => None,
        })
        .collect();
    assert_eq!(sensed, [None, None, None]);
}

#[test]
fn halt_while_running_halts_the_behaviour_and_stops() {
    let (task, plan) = gk();
    let mut world = script(&task, START);
    let factory = scripted(&task, vec![("go-near-area", vec![Spec::ok(100)])]);
    let mut exec = Executor::new(&task, &plan, factory, ExecConfig::default());
    exec.tick(&mut world, 0.0);
    exec.tick(&mut world, 0.1);
    exec.halt(&mut world, 0.2);
    assert_eq!(exec.status(), ExecStatus::Halted);
    assert_eq!(world.log, ["start (go-near-area)", "halt (go-near-area)"]);
    assert!(exec.running_actions().is_empty());
    assert_eq!(exec.tick(&mut world, 0.3), ExecStatus::Halted);
    exec.halt(&mut world, 0.4);
    assert_eq!(
        world.log.len(),
        2,
        "nothing halted twice, nothing restarted"
    );
    let halts = exec
        .events()
        .iter()
        .filter(|e| matches!(e.kind, ExecEventKind::Halted { .. }))
        .count();
    assert_eq!(halts, 1);
}

#[test]
fn halt_while_idle_never_starts() {
    let (task, plan) = gk();
    let mut world = script(&task, START);
    let mut exec = Executor::new(&task, &plan, scripted(&task, vec![]), ExecConfig::default());
    exec.halt(&mut world, 0.0);
    assert_eq!(exec.status(), ExecStatus::Halted);
    assert_eq!(exec.tick(&mut world, 0.1), ExecStatus::Halted);
    assert!(world.log.is_empty());
    assert_eq!(exec.counters().steps_started, 0);
}

/// Two independent jobs, done in one parallel step.
fn two_jobs() -> (Task, Plan) {
    let task = TaskBuilder::new("two-jobs", &["a-done", "b-done"])
        .init(&["-a-done", "-b-done"])
        .action("do-a", &["-a-done"], &[&["a-done"]], &[])
        .action("do-b", &["-b-done"], &[&["b-done"]], &[])
        .goal(&["a-done", "b-done"])
        .build();
    let plan = plan_of(&task, 2);
    assert_eq!(plan.node(plan.initial).step.len(), 2, "one parallel step");
    (task, plan)
}

#[test]
fn parallel_step_ends_when_all_its_behaviours_end() {
    let (task, plan) = two_jobs();
    let mut world = script(&task, &["-a-done", "-b-done"]);
    let factory = scripted(
        &task,
        vec![("do-a", vec![Spec::ok(1)]), ("do-b", vec![Spec::ok(3)])],
    );
    let mut exec = Executor::new(&task, &plan, factory, ExecConfig::default());
    exec.tick(&mut world, 0.0);
    assert_eq!(exec.running_actions().len(), 2);
    exec.tick(&mut world, 0.1);
    assert_eq!(exec.running_actions(), [common::action(&task, "do-b")]);
    exec.tick(&mut world, 0.2);
    assert_eq!(exec.status(), ExecStatus::Running);
    assert_eq!(exec.tick(&mut world, 0.3), ExecStatus::Succeeded);
}

#[test]
fn parallel_step_with_one_failing_behaviour_halts_the_others() {
    let (task, plan) = two_jobs();
    let mut world = script(&task, &["-a-done", "-b-done"]);
    let factory = scripted(
        &task,
        vec![("do-a", vec![Spec::fail(1)]), ("do-b", vec![Spec::ok(5)])],
    );
    let config = ExecConfig {
        max_step_failures: 0,
        ..ExecConfig::default()
    };
    let mut exec = Executor::new(&task, &plan, factory, config);
    exec.tick(&mut world, 0.0);
    let status = exec.tick(&mut world, 0.1);
    assert_eq!(status, ExecStatus::Failed(FailureReason::BehaviourFailed));
    assert_eq!(
        world.log,
        [
            "start (do-a)",
            "start (do-b)",
            "failure (do-a)",
            "halt (do-b)"
        ]
    );
    let kinds: Vec<&str> = exec
        .events()
        .iter()
        .map(|e| match e.kind {
            ExecEventKind::BehaviourEnded { .. } => "ended",
            ExecEventKind::BehaviourHalted { .. } => "halted",
            ExecEventKind::StepEnded { success: false, .. } => "step-failed",
            _ => "",
        })
        .filter(|k| !k.is_empty())
        .collect();
    assert_eq!(kinds, ["ended", "halted", "step-failed"]);
}

#[test]
fn event_log_is_valid_json_lines() {
    let (task, plan) = gk();
    let mut world = script(&task, START);
    let factory = scripted(&task, vec![("go-near-area", vec![Spec::fail(1)])]);
    let mut exec = Executor::new(&task, &plan, factory, ExecConfig::default());
    let seen = std::rc::Rc::new(std::cell::Cell::new(0));
    let counter = seen.clone();
    exec.set_observer(move |_| counter.set(counter.get() + 1));
    run(&mut exec, &mut world, 100);
    let mut out = Vec::new();
    write_json_lines(exec.events(), &mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    assert_eq!(text.lines().count(), exec.events().len());
    assert_eq!(
        seen.get(),
        exec.events().len(),
        "the observer saw every event"
    );
    for line in text.lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        assert!(v["event"].is_string() && v["tick"].is_u64(), "{line}");
    }
    assert!(text.contains(r#""event":"recovered""#));
}
