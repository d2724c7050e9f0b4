//! A second, independent semantics for epicycle's plans: runs a plan file in every initial
//! world of the problem (`epicycle verify --worlds`).
//!
//! It reads the lowered [`Model`] (the parser's and lowering's output) and nothing of the
//! grounding, the ground task's successor function or the search: lifted actions are
//! instantiated here by enumerating bindings, and the plan file is read by name. A world is a
//! set of true ground atoms; a step is run in it by evaluating preconditions, `when`
//! conditions and `oneof` choices in that world, giving non-inertial fluents (and fluents an
//! exogenous event may change) every value, and closing the result under the causal rules.
//! The edge taken is every edge whose observed literals and whose target node's known
//! literals hold in the world reached (the plan's `outcomes` indices, which number the
//! grounding's outcomes, are not read). The claim is then checked per initial world on the
//! graph of (node, world) configurations (`docs/answers.md`). Declared `(always ψ)` constraints
//! are checked in every world reached, the initial ones included; the world a step gives before
//! any non-inertial fluent drifts must satisfy them, and a drift that would break one does not
//! happen (docs/language.md, "State constraints").
//!
//! ```
//! let domain = "(define (domain d) (:predicates (at ?l) (road ?a ?b))
//!   (:action move :parameters (?a ?b) :precondition (and (at ?a) (road ?a ?b))
//!     :effect (oneof (and (not (at ?a)) (at ?b)) (and))))";
//! let problem = "(define (problem p) (:domain d) (:objects l1 l2)
//!   (:init (at l1) (road l1 l2)) (:goal (at l2)))";
//! let model = epicycle_check::model_from_str(domain, problem).unwrap();
//! let plan = r#"{"format": "epicycle-plan/1", "guarantee": "strong-cyclic", "initial": 0,
//!   "nodes": [
//!     {"id": 0, "known": ["(at l1)"], "actions": ["(move l1 l2)"], "goal": false,
//!      "edges": [{"to": 0, "observed": []}, {"to": 1, "observed": []}]},
//!     {"id": 1, "known": ["(at l2)"], "actions": [], "goal": true, "edges": []}]}"#;
//! let report = epicycle_check::check(&model, plan, &Default::default()).unwrap();
//! assert!(report.valid());
//! assert_eq!(report.worlds_checked, 1);
//! ```

mod init;
pub mod plan;
mod run;
pub mod world;

use epicycle_lang::Model;
use world::{atom_name, Rules, Unsupported};

/// At most this many non-inertial fluents: each step has 2^n successor worlds.
pub const MAX_NON_INERTIAL: usize = 10;

/// The checker's bounds.
#[derive(Clone, Debug)]
pub struct Options {
    /// Check every initial world when there are at most this many; otherwise this many
    /// sampled ones.
    pub max_worlds: usize,
    /// The sample's seed.
    pub seed: u64,
    /// Give up (`unsupported`) beyond this many (node, world) configurations.
    pub max_configurations: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            max_worlds: 4096,
            seed: 0x5eed,
            max_configurations: 2_000_000,
        }
    }
}

/// Why no verdict was reached.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CheckError {
    /// The plan file cannot be read.
    Plan(String),
    /// The checker does not handle something the problem or plan uses, or a bound was hit.
    Unsupported(String),
}

impl std::fmt::Display for CheckError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CheckError::Plan(e) => write!(f, "the plan cannot be read: {e}"),
            CheckError::Unsupported(e) => write!(f, "unsupported: {e}"),
        }
    }
}

impl std::error::Error for CheckError {}

impl From<Unsupported> for CheckError {
    fn from(u: Unsupported) -> Self {
        CheckError::Unsupported(u.0)
    }
}

/// One step of a run that fails.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RunStep {
    /// The plan node.
    pub node: usize,
    /// Its step's actions.
    pub actions: Vec<String>,
    /// How the world changed on arriving here (`+(p) -(q)`), empty for the first.
    pub change: String,
}

