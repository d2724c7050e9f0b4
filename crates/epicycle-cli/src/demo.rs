//! `epicycle demo`: the main job on the built-in example.

use crate::exit::{self, Exit};
use epicycle_plan::{SearchConfig, SolveOutcome};

/// The paper's goalkeeper exchange, built into the binary.
pub const GOALKEEPER_DOMAIN: &str = include_str!("../../../examples/goalkeeper/domain.pddl");
/// The goalkeeper problem, built into the binary.
pub const GOALKEEPER_PROBLEM: &str = include_str!("../../../examples/goalkeeper/problem.pddl");

pub fn demo() -> Exit {
    println!("epicycle demo: the goalkeeper exchange of Farinelli et al.");
    println!(
        "robot 2 becomes goalkeeper; it may enter the goal area only after sensing it free.\n"
    );
    let loaded = match epicycle_lang::load_str(
        GOALKEEPER_DOMAIN,
        "examples/goalkeeper/domain.pddl",
        GOALKEEPER_PROBLEM,
        "examples/goalkeeper/problem.pddl",
    ) {
        Ok(l) => l,
        Err(e) => {
            eprint!("{}", e.render());
            return exit::INTERNAL_ERROR;
        }
    };
    let task = &loaded.task;
    println!(
        "grounded: {} fluents, {} actions, {} events ({:.1} ms)",
        task.fluents.iter().filter(|f| !f.hidden).count(),
        task.actions.len(),
        task.events.len(),
        loaded.stats.ground_time.as_secs_f64() * 1e3
    );
    let result = epicycle_plan::solve(task, &SearchConfig::default());
    let SolveOutcome::Solved(plan) = result.outcome else {
        eprintln!("error: no plan for the built-in example");
        return exit::INTERNAL_ERROR;
    };
    println!(
        "solved: {} plan, {} nodes, {} states expanded, {:.2} ms\n",
        plan.guarantee,
        plan.nodes.len(),
        result.stats.expanded,
        result.stats.elapsed.as_secs_f64() * 1e3
    );
    print!("{}", plan.to_text(task));
    match epicycle_plan::verify(task, &plan) {
        Ok(v) => println!(
            "\nverified: {} ({} reachable nodes)",
            v.guarantee, v.reachable_nodes
        ),
        Err(e) => {
            eprintln!("error: the plan does not verify: {e}");
            return exit::INTERNAL_ERROR;
        }
    }
    println!("\n== the exchange in the soccer simulator (robot 1 clears the ball, robot 2 takes the goal)\n");
    let out = std::path::Path::new("demo.html");
    match epicycle_sim::write_demo(out) {
        Ok(report) => print!("{}", report.to_text()),
        Err(e) => {
            eprintln!("error: the simulation failed: {e}");
            return exit::INTERNAL_ERROR;
        }
    }
    let shown = std::fs::canonicalize(out).unwrap_or_else(|_| out.to_path_buf());
    println!(
        "\nreplay written to {} — open it in a browser (file://{})",
        out.display(),
        shown.display()
    );
    println!("live viewer: `epicycle sim --scenario exchange --serve` then http://127.0.0.1:8017/");
    println!("the plan as a picture: `epicycle solve examples/goalkeeper/domain.pddl examples/goalkeeper/problem.pddl --format svg --out plan.svg`");
    exit::OK
}
