//! At-most-one groups of fluents: a small invariant synthesis on the ground task.
//!
//! A candidate group is every grounding of one predicate that agrees on all arguments but one
//! (`(vehicle-at ?l)`, `(truck-at t1 ?l)`). It is an invariant when at most one member holds
//! initially and every outcome that adds a member requires another member and deletes it (or
//! requires the member it adds): a *balanced* group in the sense of Fast Downward's invariant
//! synthesis, checked on ground actions instead of lifted schemas. Rules, conditional effects on
//! members and unknown members rule a candidate out.
//!
//! The planner uses the groups only where every reachable state is fully known, so that a state
//! knowing one member true knows every other member false.
//!
//! The atoms come from the task's [`Signature`](epicycle_task::Signature): a task without one
//! (built by hand) has no groups.

use epicycle_task::{Condition, FluentId, Literal, Outcome, Task};
use rustc_hash::FxHashMap;

/// The at-most-one groups found in a task.
#[derive(Clone, Debug, Default)]
pub struct MutexGroups {
    /// The group of each fluent, if it is in one (the first found, when in several).
    group_of: Vec<Option<u32>>,
    /// Number of groups.
    count: usize,
}

impl MutexGroups {
    /// Finds the balanced groups of `task`.
    pub fn new(task: &Task) -> Self {
        // Candidate groups by (predicate, free position, the other arguments), by name so
        // that the groups are numbered in name order. Internal fluents are in none.
        let signature = &task.signature;
        let mut candidates: FxHashMap<(&str, usize, Vec<&str>), Vec<FluentId>> =
            FxHashMap::default();
        for i in 0..task.fluent_count() {
            let id = FluentId(i as u32);
            let Some(atom) = signature.atom(id) else {
                continue;
            };
            let predicate = signature.predicate_name(atom.predicate);
            for free in 0..atom.args.len() {
                let others = atom
                    .args
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != free)
                    .map(|(_, &a)| signature.object_name(a))
                    .collect();
                candidates
                    .entry((predicate, free, others))
                    .or_default()
                    .push(id);
            }
        }
        // What adds each fluent: the (source, outcome) pairs of actions and events, and rules.
        let sources: Vec<(&Condition, &[Outcome])> = task
            .actions
            .iter()
            .map(|a| (&a.precondition, a.outcomes.as_slice()))
            .chain(
                task.events
                    .iter()
                    .map(|e| (&e.precondition, e.outcomes.as_slice())),
            )
            .collect();
        let mut adders: Vec<Vec<(u32, u32)>> = vec![Vec::new(); task.fluent_count()];
        for (si, (_, outs)) in sources.iter().enumerate() {
            for (oi, o) in outs.iter().enumerate() {
                for l in o.effects.iter().flat_map(|e| &e.literals) {
                    if l.positive {
                        adders[l.fluent.index()].push((si as u32, oi as u32));
                    }
                }
            }
        }
        let mut rule_adds = vec![false; task.fluent_count()];
        for l in task.rules.iter().flat_map(|r| &r.literals) {
            if l.positive {
                rule_adds[l.fluent.index()] = true;
            }
        }
        let index = Adders {
            sources,
            adders,
            rule_adds,
        };
        let mut member: Vec<Option<u32>> = vec![None; task.fluent_count()];
        let mut group_of: Vec<Option<u32>> = vec![None; task.fluent_count()];
        let mut count = 0u32;
        let mut keys: Vec<_> = candidates
            .into_iter()
            .filter(|(_, g)| g.len() > 1)
            .collect();
        keys.sort(); // deterministic group numbers
        for (_, fluents) in keys {
            for &f in &fluents {
                member[f.index()] = Some(count);
            }
            if is_balanced(task, &index, &fluents, &member, count) {
                for &f in &fluents {
                    group_of[f.index()].get_or_insert(count);
                }
                count += 1;
            }
            for &f in &fluents {
                member[f.index()] = None;
            }
        }
        MutexGroups {
            group_of,
            count: count as usize,
        }
    }

    /// Returns the group of `fluent`, if any.
    pub fn group(&self, fluent: FluentId) -> Option<u32> {
        self.group_of.get(fluent.index()).copied().flatten()
    }

    /// Returns the number of groups.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Returns whether no group was found.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }
}

/// What adds each fluent, so that a candidate looks only at the outcomes that add a member.
struct Adders<'t> {
    sources: Vec<(&'t Condition, &'t [Outcome])>,
    /// For each fluent, the (source, outcome) pairs with an effect adding it.
    adders: Vec<Vec<(u32, u32)>>,
    /// Whether a causal rule adds the fluent.
    rule_adds: Vec<bool>,
}

/// Whether the candidate `fluents` (marked `g` in `member`) is an at-most-one invariant.
fn is_balanced(
    task: &Task,
    index: &Adders<'_>,
    fluents: &[FluentId],
    member: &[Option<u32>],
    g: u32,
) -> bool {
    let in_group = |l: &Literal| member[l.fluent.index()] == Some(g);
    let initially_true = fluents
        .iter()
        .filter(|&&f| task.initial.knows(Literal::pos(f)))
        .count();
    if initially_true > 1 || fluents.iter().any(|&f| task.initial.is_unknown(f)) {
        return false;
    }
    if fluents.iter().any(|f| index.rule_adds[f.index()]) {
        return false;
    }
    let mut outcomes: Vec<(u32, u32)> = fluents
        .iter()
        .flat_map(|f| index.adders[f.index()].iter().copied())
        .collect();
    outcomes.sort_unstable();
    outcomes.dedup();
    for (si, oi) in outcomes {
        let (pre, outs) = index.sources[si as usize];
        {
            let o = &outs[oi as usize];
            let mut added = None;
            let mut deleted: Vec<FluentId> = Vec::new();
            for e in &o.effects {
                for l in e.literals.iter().filter(|l| in_group(l)) {
                    if !e.condition.is_empty() && l.positive {
                        return false;
                    }
                    if l.positive {
                        if added.is_some_and(|a| a != l.fluent) {
                            return false;
                        }
                        added = Some(l.fluent);
                    } else if e.condition.is_empty() {
                        deleted.push(l.fluent);
                    }
                }
            }
            let Some(added) = added else {
                continue;
            };
            // Every way of applying it must hold a member that it deletes (or the one it adds).
            let balanced = pre.disjuncts.iter().all(|d| {
                d.literals.iter().any(|l| {
                    l.positive && in_group(l) && (l.fluent == added || deleted.contains(&l.fluent))
                })
            });
            if !balanced {
                return false;
            }
        }
    }
    true
}
