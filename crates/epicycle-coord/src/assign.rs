//! The deterministic greedy assignment every robot computes from the same data.

use crate::message::{Quantised, PENALISED, STEPS};
use crate::role::{RobotId, RoleId, RoleSet};
use serde::{Deserialize, Serialize};

/// One robot's data as seen by the assignment: who it is, what it holds, what it bids.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bid<'a> {
    /// The robot.
    pub robot: RobotId,
    /// The role the robot reports holding; it gets the hysteresis bonus for it.
    pub current: Option<RoleId>,
    /// The robot's quantised utility per role, in priority order; missing roles count as [`PENALISED`].
    pub utilities: &'a [Quantised],
}

/// Which role each robot is given.
///
/// Two robots that computed equal `Assignment`s agree on every robot's role.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Assignment {
    /// Sorted by robot id, one entry per robot.
    entries: Vec<(RobotId, Option<RoleId>)>,
}

impl Assignment {
    /// Returns the role given to `robot`, or `None` if it has none or is not in the assignment.
    pub fn role_of(&self, robot: RobotId) -> Option<RoleId> {
        self.entries
            .binary_search_by_key(&robot, |e| e.0)
            .ok()
            .and_then(|i| self.entries[i].1)
    }

    /// Returns the robots given `role`, lowest id first.
    pub fn holders(&self, role: RoleId) -> impl Iterator<Item = RobotId> + '_ {
        self.entries
            .iter()
            .filter(move |e| e.1 == Some(role))
            .map(|e| e.0)
    }

    /// Returns every robot with its role, lowest id first.
    pub fn iter(&self) -> impl Iterator<Item = (RobotId, Option<RoleId>)> + '_ {
        self.entries.iter().copied()
    }

    /// Returns the number of robots in the assignment.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Returns true if the assignment holds no robot.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

/// Converts a hysteresis bonus in utility units to quantisation steps.
pub fn bonus_steps(bonus: f32) -> u16 {
    if bonus.is_nan() || bonus <= 0.0 {
        0
    } else {
        (bonus.min(1.0) * STEPS).round() as u16
    }
}

fn score(bid: &Bid<'_>, role: RoleId, bonus: u16) -> u16 {
    let q = bid
        .utilities
        .get(role.index())
        .copied()
        .unwrap_or(PENALISED);
    // A penalised role earns no bonus, so the robot that failed in it lets go.
    if q != PENALISED && bid.current == Some(role) {
        u16::from(q) + bonus
    } else {
        u16::from(q)
    }
}

