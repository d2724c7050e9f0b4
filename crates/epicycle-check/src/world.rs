//! Worlds (sets of true ground atoms) and the interpreter of the lifted model's formulas,
//! effects and causal rules in one world. Nothing here is shared with the grounding: lifted
//! schemas are instantiated by enumerating bindings over each variable's objects.

use epicycle_lang::model::{GroundAtom, MAtom, MEffect, MFormula, MTerm, Model, Scope};
use std::collections::BTreeSet;
use std::sync::Arc;

/// The atoms of static predicates (no effect, rule, event or initial uncertainty touches
/// them): the same in every world, so stored once.
#[derive(Debug, Default)]
pub struct Statics {
    /// Per predicate, whether it is static.
    pub predicates: Vec<bool>,
    /// The true atoms of static predicates.
    pub facts: BTreeSet<GroundAtom>,
}

/// A world: the ground atoms that are true (every other atom is false). Compared and hashed
/// by its atoms of non-static predicates.
#[derive(Clone, Debug)]
pub struct World {
    dynamic: BTreeSet<GroundAtom>,
    statics: Arc<Statics>,
}

impl World {
    /// The world where `atoms` (and the static facts) are true.
    pub fn new(statics: &Arc<Statics>, atoms: impl IntoIterator<Item = GroundAtom>) -> World {
        let dynamic = atoms
            .into_iter()
            .filter(|a| !statics.predicates[a.0 as usize])
            .collect();
        World {
            dynamic,
            statics: statics.clone(),
        }
    }

    /// Whether `a` is true.
    pub fn contains(&self, a: &GroundAtom) -> bool {
        if self.statics.predicates[a.0 as usize] {
            self.statics.facts.contains(a)
        } else {
            self.dynamic.contains(a)
        }
    }

    /// Makes `a` true (a static atom cannot change: effects never name one).
    pub fn insert(&mut self, a: GroundAtom) {
        if !self.statics.predicates[a.0 as usize] {
            self.dynamic.insert(a);
        }
    }

    /// Makes `a` false.
    pub fn remove(&mut self, a: &GroundAtom) {
        self.dynamic.remove(a);
    }

    /// The non-static atoms true here and not in `other`.
    pub fn minus<'a>(&'a self, other: &'a World) -> impl Iterator<Item = &'a GroundAtom> {
        self.dynamic.difference(&other.dynamic)
    }
}

impl PartialEq for World {
    fn eq(&self, other: &Self) -> bool {
        self.dynamic == other.dynamic
    }
}
impl Eq for World {}
impl std::hash::Hash for World {
    fn hash<H: std::hash::Hasher>(&self, h: &mut H) {
        self.dynamic.hash(h)
    }
}
impl PartialOrd for World {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for World {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.dynamic.cmp(&other.dynamic)
    }
}

/// The predicates an effect may change.
pub fn effect_predicates(e: &MEffect, out: &mut Vec<bool>) {
    match e {
        MEffect::Literal(a, _) => out[a.predicate as usize] = true,
        MEffect::And(es) | MEffect::OneOf(es) => es.iter().for_each(|e| effect_predicates(e, out)),
        MEffect::When(_, e) | MEffect::Forall(_, e) => effect_predicates(e, out),
    }
}

/// A ground literal: an atom and its value.
pub type Lit = (GroundAtom, bool);

/// The interpreter gives up (says `unsupported`) beyond this many alternatives of one
/// effect, or bindings of one schema.
pub const EXPANSION_LIMIT: usize = 100_000;

/// Why the checker cannot decide.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Unsupported(pub String);

/// A binding of a scope's variables (`u32::MAX` = unbound).
pub type Binding = Vec<u32>;

/// Returns an empty binding for `scope`.
pub fn binding(scope: &Scope) -> Binding {
    vec![u32::MAX; scope.vars.len()]
}

fn term(t: MTerm, b: &[u32]) -> u32 {
    match t {
        MTerm::Obj(o) => o,
        MTerm::Var(v) => b[v as usize],
    }
}

/// Grounds a lifted atom under a binding.
pub fn ground(a: &MAtom, b: &[u32]) -> GroundAtom {
    (a.predicate, a.args.iter().map(|&t| term(t, b)).collect())
}

