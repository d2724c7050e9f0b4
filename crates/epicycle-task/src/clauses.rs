//! Unit propagation of the `:init` clauses over word masks.
//!
//! Closing every successor under the clauses dominated contingent search on domains that state
//! many of them (unknown-blocksworld lists every cycle of `on` as a clause: 2 486 on 7 blocks,
//! each `on` fluent in some 330 of them). Three things make it cheap here, and none changes
//! the closure (unit propagation to a fixpoint is the same whatever order the clauses are
//! visited in, and fails on the same states):
//!
//! 1. A clause is stored as, per state word it mentions, the masks of its positive and its
//!    negative literals, so counting its true and open literals is a few AND and popcount
//!    operations instead of a bit lookup per literal.
//! 2. Only clauses that can have become unit are visited: a literal that becomes known queues
//!    the clauses it may have made unit (or violated), and, given a base state already closed
//!    that the state was made from, the fluents where the two differ are queued first. Any
//!    other clause is as it was when it was last seen: neither unit nor violated.
//! 3. The lists of those clauses hold, for a clause whose literals fit one state word, its
//!    masks and its validity bit themselves, so that a visit reads the list in order and the
//!    state's words, not the clause (on ubw most visits find the clause invalid, since a move
//!    broke it, or satisfied, and end there).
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
    /// Evaluated literal by literal (a fluent occurs twice).
    by_literal: bool,
}

/// A clause as a visit reads it: its masks when its literals fit one state word
/// (`word != WIDE`); a wide clause is evaluated through `ClauseMasks::clauses`.
#[derive(Clone, Copy, Debug)]
struct Entry {
    pos: u64,
    neg: u64,
    clause: u32,
    word: u32,
    exactly_one: bool,
}

/// The validity fluent of a clause that has none.
const ALWAYS: u32 = u32::MAX;

/// Whether a clause with validity fluent `v` holds in a state whose words are `bits`.
#[inline(always)]
fn holds(v: u32, bits: &[u64]) -> bool {
    v == ALWAYS || bits[v as usize / 64] >> (v % 64) & 1 != 0
}

/// `Entry::word` of a clause evaluated through its parts (several words, or a fluent twice).
const WIDE: u32 = u32::MAX;

