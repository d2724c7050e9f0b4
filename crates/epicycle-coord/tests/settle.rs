//! Property: once utilities stop changing and the messages settle, every role
//! with a live candidate has exactly one holder and all live robots agree.

use epicycle_coord::{
    assign, quantise, Bid, CoordConfig, Coordinator, MemoryBus, MemoryBusConfig, MemoryEndpoint,
    Quantised, RobotId, RoleSet, Transport,
};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

const TICK: f64 = 0.05;
// Utilities change once, at this time; removals happen before `LAST_REMOVAL`.
const CHANGE_AT: f64 = 2.0;
const LAST_REMOVAL: f64 = 4.0;

#[derive(Clone, Debug)]
struct Case {
    at_most_one: Vec<bool>,
    before: Vec<Vec<f32>>,
    after: Vec<Vec<f32>>,
    removals: Vec<Option<f64>>,
    loss: f64,
    jitter: f64,
    seed: u64,
}

fn case() -> impl Strategy<Value = Case> {
    (2usize..=6, 1usize..=4).prop_flat_map(|(robots, roles)| {
        let matrix = || prop::collection::vec(prop::collection::vec(0.0f32..=1.0, roles), robots);
        (
            prop::collection::vec(any::<bool>(), roles),
            matrix(),
            matrix(),
            // Robot 1 is never removed, so someone is always left.
            prop::collection::vec(prop::option::weighted(0.4, 0.0..LAST_REMOVAL), robots - 1),
            0.0f64..=0.3,
            prop_oneof![Just(0.0), 0.0f64..0.15],
            any::<u64>(),
        )
            .prop_map(
                |(at_most_one, before, after, mut removals, loss, jitter, seed)| {
                    removals.insert(0, None);
                    Case {
                        at_most_one,
                        before,
                        after,
                        removals,
                        loss,
                        jitter,
                        seed,
                    }
                },
            )
    })
}

struct Robot {
    coordinator: Coordinator,
    endpoint: Option<MemoryEndpoint>,
}

/// Runs the case and checks the settled state on every tick of the last second.
fn check(case: &Case, config: CoordConfig) -> Result<(), TestCaseError> {
    let mut roles = RoleSet::new();
    for (i, &unique) in case.at_most_one.iter().enumerate() {
        roles.add(format!("r{i}"), unique);
    }
    let bus = MemoryBus::new(MemoryBusConfig {
        loss: case.loss,
        delay: 0.02,
        jitter: case.jitter,
        seed: case.seed,
    });
    let mut robots: Vec<Robot> = (0..case.before.len())
        .map(|i| {
            let id = RobotId(i as u16 + 1);
            Robot {
                coordinator: Coordinator::new(id, roles.clone(), config),
                endpoint: Some(bus.endpoint(id)),
            }
        })
        .collect();
    // Settled: one timeout, the hold time and a few periods after the last event.
    let settled = LAST_REMOVAL + config.timeout + config.hold_time + 4.0 * config.period;
    let steps = ((settled + 1.0) / TICK).round() as usize;
    for step in 0..steps {
        let now = step as f64 * TICK;
        bus.set_now(now);
        for (i, r) in robots.iter_mut().enumerate() {
            if case.removals[i].is_some_and(|t| now >= t) {
                r.endpoint = None;
            }
        }
        for r in robots.iter_mut() {
            let Some(endpoint) = r.endpoint.as_mut() else {
                continue;
            };
            for bytes in endpoint.receive().expect("bus open") {
                let _ = r.coordinator.receive_bytes(&bytes, now);
            }
        }
        for (i, r) in robots.iter_mut().enumerate() {
            let Some(endpoint) = r.endpoint.as_mut() else {
                continue;
            };
            let utilities = if now < CHANGE_AT {
                &case.before[i]
            } else {
                &case.after[i]
            };
            if let Some(message) = r.coordinator.tick(now, utilities) {
                endpoint.send(&message.encode()).expect("bus open");
            }
        }
        if now >= settled {
            check_settled(case, &roles, &robots, config, now)?;
        }
    }
    Ok(())
}

