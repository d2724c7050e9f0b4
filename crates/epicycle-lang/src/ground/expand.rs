//! Ground expansion of conditions (to DNF) and effects (to outcomes), with static atoms and
//! equality compiled away and quantifiers expanded.

use super::Grounder;
use crate::model::{MAtom, MEffect, MFormula, MTerm, Scope};
use epicycle_task::{ConditionalEffect, FluentId, Literal};

/// A condition in DNF over fluents: `vec![]` never holds, `vec![vec![]]` always holds.
pub(crate) type Dnf = Vec<Vec<Literal>>;

/// The grounding gives up beyond this many disjuncts or outcomes.
pub(crate) const MAX_ALTERNATIVES: usize = 50_000;

/// What is known of a ground atom at grounding time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum AtomValue {
    /// A static atom that holds, or a static atom that does not / an unreachable fluent.
    Const(bool),
    /// A (reachable) fluent.
    Fluent(FluentId),
}

/// Produces the DNF of part `i` of a conjunction or disjunction.
type PartFn<'a> = dyn FnMut(&mut Grounder, usize, &mut Vec<u32>) -> Result<Dnf, TooLarge> + 'a;

/// Too many alternatives: the grounding is abandoned.
#[derive(Debug)]
pub(crate) struct TooLarge;

fn and_dnf(a: &Dnf, b: &Dnf) -> Result<Dnf, TooLarge> {
    let mut out = Vec::with_capacity(a.len() * b.len());
    for x in a {
        'next: for y in b {
            let mut c = x.clone();
            for &l in y {
                if c.contains(&l.negated()) {
                    continue 'next;
                }
                if !c.contains(&l) {
                    c.push(l);
                }
            }
            out.push(c);
            if out.len() > MAX_ALTERNATIVES {
                return Err(TooLarge);
            }
        }
    }
    Ok(out)
}

/// Sorts each conjunction, removes duplicates, and drops conjunctions subsumed by an empty one.
pub(crate) fn normalize(mut d: Dnf) -> Dnf {
    for c in &mut d {
        c.sort();
        c.dedup();
    }
    if d.iter().any(Vec::is_empty) {
        return vec![Vec::new()];
    }
    d.sort();
    d.dedup();
    d
}

pub(crate) fn bound_args(atom: &MAtom, binding: &[u32], out: &mut Vec<u32>) {
    out.clear();
    out.extend(atom.args.iter().map(|t| match *t {
        MTerm::Obj(o) => o,
        MTerm::Var(v) => binding[v as usize],
    }));
}

fn term(t: MTerm, binding: &[u32]) -> u32 {
    match t {
        MTerm::Obj(o) => o,
        MTerm::Var(v) => binding[v as usize],
    }
}

/// Calls `f` for every assignment of `vars` (in `scope`) written into `binding`.
pub(crate) fn for_each_assignment<E>(
    vars: &[u32],
    scope: &Scope,
    binding: &mut Vec<u32>,
    f: &mut dyn FnMut(&mut Vec<u32>) -> Result<(), E>,
) -> Result<(), E> {
    let Some((&v, rest)) = vars.split_first() else {
        return f(binding);
    };
    for &o in &scope.vars[v as usize].domain {
        binding[v as usize] = o;
        for_each_assignment(rest, scope, binding, f)?;
    }
    Ok(())
}

impl Grounder {
    /// Relaxed check: can the formula hold, when every reachable fluent may be true or false?
    pub(crate) fn possible(
        &mut self,
        f: &MFormula,
        scope: &Scope,
        binding: &mut Vec<u32>,
        positive: bool,
    ) -> bool {
        match f {
            MFormula::True => positive,
            MFormula::Atom(a) => match self.value(a, binding) {
                AtomValue::Const(v) => v == positive,
                AtomValue::Fluent(_) => true,
            },
            MFormula::Equal(a, b) => (term(*a, binding) == term(*b, binding)) == positive,
            MFormula::Not(g) => self.possible(g, scope, binding, !positive),
            MFormula::And(gs) if positive => {
                gs.iter().all(|g| self.possible(g, scope, binding, true))
            }
            MFormula::Or(gs) if !positive => {
                gs.iter().all(|g| self.possible(g, scope, binding, false))
            }
            MFormula::And(gs) | MFormula::Or(gs) => gs
                .iter()
                .any(|g| self.possible(g, scope, binding, positive)),
            MFormula::Forall(vars, g) | MFormula::Exists(vars, g) => {
                let all = matches!(f, MFormula::Forall(..)) == positive;
                let mut result = all;
                let _ = for_each_assignment(vars, scope, binding, &mut |b| {
                    if self.possible(g, scope, b, positive) != all {
                        result = !all;
                        return Err(());
                    }
                    Ok(())
                });
                result
            }
        }
    }

    /// Grounds a condition to DNF over fluents (`positive` false grounds its negation).
    pub(crate) fn dnf(
        &mut self,
        f: &MFormula,
        scope: &Scope,
        binding: &mut Vec<u32>,
        positive: bool,
    ) -> Result<Dnf, TooLarge> {
        Ok(match f {
            MFormula::True => {
                if positive {
                    vec![Vec::new()]
                } else {
                    Vec::new()
                }
            }
            MFormula::Atom(a) => match self.value(a, binding) {
                AtomValue::Const(v) => {
                    if v == positive {
                        vec![Vec::new()]
                    } else {
                        Vec::new()
                    }
                }
                AtomValue::Fluent(id) => vec![vec![Literal {
                    fluent: id,
                    positive,
                }]],
            },
            MFormula::Equal(a, b) => {
                if (term(*a, binding) == term(*b, binding)) == positive {
                    vec![Vec::new()]
                } else {
                    Vec::new()
                }
            }
            MFormula::Not(g) => self.dnf(g, scope, binding, !positive)?,
            MFormula::And(gs) | MFormula::Or(gs) => {
                let conj = matches!(f, MFormula::And(_)) == positive;
                self.combine(
                    gs.len(),
                    conj,
                    &mut |s, i, b| s.dnf(&gs[i], scope, b, positive),
                    binding,
                )?
            }
            MFormula::Forall(vars, g) | MFormula::Exists(vars, g) => {
                let conj = matches!(f, MFormula::Forall(..)) == positive;
                let mut parts: Vec<Dnf> = Vec::new();
                for_each_assignment(vars, scope, binding, &mut |b| {
                    parts.push(self.dnf(g, scope, b, positive)?);
                    Ok(())
                })?;
                let n = parts.len();
                self.combine(
                    n,
                    conj,
                    &mut |_, i, _| Ok(std::mem::take(&mut parts[i])),
                    binding,
                )?
            }
        })
    }

