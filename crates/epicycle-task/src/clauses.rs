//! Unit propagation of the `:init` clauses over word masks.
//!
//! Closing every successor under the clauses dominated contingent search on domains that state
//! many of them (unknown-blocksworld lists every cycle of `on` as a clause: 2 486 on 7 blocks,
//! each `on` fluent in some 300 of them). Two things make it cheap here, and neither changes
//! the closure (unit propagation to a fixpoint is the same whatever order the clauses are
//! visited in, and fails on the same states):
//!
//! 1. A clause is stored as, per state word it mentions, the masks of its positive and its
//!    negative literals, so counting its true and open literals is a few AND and popcount
//!    operations instead of a bit lookup per literal.
//! 2. Only clauses that can have become unit are visited: a pass after the first visits those
//!    that mention a fluent (or the validity fluent) the previous pass changed, and, given a
//!    base state already closed that the state was made from, the first pass visits those that
//!    mention a fluent where the two differ. Any other clause is as it was when it was last
//!    seen: neither unit nor violated.
//!
//! A clause with a repeated fluent (`(or p p)`, `(or p (not p))`) does not fit the masks'
//! counting and is evaluated literal by literal, as before.

use std::cell::{Cell, RefCell};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::ids::Literal;
use crate::state::KnowledgeState;
use crate::task::{Clause, ClauseKind};

/// The literals of one clause that fall in one state word.
#[derive(Clone, Copy, Debug)]
struct Part {
    word: u32,
    pos: u64,
    neg: u64,
}

/// One compiled clause: its parts are `parts[start..end]`.
#[derive(Clone, Copy, Debug)]
struct Compiled {
    start: u32,
    end: u32,
    exactly_one: bool,
    /// The validity fluent's word and bit mask (`mask == 0`: always valid).
    validity_word: u32,
    validity_mask: u64,
    /// Evaluated literal by literal (a fluent occurs twice).
    by_literal: bool,
}

/// The task's clauses compiled to word masks (derived by `Task::finalize`).
#[derive(Clone, Debug, Default)]
pub(crate) struct ClauseMasks {
    clauses: Vec<Compiled>,
    parts: Vec<Part>,
    /// For each fluent `f`, the clauses that may become unit (or violated) when `f` becomes
    /// known true, `occurs[occurs_start[f]..occurs_start[f + 1]]`, and when it becomes known
    /// false, at `f + 64 * words`; ascending. Known true: every `oneof` that mentions `f`,
    /// every `or` with `(not f)`, every clause whose validity fluent `f` is. Known false:
    /// every `oneof` that mentions `f` and every `or` with `f`. (An `or` a literal of which
    /// becomes true is satisfied, not unit.)
    occurs_start: Vec<u32>,
    occurs: Vec<u32>,
    /// Tells compilations apart (for the cache of the last state found closed); 0 for none.
    id: u64,
    /// The clauses without a validity fluent, one bit each.
    always: Vec<u64>,
    /// Runs of clauses whose validity fluents are consecutive fluents (as `finalize` makes
    /// them), so that which clauses hold in a state is a copy of bits.
    runs: Vec<ValidityRun>,
}

/// Clauses `clause..clause + len` have validity fluents `fluent..fluent + len`.
#[derive(Clone, Copy, Debug)]
struct ValidityRun {
    clause: u32,
    fluent: u32,
    len: u32,
}

/// Adds `bits` (at most one per literal: no fluent repeats in a clause evaluated by masks) to
/// a count that stops at 2, all that unit propagation needs to know.
#[inline]
fn add_saturating(count: u32, bits: u64) -> u32 {
    if bits == 0 {
        count
    } else if bits & (bits - 1) != 0 {
        2
    } else {
        (count + 1).min(2)
    }
}

