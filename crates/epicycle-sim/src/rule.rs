//! The two-defender rule is PDDL: every role's domain in `examples/soccer/` declares it as a
//! state constraint, `(:constraints (always (forall (?r - robot) (imply (in-area ?r)
//! (area-free)))))`: while the robot is in its goal area, no teammate is. The planner takes a
//! step only where the constraint is known to hold after it (docs/language.md, "State
//! constraints"), so an entering step comes after a sensing that read the area free; the
//! baseline `goalkeeper-no-sensing` declares nothing and enters blind (its plan is the
//! experiment's control).
//!
//! Here the library checks each role's plan against the constraints its own domain declares,
//! through the verifier; no fluent is named in Rust. At the operative level, the keep-out wall
//! of [`walk_to`](crate::behaviours::walk_to) keeps every walk that is not an entering action
//! out of the area.

use epicycle_plan::{verify, Plan};
use epicycle_task::Task;

/// Returns the state constraints `task`'s domain and problem declare (each `ψ` of an
/// `(always ψ)`, as PDDL), once the verifier has checked that `plan` respects them (and is
/// valid); or the verifier's reason when it is not.
pub fn declared_constraints(task: &Task, plan: &Plan) -> Result<Vec<String>, String> {
    verify(task, plan).map_err(|v| v.to_string())?;
    Ok(task.constraints.iter().map(|c| c.name.clone()).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::library::SOURCES;

    fn goalkeeper() -> Task {
        let (_, domain, problem) = SOURCES[1];
        epicycle_lang::load_str(domain, "gk.pddl", problem, "p.pddl")
            .expect("loads")
            .task
    }

    /// The goalkeeper's `enter-area` has no `(area-free)` precondition: only the declared
    /// constraint keeps a plan from entering unsensed.
    #[test]
    fn a_goalkeeper_plan_entering_unsensed_breaks_the_declared_rule() {
        let task = goalkeeper();
        let plan = r#"{"format": "epicycle-plan/1", "guarantee": "strong", "initial": 0,
          "nodes": [
            {"id": 0, "known": ["(not (in-area me))", "(not (near-area me))",
               "(not (at-goal-pos me))"],
             "actions": ["(go-near-area me)"], "goal": false,
             "edges": [{"to": 1, "observed": []}]},
            {"id": 1, "known": ["(near-area me)", "(not (in-area me))", "(not (at-goal-pos me))"],
             "actions": ["(enter-area me)"],
             "goal": false, "edges": [{"to": 2, "observed": []}]},
            {"id": 2, "known": ["(in-area me)"], "actions": ["(go-to-goal-pos me)"],
             "goal": false, "edges": [{"to": 3, "observed": []}]},
            {"id": 3, "known": ["(at-goal-pos me)"], "actions": [], "goal": true, "edges": []}]}"#;
        let plan = Plan::from_json(&task, plan).expect("reads");
        let why = declared_constraints(&task, &plan).expect_err("breaks the rule");
        let v = verify(&task, &plan);
        assert!(
            matches!(v, Err(epicycle_plan::Violation::BreaksConstraint { .. })),
            "{v:?}"
        );
        assert!(why.contains("(enter-area me)"), "{why}");
        assert!(why.contains("is not known to respect"), "{why}");
    }
}
