//! The team simulation: hysteresis, kills, determinism and the printed metrics.

use epicycle_coord::{run_team, RobotId, TeamConfig, TeamConfigError, TeamReport};

/// Runs `config` once to find the attacker at `at`, then again with it removed then.
fn kill_the_attacker(config: &TeamConfig, at: f64) -> TeamReport {
    let baseline = run_team(config).unwrap();
    let attacker = baseline.holders_at("attacker", at);
    assert_eq!(attacker.len(), 1, "one attacker at {at}");
    run_team(&TeamConfig {
        kills: vec![(attacker[0], at)],
        ..config.clone()
    })
    .unwrap()
}

#[test]
fn hysteresis_cuts_role_changes_under_drifting_utilities() {
    for seed in 0..4 {
        let config = TeamConfig {
            duration: 120.0,
            seed,
            ..TeamConfig::default()
        };
        let with = run_team(&config).unwrap();
        let without = run_team(&TeamConfig {
            hysteresis: false,
            ..config
        })
        .unwrap();
        // The drift alone makes some changes necessary, so the count is not zero.
        assert!(with.role_changes > 0, "seed {seed}: the utilities do drift");
        assert!(
            with.role_changes_per_minute * 4.0 < without.role_changes_per_minute,
            "seed {seed}: {} vs {} changes per minute",
            with.role_changes_per_minute,
            without.role_changes_per_minute
        );
        assert!(
            with.duplicate_role_s < without.duplicate_role_s,
            "seed {seed}"
        );
    }
}

#[test]
fn the_killed_attackers_role_is_taken_over_within_timeout_and_hold() {
    for loss in [0.0, 0.1, 0.3] {
        let config = TeamConfig {
            loss,
            duration: 40.0,
            seed: 3,
            ..TeamConfig::default()
        };
        let report = kill_the_attacker(&config, 20.0);
        let kill = &report.kills[0];
        assert!(kill.expected_takeover);
        assert_eq!(report.unrecovered_kills, 0);
        let latency = report.reassignment_latency_s.expect("taken over");
        // Detecting the loss takes one timeout; the free role is then taken at once.
        let bound = config.coord.timeout + 2.0 * config.coord.period + config.tick;
        assert!(
            latency >= config.coord.timeout - config.coord.period,
            "loss {loss}: {latency}"
        );
        assert!(latency <= bound, "loss {loss}: {latency} > {bound}");
        assert_ne!(kill.taken_over_by, Some(kill.robot));
        assert_eq!(report.holders_at("attacker", 39.0).len(), 1);
        assert!(!report.holders_at("attacker", 39.0).contains(&kill.robot));
    }
}

#[test]
fn a_removed_supporter_needs_no_takeover_when_too_few_robots_remain() {
    let config = TeamConfig {
        duration: 30.0,
        ..TeamConfig::default()
    };
    let baseline = run_team(&config).unwrap();
    let supporter = baseline.holders_at("supporter", 10.0)[0];
    let report = run_team(&TeamConfig {
        kills: vec![(supporter, 10.0)],
        ..config
    })
    .unwrap();
    assert!(!report.kills[0].expected_takeover);
    assert_eq!(report.reassignment_latency_s, None);
    assert_eq!(report.unrecovered_kills, 0);
    assert_eq!(report.holders_at("attacker", 29.0).len(), 1);
    assert_eq!(report.holders_at("defender", 29.0).len(), 1);
}

#[test]
fn runs_repeat_exactly_and_seeds_matter() {
    let config = TeamConfig {
        loss: 0.2,
        duration: 30.0,
        seed: 11,
        ..TeamConfig::default()
    };
    assert_eq!(run_team(&config).unwrap(), run_team(&config).unwrap());
    let other = run_team(&TeamConfig {
        seed: 12,
        ..config.clone()
    })
    .unwrap();
    assert_ne!(run_team(&config).unwrap().timeline, other.timeline);
}