thread_local! {
    static VISITS: Cell<u64> = const { Cell::new(0) };
    /// States found closed, with the id of the masks they were checked against, in slots by
    /// hash: the search asks for the successors of every step of a state, and its look-ahead
    /// returns to the same few states.
    static CLOSED: RefCell<Vec<(u64, Vec<u64>)>> = const { RefCell::new(Vec::new()) };
}

/// The number of slots of the cache of closed states.
const CLOSED_SLOTS: usize = 256;

/// The slot of a state's words in the cache of closed states.
fn slot(bits: &[u64]) -> usize {
    use std::hash::{BuildHasher, BuildHasherDefault};
    let h = BuildHasherDefault::<rustc_hash::FxHasher>::default().hash_one(bits);
    (h >> 32) as usize % CLOSED_SLOTS
}

static COMPILATIONS: AtomicU64 = AtomicU64::new(1);

/// Returns how many clauses unit propagation has evaluated on this thread so far: the work
/// of closing states under the `:init` clauses, for tests and profiles (a counter that does
/// not depend on the machine's speed).
pub fn clause_visits() -> u64 {
    VISITS.with(Cell::get)
}

pub(crate) fn count_visits(n: u64) {
    VISITS.with(|v| v.set(v.get() + n));
}

/// Puts the counter back (a check's own visits are no work of the closure's).
pub(crate) fn set_clause_visits(n: u64) {
    VISITS.with(|v| v.set(n));
}

impl ClauseMasks {
    /// Compiles `clauses` for states of `words` words per half.
    pub(crate) fn compile(clauses: &[Clause], words: usize) -> Self {
        let mut out = ClauseMasks {
            id: COMPILATIONS.fetch_add(1, Ordering::Relaxed),
            ..ClauseMasks::default()
        };
        let fluents = 64 * words;
        let mut occurs: Vec<Vec<u32>> = vec![Vec::new(); 2 * fluents];
        out.always = vec![0; clauses.len().div_ceil(64)];
        for (ci, c) in clauses.iter().enumerate() {
            match c.validity {
                None => out.always[ci / 64] |= 1 << (ci % 64),
                Some(v) => match out.runs.last_mut() {
                    Some(r) if r.clause + r.len == ci as u32 && r.fluent + r.len == v.0 => {
                        r.len += 1;
                    }
                    _ => out.runs.push(ValidityRun {
                        clause: ci as u32,
                        fluent: v.0,
                        len: 1,
                    }),
                },
            }
            // (list index, clause): true is `f`, false is `fluents + f`.
            let exactly_one = c.kind == ClauseKind::ExactlyOne;
            let mut lists: Vec<usize> = Vec::new();
            for l in &c.literals {
                let f = l.fluent.index();
                if exactly_one {
                    lists.extend([f, fluents + f]);
                } else if l.positive {
                    lists.push(fluents + f);
                } else {
                    lists.push(f);
                }
            }
            lists.extend(c.validity.map(|v| v.index()));
            lists.sort_unstable();
            lists.dedup();
            for k in lists {
                occurs[k].push(ci as u32);
            }
            let start = out.parts.len() as u32;
            let mut by_literal = false;
            let mut lits: Vec<Literal> = c.literals.clone();
            lits.sort_by_key(|l| l.fluent);
            for (k, l) in lits.iter().enumerate() {
                if k > 0 && lits[k - 1].fluent == l.fluent {
                    by_literal = true;
                }
                let (w, bit) = (l.fluent.index() / 64, 1u64 << (l.fluent.index() % 64));
                debug_assert!(w < words, "a clause's fluent outside the state");
                if out.parts.len() == start as usize
                    || out.parts.last().is_some_and(|p| p.word as usize != w)
                {
                    out.parts.push(Part {
                        word: w as u32,
                        pos: 0,
                        neg: 0,
                    });
                }
                let p = out.parts.last_mut().expect("pushed above");
                if l.positive {
                    p.pos |= bit;
                } else {
                    p.neg |= bit;
                }
            }
            let (validity_word, validity_mask) = match c.validity {
                Some(v) => ((v.index() / 64) as u32, 1u64 << (v.index() % 64)),
                None => (0, 0),
            };
            out.clauses.push(Compiled {
                start,
                end: out.parts.len() as u32,
                exactly_one: c.kind == ClauseKind::ExactlyOne,
                validity_word,
                validity_mask,
                by_literal,
            });
        }
        out.occurs_start.push(0);
        for list in occurs {
            out.occurs.extend(list);
            out.occurs_start.push(out.occurs.len() as u32);
        }
        out
    }