/// Assigns roles greedily: roles in priority order, each to the best robot not yet assigned.
///
/// "Best" is the highest quantised utility, plus `bonus` (in utility units) for the
/// role the robot reports holding; ties go to the lowest robot id. Robots left over
/// once every role has a holder take the best role that is not `at_most_one`, or
/// none if every role is. A robot with a duplicate id counts once (its first bid).
///
/// The result depends only on the arguments, not on the order of `bids`, so every
/// robot that has the same bids computes the same assignment.
///
/// ```
/// use epicycle_coord::{assign, Bid, RobotId, RoleId, RoleSet, quantise};
/// let roles = RoleSet::soccer();
/// let (a, b) = ([quantise(0.9), quantise(0.5), 1], [quantise(0.8), quantise(0.9), 1]);
/// let bids = [
///     Bid { robot: RobotId(1), current: None, utilities: &a },
///     Bid { robot: RobotId(2), current: None, utilities: &b },
/// ];
/// let assignment = assign(&roles, &bids, 0.1);
/// assert_eq!(assignment.role_of(RobotId(1)), Some(RoleId(0)));
/// assert_eq!(assignment.role_of(RobotId(2)), Some(RoleId(1)));
/// ```
pub fn assign(roles: &RoleSet, bids: &[Bid<'_>], bonus: f32) -> Assignment {
    let bonus = bonus_steps(bonus);
    let mut sorted: Vec<&Bid<'_>> = bids.iter().collect();
    sorted.sort_by_key(|b| b.robot);
    sorted.dedup_by_key(|b| b.robot);
    let mut given: Vec<Option<RoleId>> = vec![None; sorted.len()];
    let mut taken = vec![false; sorted.len()];

    for role in roles.ids() {
        // Strictly greater keeps the lowest id among equals, since bids are sorted.
        let mut best: Option<(usize, u16)> = None;
        for (i, bid) in sorted.iter().enumerate() {
            if taken[i] {
                continue;
            }
            let s = score(bid, role, bonus);
            if best.is_none_or(|(_, b)| s > b) {
                best = Some((i, s));
            }
        }
        let Some((i, _)) = best else { break };
        taken[i] = true;
        given[i] = Some(role);
    }

    for (i, bid) in sorted.iter().enumerate() {
        if taken[i] {
            continue;
        }
        let mut best: Option<(RoleId, u16)> = None;
        for (role, spec) in roles.iter() {
            if spec.at_most_one {
                continue;
            }
            let s = score(bid, role, bonus);
            if best.is_none_or(|(_, b)| s > b) {
                best = Some((role, s));
            }
        }
        given[i] = best.map(|b| b.0);
    }

    Assignment {
        entries: sorted.iter().map(|b| b.robot).zip(given).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::message::quantise;

    fn q(us: &[f32]) -> Vec<Quantised> {
        us.iter().map(|&u| quantise(u)).collect()
    }

    fn bid(robot: u16, current: Option<u8>, utilities: &[Quantised]) -> Bid<'_> {
        Bid {
            robot: RobotId(robot),
            current: current.map(RoleId),
            utilities,
        }
    }

    #[test]
    fn roles_go_in_priority_order_to_the_best_unassigned_robot() {
        let roles = RoleSet::soccer();
        // Robot 2 is best at everything, so it gets the first role only.
        let (u1, u2, u3) = (
            q(&[0.5, 0.6, 0.1]),
            q(&[0.9, 0.9, 0.9]),
            q(&[0.4, 0.7, 0.8]),
        );
        let a = assign(
            &roles,
            &[bid(1, None, &u1), bid(2, None, &u2), bid(3, None, &u3)],
            0.0,
        );
        assert_eq!(a.role_of(RobotId(2)), Some(RoleId(0)));
        assert_eq!(a.role_of(RobotId(3)), Some(RoleId(1)));
        assert_eq!(a.role_of(RobotId(1)), Some(RoleId(2)));
    }

    #[test]
    fn ties_go_to_the_lowest_id_whatever_the_input_order() {
        let roles = RoleSet::soccer();
        let u = q(&[0.5, 0.5, 0.5]);
        let forward = assign(&roles, &[bid(4, None, &u), bid(7, None, &u)], 0.1);
        let backward = assign(&roles, &[bid(7, None, &u), bid(4, None, &u)], 0.1);
        assert_eq!(forward, backward);
        assert_eq!(forward.role_of(RobotId(4)), Some(RoleId(0)));
    }

    #[test]
    fn bonus_keeps_the_current_holder_within_the_margin() {
        let roles = RoleSet::soccer();
        let (u1, u2) = (q(&[0.55, 0.2, 0.2]), q(&[0.6, 0.2, 0.2]));
        let with = assign(&roles, &[bid(1, Some(0), &u1), bid(2, Some(1), &u2)], 0.1);
        assert_eq!(with.role_of(RobotId(1)), Some(RoleId(0)));
        let without = assign(&roles, &[bid(1, Some(0), &u1), bid(2, Some(1), &u2)], 0.0);
        assert_eq!(without.role_of(RobotId(2)), Some(RoleId(0)));
        // Beyond the margin the better robot wins despite the bonus.
        let u2 = q(&[0.7, 0.2, 0.2]);
        let beyond = assign(&roles, &[bid(1, Some(0), &u1), bid(2, Some(1), &u2)], 0.1);
        assert_eq!(beyond.role_of(RobotId(2)), Some(RoleId(0)));
    }

    #[test]
    fn penalised_role_goes_to_anyone_else_and_earns_no_bonus() {
        let roles = RoleSet::soccer();
        let mut u1 = q(&[0.9, 0.5, 0.5]);
        u1[0] = PENALISED;
        let u2 = q(&[0.0, 0.0, 0.0]);
        let a = assign(&roles, &[bid(1, Some(0), &u1), bid(2, None, &u2)], 1.0);
        assert_eq!(a.role_of(RobotId(2)), Some(RoleId(0)));
        // Alone, the failed robot still holds the role: play goes on.
        let alone = assign(&roles, &[bid(1, Some(0), &u1)], 1.0);
        assert_eq!(alone.role_of(RobotId(1)), Some(RoleId(0)));
    }

    #[test]
    fn extra_robots_share_roles_that_allow_it_only() {
        let roles = RoleSet::soccer();
        let u = q(&[0.5, 0.5, 0.5]);
        let bids: Vec<_> = (1..=5).map(|r| bid(r, None, &u)).collect();
        let a = assign(&roles, &bids, 0.0);
        assert_eq!(a.holders(RoleId(0)).count(), 1);
        assert_eq!(a.holders(RoleId(1)).count(), 1);
        assert_eq!(a.holders(RoleId(2)).count(), 3);
        let unique = RoleSet::new().with("a", true).with("b", true);
        let a = assign(&unique, &bids, 0.0);
        assert_eq!(a.iter().filter(|e| e.1.is_none()).count(), 3);
    }

    #[test]
    fn duplicate_ids_count_once_and_missing_utilities_rank_last() {
        let roles = RoleSet::soccer();
        let (short, full) = (vec![quantise(0.9)], q(&[0.1, 0.1, 0.1]));
        let a = assign(
            &roles,
            &[
                bid(1, None, &short),
                bid(1, None, &full),
                bid(2, None, &full),
            ],
            0.0,
        );
        assert_eq!(a.len(), 2);
        assert_eq!(a.role_of(RobotId(1)), Some(RoleId(0)));
        assert_eq!(a.role_of(RobotId(2)), Some(RoleId(1)));
    }
}
