//! All-but-one groups: the exploration's shortcut for the operators of a clause.
//!
//! A clause `l1 ∨ … ∨ ln` relaxes to one operator per literal, "all the others known false, so
//! `li` known true", each with the `n − 1` complements of the others as preconditions. Counted
//! one by one, settling a complement updates `n − 1` counters, so a clause costs `n(n − 1)`
//! updates per exploration: on colorballs, where each ball's position is a `oneof` over the
//! grid (45 cells on colorballs-07-4), that is 8 100 of the 9 296 updates of an exploration.
//!
//! A group counts its members instead: settling one adds its cost to the group's sum, and only
//! when all members but one are settled (the operator of the missing one is ready), and when
//! all are (every other operator is), does it credit operators. Those are exactly the moments
//! at which the counters would have reached zero, and an operator's cost is the same capped sum
//! ([`super::add_costs`] is associative), so costs *and* supporters come out unchanged. For the
//! order of firing to be the same as well, a group only replaces a run of consecutive entries
//! of a member's operator list; where its operators are interleaved with others there, the
//! clause stays counted one by one.

use super::relaxation::Operator;
use super::MAX_FINITE;

/// Marks an entry of an operator list (`pre_of`) as a group's member rather than an operator:
/// the rest is an index into [`Groups::entries`].
pub(super) const GROUP_ENTRY: u32 = 1 << 31;

/// No operator for this member (dropped, or not of the group's shape).
const NONE: u32 = u32::MAX;

/// The all-but-one groups of a relaxation, and their counts during an exploration.
#[derive(Default)]
pub(super) struct Groups {
    /// Members of group `g`: `members[start[g]..start[g + 1]]`, with the operator that needs
    /// all members but each one in `op_of` (same positions).
    start: Vec<u32>,
    members: Vec<u32>,
    op_of: Vec<u32>,
    /// The xor of the positions `0..n` of each group's members.
    all_xor: Vec<u32>,
    /// (group, position of the member) of each [`GROUP_ENTRY`].
    entries: Vec<(u32, u32)>,
    // Per exploration: members settled, xor of their positions, sum of their costs.
    settled: Vec<u32>,
    xor: Vec<u32>,
    sum: Vec<u64>,
    /// Operators whose group part became settled in the last [`Groups::settle`], with that
    /// part's cost, in operator order.
    pub(super) ready: Vec<(u32, u32)>,
}

/// The exploration's index of a relaxation with its groups.
pub(super) struct Index {
    /// Preconditions each operator waits for (a group's members count as one).
    pub(super) pre_count: Vec<u32>,
    /// Operators (or [`GROUP_ENTRY`] entries) waiting for each fact, as compressed rows.
    pub(super) pre_of_start: Vec<u32>,
    pub(super) pre_of: Vec<u32>,
    /// How many operators have each fact as a precondition (groups not counted as one).
    pub(super) fanout: Vec<u32>,
    pub(super) groups: Groups,
}

/// The operators with each fact as a precondition, in operator order.
struct Plain {
    start: Vec<u32>,
    ops: Vec<u32>,
}

impl Plain {
    fn list(&self, f: usize) -> &[u32] {
        &self.ops[self.start[f] as usize..self.start[f + 1] as usize]
    }
}

/// Builds the exploration's index of `ops` (preconditions sorted and deduplicated) over
/// `facts`, with those of the candidate groups `members` (see [`super::relaxation`]) that have
/// the shape and the order the shortcut needs.
pub(super) fn index(ops: &[Operator], facts: usize, members: &[Vec<u32>]) -> Index {
    // The operators needing each fact, as compressed rows: built at every learned forbidden
    // pair (FOND), so without a vector per fact.
    let mut start = vec![0u32; facts + 1];
    for op in ops {
        for &p in &op.pre {
            start[p as usize + 1] += 1;
        }
    }
    for f in 0..facts {
        start[f + 1] += start[f];
    }
    let mut plain_ops = vec![0u32; start[facts] as usize];
    let mut fill = start.clone();
    for (o, op) in ops.iter().enumerate() {
        for &p in &op.pre {
            plain_ops[fill[p as usize] as usize] = o as u32;
            fill[p as usize] += 1;
        }
    }
    let plain = Plain {
        start,
        ops: plain_ops,
    };
    let fanout = (0..facts).map(|f| plain.list(f).len() as u32).collect();
    let mut groups = Groups::default();
    // The group and position of each grouped operator's excluded member.
    let mut grouped: Vec<Option<(u32, u32)>> = vec![None; ops.len()];
    let mut by_group: Vec<Vec<(usize, u32)>> = vec![Vec::new(); members.len()];
    for (o, op) in ops.iter().enumerate() {
        if let Some(tagged) = op.group.and_then(|(g, _)| by_group.get_mut(g as usize)) {
            tagged.push((o, op.group.map_or(0, |(_, k)| k)));
        }
    }
    groups.start.push(0);
    for (m, tagged) in members.iter().zip(by_group) {
        let Some(op_of) = shaped(ops, facts, m, &tagged, &plain) else {
            continue;
        };
        let g = groups.start.len() as u32 - 1;
        for (k, &o) in op_of.iter().enumerate() {
            if o != NONE {
                grouped[o as usize] = Some((g, k as u32));
            }
        }
        groups.members.extend(m);
        groups.op_of.extend(op_of);
        groups.start.push(groups.members.len() as u32);
        groups
            .all_xor
            .push((0..m.len() as u32).fold(0, |x, k| x ^ k));
    }
    let n_groups = groups.all_xor.len();
    if n_groups == 0 {
        return Index {
            pre_count: ops.iter().map(|op| op.pre.len() as u32).collect(),
            pre_of_start: plain.start,
            pre_of: plain.ops,
            fanout,
            groups,
        };
    }
    groups.settled = vec![0; n_groups];
    groups.xor = vec![0; n_groups];
    groups.sum = vec![0; n_groups];
    let pre_count = ops
        .iter()
        .enumerate()
        .map(|(o, op)| match grouped[o] {
            Some((g, _)) => (op.pre.len() - (groups.len_of(g) - 1) + 1) as u32,
            None => op.pre.len() as u32,
        })
        .collect();
    let mut pre_of_start = vec![0u32];
    let mut pre_of = Vec::new();
    for f in 0..facts {
        let list = plain.list(f);
        let mut last_group = None;
        for &o in list {
            let member_of = grouped[o as usize]
                .map(|(g, _)| g)
                .and_then(|g| groups.position(g, f as u32).map(|k| (g, k)));
            match member_of {
                // The run's first operator stands for the run (it is consecutive: `shaped`).
                Some((g, k)) if last_group != Some(g) => {
                    last_group = Some(g);
                    pre_of.push(GROUP_ENTRY | groups.entries.len() as u32);
                    groups.entries.push((g, k));
                }
                Some(_) => {}
                None => pre_of.push(o),
            }
        }
        pre_of_start.push(pre_of.len() as u32);
    }
    Index {
        pre_count,
        pre_of_start,
        pre_of,
        fanout,
        groups,
    }
}

