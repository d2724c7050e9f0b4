//! The drifting utilities of the team simulations: per robot and role, an offset plus a slow
//! and a fast sinusoid, plus per-tick noise like perception noise.

use crate::rng::SplitMix64;
use crate::robot::RoleExecution;
use crate::role::RobotId;
use std::f64::consts::TAU;

/// One robot's utility for one role over time, without the noise.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Drift {
    offset: f64,
    slow: (f64, f64, f64),
    fast: (f64, f64, f64),
}

impl Drift {
    fn new(rng: &mut SplitMix64, speed: f64) -> Self {
        Self {
            offset: rng.range(0.35, 0.65),
            slow: (
                rng.range(0.15, 0.3),
                speed * rng.range(0.01, 0.04),
                rng.range(0.0, TAU),
            ),
            fast: (
                rng.range(0.03, 0.08),
                speed * rng.range(0.05, 0.15),
                rng.range(0.0, TAU),
            ),
        }
    }

    /// The utility at time `t`.
    pub(crate) fn at(&self, t: f64) -> f64 {
        let wave = |(a, f, p): (f64, f64, f64)| a * (TAU * f * t + p).sin();
        self.offset + wave(self.slow) + wave(self.fast)
    }
}

/// Returns the drifts of robots `1..=robots`, each with one per role: drawn robot by robot,
/// role by role from `seed`, so robot `i`'s drifts do not depend on the team's size.
pub(crate) fn drifts(seed: u64, robots: u16, roles: usize, speed: f64) -> Vec<Vec<Drift>> {
    let mut rng = SplitMix64::new(seed);
    (0..robots)
        .map(|_| (0..roles).map(|_| Drift::new(&mut rng, speed)).collect())
        .collect()
}

/// The utilities [`run_team`](crate::run_team) gives one robot, for a robot that runs on its
/// own (one process per robot): the same drifts as robot `robot` of `run_team` with this
/// seed, with noise drawn from the robot's own stream (a team's processes share no state).
#[derive(Clone, Debug)]
pub struct DriftingUtilities {
    drifts: Vec<Drift>,
    noise: f64,
    rng: SplitMix64,
}

impl DriftingUtilities {
    /// Returns robot `robot`'s utilities for `roles` roles; `noise` is the amplitude of the
    /// per-tick noise ([`TeamConfig::utility_noise`](crate::TeamConfig::utility_noise)).
    pub fn for_robot(seed: u64, robot: RobotId, roles: usize, noise: f32) -> Self {
        let mut all = drifts(seed, robot.0, roles, 1.0);
        let drifts = all.pop().unwrap_or_default();
        let stream = seed ^ 1 ^ u64::from(robot.0).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        Self {
            drifts,
            noise: f64::from(noise),
            rng: SplitMix64::new(stream),
        }
    }
}

impl RoleExecution for DriftingUtilities {
    fn utilities(&mut self, _: RobotId, now: f64, utilities: &mut [f32]) {
        for (u, d) in utilities.iter_mut().zip(&self.drifts) {
            *u = (d.at(now) + self.noise * self.rng.range(-1.0, 1.0)) as f32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_robots_drifts_are_those_of_the_same_robot_in_a_team() {
        let team = drifts(5, 4, 3, 1.0);
        let mut alone = DriftingUtilities::for_robot(5, RobotId(3), 3, 0.0);
        let mut u = [0.0f32; 3];
        alone.utilities(RobotId(3), 12.5, &mut u);
        for (role, d) in team[2].iter().enumerate() {
            assert_eq!(u[role], d.at(12.5) as f32);
        }
        let mut other = DriftingUtilities::for_robot(5, RobotId(2), 3, 0.0);
        let mut v = [0.0f32; 3];
        other.utilities(RobotId(2), 12.5, &mut v);
        assert_ne!(u, v);
    }
}
