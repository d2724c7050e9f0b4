//! The plan library: one plan per role, generated at start from the PDDL files in
//! `examples/soccer/` (embedded in the binary) or from a directory laid out the same way
//! (`epicycle sim --domains DIR`: edit a domain, see the behaviour change), and verified.

use crate::world_model::FluentKind;
use crate::SimError;
use epicycle_plan::{solve, verify, Guarantee, Plan, SearchConfig, SolveOutcome};
use epicycle_task::Task;
use std::sync::OnceLock;

/// The soccer domains and problems, embedded: (plan name, domain, problem).
pub const SOURCES: [(&str, &str, &str); 5] = [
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
        "attacker-pass",
        include_str!("../../../examples/soccer/attacker-pass/domain.pddl"),
        include_str!("../../../examples/soccer/attacker-pass/problem.pddl"),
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
    /// The plan's name: the role, `goalkeeper-no-sensing` for the baseline, or `attacker-pass`
    /// for an attacker that passes to a teammate first.
    pub name: &'static str,
    /// The ground task.
    pub task: Task,
    /// The plan.
    pub plan: Plan,
    /// The guarantee the verifier confirmed.
    pub guarantee: Guarantee,
    /// The world-model kind of every fluent of the task.
    pub fluents: Vec<FluentKind>,
    /// The state constraints its domain declares (the two-defender rule for every role but the
    /// baseline, [`crate::rule`]), which the verifier checked the plan respects.
    pub constraints: Vec<String>,
}

/// Every role's plan, solved and verified.
#[derive(Debug)]
pub struct PlanLibrary {
    /// The plans, in the order of [`SOURCES`].
    pub plans: Vec<RolePlan>,
}

impl PlanLibrary {
    /// Loads, solves and verifies every soccer domain (the embedded copies).
    pub fn generate() -> Result<PlanLibrary, SimError> {
        let sources = SOURCES.map(|(name, domain, problem)| {
            (
                name,
                domain.to_string(),
                format!("examples/soccer/{name}/domain.pddl"),
                problem.to_string(),
                format!("examples/soccer/{name}/problem.pddl"),
            )
        });
        PlanLibrary::from_sources(&sources)
    }

    /// Loads, solves and verifies `DIR/<role>/domain.pddl` and `DIR/<role>/problem.pddl` for
    /// every plan name of [`SOURCES`] (the layout of `examples/soccer/`).
    pub fn from_dir(dir: &std::path::Path) -> Result<PlanLibrary, SimError> {
        let mut sources = Vec::new();
        for (name, _, _) in SOURCES {
            let read = |file: &str| {
                let path = dir.join(name).join(file);
                std::fs::read_to_string(&path)
                    .map(|text| (text, path.display().to_string()))
                    .map_err(|e| SimError::Io(format!("cannot read {}: {e}", path.display())))
            };
            let (domain, domain_name) = read("domain.pddl")?;
            let (problem, problem_name) = read("problem.pddl")?;
            sources.push((name, domain, domain_name, problem, problem_name));
        }
        PlanLibrary::from_sources(&sources)
    }

    /// Returns the library of `dir`, for the rest of the process (one per process: the
    /// simulated robots hold plans for as long as they run).
    pub fn leak_from_dir(dir: &std::path::Path) -> Result<&'static PlanLibrary, SimError> {
        Ok(Box::leak(Box::new(PlanLibrary::from_dir(dir)?)))
    }

    fn from_sources(
        sources: &[(&'static str, String, String, String, String)],
    ) -> Result<PlanLibrary, SimError> {
        let mut plans = Vec::new();
        for (name, domain, domain_name, problem, problem_name) in sources {
            let name = *name;
            let loaded = epicycle_lang::load_str(domain, domain_name, problem, problem_name)
                .map_err(|e| SimError::Domain(name.to_string(), e.render()))?;
            let task = loaded.task;
            // A domain that declares resources (legs, head) may run compatible actions in one
            // step; the others are planned one action per step.
            let concurrent = task.actions.iter().any(|a| !a.resources.is_empty());
            let config = SearchConfig {
                max_parallel: if concurrent { 2 } else { 1 },
                ..SearchConfig::default()
            };
            let result = solve(&task, &config);
            let SolveOutcome::Solved(plan) = result.outcome else {
                return Err(SimError::Domain(
                    name.to_string(),
                    format!("no plan: {:?}", result.outcome),
                ));
            };
            let verdict = verify(&task, &plan)
                .map_err(|v| SimError::Domain(name.to_string(), format!("plan rejected: {v:?}")))?;
            let fluents = FluentKind::bind(&task);
            if let Some(f) = task
                .fluents
                .iter()
                .zip(&fluents)
                .find(|(f, k)| !f.hidden && **k == FluentKind::Unmodelled)
            {
                return Err(SimError::Domain(
                    name.to_string(),
                    format!(
                        "{problem_name}: the simulator's world model cannot evaluate the fluent {} \
                         (it knows in-area, near-area, at-goal-pos, area-free, ball-seen, has-ball, \
                         ball-advanced, at-defence-pos, teammate-has-ball)",
                        f.0.name
                    ),
                ));
            }
            let constraints = crate::rule::declared_constraints(&task, &plan)
                .map_err(|why| SimError::Domain(name.to_string(), why))?;
            plans.push(RolePlan {
                name,
                task,
                plan,
                guarantee: verdict.guarantee,
                fluents,
                constraints,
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
        assert_eq!(guarantee("attacker-pass"), Guarantee::StrongCyclic);
        for p in &library.plans {
            assert!(verify(&p.task, &p.plan).is_ok(), "{}", p.name);
            assert!(!p.fluents.contains(&FluentKind::Unmodelled), "{}", p.name);
        }
        // The two-defender rule: every role's domain declares it (and its plan was verified
        // against it); only the baseline does not.
        for p in &library.plans {
            let declares = p.name != "goalkeeper-no-sensing";
            assert_eq!(p.constraints.len(), usize::from(declares), "{}", p.name);
            for c in &p.constraints {
                assert!(
                    c.contains("(in-area me)") && c.contains("(area-free)"),
                    "{c}"
                );
            }
        }
        // The defender tracks the ball while it walks: one step of two actions.
        let defender = library.get("defender").unwrap();
        let track = defender.task.action_by_name("(track-ball me)").unwrap();
        assert!(defender
            .plan
            .nodes
            .iter()
            .any(|n| n.step.len() == 2 && n.step.contains(&track)));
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