/// Calls `f` with every binding of `vars` (over their domains) added to `b`; stops early
/// when `f` returns `false`, and returns whether it never did.
pub fn for_each_binding(
    scope: &Scope,
    vars: &[u32],
    b: &mut Binding,
    f: &mut dyn FnMut(&mut Binding) -> bool,
) -> bool {
    let Some((&v, rest)) = vars.split_first() else {
        return f(b);
    };
    let saved = b[v as usize];
    for &o in &scope.vars[v as usize].domain {
        b[v as usize] = o;
        if !for_each_binding(scope, rest, b, f) {
            b[v as usize] = saved;
            return false;
        }
    }
    b[v as usize] = saved;
    true
}

/// Whether `f` holds in `w` under `b`.
pub fn holds(f: &MFormula, scope: &Scope, w: &World, b: &mut Binding) -> bool {
    match f {
        MFormula::True => true,
        MFormula::Atom(a) => w.contains(&ground(a, b)),
        MFormula::Equal(x, y) => term(*x, b) == term(*y, b),
        MFormula::Not(g) => !holds(g, scope, w, b),
        MFormula::And(gs) => gs.iter().all(|g| holds(g, scope, w, b)),
        MFormula::Or(gs) => gs.iter().any(|g| holds(g, scope, w, b)),
        MFormula::Forall(vars, g) => {
            for_each_binding(scope, vars, b, &mut |b| holds(g, scope, w, b))
        }
        MFormula::Exists(vars, g) => {
            !for_each_binding(scope, vars, b, &mut |b| !holds(g, scope, w, b))
        }
    }
}

/// Every alternative set of literals `e` produces in `w` under `b`: one per combination of
/// `oneof` choices (each ground `oneof` chooses independently); `when` conditions are read
/// in `w`, the world before the step.
pub fn alternatives(
    e: &MEffect,
    scope: &Scope,
    w: &World,
    b: &mut Binding,
) -> Result<Vec<Vec<Lit>>, Unsupported> {
    Ok(match e {
        MEffect::Literal(a, positive) => vec![vec![(ground(a, b), *positive)]],
        MEffect::And(es) => {
            let mut acc = vec![Vec::new()];
            for e in es {
                acc = product(acc, alternatives(e, scope, w, b)?)?;
            }
            acc
        }
        MEffect::When(c, e) => {
            if holds(c, scope, w, b) {
                alternatives(e, scope, w, b)?
            } else {
                vec![Vec::new()]
            }
        }
        MEffect::Forall(vars, e) => {
            let mut acc = Ok(vec![Vec::new()]);
            for_each_binding(scope, vars, b, &mut |b| {
                acc = acc
                    .clone()
                    .and_then(|a| product(a, alternatives(e, scope, w, b)?));
                acc.is_ok()
            });
            acc?
        }
        MEffect::OneOf(es) => {
            let mut acc = Vec::new();
            for e in es {
                acc.extend(alternatives(e, scope, w, b)?);
            }
            if acc.len() > EXPANSION_LIMIT {
                return Err(too_many());
            }
            acc
        }
    })
}

fn too_many() -> Unsupported {
    Unsupported(format!(
        "an effect with more than {EXPANSION_LIMIT} alternatives in one world"
    ))
}

/// The cross product of two lists of alternatives.
pub fn product(a: Vec<Vec<Lit>>, b: Vec<Vec<Lit>>) -> Result<Vec<Vec<Lit>>, Unsupported> {
    if a.len().saturating_mul(b.len()) > EXPANSION_LIMIT {
        return Err(too_many());
    }
    let mut out = Vec::with_capacity(a.len() * b.len());
    for x in &a {
        for y in &b {
            let mut z = x.clone();
            z.extend(y.iter().cloned());
            out.push(z);
        }
    }
    Ok(out)
}

