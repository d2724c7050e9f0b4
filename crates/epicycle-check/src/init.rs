//! The initial worlds of a problem's belief, read from the lowered `:init`: every full
//! assignment that keeps the known literals, makes exactly one alternative of each `oneof` and
//! of each state variable true, at least one of each `or` clause, and is closed under the
//! causal rules.

use crate::world::{
    effect_atoms, effect_predicates, for_each_binding, ground, Lit, Rules, Statics, Unsupported,
    World,
};
use epicycle_lang::model::{GroundAtom, MInit, Model};
use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

/// How many alternatives of a constraint must hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    ExactlyOne,
    AtLeastOne,
}

/// A constraint: alternatives, each a conjunction of literals.
#[derive(Clone, Debug)]
struct Constraint {
    kind: Kind,
    alternatives: Vec<Vec<Lit>>,
}

/// The initial belief: fixed literals, free atoms and constraints over them.
#[derive(Debug)]
pub struct Belief {
    /// Atoms known true (every other non-free atom is false).
    known_true: BTreeSet<GroundAtom>,
    /// Literals known from `:init` (the rules must not contradict them).
    known: Vec<Lit>,
    /// Atoms whose value the belief leaves open, in a fixed order.
    pub free: Vec<GroundAtom>,
    statics: Arc<Statics>,
    free_set: BTreeSet<GroundAtom>,
    constraints: Vec<Constraint>,
}

/// The initial worlds found.
#[derive(Debug)]
pub struct Worlds {
    /// The worlds to check.
    pub worlds: Vec<World>,
    /// Whether they are every world of the belief (otherwise a seeded sample of them).
    pub exhaustive: bool,
}

impl Belief {
    /// Reads the belief of `model`'s `:init`.
    pub fn new(model: &Model) -> Self {
        let mut known_true = BTreeSet::new();
        let mut known = Vec::new();
        let mut open = BTreeSet::new();
        let mut constraints = Vec::new();
        for item in &model.init {
            match item {
                MInit::Known(a, positive) => {
                    known.push((a.clone(), *positive));
                    if *positive {
                        known_true.insert(a.clone());
                    }
                }
                MInit::Unknown(a) => {
                    open.insert(a.clone());
                }
                MInit::OneOf(alts) | MInit::Or(alts) => {
                    open.extend(alts.iter().flatten().map(|(a, _)| a.clone()));
                    let kind = if matches!(item, MInit::OneOf(_)) {
                        Kind::ExactlyOne
                    } else {
                        Kind::AtLeastOne
                    };
                    constraints.push(Constraint {
                        kind,
                        alternatives: alts.clone(),
                    });
                }
            }
        }
        for v in model.variables.iter().filter(|v| !v.observation) {
            let params: Vec<u32> = (0..v.scope.params as u32).collect();
            let mut b = crate::world::binding(&v.scope);
            for_each_binding(&v.scope, &params, &mut b, &mut |b| {
                let mut atoms = BTreeSet::new();
                effect_atoms(&v.values, &v.scope, b, &mut atoms);
                open.extend(atoms.iter().cloned());
                // One atom: it is just unknown; several: exactly one holds.
                if atoms.len() > 1 {
                    constraints.push(Constraint {
                        kind: Kind::ExactlyOne,
                        alternatives: atoms.into_iter().map(|a| vec![(a, true)]).collect(),
                    });
                }
                true
            });
        }
        for a in non_inertial_atoms(model) {
            open.insert(a);
        }
        let fixed: BTreeSet<&GroundAtom> = known.iter().map(|(a, _)| a).collect();
        let statics = Self::find_statics(model, &known_true, &open);
        let free: Vec<GroundAtom> = open.into_iter().filter(|a| !fixed.contains(a)).collect();
        Belief {
            statics,
            known_true,
            known,
            free_set: free.iter().cloned().collect(),
            free,
            constraints,
        }
    }

    fn value(&self, a: &GroundAtom, assigned: &BTreeMap<&GroundAtom, bool>) -> Option<bool> {
        match assigned.get(a) {
            Some(&v) => Some(v),
            None if self.free_set.contains(a) => None,
            None => Some(self.known_true.contains(a)),
        }
    }

    /// Whether the constraints can still hold under a partial assignment.
    fn consistent(&self, assigned: &BTreeMap<&GroundAtom, bool>) -> bool {
        self.constraints.iter().all(|c| {
            let (mut yes, mut maybe) = (0, 0);
            for alt in &c.alternatives {
                let mut status = Some(true);
                for (a, positive) in alt {
                    match self.value(a, assigned) {
                        Some(v) if v != *positive => {
                            status = Some(false);
                            break;
                        }
                        Some(_) => {}
                        None => status = None,
                    }
                }
                match status {
                    Some(true) => yes += 1,
                    None => maybe += 1,
                    Some(false) => {}
                }
            }
            match c.kind {
                Kind::ExactlyOne => yes <= 1 && yes + maybe >= 1,
                Kind::AtLeastOne => yes + maybe >= 1,
            }
        })
    }