    /// Sets `valid` (one bit per clause) to the clauses that hold in a state whose known-true
    /// words are `known_true`: those without a validity fluent and those whose validity
    /// fluent is known true.
    fn valid_clauses(&self, known_true: &[u64], valid: &mut [u64]) {
        valid.copy_from_slice(&self.always);
        for r in &self.runs {
            let mut k = 0;
            while k < r.len {
                let n = (r.len - k).min(64);
                let bits = extract(known_true, (r.fluent + k) as usize, n);
                deposit(valid, (r.clause + k) as usize, bits);
                k += n;
            }
        }
    }

    /// Marks in `candidates` (one bit per clause) every clause that may have become unit by
    /// what `filter` says became known: in the layout of a state, the fluents that became
    /// known true, then those that became known false. Returns false, marking nothing, when
    /// that would cost more than visiting every clause (the lists are longer than that).
    fn mark_candidates(&self, filter: &[u64], candidates: &mut [u64]) -> bool {
        let h = filter.len() / 2;
        let mut occurrences = 0;
        for (w, &word) in filter.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let f = 64 * (w % h) + bits.trailing_zeros() as usize + 64 * h * (w / h);
                bits &= bits - 1;
                occurrences += (self.occurs_start[f + 1] - self.occurs_start[f]) as usize;
            }
        }
        if occurrences >= self.clauses.len() {
            return false;
        }
        candidates.iter_mut().for_each(|w| *w = 0);
        for (w, &word) in filter.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let f = 64 * (w % h) + bits.trailing_zeros() as usize + 64 * h * (w / h);
                bits &= bits - 1;
                let (a, b) = (self.occurs_start[f], self.occurs_start[f + 1]);
                for &c in &self.occurs[a as usize..b as usize] {
                    candidates[c as usize / 64] |= 1 << (c % 64);
                }
            }
        }
        true
    }

    /// Returns the number of compiled clauses.
    pub(crate) fn len(&self) -> usize {
        self.clauses.len()
    }

    /// Returns whether no clause of `state` is unit or violated (`state` is closed under
    /// them), visiting every valid clause once.
    pub(crate) fn is_closed(&self, state: &KnowledgeState, source: &[Clause]) -> bool {
        let bits = state.words();
        let slot = slot(bits);
        let known = CLOSED.with(|c| {
            c.borrow()
                .get(slot)
                .is_some_and(|(id, words)| *id == self.id && words == bits)
        });
        if known {
            return true;
        }
        let h = bits.len() / 2;
        let mut visits = 0;
        let mut closed = true;
        let mut valid = vec![0u64; self.always.len()];
        self.valid_clauses(&bits[..h], &mut valid);
        let mut next = 0;
        while let Some(i) = next_bit(&valid, next) {
            next = i + 1;
            let c = &self.clauses[i];
            visits += 1;
            let (t, open) = if c.by_literal {
                count_literals(state, &source[i])
            } else {
                self.count(c, bits, h)
            };
            if t > 1 && c.exactly_one || t == 0 && open <= 1 || c.exactly_one && t == 1 && open > 0
            {
                closed = false;
                break;
            }
        }
        count_visits(visits);
        if closed {
            CLOSED.with(|c| {
                let mut c = c.borrow_mut();
                if c.is_empty() {
                    c.resize(CLOSED_SLOTS, (0, Vec::new()));
                }
                let (id, words) = &mut c[slot];
                *id = self.id;
                words.clear();
                words.extend_from_slice(bits);
            });
        }
        closed
    }

    /// Returns the true and the open literals of a clause evaluated by masks, each counted up
    /// to 2.
    #[inline]
    fn count(&self, c: &Compiled, bits: &[u64], h: usize) -> (u32, u32) {
        let (mut t, mut open) = (0, 0);
        for p in &self.parts[c.start as usize..c.end as usize] {
            let (tw, fw) = (bits[p.word as usize], bits[h + p.word as usize]);
            let unknown = !(tw | fw);
            t = add_saturating(t, (tw & p.pos) | (fw & p.neg));
            open = add_saturating(open, unknown & (p.pos | p.neg));
        }
        (t, open)
    }

    /// Unit-propagates the clauses on `state` to a fixpoint; returns false on a contradiction
    /// (the state is then of no use). With `seed`, a mask of fluents (one bit per fluent),
    /// the first pass visits only clauses that mention one of them: the caller vouches that
    /// every other valid clause is neither unit nor violated in `state`. Each later pass
    /// visits the clauses that what the pass before set may have made unit.
    pub(crate) fn propagate(
        &self,
        state: &mut KnowledgeState,
        source: &[Clause],
        seed: Option<Vec<u64>>,
    ) -> bool {
        let h = state.words().len() / 2;
        // Anything may have happened to a seed fluent: it counts as become true and false.
        let mut filter = seed.map(|s| [s.as_slice(), s.as_slice()].concat());
        let mut delta = vec![0u64; 2 * h];
        let mut candidates = vec![0u64; self.always.len()];
        let mut valid = vec![0u64; self.always.len()];
        let mut visits = 0u64;
        let result = loop {
            let mut changed = false;
            let mut failed = false;
            // The clauses to visit: the valid ones (of those the filter's fluents occur in).
            self.valid_clauses(&state.words()[..h], &mut valid);
            let marked = filter
                .as_deref()
                .is_some_and(|f| self.mark_candidates(f, &mut candidates));
            if marked {
                candidates.iter_mut().zip(&valid).for_each(|(c, v)| *c &= v);
            } else {
                candidates.copy_from_slice(&valid);
            }
            let mut next = 0usize;
            while let Some(i) = next_bit(&candidates, next) {
                next = i + 1;
                let c = &self.clauses[i];
                let bits = state.words();
                if c.validity_mask != 0 && bits[c.validity_word as usize] & c.validity_mask == 0 {
                    continue;
                }
                visits += 1;
                let step = if c.by_literal {
                    unit_by_literal(state, &source[i], &mut delta)
                } else {
                    self.unit_by_masks(c, state, &mut delta)
                };
                match step {
                    Unit::Conflict => {
                        failed = true;
                        break;
                    }
                    Unit::Set => changed = true,
                    Unit::Nothing => {}
                }
            }
            if failed {
                break false;
            }
            if !changed {
                break true;
            }
            // The next pass needs only the clauses of what this one set.
            match filter.as_mut() {
                Some(f) => f.copy_from_slice(&delta),
                None => filter = Some(delta.clone()),
            }
            delta.iter_mut().for_each(|w| *w = 0);
        };
        count_visits(visits);
        result
    }

    /// Applies one clause evaluated by masks, recording in `delta` (laid out as a state) the
    /// literals it sets.
    #[inline]
    fn unit_by_masks(&self, c: &Compiled, state: &mut KnowledgeState, delta: &mut [u64]) -> Unit {
        let bits = state.words_mut();
        let h = bits.len() / 2;
        let (t, open) = self.count(c, bits, h);
        let parts = &self.parts[c.start as usize..c.end as usize];
        if c.exactly_one {
            if t > 1 || t == 0 && open == 0 {
                return Unit::Conflict;
            }
            if t == 1 && open > 0 {
                // The one true literal excludes the open ones.
                for p in parts {
                    let w = p.word as usize;
                    let unknown = !(bits[w] | bits[h + w]);
                    bits[h + w] |= p.pos & unknown;
                    bits[w] |= p.neg & unknown;
                    delta[h + w] |= p.pos & unknown;
                    delta[w] |= p.neg & unknown;
                }
                return Unit::Set;
            }
        } else if t == 0 && open == 0 {
            return Unit::Conflict;
        }
        if t == 0 && open == 1 {
            // The only literal left must hold.
            for p in parts {
                let w = p.word as usize;
                let unknown = !(bits[w] | bits[h + w]);
                bits[w] |= p.pos & unknown;
                bits[h + w] |= p.neg & unknown;
                delta[w] |= p.pos & unknown;
                delta[h + w] |= p.neg & unknown;
            }
            return Unit::Set;
        }
        Unit::Nothing
    }
}