/// The first failing world.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Failure {
    /// Which checked world it is (0-based, in enumeration order).
    pub index: usize,
    /// The values of the belief's open atoms in that world.
    pub world: Vec<String>,
    /// The run from the initial node to the node where it fails.
    pub run: Vec<RunStep>,
    /// The node where it fails.
    pub node: usize,
    /// What fails there.
    pub reason: String,
}

/// The verdict.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Report {
    /// The guarantee the plan claims.
    pub guarantee: &'static str,
    /// How many initial worlds were checked.
    pub worlds_checked: usize,
    /// Whether those are all the initial worlds (otherwise a seeded sample).
    pub exhaustive: bool,
    /// How many of them fail.
    pub worlds_failing: usize,
    /// (node, world) configurations explored.
    pub configurations: usize,
    /// The first failing world.
    pub first_failure: Option<Failure>,
}

impl Report {
    /// Whether no checked world fails (and at least one was checked).
    pub fn valid(&self) -> bool {
        self.worlds_failing == 0 && self.worlds_checked > 0
    }
}

/// Parses and lowers a domain and a problem (no grounding). Errors are rendered diagnostics.
pub fn model_from_str(domain: &str, problem: &str) -> Result<Model, String> {
    lower(
        ("domain.pddl", domain.as_bytes()),
        ("problem.pddl", problem.as_bytes()),
    )
}

/// Reads, parses and lowers a domain and a problem file (no grounding).
pub fn model_from_files(
    domain: &std::path::Path,
    problem: &std::path::Path,
) -> Result<Model, String> {
    let read = |p: &std::path::Path| {
        std::fs::read(p).map_err(|e| format!("error: cannot read {}: {e}\n", p.display()))
    };
    let (d, p) = (read(domain)?, read(problem)?);
    let (dn, pn) = (domain.display().to_string(), problem.display().to_string());
    lower((&dn, &d), (&pn, &p))
}

fn lower(domain: (&str, &[u8]), problem: (&str, &[u8])) -> Result<Model, String> {
    let mut sources = epicycle_lang::SourceMap::new();
    let (d, mut diagnostics) = epicycle_lang::parse_str(&mut sources, domain.0, domain.1);
    let (p, more) = epicycle_lang::parse_str(&mut sources, problem.0, problem.1);
    diagnostics.extend(more);
    let model = match (d, p) {
        (Some(d), Some(p)) => epicycle_lang::lower(&d, &p, &mut diagnostics),
        _ => None,
    };
    match model {
        Some(m) if !epicycle_lang::has_errors(&diagnostics) => Ok(m),
        _ => Err(diagnostics
            .iter()
            .map(|d| epicycle_lang::render(d, &sources))
            .collect()),
    }
}

/// Runs the plan (JSON text, `docs/plan-format.md`) in the initial worlds of `model`.
pub fn check(model: &Model, plan_json: &str, options: &Options) -> Result<Report, CheckError> {
    if model.approximate_sensing {
        return Err(CheckError::Unsupported(
            "a sensing model with conditions (`when`): the observation it produces is not \
             interpreted"
                .into(),
        ));
    }
    init::check_sizes(model)?;
    let plan = plan::read(model, plan_json).map_err(CheckError::Plan)?;
    let rules = Rules::new(model)?;
    let belief = init::Belief::new(model);
    let worlds = belief.worlds(&rules, options.max_worlds, options.seed);
    if worlds.worlds.is_empty() {
        return Err(CheckError::Unsupported(
            "no initial world satisfies the `:init` constraints and the rules".into(),
        ));
    }
    let non_inertial = init::non_inertial_atoms(model).into_iter().collect();
    let mut graph = run::Graph::new(model, &plan, &rules, non_inertial);
    let mut starts = Vec::with_capacity(worlds.worlds.len());
    for w in &worlds.worlds {
        starts.push(graph.explore(w.clone(), options.max_configurations)?);
    }
    let solved = run::judge(&graph, plan.claim);
    let failing: Vec<usize> = (0..starts.len()).filter(|&i| !solved[starts[i]]).collect();
    let first_failure = failing.first().map(|&i| {
        let world = belief
            .free
            .iter()
            .map(|a| {
                let name = atom_name(model, a);
                if worlds.worlds[i].contains(a) {
                    name
                } else {
                    format!("(not {name})")
                }
            })
            .collect();
        let (node, reason, run) = explain(&graph, &plan, starts[i], &solved, model);
        Failure {
            index: i,
            world,
            run,
            node,
            reason,
        }
    });
    Ok(Report {
        guarantee: plan.claim.name(),
        worlds_checked: starts.len(),
        exhaustive: worlds.exhaustive,
        worlds_failing: failing.len(),
        configurations: graph.configs.len(),
        first_failure,
    })
}