fn check_settled(
    case: &Case,
    roles: &RoleSet,
    robots: &[Robot],
    config: CoordConfig,
    now: f64,
) -> Result<(), TestCaseError> {
    let live: Vec<(usize, &Coordinator)> = robots
        .iter()
        .enumerate()
        .filter(|(_, r)| r.endpoint.is_some())
        .map(|(i, r)| (i, &r.coordinator))
        .collect();
    let first = live[0].1.assignment();
    for (_, c) in &live {
        prop_assert_eq!(c.assignment(), first, "robots disagree at {}", now);
        prop_assert_eq!(
            c.my_role(),
            first.role_of(c.id()),
            "{} not in its role at {}",
            c.id(),
            now
        );
    }
    let ids: Vec<RobotId> = first.iter().map(|e| e.0).collect();
    let live_ids: Vec<RobotId> = live.iter().map(|(_, c)| c.id()).collect();
    prop_assert_eq!(ids, live_ids, "removed robots are gone, live ones present");

    // The greedy assignment on the true final utilities, with the held roles as bonus.
    let quantised: Vec<Vec<Quantised>> = live
        .iter()
        .map(|(i, _)| case.after[*i].iter().map(|&u| quantise(u)).collect())
        .collect();
    let bids: Vec<Bid<'_>> = live
        .iter()
        .zip(&quantised)
        .map(|((_, c), u)| Bid {
            robot: c.id(),
            current: c.my_role(),
            utilities: u,
        })
        .collect();
    prop_assert_eq!(&assign(roles, &bids, config.hysteresis_bonus), first);

    for (role, spec) in roles.iter() {
        let holders = live
            .iter()
            .filter(|(_, c)| c.my_role() == Some(role))
            .count();
        let has_candidate = role.index() < live.len();
        if spec.at_most_one {
            prop_assert_eq!(
                holders,
                usize::from(has_candidate),
                "role {} at {}",
                role,
                now
            );
        } else if has_candidate {
            prop_assert!(
                holders >= 1,
                "shared role {} has no holder at {}",
                role,
                now
            );
        }
    }
    let unassigned = live.iter().filter(|(_, c)| c.my_role().is_none()).count();
    let shared = case.at_most_one.iter().any(|u| !u);
    prop_assert_eq!(
        unassigned,
        if shared {
            0
        } else {
            live.len().saturating_sub(roles.len())
        }
    );
    Ok(())
}

proptest! {
    // Fixed seed: the run is the same on every machine. With loss up to 30 %, the
    // timeout is raised to 2.5 s (12 periods), so that a live teammate is wrongly
    // dropped with probability 0.3^12 per message instead of 0.3^5 (see CoordConfig::timeout).
    #![proptest_config(ProptestConfig {
        cases: 96,
        rng_seed: RngSeed::Fixed(0xc00d),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn settled_team_agrees_and_fills_each_role_once(case in case()) {
        check(&case, CoordConfig { timeout: 2.5, ..CoordConfig::default() })?;
    }

    #[test]
    fn settled_team_without_hysteresis_agrees_too(case in case()) {
        check(&case, CoordConfig { timeout: 2.5, ..CoordConfig::default() }.without_hysteresis())?;
    }
}

#[test]
fn default_timeout_settles_a_lossless_team_after_removals() {
    let case = Case {
        at_most_one: vec![true, true, false],
        before: vec![
            vec![0.9, 0.1, 0.2],
            vec![0.5, 0.8, 0.1],
            vec![0.4, 0.4, 0.4],
            vec![0.1, 0.2, 0.9],
        ],
        after: vec![
            vec![0.1, 0.9, 0.2],
            vec![0.9, 0.1, 0.1],
            vec![0.5, 0.5, 0.5],
            vec![0.3, 0.2, 0.1],
        ],
        removals: vec![None, Some(3.0), None, Some(1.0)],
        loss: 0.0,
        jitter: 0.0,
        seed: 1,
    };
    check(&case, CoordConfig::default()).unwrap();
}
