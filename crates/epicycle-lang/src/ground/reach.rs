//! Relaxed reachability: which fluents can ever be true, and which bindings of each schema can
//! ever apply. Starts from the known and possibly-true initial facts; negative conditions on
//! fluents are assumed satisfiable (the relaxation).

use super::expand::{bound_args, for_each_assignment};
use super::Grounder;
use crate::model::{MAtom, MEffect, MFormula, MTerm, Scope};
use rustc_hash::FxHashSet;

pub(crate) const UNBOUND: u32 = u32::MAX;

/// A schema for reachability: its scope, the condition to match and the effect it adds.
pub(crate) struct Reachable<'m> {
    pub scope: &'m Scope,
    pub condition: &'m MFormula,
    pub effect: Option<&'m MEffect>,
    pub rule_adds: Option<&'m [(MAtom, bool)]>,
}

/// The positive atoms of a top-level conjunction whose variables are all parameters.
fn matchers<'f>(f: &'f MFormula, params: usize, out: &mut Vec<&'f MAtom>) {
    match f {
        MFormula::And(gs) => gs.iter().for_each(|g| matchers(g, params, out)),
        MFormula::Atom(a)
            if a.args.iter().all(|t| {
                matches!(t, MTerm::Obj(_)) || matches!(t, MTerm::Var(v) if (*v as usize) < params)
            }) =>
        {
            out.push(a);
        }
        _ => {}
    }
}

impl Grounder {
    /// Returns every parameter binding whose matchable atoms are in the current fact lists.
    fn candidates(&self, scope: &Scope, condition: &MFormula) -> Vec<Vec<u32>> {
        let mut pending = Vec::new();
        matchers(condition, scope.params, &mut pending);
        // Join order: start with the smallest relation, then prefer atoms sharing variables.
        let mut ms: Vec<&MAtom> = Vec::with_capacity(pending.len());
        let mut bound = vec![false; scope.vars.len()];
        while !pending.is_empty() {
            let best = (0..pending.len())
                .min_by_key(|&i| {
                    let a = pending[i];
                    let shared = a
                        .args
                        .iter()
                        .filter(|t| {
                            matches!(t, MTerm::Obj(_))
                                || matches!(t, MTerm::Var(v) if bound[*v as usize])
                        })
                        .count();
                    (
                        usize::MAX - shared,
                        self.by_pred[a.predicate as usize].len(),
                    )
                })
                .unwrap_or(0);
            let a = pending.swap_remove(best);
            for t in &a.args {
                if let MTerm::Var(v) = t {
                    bound[*v as usize] = true;
                }
            }
            ms.push(a);
        }
        let mut out = Vec::new();
        let mut binding = vec![UNBOUND; scope.vars.len()];
        self.search(0, &ms, scope, &mut binding, &mut out);
        out
    }