/// The task's clauses compiled to word masks (derived by `Task::finalize`).
#[derive(Clone, Debug, Default)]
pub(crate) struct ClauseMasks {
    clauses: Vec<Compiled>,
    parts: Vec<Part>,
    /// One entry per clause, in order (full passes and `is_closed`), and its validity fluent
    /// (`ALWAYS`: none).
    entries: Vec<Entry>,
    validity: Vec<u32>,
    /// For each fluent `f`, the clauses that may become unit (or violated) when `f` becomes
    /// known true, `occurs[occurs_start[f]..occurs_start[f + 1]]`, and when it becomes known
    /// false, at `f + 64 * words`; ascending. Known true: every `oneof` that mentions `f`,
    /// every `or` with `(not f)`, every clause whose validity fluent `f` is. Known false:
    /// every `oneof` that mentions `f` and every `or` with `f`. (An `or` a literal of which
    /// becomes true is satisfied, not unit.)
    /// The validity fluents of `occurs` apart: a visit to a clause a move broke (most of them
    /// on ubw) reads four bytes of the list.
    occurs_start: Vec<u32>,
    occurs: Vec<Entry>,
    occurs_validity: Vec<u32>,
    /// Tells compilations apart (for the cache of the last state found closed); 0 for none.
    id: u64,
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

/// The work of one propagation: the lists to visit (`f`: became known true, `fluents + f`:
/// known false), the clauses evaluated, and a state-shaped scratch for wide clauses.
struct Work {
    queue: Vec<u32>,
    visits: u64,
    delta: Vec<u64>,
}

impl Work {
    /// Queues the lists of the literals set in `bits`, known true (`negative == false`) or
    /// false, of state word `w`.
    #[inline]
    fn push_word(&mut self, w: usize, mut bits: u64, negative: bool, fluents: usize) {
        while bits != 0 {
            let f = 64 * w + bits.trailing_zeros() as usize;
            bits &= bits - 1;
            self.queue
                .push((f + if negative { fluents } else { 0 }) as u32);
        }
    }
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
        for (ci, c) in clauses.iter().enumerate() {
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
            let end = out.parts.len() as u32;
            let narrow = !by_literal && end == start + 1;
            let part = out.parts.get(start as usize).copied();
            out.validity.push(c.validity.map_or(ALWAYS, |v| v.0));
            out.entries.push(Entry {
                pos: part.filter(|_| narrow).map_or(0, |p| p.pos),
                neg: part.filter(|_| narrow).map_or(0, |p| p.neg),
                clause: ci as u32,
                word: part.filter(|_| narrow).map_or(WIDE, |p| p.word),
                exactly_one,
            });
            out.clauses.push(Compiled {
                start,
                end,
                exactly_one,
                by_literal,
            });
        }
        out.occurs_start.push(0);
        for list in occurs {
            out.occurs
                .extend(list.iter().map(|&c| out.entries[c as usize]));
            out.occurs_validity
                .extend(list.iter().map(|&c| out.validity[c as usize]));
            out.occurs_start.push(out.occurs.len() as u32);
        }
        out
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
        for (e, &v) in self.entries.iter().zip(&self.validity) {
            if !holds(v, bits) {
                continue;
            }
            visits += 1;
            let (t, open) = if e.word != WIDE {
                let (tw, fw) = (bits[e.word as usize], bits[h + e.word as usize]);
                let t = add_saturating(0, (tw & e.pos) | (fw & e.neg));
                (t, add_saturating(0, !(tw | fw) & (e.pos | e.neg)))
            } else if self.clauses[e.clause as usize].by_literal {
                count_literals(state, &source[e.clause as usize])
            } else {
                self.count(&self.clauses[e.clause as usize], bits, h)
            };
            if t > 1 && e.exactly_one || t == 0 && open <= 1 || e.exactly_one && t == 1 && open > 0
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
    /// only clauses that mention one of them are visited first: the caller vouches that every
    /// other valid clause is neither unit nor violated in `state`. Every literal set then
    /// queues the clauses it may have made unit.
    pub(crate) fn propagate(
        &self,
        state: &mut KnowledgeState,
        source: &[Clause],
        seed: Option<Vec<u64>>,
    ) -> bool {
        let h = state.words().len() / 2;
        let fluents = 64 * h;
        let mut work = Work {
            queue: Vec::new(),
            visits: 0,
            delta: Vec::new(),
        };
        // Anything may have happened to a seed fluent: it counts as become true and false.
        // When its lists are longer than the clause set, one pass over every clause is less.
        let seeded = seed.is_some_and(|s| {
            let mut occurrences = 0;
            for (w, &word) in s.iter().enumerate() {
                work.push_word(w, word, false, fluents);
                work.push_word(w, word, true, fluents);
            }
            for &k in &work.queue {
                occurrences +=
                    (self.occurs_start[k as usize + 1] - self.occurs_start[k as usize]) as usize;
            }
            occurrences < self.clauses.len() || {
                work.queue.clear();
                false
            }
        });
        let ok = (seeded
            || self.entries.iter().zip(&self.validity).all(|(e, &v)| {
                !holds(v, state.words()) || self.visit(e, state, source, &mut work)
            }))
            && self.drain(state, source, &mut work);
        count_visits(work.visits);
        ok
    }

    /// Visits the lists queued in `work` until none is left; false on a contradiction.
    fn drain(&self, state: &mut KnowledgeState, source: &[Clause], work: &mut Work) -> bool {
        while let Some(k) = work.queue.pop() {
            let (a, b) = (
                self.occurs_start[k as usize],
                self.occurs_start[k as usize + 1],
            );
            let (a, b) = (a as usize, b as usize);
            for (e, &v) in self.occurs[a..b].iter().zip(&self.occurs_validity[a..b]) {
                if holds(v, state.words()) && !self.visit(e, state, source, work) {
                    return false;
                }
            }
        }
        true
    }

    /// Applies one valid clause, queueing the lists of the literals it sets; false on a
    /// contradiction.
    #[inline(always)]
    fn visit(
        &self,
        e: &Entry,
        state: &mut KnowledgeState,
        source: &[Clause],
        work: &mut Work,
    ) -> bool {
        work.visits += 1;
        if e.word == WIDE {
            return self.visit_wide(e.clause as usize, state, source, work);
        }
        let bits = state.words_mut();
        let h = bits.len() / 2;
        let w = e.word as usize;
        let (tw, fw) = (bits[w], bits[h + w]);
        let t = (tw & e.pos) | (fw & e.neg);
        let unknown = !(tw | fw) & (e.pos | e.neg);
        let (set_true, set_false) = if e.exactly_one {
            if t & t.wrapping_sub(1) != 0 || t == 0 && unknown == 0 {
                return false;
            }
            if t != 0 && unknown != 0 {
                // The one true literal excludes the open ones.
                (e.neg & unknown, e.pos & unknown)
            } else if t == 0 && unknown & (unknown - 1) == 0 {
                (e.pos & unknown, e.neg & unknown)
            } else {
                return true;
            }
        } else if t != 0 {
            return true;
        } else if unknown == 0 {
            return false;
        } else if unknown & (unknown - 1) == 0 {
            // The only literal left must hold.
            (e.pos & unknown, e.neg & unknown)
        } else {
            return true;
        };
        bits[w] |= set_true;
        bits[h + w] |= set_false;
        work.push_word(w, set_true, false, 64 * h);
        work.push_word(w, set_false, true, 64 * h);
        true
    }

    /// Applies a clause of several words or with a repeated fluent; false on a contradiction.
    #[inline(never)]
    fn visit_wide(
        &self,
        i: usize,
        state: &mut KnowledgeState,
        source: &[Clause],
        work: &mut Work,
    ) -> bool {
        let c = &self.clauses[i];
        let h = state.words().len() / 2;
        if work.delta.is_empty() {
            work.delta = vec![0; 2 * h];
        }
        let mut delta = std::mem::take(&mut work.delta);
        let step = if c.by_literal {
            unit_by_literal(state, &source[i], &mut delta)
        } else {
            self.unit_by_masks(c, state, &mut delta)
        };
        for w in 0..h {
            work.push_word(w, delta[w], false, 64 * h);
            work.push_word(w, delta[h + w], true, 64 * h);
        }
        delta.iter_mut().for_each(|w| *w = 0);
        work.delta = delta;
        !matches!(step, Unit::Conflict)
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