/// The operator of each member of candidate group `m` (tagged `(o, k)`), if the group has the
/// shortcut's shape: distinct members, each tagged operator needing all members but its own,
/// at least two of them, in the order of their members, and, in each member's operator list,
/// as one run with no other operator in between (so that they fire in the same order).
fn shaped(
    ops: &[Operator],
    facts: usize,
    m: &[u32],
    tagged: &[(usize, u32)],
    plain: &Plain,
) -> Option<Vec<u32>> {
    let mut sorted = m.to_vec();
    sorted.sort_unstable();
    sorted.dedup();
    if sorted.len() != m.len() || m.iter().any(|&f| f as usize >= facts) {
        return None;
    }
    let mut op_of = vec![NONE; m.len()];
    for &(o, k) in tagged {
        let k = k as usize;
        let pre = &ops[o].pre;
        let has = |f: u32| pre.binary_search(&f).is_ok();
        let fits = k < m.len()
            && op_of[k] == NONE
            && !has(m[k])
            && m.iter().enumerate().all(|(j, &f)| j == k || has(f));
        if fits {
            op_of[k] = o as u32;
        }
    }
    let present: Vec<u32> = op_of.iter().copied().filter(|&o| o != NONE).collect();
    if present.len() < 2 || present.windows(2).any(|w| w[0] >= w[1]) {
        return None;
    }
    for (j, &f) in m.iter().enumerate() {
        let run: Vec<u32> = (0..m.len())
            .filter(|&k| k != j && op_of[k] != NONE)
            .map(|k| op_of[k])
            .collect();
        let list = plain.list(f as usize);
        let at = list.iter().position(|&o| o == run[0])?;
        if list.get(at..at + run.len()) != Some(run.as_slice()) {
            return None;
        }
    }
    Some(op_of)
}

impl Groups {
    fn len_of(&self, g: u32) -> usize {
        (self.start[g as usize + 1] - self.start[g as usize]) as usize
    }

    fn position(&self, g: u32, f: u32) -> Option<u32> {
        let (a, b) = (
            self.start[g as usize] as usize,
            self.start[g as usize + 1] as usize,
        );
        self.members[a..b]
            .iter()
            .position(|&x| x == f)
            .map(|k| k as u32)
    }

    /// Number of groups.
    pub(super) fn count(&self) -> usize {
        self.all_xor.len()
    }

    /// Forgets the counts of the last exploration.
    pub(super) fn reset(&mut self) {
        self.settled.fill(0);
        self.xor.fill(0);
        self.sum.fill(0);
    }

    /// Settles the member of entry `e` at cost `c` (`cost`: the settled facts' costs) and puts
    /// in [`Groups::ready`] the operators whose members are now all settled.
    pub(super) fn settle(&mut self, e: u32, c: u32, cost: &[u32]) {
        self.ready.clear();
        let (g, k) = self.entries[(e & !GROUP_ENTRY) as usize];
        let gi = g as usize;
        let n = self.len_of(g) as u32;
        self.settled[gi] += 1;
        self.xor[gi] ^= k;
        self.sum[gi] += u64::from(c);
        let base = self.start[gi] as usize;
        let capped = |s: u64| s.min(u64::from(MAX_FINITE)) as u32;
        if self.settled[gi] == n - 1 {
            // One member is missing: its operator needs all the others, settled now.
            let missing = (self.all_xor[gi] ^ self.xor[gi]) as usize;
            let o = self.op_of[base + missing];
            if o != NONE {
                self.ready.push((o, capped(self.sum[gi])));
            }
        } else if self.settled[gi] == n {
            // Every operator but the one of this member (ready before) is ready now.
            for j in 0..n as usize {
                let o = self.op_of[base + j];
                if j != k as usize && o != NONE {
                    let own = u64::from(cost[self.members[base + j] as usize]);
                    self.ready.push((o, capped(self.sum[gi] - own)));
                }
            }
        }
    }
}