#[test]
fn message_rate_and_size_match_the_protocol() {
    let report = run_team(&TeamConfig {
        duration: 60.0,
        ..TeamConfig::default()
    })
    .unwrap();
    // 5 Hz plus one extra message per role change.
    assert!(
        (5.0..5.3).contains(&report.messages_per_second),
        "{}",
        report.messages_per_second
    );
    // Three roles: 8 bytes while the sequence is below 128, 10 afterwards.
    assert!(
        (8.0..=10.0).contains(&report.bytes_per_message),
        "{}",
        report.bytes_per_message
    );
    let json = serde_json::to_value(&report).unwrap();
    for key in [
        "reassignment_latency_s",
        "duplicate_role_s",
        "disagreement_s",
        "role_changes",
        "bytes_per_message",
        "messages_per_second",
        "timeline",
    ] {
        assert!(json.get(key).is_some(), "{key} in the JSON report");
    }
}

#[test]
fn invalid_configurations_are_errors_not_panics() {
    let bad = |c: TeamConfig| run_team(&c).unwrap_err();
    assert_eq!(
        bad(TeamConfig {
            robots: 0,
            ..TeamConfig::default()
        }),
        TeamConfigError::NoRobots
    );
    assert_eq!(
        bad(TeamConfig {
            loss: 1.5,
            ..TeamConfig::default()
        }),
        TeamConfigError::InvalidLoss(1.5)
    );
    assert!(matches!(
        bad(TeamConfig {
            tick: 0.0,
            ..TeamConfig::default()
        }),
        TeamConfigError::InvalidTime { name: "tick", .. }
    ));
    assert_eq!(
        bad(TeamConfig {
            kills: vec![(RobotId(9), 1.0)],
            ..TeamConfig::default()
        }),
        TeamConfigError::UnknownRobot(RobotId(9), 3)
    );
}

/// At three loss rates the killed attacker's role is taken over within 2 s, and hysteresis
/// cuts role changes and the time two robots hold one role (the run prints the metrics quoted
/// in the notes: `cargo test -p epicycle-coord --test team hysteresis -- --nocapture`).
#[test]
fn hysteresis_cuts_role_changes_at_three_loss_rates() {
    for loss in [0.0, 0.1, 0.3] {
        let [with, without] = [true, false].map(|hysteresis| {
            let config = TeamConfig {
                loss,
                hysteresis,
                duration: 120.0,
                seed: 7,
                ..TeamConfig::default()
            };
            let r = kill_the_attacker(&config, 20.0);
            println!(
                "loss {loss:.1} hysteresis {hysteresis:5}: reassignment_latency_s {:?}, duplicate_role_s {:.2}, \
                 disagreement_s {:.2}, role_changes {} ({:.1}/min), bytes_per_message {:.2}, messages_per_second {:.2}",
                r.reassignment_latency_s, r.duplicate_role_s, r.disagreement_s, r.role_changes,
                r.role_changes_per_minute, r.bytes_per_message, r.messages_per_second,
            );
            r
        });
        for r in [&with, &without] {
            let latency = r.reassignment_latency_s.expect("the role is taken over");
            assert!(latency <= 2.0, "loss {loss}: takeover after {latency} s");
        }
        assert!(
            with.role_changes * 5 <= without.role_changes,
            "loss {loss}: {} role changes with hysteresis, {} without",
            with.role_changes,
            without.role_changes
        );
        assert!(
            with.duplicate_role_s < without.duplicate_role_s,
            "loss {loss}"
        );
    }
}

#[test]
fn a_five_robot_team_survives_two_kills_with_shared_supporters() {
    let config = TeamConfig {
        robots: 5,
        loss: 0.1,
        duration: 60.0,
        seed: 5,
        ..TeamConfig::default()
    };
    let baseline = run_team(&config).unwrap();
    let attacker = baseline.holders_at("attacker", 15.0)[0];
    let defender = baseline.holders_at("defender", 30.0)[0];
    let report = run_team(&TeamConfig {
        kills: vec![(attacker, 15.0), (defender, 30.0)],
        ..config
    })
    .unwrap();
    assert_eq!(report.unrecovered_kills, 0);
    assert!(report.kills.iter().all(|k| k.expected_takeover));
    assert!(report.reassignment_latency_s.unwrap() <= 1.5);
    assert_eq!(report.holders_at("attacker", 59.0).len(), 1);
    assert_eq!(report.holders_at("defender", 59.0).len(), 1);
    assert_eq!(report.holders_at("supporter", 59.0).len(), 1);
    // Duplicates of the at-most-one roles stay short: startup and swaps only.
    assert!(report.duplicate_role_s < 1.0, "{}", report.duplicate_role_s);
}
