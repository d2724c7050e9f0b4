//! What the CLI tells a newcomer beyond the result: the examples under `epicycle --help`, and
//! after `solve`, what was found, where it went and how to look at it.

use crate::plan::{PlanFormat, SolveArgs};
use epicycle_plan::Plan;

/// Shown under `epicycle --help`: one example per subcommand, in the order a newcomer uses them
/// (the order of the list above it).
pub const EXAMPLES: &str = "\
Examples (the order to try them in):
  epicycle demo                      # the goalkeeper exchange: plan, verify, simulate, demo.html
  epicycle solve examples/goalkeeper/domain.pddl examples/goalkeeper/problem.pddl --format json --out plan.json
  epicycle verify examples/goalkeeper/domain.pddl examples/goalkeeper/problem.pddl plan.json
  epicycle run examples/goalkeeper/domain.pddl examples/goalkeeper/problem.pddl
  epicycle sim --scenario exchange --serve       # then open http://127.0.0.1:8017/
  epicycle team --robots 3 --roles goalkeeper,defender,attacker --kill 2@10
  epicycle parse examples/office/domain.pddl examples/office/problem.pddl
  epicycle ground examples/office/domain.pddl examples/office/problem.pddl --stats
  epicycle completions bash > ~/.local/share/bash-completion/completions/epicycle
  epicycle man > ~/.local/share/man/man1/epicycle.1";

/// Quotes a path for a shell command line when it needs it.
fn shell(path: &std::path::Path) -> String {
    let s = path.display().to_string();
    if s.chars()
        .all(|c| c.is_ascii_alphanumeric() || "/._-+,:=@".contains(c))
    {
        s
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// The closing lines of a successful `solve` (on stderr, after the summary line): the plan
/// found, where it went, and the commands that show it, verify it and execute it.
pub fn after_solve(args: &SolveArgs, plan: &Plan) -> String {
    let (d, p) = (shell(&args.domain), shell(&args.problem));
    let steps = plan.step_count();
    let found = format!(
        "found: a {} plan, {steps} step{} in {} nodes",
        plan.guarantee,
        if steps == 1 { "" } else { "s" },
        plan.nodes.len()
    );
    let format = match args.format {
        PlanFormat::Text => "text",
        PlanFormat::Json => "JSON",
        PlanFormat::Dot => "Graphviz DOT",
        PlanFormat::Svg => "SVG",
    };
    let went = match &args.out {
        Some(out) => format!("written to {} ({format})", shell(out)),
        None => format!("printed above ({format}, on stdout)"),
    };
    let json = match (&args.out, args.format) {
        (Some(out), PlanFormat::Json) => shell(out),
        _ => "plan.json".to_string(),
    };
    let mut out = format!("{found}; {went}\n");
    if args.format != PlanFormat::Svg {
        out += &format!(
            "  see it:    epicycle solve {d} {p} --format svg --out plan.svg   (needs Graphviz)\n"
        );
    }
    if json == "plan.json" {
        out += &format!("  keep it:   epicycle solve {d} {p} --format json --out plan.json\n");
    }
    out += &format!("  verify it: epicycle verify {d} {p} {json}\n");
    out += &format!(
        "  run it:    epicycle run {d} {p} --plan {json}   (in a simulated world with faults)\n"
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Solve {
        #[command(flatten)]
        args: SolveArgs,
    }

    fn plan() -> Plan {
        let loaded = epicycle_lang::load_str(
            crate::demo::GOALKEEPER_DOMAIN,
            "d.pddl",
            crate::demo::GOALKEEPER_PROBLEM,
            "p.pddl",
        )
        .unwrap();
        match epicycle_plan::solve(&loaded.task, &Default::default()).outcome {
            epicycle_plan::SolveOutcome::Solved(p) => p,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn after_solve_says_what_where_and_the_next_commands() {
        let plan = plan();
        let args = Solve::parse_from(["solve", "my dir/d.pddl", "p.pddl"]).args;
        let text = after_solve(&args, &plan);
        assert!(
            text.starts_with(
                "found: a strong-cyclic plan, 4 steps in 5 nodes; printed above (text"
            ),
            "{text}"
        );
        assert!(
            text.contains("epicycle solve 'my dir/d.pddl' p.pddl --format svg --out plan.svg"),
            "{text}"
        );
        assert!(text.contains("--format json --out plan.json"), "{text}");
        let args = Solve::parse_from([
            "solve", "d.pddl", "p.pddl", "--format", "json", "--out", "x.json",
        ])
        .args;
        let text = after_solve(&args, &plan);
        assert!(text.contains("written to x.json (JSON)"), "{text}");
        assert!(
            text.contains("epicycle verify d.pddl p.pddl x.json"),
            "{text}"
        );
        assert!(text.contains("--plan x.json"), "{text}");
        assert!(!text.contains("keep it"), "{text}");
    }
}
