//! The depth-first policy search (`search/depth_first.rs`): its plans verify, with loops and
//! without; it never claims `unsolvable` when it merely found nothing; and the portfolio runs
//! it after the partial-state policy search gave up.

use epicycle_plan::examples::{slippery, tireworld};
use epicycle_plan::search::portfolio::{self, Runs, Share, PORTFOLIO};
use epicycle_plan::search::{DepthFirst, Engine, Tuning};
use epicycle_plan::{verify, Guarantee, Request, SearchConfig, SolveOutcome, SolveResult};
use epicycle_task::{Budget, Task};
use std::path::PathBuf;
use std::time::Duration;

fn reference(domain: &str, domain_file: &str, problem: &str) -> Task {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../benchmarks/suites/ref/fond")
        .join(domain);
    epicycle_lang::load(&dir.join(domain_file), &dir.join(problem))
        .unwrap_or_else(|e| panic!("{domain}/{problem}: {}", e.render()))
        .task
}

fn depth_first(task: &Task) -> SolveResult {
    let budget = Budget::unlimited().share(Duration::from_secs(60));
    DepthFirst.run(task, &SearchConfig::default(), &budget, &Tuning::default())
}

/// Solves with the depth-first engine alone and verifies the plan; returns its guarantee.
fn solved_and_verified(name: &str, task: &Task) -> Guarantee {
    let result = depth_first(task);
    let SolveOutcome::Solved(plan) = &result.outcome else {
        panic!("{name}: {:?}", result.outcome);
    };
    let verdict = verify(task, plan);
    assert!(verdict.is_ok(), "{name}: {verdict:?}");
    plan.guarantee
}

#[test]
fn its_plans_verify_with_and_without_loops() {
    assert_eq!(
        solved_and_verified("slippery", &slippery()),
        Guarantee::StrongCyclic
    );
    assert_eq!(
        solved_and_verified("tireworld", &tireworld(true)),
        Guarantee::Strong
    );
    let cases = [
        ("acrobatics", "domain.pddl", "p1.pddl"),
        ("acrobatics", "domain.pddl", "p5.pddl"),
        ("triangle-tireworld", "domain.pddl", "p1.pddl"),
        ("blocksworld-new", "domain-fixed.pddl", "p1.pddl"),
        ("faults-new", "d_10_1-fixed.pddl", "p_10_1.pddl"),
        ("doors", "domain.pddl", "p5.pddl"),
        ("zenotravel", "domain.pddl", "p01.pddl"),
    ];
    let mut cyclic = 0;
    for (domain, d, p) in cases {
        let task = reference(domain, d, p);
        if solved_and_verified(&format!("{domain}/{p}"), &task) == Guarantee::StrongCyclic {
            cyclic += 1;
        }
    }
    assert!(cyclic > 0, "no reference case needed a loop");
}

/// Without the spare at `b`, a flat tyre there is a dead end and no strong cyclic plan exists;
/// the depth-first search prunes by what failed before, so it proves nothing and gives up.
#[test]
fn finding_nothing_is_incomplete_not_unsolvable() {
    let result = depth_first(&tireworld(false));
    assert!(
        matches!(result.outcome, SolveOutcome::Incomplete),
        "{:?}",
        result.outcome
    );
    assert!(!result.stats.strong_impossible);
}

#[test]
fn the_table_runs_it_after_the_policy_search_gave_up() {
    let slot = PORTFOLIO
        .iter()
        .position(|s| s.engine.name() == "depth-first")
        .expect("a slot");
    let policy = PORTFOLIO
        .iter()
        .position(|s| s.engine.name() == "partial-policy")
        .expect("a slot");
    assert!(policy < slot);
    assert_eq!(PORTFOLIO[slot].runs, Runs::AfterGiveUp);
    // The policy search keeps the whole budget (a share cost instances and gained none).
    assert_eq!(PORTFOLIO[policy].share, Share::Rest);
    let tuning = Tuning::default();
    let fond = tireworld(true);
    let auto = SearchConfig::default();
    assert!((PORTFOLIO[slot].when)(&fond, &auto, &tuning));
    let strong = SearchConfig {
        request: Request::Exactly(Guarantee::Strong),
        ..SearchConfig::default()
    };
    assert!(!portfolio::depth_first_applies(&fond, &strong, &tuning));
    let full = SearchConfig {
        partial_states: false,
        ..SearchConfig::default()
    };
    assert!(!portfolio::depth_first_applies(&fond, &full, &tuning));
}
