//! Seeded, headless, short golden runs: each scenario reaches its purpose, and the properties
//! the seed paper claims hold (no violation by a robot that senses the area, the baseline does
//! violate, a stuck goalkeeper loses the attacker role, a removed robot's role is covered).

use epicycle_sim::{run_scenario, ScenarioOptions, ScenarioReport, SCENARIOS};

const SEEDS: [u64; 4] = [1, 2, 3, 17];

fn run(name: &str, seed: u64) -> ScenarioReport {
    run_scenario(name, seed, ScenarioOptions::default()).unwrap()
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

#[test]
fn baseline_without_sensing_violates() {
    for seed in SEEDS {
        let r = run("exchange-no-sensing", seed);
        assert!(r.violations > 0, "seed {seed}:\n{}", r.to_text());
        assert_eq!(r.violations_with_sensing, 0);
        assert_eq!(r.violation_log[0].robot.0, 2);
        assert_eq!(r.sensing_loops, 0);
    }
}

#[test]
fn pass_back_hands_the_attack_to_robot_two() {
    for seed in SEEDS {
        let r = run("pass-back", seed);
        assert!(r.completed, "seed {seed}:\n{}", r.to_text());
        assert_eq!(r.violations, 0);
        assert!(r.reassignment_latency_s.is_some());
    }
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
