//! The plan library: one plan per role, generated "off-line" from the PDDL files in
//! `examples/soccer/` when the simulator first needs them, and verified.

use crate::world_model::FluentKind;
use crate::SimError;
use epicycle_plan::{solve, verify, Guarantee, Plan, SearchConfig, SolveOutcome};
use epicycle_task::Task;
use std::sync::OnceLock;

/// The soccer domains and problems, embedded: (plan name, domain, problem).
pub const SOURCES: [(&str, &str, &str); 4] = [
    (
        "attacker",
        include_str!("../../../examples/soccer/attacker/domain.pddl"),
        include_str!("../../../examples/soccer/attacker/problem.pddl"),
    ),
    (
        "goalkeeper",
        include_str!("../../../examples/soccer/goalkeeper/domain.pddl"),
        include_str!("../../../examples/soccer/goalkeeper/problem.pddl"),
    ),
    (
        "defender",
        include_str!("../../../examples/soccer/defender/domain.pddl"),
        include_str!("../../../examples/soccer/defender/problem.pddl"),
    ),
    (
        "goalkeeper-no-sensing",
        include_str!("../../../examples/soccer/goalkeeper-no-sensing/domain.pddl"),
        include_str!("../../../examples/soccer/goalkeeper-no-sensing/problem.pddl"),
    ),
];

/// One plan of the library, with its task and the world model's binding of its fluents.
#[derive(Debug)]
pub struct RolePlan {
    /// The plan's name: the role, or `goalkeeper-no-sensing` for the baseline.
    pub name: &'static str,
    /// The ground task.
    pub task: Task,
    /// The plan.
    pub plan: Plan,
    /// The guarantee the verifier confirmed.
    pub guarantee: Guarantee,
    /// The world-model kind of every fluent of the task.
    pub fluents: Vec<FluentKind>,
}

/// Every role's plan, solved and verified.
#[derive(Debug)]
pub struct PlanLibrary {
    /// The plans, in the order of [`SOURCES`].
    pub plans: Vec<RolePlan>,
}

impl PlanLibrary {
    /// Loads, solves and verifies every soccer domain.
    pub fn generate() -> Result<PlanLibrary, SimError> {
        let mut plans = Vec::new();
        for (name, domain, problem) in SOURCES {
            let loaded = epicycle_lang::load_str(
                domain,
                &format!("examples/soccer/{name}/domain.pddl"),
                problem,
                &format!("examples/soccer/{name}/problem.pddl"),
            )
            .map_err(|e| SimError::Domain(name.to_string(), e.render()))?;
            let task = loaded.task;
            let result = solve(&task, &SearchConfig::default());
            let SolveOutcome::Solved(plan) = result.outcome else {
                return Err(SimError::Domain(
                    name.to_string(),
                    format!("no plan: {:?}", result.outcome),
                ));
            };
            let verdict = verify(&task, &plan)
                .map_err(|v| SimError::Domain(name.to_string(), format!("plan rejected: {v:?}")))?;
            let fluents = FluentKind::bind(&task);
            plans.push(RolePlan {
                name,
                task,
                plan,
                guarantee: verdict.guarantee,
                fluents,
            });
        }
        Ok(PlanLibrary { plans })
    }

    /// Returns the library of this process, generated on first use.
    pub fn shared() -> Result<&'static PlanLibrary, SimError> {
        static LIBRARY: OnceLock<Result<PlanLibrary, SimError>> = OnceLock::new();
        LIBRARY
            .get_or_init(PlanLibrary::generate)
            .as_ref()
            .map_err(Clone::clone)
    }

    /// Returns the plan called `name`.
    pub fn get(&self, name: &str) -> Option<&RolePlan> {
        self.plans.iter().find(|p| p.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_role_domain_solves_and_verifies() {
        let library = PlanLibrary::generate().unwrap();
        let guarantee = |n| library.get(n).unwrap().guarantee;
        assert_eq!(guarantee("goalkeeper"), Guarantee::StrongCyclic);
        assert_eq!(guarantee("goalkeeper-no-sensing"), Guarantee::Strong);
        assert_eq!(guarantee("attacker"), Guarantee::StrongCyclic);
        assert_eq!(guarantee("defender"), Guarantee::Strong);
        for p in &library.plans {
            assert!(verify(&p.task, &p.plan).is_ok(), "{}", p.name);
            assert!(!p.fluents.contains(&FluentKind::Unmodelled), "{}", p.name);
        }
        // The goalkeeper loops on sensing the area, as in the seed's Fig. 3b.
        let gk = library.get("goalkeeper").unwrap();
        let sense = gk.task.action_by_name("(sense-free-area me)").unwrap();
        let node = gk
            .plan
            .nodes
            .iter()
            .position(|n| n.step == [sense])
            .unwrap();
        assert!(gk.plan.nodes[node]
            .edges
            .iter()
            .any(|e| e.to.index() == node));
    }
}
