//! Seeded, headless, short golden runs: each scenario reaches its purpose, and the properties
//! the seed paper claims hold (no violation by a robot that senses the area, the baseline does
//! violate, a stuck goalkeeper loses the attacker role, a removed robot's role is covered).

use epicycle_sim::field::SimConfig;
use epicycle_sim::library::PlanLibrary;
use epicycle_sim::params::{Noise, Params};
use epicycle_sim::{run_scenario, simulate, ScenarioOptions, ScenarioReport, SCENARIOS};
use std::collections::BTreeSet;

const SEEDS: [u64; 4] = [1, 2, 3, 17];

fn run(name: &str, seed: u64) -> ScenarioReport {
    run_scenario(name, seed, ScenarioOptions::default()).unwrap()
}

/// The world of issue 19's "Done when": message loss 0.3, noise level 0.05.
fn rough() -> ScenarioOptions {
    let params = Params {
        world: SimConfig {
            message_loss: 0.3,
            ..SimConfig::default()
        },
        noise: Noise::level(0.05),
        ..Params::default()
    };
    ScenarioOptions::from_params(&params)
}

/// Runs seeds 1..=20 of a scenario.
fn twenty(name: &str, options: &ScenarioOptions) -> Vec<ScenarioReport> {
    (1..=20)
        .map(|seed| simulate(name, seed, options).unwrap().0)
        .collect()
}

fn completed(reports: &[ScenarioReport]) -> usize {
    reports.iter().filter(|r| r.completed).count()
}

#[test]
fn exchange_senses_before_entering_and_never_violates() {
    for seed in SEEDS {
        let r = run("exchange", seed);
        assert!(r.completed, "seed {seed}:\n{}", r.to_text());
        assert_eq!(r.violations, 0, "seed {seed}");
        assert_eq!(r.steps_crowded, 0, "seed {seed}");
        assert!(
            r.sensing_loops > 0,
            "robot 2 waited for robot 1 to leave (seed {seed})"
        );
        assert!(r.exchange_time_s.is_some_and(|t| t > 0.0 && t < 20.0));
    }
}

/// Issue 19: at loss 0.3 and noise 0.05, over 20 seeds, the exchange completes in at least 90 %
/// of the runs, the runs differ, and a robot that senses the area never violates the rule.
#[test]
fn exchange_under_loss_and_noise_completes_and_sensing_robots_never_violate() {
    let reports = twenty("exchange", &rough());
    assert!(
        completed(&reports) >= 18,
        "{} of 20 completed",
        completed(&reports)
    );
    assert!(reports.iter().all(|r| r.violations_with_sensing == 0));
    assert!(reports.iter().all(|r| r.loss == 0.3 && r.noise == 0.05));
    let distinct: BTreeSet<String> = reports
        .iter()
        .map(|r| format!("{:?}", r.role_timeline))
        .collect();
    assert!(distinct.len() >= 5, "{} distinct runs", distinct.len());
    assert!(reports.iter().all(|r| r.messages_lost > 0));
}

/// The baseline without sensing violates the rule in most runs (not all: with some start
/// positions robot 1 has left before robot 2 arrives), in the exact and in the rough world.
#[test]
fn baseline_without_sensing_violates() {
    for options in [ScenarioOptions::default(), rough()] {
        let reports = twenty("exchange-no-sensing", &options);
        let violating = reports.iter().filter(|r| r.violations > 0).count();
        assert!(violating >= 15, "{violating} of 20 runs violate");
        for r in &reports {
            assert_eq!(r.violations_with_sensing, 0);
            assert_eq!(r.sensing_loops, 0);
            if let Some(v) = r.violation_log.first() {
                assert_eq!(v.robot.0, 2);
            }
        }
    }
}