/// Collects every atom `f` mentions (quantifiers expanded).
pub fn formula_atoms(f: &MFormula, scope: &Scope, b: &mut Binding, out: &mut BTreeSet<GroundAtom>) {
    match f {
        MFormula::True | MFormula::Equal(..) => {}
        MFormula::Atom(a) => {
            out.insert(ground(a, b));
        }
        MFormula::Not(g) => formula_atoms(g, scope, b, out),
        MFormula::And(gs) | MFormula::Or(gs) => {
            gs.iter().for_each(|g| formula_atoms(g, scope, b, out))
        }
        MFormula::Forall(vars, g) | MFormula::Exists(vars, g) => {
            for_each_binding(scope, vars, b, &mut |b| {
                formula_atoms(g, scope, b, out);
                true
            });
        }
    }
}

/// Collects every atom an effect may change, whatever its conditions and choices.
pub fn effect_atoms(e: &MEffect, scope: &Scope, b: &mut Binding, out: &mut BTreeSet<GroundAtom>) {
    match e {
        MEffect::Literal(a, _) => {
            out.insert(ground(a, b));
        }
        MEffect::And(es) | MEffect::OneOf(es) => {
            es.iter().for_each(|e| effect_atoms(e, scope, b, out))
        }
        MEffect::When(_, e) => effect_atoms(e, scope, b, out),
        MEffect::Forall(vars, e) => {
            for_each_binding(scope, vars, b, &mut |b| {
                effect_atoms(e, scope, b, out);
                true
            });
        }
    }
}

/// Every binding of a scope's parameters (a schema's ground instances).
pub fn instances(scope: &Scope) -> Result<Vec<Binding>, Unsupported> {
    let params: Vec<u32> = (0..scope.params as u32).collect();
    let mut out = Vec::new();
    let mut b = binding(scope);
    for_each_binding(scope, &params, &mut b, &mut |b| {
        out.push(b.clone());
        out.len() <= EXPANSION_LIMIT
    });
    if out.len() > EXPANSION_LIMIT {
        return Err(Unsupported(format!(
            "a schema with more than {EXPANSION_LIMIT} ground instances"
        )));
    }
    Ok(out)
}

/// The ground causal rules of a model: (rule index, binding of its parameters).
pub struct Rules<'m> {
    model: &'m Model,
    ground: Vec<(usize, Binding)>,
}

impl<'m> Rules<'m> {
    /// Instantiates every rule of `model`.
    pub fn new(model: &'m Model) -> Result<Self, Unsupported> {
        let mut ground = Vec::new();
        for (i, r) in model.rules.iter().enumerate() {
            ground.extend(instances(&r.scope)?.into_iter().map(|b| (i, b)));
        }
        Ok(Rules { model, ground })
    }

    /// Applies the rules to `w` until none changes it. `fixed` are literals the rules must not
    /// contradict (the step's fired effects, or the known initial literals); two rules that
    /// force opposite values also make the world impossible. Returns `None` for an impossible
    /// world.
    pub fn close(&self, mut w: World, fixed: &[Lit]) -> Option<World> {
        let mut forced: Vec<Lit> = Vec::new();
        loop {
            let mut changed = false;
            for (i, b) in &self.ground {
                let rule = &self.model.rules[*i];
                let mut b = b.clone();
                if !holds(&rule.condition, &rule.scope, &w, &mut b) {
                    continue;
                }
                for (a, positive) in &rule.literals {
                    let atom = ground(a, &b);
                    let clash = |l: &Lit| l.0 == atom && l.1 != *positive;
                    if fixed.iter().any(clash) || forced.iter().any(clash) {
                        return None;
                    }
                    if w.contains(&atom) != *positive {
                        if *positive {
                            w.insert(atom.clone());
                        } else {
                            w.remove(&atom);
                        }
                        forced.push((atom, *positive));
                        changed = true;
                    }
                }
            }
            // Each atom is forced at most once (a second, opposite force is a clash above),
            // so this ends after at most as many rounds as there are atoms.
            if !changed {
                return Some(w);
            }
        }
    }
}

/// Prints a ground atom as PDDL.
pub fn atom_name(model: &Model, a: &GroundAtom) -> String {
    model.atom_name(a.0, &a.1)
}

/// Prints a ground literal as PDDL.
pub fn lit_name(model: &Model, l: &Lit) -> String {
    if l.1 {
        atom_name(model, &l.0)
    } else {
        format!("(not {})", atom_name(model, &l.0))
    }
}
