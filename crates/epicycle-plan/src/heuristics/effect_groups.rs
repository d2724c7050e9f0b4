//! Effect groups: the exploration's shortcut for the other half of an exactly-one clause.
//!
//! An exactly-one clause over `l1 … ln` also relaxes to "`li` known true, so every other known
//! false": one operator per literal, each with the `n − 1` complements of the others as
//! effects (a group's members, see `groups.rs`, but one). Firing one checks all `n − 1`
//! effects; on colorballs-07-4, with 45 cells per ball, that was most of the effect checks of
//! an exploration. Once such an operator fired at cost `c*`, every member but its own costs at
//! most `c*`, so a later one firing at `c ≥ c*` can only improve that one member: it checks
//! only that one. The pushes, their order and the supporters are exactly those of checking all
//! (an improvement is strict).

use super::hadd::AdditiveHeuristic;
use super::relaxation::Operator;
use super::{add_costs, INFINITE};

/// Not in an effect group.
const NONE: u32 = u32::MAX;

/// The effect groups of a relaxation, and the cheapest firing of each in an exploration.
#[derive(Default)]
pub(super) struct EffectGroups {
    /// Each operator's (group, position of the member it does not make true), or [`NONE`].
    of_op: Vec<(u32, u32)>,
    /// Members of group `g`: `members[start[g]..start[g + 1]]`.
    start: Vec<u32>,
    members: Vec<u32>,
    // Per exploration: the cost and position of the cheapest operator fired so far.
    best_cost: Vec<u32>,
    best_pos: Vec<u32>,
}

/// What a firing operator must check.
enum Check {
    /// Every effect (not in an effect group, or the cheapest of its group so far).
    All,
    /// Only this fact.
    Only(u32),
    /// Nothing.
    Nothing,
}

impl EffectGroups {
    /// The effect groups among `ops` (effects as built) for the candidate groups `members`:
    /// each tagged operator whose effects are its group's members but its own, exactly once.
    pub(super) fn new(ops: &[Operator], members: &[Vec<u32>]) -> Self {
        let mut g = EffectGroups {
            of_op: vec![(NONE, 0); ops.len()],
            start: vec![0],
            ..Default::default()
        };
        let mut slot: Vec<u32> = vec![NONE; members.len()];
        for (o, op) in ops.iter().enumerate() {
            let Some((gi, k)) = op.eff_group else {
                continue;
            };
            let Some(m) = members.get(gi as usize) else {
                continue;
            };
            let k = k as usize;
            let mut want: Vec<u32> = m
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != k)
                .map(|(_, &f)| f)
                .collect();
            want.sort_unstable();
            let mut eff = op.eff.clone();
            eff.sort_unstable();
            let mut all = m.clone();
            all.sort_unstable();
            let distinct = all.windows(2).all(|w| w[0] < w[1]);
            if k >= m.len() || !distinct || eff != want {
                continue;
            }
            if slot[gi as usize] == NONE {
                slot[gi as usize] = g.start.len() as u32 - 1;
                g.members.extend(m);
                g.start.push(g.members.len() as u32);
            }
            g.of_op[o] = (slot[gi as usize], k as u32);
        }
        let n = g.start.len() - 1;
        g.best_cost = vec![INFINITE; n];
        g.best_pos = vec![0; n];
        g
    }

    /// Forgets the firings of the last exploration.
    pub(super) fn reset(&mut self) {
        self.best_cost.fill(INFINITE);
    }

    fn check(&mut self, op: usize, c: u32) -> Check {
        let (g, k) = self.of_op[op];
        if g == NONE {
            return Check::All;
        }
        let g = g as usize;
        if c < self.best_cost[g] {
            self.best_cost[g] = c;
            self.best_pos[g] = k;
            return Check::All;
        }
        let a = self.best_pos[g];
        if a == k {
            Check::Nothing
        } else {
            Check::Only(self.members[self.start[g] as usize + a as usize])
        }
    }
}

impl AdditiveHeuristic {
    /// Fires operator `op` at cost `c`: its effects cheaper through it get it as supporter and
    /// are queued.
    pub(super) fn fire(&mut self, op: usize, c: u32) {
        // Without effect groups (every FOND task), not even their per-operator tag is read.
        let check = if self.effect_groups.members.is_empty() {
            Check::All
        } else {
            self.effect_groups.check(op, c)
        };
        let (a, b) = match check {
            Check::All => (self.eff_start[op] as usize, self.eff_start[op + 1] as usize),
            Check::Only(e) => {
                self.work.effect_checks += 1;
                self.improve(op, e as usize, c);
                return;
            }
            Check::Nothing => return,
        };
        self.work.effect_checks += (b - a) as u64;
        for k in a..b {
            self.improve(op, self.eff[k] as usize, c);
        }
    }

    #[inline]
    fn improve(&mut self, op: usize, e: usize, c: u32) {
        if c < self.cost[e] {
            self.cost[e] = c;
            self.supporter[e] = op as u32;
            self.queue.push(c, e as u32);
        }
    }

    /// Settles a group's member at cost `c` and credits the operators it made ready with
    /// their group part, as their counters would have been.
    pub(super) fn settle_group(&mut self, e: u32, c: u32) {
        self.groups.settle(e, c, &self.cost);
        self.work.counter_updates += self.groups.ready.len() as u64;
        for i in 0..self.groups.ready.len() {
            let (op, part) = self.groups.ready[i];
            let op = op as usize;
            self.op_cost[op] = add_costs(self.op_cost[op], part);
            self.unsat[op] -= 1;
            if self.unsat[op] == 0 {
                self.fire(op, self.op_cost[op]);
            }
        }
    }
}
