//! Reading a plan file (`docs/plan-format.md`) against the lifted model: node literals and
//! edge observations become ground literals, action names become (schema, objects).

use crate::world::Lit;
use epicycle_lang::model::Model;
use serde::Deserialize;

#[derive(Deserialize)]
struct RawPlan {
    format: String,
    guarantee: String,
    initial: u32,
    nodes: Vec<RawNode>,
}

#[derive(Deserialize)]
struct RawNode {
    id: u32,
    #[serde(default)]
    known: Vec<String>,
    #[serde(default)]
    actions: Vec<String>,
    #[serde(default)]
    goal: bool,
    #[serde(default)]
    edges: Vec<RawEdge>,
}

#[derive(Deserialize)]
struct RawEdge {
    to: u32,
    #[serde(default)]
    observed: Vec<String>,
}

/// The guarantee a plan claims.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Claim {
    /// Every run reaches the goal; no run repeats a (node, world) pair.
    Strong,
    /// From every reachable (node, world) pair a goal node stays reachable.
    StrongCyclic,
    /// Some run reaches the goal.
    Weak,
}

impl Claim {
    /// The name in the plan format.
    pub fn name(self) -> &'static str {
        match self {
            Claim::Strong => "strong",
            Claim::StrongCyclic => "strong-cyclic",
            Claim::Weak => "weak",
        }
    }
}

/// A ground action of the plan: the schema's index in `Model::actions` and its objects.
pub type GroundAction = (usize, Vec<u32>);

/// A plan node, resolved.
pub struct Node {
    /// Literals the node claims to know, in the input's vocabulary (bookkeeping atoms of other
    /// predicates are left out).
    pub known: Vec<Lit>,
    /// The step's actions as written, with their resolution (or why it failed).
    pub actions: Vec<(String, Result<GroundAction, String>)>,
    /// Whether the node claims the goal.
    pub goal: bool,
    /// The edges.
    pub edges: Vec<Edge>,
}

/// A plan edge, resolved.
pub struct Edge {
    /// The target node.
    pub to: usize,
    /// The observed literals (an error for a name outside the input's vocabulary).
    pub observed: Vec<Result<Lit, String>>,
}

/// A plan, resolved against a model.
pub struct Plan {
    /// The claimed guarantee.
    pub claim: Claim,
    /// The initial node.
    pub initial: usize,
    /// The nodes.
    pub nodes: Vec<Node>,
}

/// Splits `(name a b)` into lower-case tokens; `None` when it is not a flat list.
fn tokens(s: &str) -> Option<Vec<String>> {
    let inner = s.trim().strip_prefix('(')?.strip_suffix(')')?;
    if inner.contains(['(', ')']) {
        return None;
    }
    let t: Vec<String> = inner.split_whitespace().map(str::to_lowercase).collect();
    (!t.is_empty()).then_some(t)
}

enum Resolved {
    Lit(Lit),
    /// A predicate the input does not declare (the planner's bookkeeping).
    Foreign,
}

fn literal(model: &Model, s: &str) -> Result<Resolved, String> {
    let s = s.trim();
    let (positive, atom) = match s.strip_prefix("(not ").and_then(|r| r.strip_suffix(')')) {
        Some(inner) => (false, inner.trim()),
        None => (true, s),
    };
    let t = tokens(atom).ok_or_else(|| format!("`{s}` is not a literal"))?;
    let Some(p) = model.predicates.iter().position(|p| p.name == t[0]) else {
        return Ok(Resolved::Foreign);
    };
    let args = objects(model, &t[1..])?;
    if args.len() != model.predicates[p].params.len() {
        return Err(format!("`{s}`: wrong number of arguments"));
    }
    Ok(Resolved::Lit(((p as u32, args), positive)))
}

fn objects(model: &Model, names: &[String]) -> Result<Vec<u32>, String> {
    names
        .iter()
        .map(|n| {
            model
                .objects
                .iter()
                .position(|o| o == n)
                .map(|i| i as u32)
                .ok_or_else(|| format!("unknown object `{n}`"))
        })
        .collect()
}

fn action(model: &Model, s: &str) -> Result<GroundAction, String> {
    let t = tokens(s).ok_or_else(|| format!("`{s}` is not an action"))?;
    let args = objects(model, &t[1..])?;
    // Overloading by arity: the name and the number of objects pick the schema.
    let Some(i) = model
        .actions
        .iter()
        .position(|a| a.name == t[0] && a.scope.params == args.len())
    else {
        return Err(format!("`{s}` is not an action of the domain"));
    };
    let scope = &model.actions[i].scope;
    for (k, o) in args.iter().enumerate() {
        if !scope.vars[k].domain.contains(o) {
            return Err(format!(
                "`{s}`: `{}` does not fit parameter {}",
                model.objects[*o as usize],
                k + 1
            ));
        }
    }
    Ok((i, args))
}

/// Reads a plan file. Errors are malformed files; unknown actions and literals are kept and
/// reported where a run meets them.
pub fn read(model: &Model, text: &str) -> Result<Plan, String> {
    let raw: RawPlan = serde_json::from_str(text).map_err(|e| format!("not a plan: {e}"))?;
    if raw.format != "epicycle-plan/1" {
        return Err(format!("unknown plan format `{}`", raw.format));
    }
    let claim = match raw.guarantee.as_str() {
        "strong" => Claim::Strong,
        "strong-cyclic" => Claim::StrongCyclic,
        "weak" => Claim::Weak,
        g => return Err(format!("unknown guarantee `{g}`")),
    };
    let n = raw.nodes.len();
    if raw.initial as usize >= n {
        return Err(format!("initial node {} does not exist", raw.initial));
    }
    let mut nodes = Vec::with_capacity(n);
    for (i, node) in raw.nodes.into_iter().enumerate() {
        if node.id as usize != i {
            return Err(format!("node {} is listed at position {i}", node.id));
        }
        let mut known = Vec::new();
        for k in &node.known {
            match literal(model, k).map_err(|e| format!("node {i}: {e}"))? {
                Resolved::Lit(l) => known.push(l),
                Resolved::Foreign => {}
            }
        }
        let actions = node
            .actions
            .iter()
            .map(|a| (a.clone(), action(model, a)))
            .collect();
        let mut edges = Vec::new();
        for e in node.edges {
            if e.to as usize >= n {
                return Err(format!("node {i}: edge to missing node {}", e.to));
            }
            let observed = e
                .observed
                .iter()
                .map(|o| match literal(model, o) {
                    Ok(Resolved::Lit(l)) => Ok(l),
                    Ok(Resolved::Foreign) => Err(format!("`{o}` is not a fluent of the input")),
                    Err(e) => Err(e),
                })
                .collect();
            edges.push(Edge {
                to: e.to as usize,
                observed,
            });
        }
        nodes.push(Node {
            known,
            actions,
            goal: node.goal,
            edges,
        });
    }
    Ok(Plan {
        claim,
        initial: raw.initial as usize,
        nodes,
    })
}