/// The `n` (1 to 64) bits of `words` from bit `at`.
#[inline]
fn extract(words: &[u64], at: usize, n: u32) -> u64 {
    let (w, o) = (at / 64, at % 64);
    let mut v = words[w] >> o;
    if o > 0 && w + 1 < words.len() {
        v |= words[w + 1] << (64 - o);
    }
    if n < 64 {
        v &= (1u64 << n) - 1;
    }
    v
}

/// ORs `v` into `words` from bit `at` (the bits past the end are dropped: there are none).
#[inline]
fn deposit(words: &mut [u64], at: usize, v: u64) {
    let (w, o) = (at / 64, at % 64);
    words[w] |= v << o;
    if o > 0 && w + 1 < words.len() {
        words[w + 1] |= v >> (64 - o);
    }
}

/// The first set bit of `bits` at or after `from`.
#[inline]
fn next_bit(bits: &[u64], from: usize) -> Option<usize> {
    let mut w = from / 64;
    let mut word = bits.get(w)? & (!0u64 << (from % 64));
    loop {
        if word != 0 {
            return Some(64 * w + word.trailing_zeros() as usize);
        }
        w += 1;
        word = *bits.get(w)?;
    }
}

/// What applying one clause did.
enum Unit {
    Nothing,
    Set,
    Conflict,
}