    /// Depth-first search for full assignments; `choose` gives the value tried first for
    /// atom `i`. Calls `found` with each; stops when it returns `false`.
    fn search<'a>(
        &'a self,
        i: usize,
        assigned: &mut BTreeMap<&'a GroundAtom, bool>,
        choose: &mut dyn FnMut(usize) -> bool,
        found: &mut dyn FnMut(&BTreeMap<&'a GroundAtom, bool>) -> bool,
    ) -> bool {
        if !self.consistent(assigned) {
            return true;
        }
        if i == self.free.len() {
            return found(assigned);
        }
        let first = choose(i);
        for v in [first, !first] {
            assigned.insert(&self.free[i], v);
            if !self.search(i + 1, assigned, choose, found) {
                assigned.remove(&self.free[i]);
                return false;
            }
        }
        assigned.remove(&self.free[i]);
        true
    }

    fn world(&self, assigned: &BTreeMap<&GroundAtom, bool>) -> World {
        let chosen = assigned
            .iter()
            .filter(|(_, &v)| v)
            .map(|(a, _)| (*a).clone());
        World::new(&self.statics, self.known_true.iter().cloned().chain(chosen))
    }

    /// The static predicates and their facts: no effect, rule, event, non-inertial schema,
    /// state variable or initial uncertainty touches them.
    fn find_statics(
        model: &Model,
        known_true: &BTreeSet<GroundAtom>,
        open: &BTreeSet<GroundAtom>,
    ) -> Arc<Statics> {
        let mut touched = vec![false; model.predicates.len()];
        for s in model.actions.iter().chain(&model.events) {
            effect_predicates(&s.effect, &mut touched);
        }
        for v in &model.variables {
            effect_predicates(&v.values, &mut touched);
        }
        for r in &model.rules {
            for (a, _) in &r.literals {
                touched[a.predicate as usize] = true;
            }
        }
        for (_, a) in &model.non_inertial {
            touched[a.predicate as usize] = true;
        }
        for a in open {
            touched[a.0 as usize] = true;
        }
        let predicates: Vec<bool> = touched.iter().map(|t| !t).collect();
        let facts = known_true
            .iter()
            .filter(|a| predicates[a.0 as usize])
            .cloned()
            .collect();
        Arc::new(Statics { predicates, facts })
    }

    /// Every initial world when there are at most `limit`; otherwise `limit` draws of a seeded
    /// random depth-first search (duplicates removed), closed under the rules.
    pub fn worlds(&self, rules: &Rules, limit: usize, seed: u64) -> Worlds {
        let mut raw = Vec::new();
        let mut assigned = BTreeMap::new();
        self.search(0, &mut assigned, &mut |_| false, &mut |a| {
            raw.push(self.world(a));
            raw.len() <= limit
        });
        let exhaustive = raw.len() <= limit;
        if !exhaustive {
            raw.clear();
            let mut rng = SplitMix(seed);
            for _ in 0..limit {
                let mut assigned = BTreeMap::new();
                self.search(0, &mut assigned, &mut |_| rng.next() & 1 == 1, &mut |a| {
                    raw.push(self.world(a));
                    false
                });
            }
        }
        let mut seen = BTreeSet::new();
        let worlds = raw
            .into_iter()
            .filter_map(|w| rules.close(w, &self.known))
            .filter(|w| seen.insert(w.clone()))
            .collect();
        Worlds { worlds, exhaustive }
    }
}

/// The non-inertial atoms: every grounding of a `:non-inertial` schema and every atom an
/// event may change (`docs/language.md`: such fluents become non-inertial).
pub fn non_inertial_atoms(model: &Model) -> BTreeSet<GroundAtom> {
    let mut out = BTreeSet::new();
    for (scope, atom) in &model.non_inertial {
        let vars: Vec<u32> = (0..scope.vars.len() as u32).collect();
        let mut b = crate::world::binding(scope);
        for_each_binding(scope, &vars, &mut b, &mut |b| {
            out.insert(ground(atom, b));
            true
        });
    }
    for e in &model.events {
        let params: Vec<u32> = (0..e.scope.params as u32).collect();
        let mut b = crate::world::binding(&e.scope);
        for_each_binding(&e.scope, &params, &mut b, &mut |b| {
            effect_atoms(&e.effect, &e.scope, b, &mut out);
            true
        });
    }
    out
}

/// Whether an event or non-inertial schema is present whose atoms cannot all be listed.
pub fn check_sizes(model: &Model) -> Result<(), Unsupported> {
    let n = non_inertial_atoms(model).len();
    if n > crate::MAX_NON_INERTIAL {
        return Err(Unsupported(format!(
            "{n} non-inertial fluents (each step has 2^{n} successor worlds; at most {} are enumerated)",
            crate::MAX_NON_INERTIAL
        )));
    }
    Ok(())
}

/// A small seeded generator (SplitMix64): the sample is the same on every run.
pub struct SplitMix(pub u64);

impl SplitMix {
    /// The next 64 random bits.
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}