    fn combine(
        &mut self,
        n: usize,
        conj: bool,
        part: &mut PartFn<'_>,
        binding: &mut Vec<u32>,
    ) -> Result<Dnf, TooLarge> {
        let mut acc: Dnf = if conj { vec![Vec::new()] } else { Vec::new() };
        for i in 0..n {
            let d = part(self, i, binding)?;
            if conj {
                if d.is_empty() {
                    return Ok(Vec::new());
                }
                acc = if d.len() == 1 && d[0].is_empty() {
                    acc
                } else {
                    and_dnf(&acc, &d)?
                };
            } else {
                acc.extend(d);
                if acc.len() > MAX_ALTERNATIVES {
                    return Err(TooLarge);
                }
            }
        }
        Ok(normalize(acc))
    }

    /// Grounds an effect to its alternative outcomes (one for a deterministic effect).
    pub(crate) fn outcomes(
        &mut self,
        e: &MEffect,
        scope: &Scope,
        binding: &mut Vec<u32>,
    ) -> Result<Vec<Vec<ConditionalEffect>>, TooLarge> {
        Ok(match e {
            MEffect::Literal(a, positive) => {
                let id = match self.value(a, binding) {
                    AtomValue::Fluent(id) => Some(id),
                    // An add of an atom the relaxed check skipped: it is a fluent after all.
                    AtomValue::Const(_) if *positive => Some(self.intern_bound(a, binding)),
                    AtomValue::Const(_) => None,
                };
                match id {
                    Some(id) => vec![vec![ConditionalEffect {
                        condition: Vec::new(),
                        literals: vec![Literal {
                            fluent: id,
                            positive: *positive,
                        }],
                    }]],
                    None => vec![Vec::new()],
                }
            }
            MEffect::And(es) => {
                let mut acc = vec![Vec::new()];
                for e in es {
                    let part = self.outcomes(e, scope, binding)?;
                    acc = cross(acc, part)?;
                }
                acc
            }
            MEffect::Forall(vars, body) => {
                let mut acc = vec![Vec::new()];
                for_each_assignment(vars, scope, binding, &mut |b| {
                    let part = self.outcomes(body, scope, b)?;
                    acc = cross(std::mem::take(&mut acc), part)?;
                    Ok(())
                })?;
                acc
            }
            MEffect::OneOf(es) => {
                let mut acc = Vec::new();
                for e in es {
                    acc.extend(self.outcomes(e, scope, binding)?);
                    if acc.len() > MAX_ALTERNATIVES {
                        return Err(TooLarge);
                    }
                }
                acc
            }
            MEffect::When(c, body) => {
                let cond = self.dnf(c, scope, binding, true)?;
                if cond.is_empty() {
                    return Ok(vec![Vec::new()]);
                }
                let inner = self.outcomes(body, scope, binding)?;
                inner
                    .into_iter()
                    .map(|o| {
                        let mut out = Vec::new();
                        for d in &cond {
                            'effects: for ce in &o {
                                let mut condition = d.clone();
                                for &l in &ce.condition {
                                    if condition.contains(&l.negated()) {
                                        continue 'effects;
                                    }
                                    condition.push(l);
                                }
                                out.push(ConditionalEffect {
                                    condition,
                                    literals: ce.literals.clone(),
                                });
                            }
                        }
                        out
                    })
                    .collect()
            }
        })
    }
}

fn cross(
    acc: Vec<Vec<ConditionalEffect>>,
    part: Vec<Vec<ConditionalEffect>>,
) -> Result<Vec<Vec<ConditionalEffect>>, TooLarge> {
    if part.len() == 1 {
        let p = &part[0];
        return Ok(acc
            .into_iter()
            .map(|mut o| {
                o.extend(p.iter().cloned());
                o
            })
            .collect());
    }
    if acc.len() * part.len() > MAX_ALTERNATIVES {
        return Err(TooLarge);
    }
    let mut out = Vec::with_capacity(acc.len() * part.len());
    for a in &acc {
        for p in &part {
            let mut o = a.clone();
            o.extend(p.iter().cloned());
            out.push(o);
        }
    }
    Ok(out)
}

/// Merges effects with equal conditions, removes duplicate literals and empty effects.
pub(crate) fn tidy(outcome: Vec<ConditionalEffect>) -> Vec<ConditionalEffect> {
    let mut merged: Vec<ConditionalEffect> = Vec::new();
    for mut ce in outcome {
        ce.condition.sort();
        ce.condition.dedup();
        match merged.iter_mut().find(|m| m.condition == ce.condition) {
            Some(m) => m.literals.extend(ce.literals),
            None => merged.push(ce),
        }
    }
    for m in &mut merged {
        m.literals.sort();
        m.literals.dedup();
    }
    merged.retain(|m| !m.literals.is_empty());
    merged
}