/// The true and open literals of `c`, literal by literal.
fn count_literals(state: &KnowledgeState, c: &Clause) -> (u32, u32) {
    let (mut t, mut open) = (0, 0);
    for &l in &c.literals {
        if state.knows(l) {
            t += 1;
        } else if !state.knows(l.negated()) {
            open += 1;
        }
    }
    (t, open)
}

/// Applies one clause literal by literal (the rule of the full passes in `closure.rs`), recording in
/// `delta` (laid out as a state) the literals it sets.
fn unit_by_literal(state: &mut KnowledgeState, c: &Clause, delta: &mut [u64]) -> Unit {
    let (t, open) = count_literals(state, c);
    let h = delta.len() / 2;
    let mut set = |state: &mut KnowledgeState, l: Literal| {
        if !state.knows(l) {
            state.set(l);
            let off = if l.positive { 0 } else { h };
            delta[off + l.fluent.index() / 64] |= 1 << (l.fluent.index() % 64);
        }
    };
    match c.kind {
        ClauseKind::ExactlyOne if t > 1 || t == 0 && open == 0 => Unit::Conflict,
        ClauseKind::ExactlyOne if t == 1 && open > 0 => {
            for &l in &c.literals {
                if !state.knows(l) {
                    set(state, l.negated());
                }
            }
            Unit::Set
        }
        ClauseKind::AtLeastOne if t == 0 && open == 0 => Unit::Conflict,
        _ if t == 0 && open == 1 => {
            let l = c
                .literals
                .iter()
                .copied()
                .find(|&l| !state.knows(l) && !state.knows(l.negated()))
                .expect("one open literal");
            set(state, l);
            Unit::Set
        }
        _ => Unit::Nothing,
    }
}