    fn search(
        &self,
        k: usize,
        ms: &[&MAtom],
        scope: &Scope,
        binding: &mut Vec<u32>,
        out: &mut Vec<Vec<u32>>,
    ) {
        let Some(m) = ms.get(k) else {
            let free: Vec<u32> = (0..scope.params as u32)
                .filter(|&v| binding[v as usize] == UNBOUND)
                .collect();
            let _ = for_each_assignment::<()>(&free, scope, binding, &mut |b| {
                if self.out_of_budget() {
                    return Err(());
                }
                out.push(b[..scope.params].to_vec());
                Ok(())
            });
            for v in free {
                binding[v as usize] = UNBOUND;
            }
            return;
        };
        let facts = &self.by_pred[m.predicate as usize];
        // Use the index on the first argument already known, if any.
        let key = m.args.iter().enumerate().find_map(|(i, t)| match *t {
            MTerm::Obj(o) => Some((i, o)),
            MTerm::Var(v) if binding[v as usize] != UNBOUND => Some((i, binding[v as usize])),
            MTerm::Var(_) => None,
        });
        let indexed: Option<&Vec<u32>> = key.map(|(i, o)| {
            self.fact_index
                .get(&(m.predicate, i as u32, o))
                .unwrap_or(&self.no_facts)
        });
        let count = indexed.map_or(facts.len(), Vec::len);
        let mut newly: Vec<u32> = Vec::with_capacity(m.args.len());
        'facts: for j in 0..count {
            if self.out_of_budget() {
                break;
            }
            let args = &facts[indexed.map_or(j, |ix| ix[j] as usize)];
            for v in newly.drain(..) {
                binding[v as usize] = UNBOUND;
            }
            for (t, &o) in m.args.iter().zip(args) {
                match *t {
                    MTerm::Obj(x) if x != o => continue 'facts,
                    MTerm::Obj(_) => {}
                    MTerm::Var(v) => {
                        let slot = binding[v as usize];
                        if slot == UNBOUND {
                            if scope.vars[v as usize].domain.binary_search(&o).is_err() {
                                continue 'facts;
                            }
                            binding[v as usize] = o;
                            newly.push(v);
                        } else if slot != o {
                            continue 'facts;
                        }
                    }
                }
            }
            self.search(k + 1, ms, scope, binding, out);
        }
        for v in newly {
            binding[v as usize] = UNBOUND;
        }
    }

    /// Adds the atoms an effect can make true; returns whether any is new. Sets `blocked` when
    /// a `when` condition is not (yet) possible: the binding must be looked at again once more
    /// atoms are reachable.
    fn add_effects(
        &mut self,
        e: &MEffect,
        scope: &Scope,
        binding: &mut Vec<u32>,
        blocked: &mut bool,
    ) -> bool {
        match e {
            MEffect::Literal(a, true) => self.intern_new(a, binding),
            MEffect::Literal(_, false) => false,
            MEffect::And(es) | MEffect::OneOf(es) => {
                let mut changed = false;
                for e in es {
                    changed |= self.add_effects(e, scope, binding, blocked);
                }
                changed
            }
            MEffect::When(c, body) => {
                if self.possible(c, scope, binding, true) {
                    self.add_effects(body, scope, binding, blocked)
                } else {
                    *blocked = true;
                    false
                }
            }
            MEffect::Forall(vars, body) => {
                let mut changed = false;
                let _ = for_each_assignment::<()>(vars, scope, binding, &mut |b| {
                    changed |= self.add_effects(body, scope, b, blocked);
                    Ok(())
                });
                changed
            }
        }
    }

    fn intern_new(&mut self, a: &MAtom, binding: &[u32]) -> bool {
        let mut args = Vec::new();
        bound_args(a, binding, &mut args);
        let before = self.fluent_atoms.len();
        self.intern((a.predicate, args));
        self.fluent_atoms.len() > before
    }

    /// Runs the fixpoint; returns, for each schema, the bindings that can apply.
    ///
    /// A true fixpoint, independent of declaration order: a binding whose conditional effects
    /// were not all enabled when it was first accepted stays *pending* and its effects are
    /// applied again in every round until all are enabled or nothing changes (a `when` may be
    /// enabled by a later schema, or by a later outcome of the same one).
    pub(crate) fn reach(&mut self, schemas: &[Reachable<'_>]) -> Vec<Vec<Vec<u32>>> {
        let mut accepted: Vec<Vec<Vec<u32>>> = vec![Vec::new(); schemas.len()];
        let mut seen: Vec<FxHashSet<Vec<u32>>> = vec![FxHashSet::default(); schemas.len()];
        // (schema, full binding) of accepted bindings with a blocked `when`.
        let mut pending: Vec<(usize, Vec<u32>)> = Vec::new();
        loop {
            let mut changed = false;
            let mut k = 0;
            while k < pending.len() {
                let (i, mut binding) = std::mem::take(&mut pending[k]);
                let mut blocked = false;
                if let Some(e) = schemas[i].effect {
                    changed |= self.add_effects(e, schemas[i].scope, &mut binding, &mut blocked);
                }
                if blocked {
                    pending[k] = (i, binding);
                    k += 1;
                } else {
                    pending.swap_remove(k);
                }
            }
            for (i, s) in schemas.iter().enumerate() {
                for params in self.candidates(s.scope, s.condition) {
                    if self.out_of_budget() {
                        return accepted;
                    }
                    if seen[i].contains(&params) {
                        continue;
                    }
                    let mut binding = params.clone();
                    binding.resize(s.scope.vars.len(), UNBOUND);
                    if !self.possible(s.condition, s.scope, &mut binding, true) {
                        continue;
                    }
                    let mut blocked = false;
                    if let Some(e) = s.effect {
                        changed |= self.add_effects(e, s.scope, &mut binding, &mut blocked);
                    }
                    for (a, positive) in s.rule_adds.unwrap_or(&[]) {
                        if *positive {
                            changed |= self.intern_new(a, &binding);
                        }
                    }
                    if blocked {
                        pending.push((i, binding));
                    }
                    seen[i].insert(params.clone());
                    accepted[i].push(params);
                }
            }
            if !changed {
                return accepted;
            }
        }
    }
}
