//! The two-defender rule as a state constraint that every role's plan must respect, checked on
//! the plans the library generates (the language has no state constraints over non-inertial
//! fluents: an `:init` clause constrains only the initial state).
//!
//! The constraint: a robot enters its own goal area only in a step taken where `(area-free)` is
//! known true. For a plan of a domain without `(area-free)` (the attacker, the defender) that
//! means no step may make `(in-area me)` true at all, directly or through a causal rule. The
//! baseline `goalkeeper-no-sensing` breaks it on purpose (its plan is the experiment's control).
//! At the operative level, the keep-out wall of [`walk_to`](crate::behaviours::walk_to) keeps
//! every walk that is not an entering action out of the area.

use crate::world_model::FluentKind;
use epicycle_plan::Plan;
use epicycle_task::{FluentId, Literal, Task};

/// Returns `None` if `plan` respects the two-defender rule, or the name of the first action it
/// may enter the area with although `(area-free)` is not known true there.
pub fn two_defender_violation(task: &Task, fluents: &[FluentKind], plan: &Plan) -> Option<String> {
    let find = |kind| fluents.iter().position(|&k| k == kind);
    let in_area = find(FluentKind::InArea)?;
    let in_area = Literal::pos(FluentId(in_area as u32));
    // Fluents that make the robot in the area by a causal rule (at-goal-pos -> in-area).
    let implies: Vec<Literal> = task
        .rules
        .iter()
        .filter(|r| r.literals.contains(&in_area))
        .flat_map(|r| r.condition.iter().copied())
        .collect();
    let free = find(FluentKind::AreaFree).map(|f| Literal::pos(FluentId(f as u32)));
    for node in &plan.nodes {
        if node.state.knows(in_area) || free.is_some_and(|f| node.state.knows(f)) {
            continue;
        }
        for &a in &node.step {
            let action = task.action(a);
            let enters = action.outcomes.iter().any(|o| {
                o.effects.iter().any(|e| {
                    e.literals
                        .iter()
                        .any(|l| *l == in_area || implies.contains(l))
                })
            });
            if enters {
                return Some(action.name.clone());
            }
        }
    }
    None
}
