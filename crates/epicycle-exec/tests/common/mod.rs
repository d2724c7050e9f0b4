//! Scripted worlds and behaviours for the lifecycle tests.

#![allow(dead_code)] // Each test binary uses a different part of the harness.

use epicycle_exec::{Behaviour, BehaviourStatus, WorldModel};
use epicycle_plan::{solve, NodeId, Plan, SearchConfig, SolveOutcome};
use epicycle_task::{ActionId, FluentId, KnowledgeState, Literal, Task, Truth};
use std::collections::{HashMap, VecDeque};

/// A world model the test sets by hand, and a log of what the behaviours did.
pub struct Script {
    /// What the world model reports.
    pub world: KnowledgeState,
    /// `start (a)`, `halt (a)`, `success (a)`, `failure (a)` in order.
    pub log: Vec<String>,
}

impl WorldModel for Script {
    fn truth(&self, fluent: FluentId) -> Truth {
        self.world.truth(fluent)
    }
}

/// What one run of a scripted behaviour does.
#[derive(Clone, Debug)]
pub struct Spec {
    /// Ticks until it ends (at least 1).
    pub ticks: u32,
    /// How it ends.
    pub end: BehaviourStatus,
    /// Literals set in the world when it ends; `None`: the action's first outcome.
    pub effects: Option<Vec<Literal>>,
}

impl Spec {
    /// Succeeds after `ticks` ticks with the modelled effects.
    pub fn ok(ticks: u32) -> Self {
        Spec {
            ticks,
            end: BehaviourStatus::Success,
            effects: None,
        }
    }

    /// Fails after `ticks` ticks with no effect.
    pub fn fail(ticks: u32) -> Self {
        Spec {
            ticks,
            end: BehaviourStatus::Failure,
            effects: Some(vec![]),
        }
    }

    /// Ends after `ticks` ticks as `end`, setting `effects`.
    pub fn with(ticks: u32, end: BehaviourStatus, effects: Vec<Literal>) -> Self {
        Spec {
            ticks,
            end,
            effects: Some(effects),
        }
    }
}

struct Scripted {
    name: String,
    left: u32,
    end: BehaviourStatus,
    effects: Vec<Literal>,
}

impl Behaviour<Script> for Scripted {
    fn start(&mut self, s: &mut Script, _: f64) {
        s.log.push(format!("start {}", self.name));
    }
    fn tick(&mut self, s: &mut Script, _: f64) -> BehaviourStatus {
        self.left = self.left.saturating_sub(1);
        if self.left > 0 {
            return BehaviourStatus::Running;
        }
        for &l in &self.effects {
            s.world.set(l);
        }
        let word = if self.end == BehaviourStatus::Success {
            "success"
        } else {
            "failure"
        };
        s.log.push(format!("{word} {}", self.name));
        self.end
    }
    fn halt(&mut self, s: &mut Script, _: f64) {
        s.log.push(format!("halt {}", self.name));
    }
}

/// A behaviour factory that plays, for each action, its queued specs in order, then `Spec::ok(1)`.
pub fn scripted(
    task: &Task,
    scripts: Vec<(&str, Vec<Spec>)>,
) -> impl FnMut(&Task, ActionId) -> Option<Box<dyn Behaviour<Script>>> {
    let mut queues: HashMap<ActionId, VecDeque<Spec>> = scripts
        .into_iter()
        .map(|(name, specs)| (action(task, name), specs.into()))
        .collect();
    move |task: &Task, a: ActionId| {
        let spec = queues
            .get_mut(&a)
            .and_then(|q| q.pop_front())
            .unwrap_or(Spec::ok(1));
        let effects = spec.effects.unwrap_or_else(|| {
            task.action(a).outcomes[0]
                .effects
                .iter()
                .flat_map(|e| e.literals.iter().copied())
                .collect()
        });
        Some(Box::new(Scripted {
            name: task.action(a).name.clone(),
            left: spec.ticks.max(1),
            end: spec.end,
            effects,
        }) as Box<dyn Behaviour<Script>>)
    }
}

/// Returns the action named `(name)`.
pub fn action(task: &Task, name: &str) -> ActionId {
    task.action_by_name(&format!("({name})"))
        .unwrap_or_else(|| panic!("no action {name}"))
}

/// Returns the literal `name` / `-name` of fluent `(name)`.
pub fn lit(task: &Task, name: &str) -> Literal {
    let (positive, name) = match name.strip_prefix('-') {
        Some(rest) => (false, rest),
        None => (true, name),
    };
    let fluent = task
        .fluent_by_name(&format!("({name})"))
        .unwrap_or_else(|| panic!("no fluent {name}"));
    Literal { fluent, positive }
}

/// Returns a scripted world where `known` hold and everything else is unknown.
pub fn script(task: &Task, known: &[&str]) -> Script {
    let mut world = KnowledgeState::unknown(task.fluent_count());
    for k in known {
        world.set(lit(task, k));
    }
    Script {
        world,
        log: Vec::new(),
    }
}

/// Solves `task` (auto guarantee, `max_parallel` actions per step).
pub fn plan_of(task: &Task, max_parallel: usize) -> Plan {
    let config = SearchConfig {
        max_parallel,
        ..SearchConfig::default()
    };
    match solve(task, &config).outcome {
        SolveOutcome::Solved(plan) => plan,
        other => panic!("no plan: {other:?}"),
    }
}

/// Returns the node whose step is exactly the action `name`.
pub fn node_running(task: &Task, plan: &Plan, name: &str) -> NodeId {
    let a = action(task, name);
    let i = plan
        .nodes
        .iter()
        .position(|n| n.step == [a])
        .unwrap_or_else(|| panic!("no node runs {name}"));
    NodeId(i as u32)
}