/// Pass-back (issue 19): the pass is planned (`attacker-pass`, whose `pass-to-teammate` the
/// executor sees succeed only when the receiver has the ball); at least 90 % of 20 runs
/// complete, exact or at loss 0.3 and noise 0.05, the runs differ, and no sensing robot violates.
#[test]
fn pass_back_hands_the_attack_to_robot_two() {
    for options in [ScenarioOptions::default(), rough()] {
        let runs: Vec<_> = (1..=20)
            .map(|seed| simulate("pass-back", seed, &options).unwrap())
            .collect();
        let reports: Vec<ScenarioReport> = runs.iter().map(|(r, _)| r.clone()).collect();
        assert!(
            completed(&reports) >= 18,
            "{} of 20 completed",
            completed(&reports)
        );
        assert!(reports.iter().all(|r| r.violations_with_sensing == 0));
        assert!(reports
            .iter()
            .filter(|r| r.completed)
            .all(|r| r.reassignment_latency_s.is_some()));
        let distinct: BTreeSet<String> = reports
            .iter()
            .map(|r| format!("{:?}", r.role_timeline))
            .collect();
        assert!(distinct.len() >= 5, "{} distinct runs", distinct.len());
        // The pass is robot 1's planned action: it kicked in `pass-to-teammate` of its
        // `attacker-pass` plan. Its outcome is observed (the plan succeeds) unless the
        // coordination hands the role over first, while the ball still rolls to robot 2.
        for (report, recording) in runs.iter().filter(|(r, _)| r.completed) {
            let passing = recording.frames.iter().any(|f| {
                f.robots.iter().any(|r| {
                    r.id == 1
                        && r.plan.as_deref() == Some("attacker-pass")
                        && r.action.as_deref() == Some("(pass-to-teammate me)")
                })
            });
            assert!(passing, "seed {}: no planned pass", report.seed);
        }
    }
}

/// The pass's outcome is observed by robot 1's executor: with the roles pinned (robot 1 attacker,
/// robot 2 goalkeeper, so no hand-over halts the plan) `attacker-pass` ends only when robot 2
/// has the ball, and a pass that does not arrive sends robot 1 back to the ball.
#[test]
fn the_pass_is_a_planned_action_whose_arrival_the_executor_observes() {
    use epicycle_sim::world_model::Perception;
    let pinned: epicycle_sim::agent::UtilityFunction = std::sync::Arc::new(|p: &Perception| {
        if p.me.0 == 1 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        }
    });
    let options = ScenarioOptions {
        utility: Some(pinned),
        ..ScenarioOptions::default()
    };
    let mut observed = 0;
    for seed in 1..=10 {
        let (_, recording) = simulate("pass-back", seed, &options).unwrap();
        let at = recording.frames.iter().find(|f| {
            f.events.iter().any(|e| {
                e.robot == Some(1)
                    && e.kind == "plan-succeeded"
                    && e.text.ends_with("attacker-pass")
            })
        });
        let Some(frame) = at else { continue };
        observed += 1;
        // Robot 2 is by the ball when robot 1's executor sees the pass arrive.
        let r2 = frame.robots.iter().find(|r| r.id == 2).unwrap();
        let d = (frame.ball[0] - r2.x).hypot(frame.ball[1] - r2.y);
        assert!(d < 0.75, "seed {seed}: the ball is {d:.2} m from robot 2");
    }
    assert!(observed >= 5, "{observed} of 10 passes observed to arrive");
}

/// The stuck goalkeeper at loss 0.3 and noise 0.05: at least 90 % of 20 runs complete.
#[test]
fn stuck_under_loss_and_noise_completes() {
    let reports = twenty("stuck", &rough());
    assert!(completed(&reports) >= 18, "{} of 20", completed(&reports));
    assert!(reports.iter().all(|r| r.violations_with_sensing == 0));
}