/// The run from `start` to the nearest configuration with a local fault, through unsolved
/// ones; without one, the claim fails by looping (strong) or by losing the goal (strong
/// cyclic, weak), and the run is the initial node.
fn explain(
    g: &run::Graph,
    plan: &plan::Plan,
    start: usize,
    solved: &[bool],
    model: &Model,
) -> (usize, String, Vec<RunStep>) {
    let step = |c: usize, prev: Option<usize>| {
        let (node, w) = g.configs[c];
        RunStep {
            node,
            actions: plan.nodes[node]
                .actions
                .iter()
                .map(|(a, _)| a.clone())
                .collect(),
            change: prev.map_or_else(String::new, |p| {
                run::diff(model, &g.worlds[g.configs[p].1], &g.worlds[w])
            }),
        }
    };
    let mut parent = vec![usize::MAX; g.configs.len()];
    let mut queue = std::collections::VecDeque::from([start]);
    parent[start] = start;
    let mut end = None;
    while let Some(c) = queue.pop_front() {
        if g.expanded[c].fail.is_some() {
            end = Some(c);
            break;
        }
        for &s in g.expanded[c].alts.iter().flatten() {
            if !solved[s] && parent[s] == usize::MAX {
                parent[s] = c;
                queue.push_back(s);
            }
        }
    }
    let Some(end) = end else {
        let why = match plan.claim {
            plan::Claim::Strong => {
                "every choice of edges lets some run loop or stop short of the goal"
            }
            plan::Claim::StrongCyclic => {
                "some run reaches a point from which the goal cannot be reached"
            }
            plan::Claim::Weak => "no run from the initial node reaches the goal",
        };
        return (
            g.configs[start].0,
            format!("{why} in this world"),
            vec![step(start, None)],
        );
    };
    let mut path = vec![end];
    while *path.last().expect("non-empty") != start {
        let c = *path.last().expect("non-empty");
        path.push(parent[c]);
    }
    path.reverse();
    let run = path
        .iter()
        .enumerate()
        .map(|(k, &c)| step(c, (k > 0).then(|| path[k - 1])))
        .collect();
    let reason = g.expanded[end].fail.clone().unwrap_or_default();
    (g.configs[end].0, reason, run)
}

/// Renders a report as text (what `epicycle verify --worlds` prints).
pub fn render(r: &Report) -> String {
    let mut s = String::new();
    let how = if r.exhaustive {
        "all initial worlds"
    } else {
        "a seeded sample of the initial worlds"
    };
    if r.valid() {
        s.push_str(&format!(
            "valid in every world: {} plan, {} worlds checked ({how}), {} configurations\n",
            r.guarantee, r.worlds_checked, r.configurations
        ));
    } else {
        s.push_str(&format!(
            "invalid: {} of {} worlds checked ({how}) fail the {} claim\n",
            r.worlds_failing, r.worlds_checked, r.guarantee
        ));
    }
    if let Some(f) = &r.first_failure {
        s.push_str(&format!(
            "first failing world (#{}): {}\n",
            f.index,
            f.world.join(" ")
        ));
        s.push_str("run:\n");
        for st in &f.run {
            let change = if st.change.is_empty() {
                String::new()
            } else {
                format!("  [{}]", st.change)
            };
            s.push_str(&format!(
                "  node {}: {}{change}\n",
                st.node,
                st.actions.join(" ")
            ));
        }
        s.push_str(&format!("fails at node {}: {}\n", f.node, f.reason));
    }
    s
}
