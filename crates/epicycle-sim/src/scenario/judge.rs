//! Whether a run reached its scenario's [`Purpose`], from what the [`Monitor`] saw.

use super::table::Purpose;
use crate::physics::World;
use crate::report::Monitor;
use epicycle_coord::RobotId;

/// What the judge found: completed, the exchange time and the reassignment latency.
pub type Verdict = (bool, Option<f64>, Option<f64>);

/// Decides whether the purpose was reached; `drop` is when the ball was placed, `removed` when
/// the first robot was removed.
pub fn judge(
    purpose: Purpose,
    m: &Monitor,
    world: &World,
    drop: f64,
    removed: Option<f64>,
) -> Verdict {
    let kicked_after = |robot: u16, t: f64| {
        m.kicks
            .iter()
            .any(|(k, id)| *id == RobotId(robot) && *k > t)
    };
    match purpose {
        Purpose::Exchange { old, new } => {
            let attacker = m.took_role(old, "attacker", drop);
            let time = exchange(m, new, attacker);
            (time.is_some(), time, attacker.map(|t| t - drop))
        }
        Purpose::PassBack { passer, receiver } => {
            let Some(pass) = m
                .kicks
                .iter()
                .find(|(t, id)| *id == RobotId(passer) && *t >= drop)
                .map(|(t, _)| *t)
            else {
                return (false, None, None);
            };
            // After the pass, the receiver becomes attacker and pushes the ball, and the passer
            // is back at the goal position (in either order: it may be back before the swap).
            let taken = m.took_role(receiver, "attacker", pass);
            let pushed = taken.is_some_and(|t| kicked_after(receiver, t));
            let back = m.succeeded(passer, "goalkeeper", pass);
            let attacker = m.took_role(passer, "attacker", drop);
            (
                pushed && back.is_some(),
                exchange(m, receiver, attacker),
                taken.map(|t| t - pass),
            )
        }
        Purpose::Stuck { stuck, helper } => {
            let failure = m
                .failures
                .iter()
                .find(|f| f.robot == RobotId(stuck) && f.role == "attacker")
                .map(|f| f.time);
            let taken = failure.and_then(|t| m.took_role(helper, "attacker", t));
            let done = taken.is_some_and(|t| kicked_after(helper, t))
                && m.final_role(helper) == Some("attacker")
                && m.final_role(stuck) == Some("goalkeeper");
            (done, None, failure.zip(taken).map(|(f, r)| r - f))
        }
        Purpose::Removal { offender, covers } => {
            let Some(removed) = removed else {
                return (false, None, None);
            };
            let (keeper, taken) = covers
                .into_iter()
                .filter_map(|k| m.took_role(k, "goalkeeper", removed).map(|t| (k, t)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map_or((covers[0], None), |(k, t)| (k, Some(t)));
            let in_goal = taken.and_then(|t| m.succeeded(keeper, "goalkeeper", t));
            let back = world
                .robots
                .iter()
                .any(|r| r.id == RobotId(offender) && r.on_field)
                && m.final_role(offender).is_some();
            let covered = in_goal.is_some_and(|t| t < removed + world.config.penalty_time);
            (
                covered && back,
                exchange(m, keeper, taken),
                taken.map(|t| t - removed),
            )
        }
    }
}

/// Returns the time from `from` to `keeper` reaching the goal position as goalkeeper.
fn exchange(m: &Monitor, keeper: u16, from: Option<f64>) -> Option<f64> {
    let from = from?;
    let at = m.succeeded(keeper, "goalkeeper", from)?;
    Some(at - from)
}
