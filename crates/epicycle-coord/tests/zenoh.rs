//! Two coordinators over real Zenoh sessions on loopback (feature `zenoh`).
#![cfg(feature = "zenoh")]

use epicycle_coord::transport::{ZenohConfig, ZenohTransport};
use epicycle_coord::{CoordConfig, Coordinator, RobotId, RoleSet, Transport};
use std::time::{Duration, Instant};

#[test]
fn two_robots_agree_over_zenoh_on_loopback() {
    // Ports away from Zenoh's default 7447, so a local zenohd does not interfere.
    let mut a = ZenohTransport::open(&ZenohConfig::loopback(17_471, &[])).unwrap();
    let mut b = ZenohTransport::open(&ZenohConfig::loopback(17_472, &[17_471])).unwrap();
    let roles = RoleSet::soccer();
    let mut ca = Coordinator::new(RobotId(1), roles.clone(), CoordConfig::default());
    let mut cb = Coordinator::new(RobotId(2), roles, CoordConfig::default());
    let start = Instant::now();
    // Simulated time runs with the wall clock here; give the sessions up to 10 s to connect.
    while start.elapsed() < Duration::from_secs(10) {
        let now = start.elapsed().as_secs_f64();
        for (c, t, u) in [
            (&mut ca, &mut a, [0.3, 0.9, 0.1]),
            (&mut cb, &mut b, [0.8, 0.2, 0.1]),
        ] {
            for bytes in t.receive().unwrap() {
                let _ = c.receive_bytes(&bytes, now);
            }
            if let Some(m) = c.tick(now, &u) {
                t.send(&m.encode()).unwrap();
            }
        }
        if ca.teammates().count() == 1 && cb.teammates().count() == 1 && now > 2.0 {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    assert_eq!(ca.teammates().collect::<Vec<_>>(), [RobotId(2)]);
    assert_eq!(cb.teammates().collect::<Vec<_>>(), [RobotId(1)]);
    assert_eq!(ca.assignment(), cb.assignment());
    assert_eq!(cb.my_role(), RoleSet::soccer().find("attacker"));
    assert_eq!(ca.my_role(), RoleSet::soccer().find("defender"));
}
