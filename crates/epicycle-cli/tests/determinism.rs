//! Identical runs give identical answers: the same plan, byte for byte, and the same counts,
//! however fast the machine runs them (issue #16). The search's decisions on how much more to
//! spend count work, not time; only a budget running out depends on the clock.

use epicycle_plan::heuristics::{AdditiveHeuristic, Estimate, Heuristic, MutexGroups, Requirement};
use epicycle_plan::search::{portfolio, SearchConfig, SolveOutcome, Tuning};
use epicycle_task::{ActionId, Budget, KnowledgeState, Task};
use std::cell::Cell;
use std::time::Duration;
mod common;
use common::{epicycle, root};

/// A first-responders instance whose policy is cyclic: under `auto` the search then looks for
/// a strong plan in the reachable graph for a while, the decision that used to be timed.
const FIRST_RESPONDERS: [&str; 2] = [
    "benchmarks/suites/ref/fond/first-responders-new/domain-fixed.pddl",
    "benchmarks/suites/ref/fond/first-responders-new/p_15_20.pddl",
];

thread_local! {
    /// Evaluations after this many sleep (the search runs on the test's thread).
    static SLOW_AFTER: Cell<usize> = const { Cell::new(usize::MAX) };
    static EVALUATIONS: Cell<usize> = const { Cell::new(0) };
}

/// h-add, slowed down after [`SLOW_AFTER`] evaluations: the same estimates on a slower machine.
struct Slowed(AdditiveHeuristic);

impl Slowed {
    fn tick() {
        let n = EVALUATIONS.get() + 1;
        EVALUATIONS.set(n);
        if n > SLOW_AFTER.get() {
            std::thread::sleep(Duration::from_micros(300));
        }
    }
}

impl Heuristic for Slowed {
    fn evaluate(&mut self, state: &KnowledgeState) -> u32 {
        Slowed::tick();
        self.0.evaluate(state)
    }

    fn evaluate_helpful(
        &mut self,
        state: &KnowledgeState,
        helpful: &mut Vec<ActionId>,
    ) -> Estimate {
        Slowed::tick();
        self.0.evaluate_helpful(state, helpful)
    }

    fn generalize_dead_end(
        &mut self,
        state: &KnowledgeState,
        mutex: Option<&MutexGroups>,
    ) -> Option<KnowledgeState> {
        self.0.generalize_dead_end(state, mutex)
    }

    fn learn_forbidden(&mut self, task: &Task, forbidden: &[Requirement]) {
        *self = Slowed(AdditiveHeuristic::restricted(task, forbidden));
    }
}

fn slowed(task: &Task) -> Box<dyn Heuristic> {
    Box::new(Slowed(AdditiveHeuristic::new(task)))
}

/// The plan's JSON and the counters of one library run, the evaluations after `slow_after`
/// slowed down.
fn solve(task: &Task, slow_after: usize) -> (String, [usize; 4]) {
    SLOW_AFTER.set(slow_after);
    EVALUATIONS.set(0);
    let tuning = Tuning {
        heuristic: slowed,
        ..Tuning::default()
    };
    let config = SearchConfig {
        budget: Budget::unlimited().with_time_limit(Duration::from_secs(300)),
        ..SearchConfig::default()
    };
    let result = portfolio::solve_with(task, &config, &tuning);
    let SolveOutcome::Solved(plan) = &result.outcome else {
        panic!("not solved: {:?}", result.outcome);
    };
    let s = &result.stats;
    let counts = [s.expanded, s.states, s.evaluations, s.successors];
    (plan.to_json(task).to_string(), counts)
}

#[test]
fn a_slower_machine_gives_the_same_plan_and_counts() {
    let root = root();
    let loaded = epicycle_lang::load(
        &root.join(FIRST_RESPONDERS[0]),
        &root.join(FIRST_RESPONDERS[1]),
    )
    .expect("loads");
    let task = &loaded.task;
    let (plan, counts) = solve(task, usize::MAX);
    // Slow down what comes after the policy (the strong-plan retry): when the retry's share was
    // a quarter of the policy's time, it then got through fewer states than at full speed.
    let policy_evaluations = counts[2] / 4;
    let (slow_plan, slow_counts) = solve(task, policy_evaluations);
    assert_eq!(
        slow_counts, counts,
        "expanded, states, evaluations, successors"
    );
    assert_eq!(slow_plan, plan);
}

#[test]
fn two_runs_of_the_cli_write_the_same_plan_and_counts() {
    let dir = std::env::temp_dir().join(format!("epicycle-determinism-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |name: &str| {
        let out = dir.join(name);
        let o = epicycle(&[
            "solve",
            FIRST_RESPONDERS[0],
            FIRST_RESPONDERS[1],
            "--format",
            "json",
            "--out",
            out.to_str().unwrap(),
            "--json-summary",
            "--time-limit",
            "300",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
        let summary: serde_json::Value = stderr
            .lines()
            .find(|l| l.starts_with('{'))
            .map(|l| serde_json::from_str(l).expect("JSON"))
            .expect("a summary");
        let counts: Vec<_> = ["expanded", "states", "evaluations", "plan_nodes", "engine"]
            .iter()
            .map(|k| summary[k].clone())
            .collect();
        (std::fs::read(&out).expect("a plan"), counts)
    };
    let (a, counts_a) = run("a.json");
    let (b, counts_b) = run("b.json");
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(
        counts_a, counts_b,
        "expanded, states, evaluations, plan nodes, engine"
    );
    assert!(a == b, "the plans differ");
}