#[test]
fn stuck_goalkeeper_loses_the_attacker_role_and_the_loop_is_bounded() {
    for seed in SEEDS {
        let r = run("stuck", seed);
        assert!(r.completed, "seed {seed}:\n{}", r.to_text());
        assert_eq!(r.violations, 0);
        let reasons: Vec<&str> = r.failure_log.iter().map(|f| f.reason.as_str()).collect();
        assert!(
            reasons.contains(&"loop-bound"),
            "robot 2's sensing loop was cut: {reasons:?}"
        );
        assert!(r
            .failure_log
            .iter()
            .any(|f| f.robot.0 == 1 && f.role == "attacker"));
    }
}

#[test]
fn removal_covers_the_goalkeeper_role_and_the_offender_rejoins() {
    for seed in SEEDS {
        let r = run("removal", seed);
        assert!(r.completed, "seed {seed}:\n{}", r.to_text());
        assert_eq!(
            r.violations_with_sensing, 0,
            "only the no-sensing robot 2 violates"
        );
        assert_eq!(r.violation_log.len(), 1);
        assert_eq!(r.violation_log[0].robot.0, 2);
        assert!(r.role_coverage["goalkeeper"] > 0.9, "{:?}", r.role_coverage);
        assert!(r
            .role_timeline
            .iter()
            .any(|c| c.robot.0 == 3 && c.to.as_deref() == Some("goalkeeper")));
    }
}

#[test]
fn runs_repeat_exactly_and_record_json_lines() {
    let dir = std::env::temp_dir().join(format!("epicycle-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("exchange.jsonl");
    let options = ScenarioOptions {
        record: Some(path.clone()),
        ..Default::default()
    };
    let mut a = run_scenario("exchange", 5, options).unwrap();
    let mut b = run("exchange", 5);
    a.wall_seconds = 0.0;
    b.wall_seconds = 0.0;
    assert_eq!(a, b);
    let text = std::fs::read_to_string(&path).unwrap();
    let recording = epicycle_sim::record::Recording::from_json_lines(&text).unwrap();
    assert_eq!(recording.header.scenario, "exchange");
    assert_eq!(recording.frames.len(), 300, "30 s at 10 frames per second");
    assert!(recording
        .frames
        .iter()
        .any(|f| f.events.iter().any(|e| e.kind == "role-change")));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn unknown_scenarios_are_an_error() {
    assert!(run_scenario("penalty-shootout", 1, ScenarioOptions::default()).is_err());
    assert_eq!(SCENARIOS.len(), 5);
}

/// `--domains DIR`: the plans are generated from the files, so editing a domain changes the
/// behaviour. A goalkeeper domain without `sense-free-area` makes the exchange violate.
#[test]
fn plans_are_generated_from_a_domain_directory() {
    let soccer = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/soccer");
    let dir = std::env::temp_dir().join(format!("epicycle-domains-{}", std::process::id()));
    for role in [
        "attacker",
        "attacker-pass",
        "defender",
        "goalkeeper",
        "goalkeeper-no-sensing",
    ] {
        std::fs::create_dir_all(dir.join(role)).unwrap();
        let from = if role == "goalkeeper" {
            "goalkeeper-no-sensing"
        } else {
            role
        };
        for file in ["domain.pddl", "problem.pddl"] {
            std::fs::copy(soccer.join(from).join(file), dir.join(role).join(file)).unwrap();
        }
    }
    let run_with = |library| {
        let options = ScenarioOptions {
            library: Some(library),
            ..ScenarioOptions::default()
        };
        simulate("exchange", 1, &options).unwrap().0
    };
    let edited = PlanLibrary::leak_from_dir(&dir).unwrap();
    assert!(run_with(edited).violations > 0);
    let original = PlanLibrary::leak_from_dir(&soccer).unwrap();
    assert_eq!(run_with(original).violations, 0);
    std::fs::write(dir.join("defender/domain.pddl"), "(define (domain x").unwrap();
    let e = PlanLibrary::from_dir(&dir).unwrap_err().to_string();
    assert!(e.contains("defender/domain.pddl:1:"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
