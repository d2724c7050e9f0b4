//! The knowledge state: two packed bitsets, known true and known false.
//!
//! [`KnowledgeState`] owns its words; [`Knowledge`] borrows them, from a `KnowledgeState` or
//! from an arena that packs many states into one vector (the search graph does), and holds the
//! read methods. It is a sized `Copy` view rather than an unsized `[u64]` newtype (as `Path` is
//! to `PathBuf`) because casting `&[u64]` to such a type needs `unsafe`, which the workspace
//! forbids.

use crate::ids::{FluentId, Literal, Truth};

/// What the robot knows: for each fluent, known true, known false or unknown.
///
/// Stored as one boxed slice of `2 * words` 64-bit words: the known-true bits, then the
/// known-false bits. A consistent state never has both bits of a fluent set. The read methods
/// are those of its [`view`](KnowledgeState::view).
#[derive(Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct KnowledgeState {
    bits: Box<[u64]>,
}

/// A borrowed knowledge state (see [`KnowledgeState`] for the layout of its words).
///
/// Hashes, compares and orders exactly as the `KnowledgeState` with the same words, so either
/// can look up the other.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Knowledge<'a> {
    bits: &'a [u64],
}

fn debug_literals(k: Knowledge<'_>, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
    let lits: Vec<String> = k
        .literals()
        .map(|l| format!("{}{}", if l.positive { "" } else { "-" }, l.fluent.0))
        .collect();
    write!(f, "{{{}}}", lits.join(" "))
}

impl std::fmt::Debug for KnowledgeState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        debug_literals(self.view(), f)
    }
}

impl std::fmt::Debug for Knowledge<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        debug_literals(*self, f)
    }
}

/// Returns the number of 64-bit words needed for `fluents` bits.
#[inline]
pub fn words_for(fluents: usize) -> usize {
    fluents.div_ceil(64).max(1)
}

impl<'a> From<&'a KnowledgeState> for Knowledge<'a> {
    #[inline]
    fn from(state: &'a KnowledgeState) -> Self {
        state.view()
    }
}

impl<'a> From<&Knowledge<'a>> for Knowledge<'a> {
    #[inline]
    fn from(state: &Knowledge<'a>) -> Self {
        *state
    }
}

impl From<Knowledge<'_>> for KnowledgeState {
    fn from(state: Knowledge<'_>) -> Self {
        state.to_state()
    }
}

impl PartialEq<Knowledge<'_>> for KnowledgeState {
    fn eq(&self, other: &Knowledge<'_>) -> bool {
        *self.bits == *other.bits
    }
}

impl PartialEq<KnowledgeState> for Knowledge<'_> {
    fn eq(&self, other: &KnowledgeState) -> bool {
        *self.bits == *other.bits
    }
}

impl<'a> Knowledge<'a> {
    /// Views `words` (known true, then known false; an even number) as a state.
    #[inline]
    pub fn from_words(words: &'a [u64]) -> Self {
        debug_assert!(words.len().is_multiple_of(2), "a state has two halves");
        Knowledge { bits: words }
    }

    /// Returns an owned copy.
    pub fn to_state(self) -> KnowledgeState {
        KnowledgeState {
            bits: self.bits.into(),
        }
    }

    #[inline]
    fn half(self) -> usize {
        self.bits.len() / 2
    }

    /// Returns what is known of `fluent`.
    #[inline]
    pub fn truth(self, fluent: FluentId) -> Truth {
        let (w, b) = (fluent.index() / 64, fluent.index() % 64);
        if self.bits[w] >> b & 1 == 1 {
            Truth::True
        } else if self.bits[self.half() + w] >> b & 1 == 1 {
            Truth::False
        } else {
            Truth::Unknown
        }
    }

    /// Returns whether `literal` is known to hold.
    #[inline]
    pub fn knows(self, literal: Literal) -> bool {
        let i = literal.fluent.index();
        let off = if literal.positive { 0 } else { self.half() };
        self.bits[off + i / 64] >> (i % 64) & 1 == 1
    }

    /// Returns whether `fluent` is unknown.
    #[inline]
    pub fn is_unknown(self, fluent: FluentId) -> bool {
        self.truth(fluent) == Truth::Unknown
    }

    /// Returns whether everything `self` knows is also known in `other`.
    #[inline]
    pub fn is_entailed_by<'b>(self, other: impl Into<Knowledge<'b>>) -> bool {
        let other = other.into();
        self.bits
            .iter()
            .zip(other.bits.iter())
            .all(|(a, b)| a & !b == 0)
    }

    /// Returns the knowledge common to `self` and `other`.
    #[must_use]
    pub fn meet<'b>(self, other: impl Into<Knowledge<'b>>) -> KnowledgeState {
        let other = other.into();
        let bits = self
            .bits
            .iter()
            .zip(other.bits.iter())
            .map(|(a, b)| a & b)
            .collect();
        KnowledgeState { bits }
    }

    /// Returns whether `self` and `other` contradict each other on some fluent.
    pub fn contradicts<'b>(self, other: impl Into<Knowledge<'b>>) -> bool {
        let other = other.into();
        let h = self.half();
        (0..h)
            .any(|w| self.bits[w] & other.bits[h + w] != 0 || self.bits[h + w] & other.bits[w] != 0)
    }

    /// Iterates over the known literals, by fluent id.
    pub fn literals(self) -> impl Iterator<Item = Literal> + 'a {
        let h = self.half();
        let bits_of = self.bits;
        (0..h).flat_map(move |w| {
            let mut bits = bits_of[w] | bits_of[h + w];
            let positive = bits_of[w];
            std::iter::from_fn(move || {
                if bits == 0 {
                    return None;
                }
                let b = bits.trailing_zeros();
                bits &= bits - 1;
                Some(Literal {
                    fluent: FluentId((w * 64) as u32 + b),
                    positive: positive >> b & 1 == 1,
                })
            })
        })
    }

    /// Returns the number of known literals.
    pub fn known_count(self) -> usize {
        self.bits.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// Returns the raw words (known true, then known false).
    #[inline]
    pub fn words(self) -> &'a [u64] {
        self.bits
    }

    /// Returns the size of the state's bitsets in bytes.
    pub fn byte_size(self) -> usize {
        self.bits.len() * 8
    }
}

impl KnowledgeState {
    /// Returns the state where nothing is known, for a task with `fluents` fluents.
    pub fn unknown(fluents: usize) -> Self {
        Self {
            bits: vec![0; 2 * words_for(fluents)].into_boxed_slice(),
        }
    }

    /// Returns the borrowed view that holds the read methods.
    #[inline]
    pub fn view(&self) -> Knowledge<'_> {
        Knowledge { bits: &self.bits }
    }

    /// Overwrites `self` with `other` (reusing the allocation when the sizes agree).
    pub fn copy_from(&mut self, other: Knowledge<'_>) {
        if self.bits.len() == other.bits.len() {
            self.bits.copy_from_slice(other.bits);
        } else {
            self.bits = other.bits.into();
        }
    }

    #[inline]
    fn half(&self) -> usize {
        self.bits.len() / 2
    }

    /// Returns what is known of `fluent`.
    #[inline]
    pub fn truth(&self, fluent: FluentId) -> Truth {
        self.view().truth(fluent)
    }

    /// Returns whether `literal` is known to hold.
    #[inline]
    pub fn knows(&self, literal: Literal) -> bool {
        self.view().knows(literal)
    }

    /// Returns whether `fluent` is unknown.
    #[inline]
    pub fn is_unknown(&self, fluent: FluentId) -> bool {
        self.view().is_unknown(fluent)
    }

    /// Makes `literal` known, overriding what was known of its fluent.
    #[inline]
    pub fn set(&mut self, literal: Literal) {
        let i = literal.fluent.index();
        let (w, m) = (i / 64, 1u64 << (i % 64));
        let h = self.half();
        if literal.positive {
            self.bits[w] |= m;
            self.bits[h + w] &= !m;
        } else {
            self.bits[h + w] |= m;
            self.bits[w] &= !m;
        }
    }

    /// Makes `fluent` unknown.
    #[inline]
    pub fn forget(&mut self, fluent: FluentId) {
        let i = fluent.index();
        let (w, m) = (i / 64, !(1u64 << (i % 64)));
        let h = self.half();
        self.bits[w] &= m;
        self.bits[h + w] &= m;
    }

    /// Forgets every fluent whose bit is set in `mask` (a slice of `words` words).
    #[inline]
    pub fn forget_mask(&mut self, mask: &[u64]) {
        let h = self.half();
        for (w, m) in mask.iter().enumerate() {
            self.bits[w] &= !m;
            self.bits[h + w] &= !m;
        }
    }

    /// Returns whether everything `self` knows is also known in `other`.
    #[inline]
    pub fn is_entailed_by<'b>(&self, other: impl Into<Knowledge<'b>>) -> bool {
        self.view().is_entailed_by(other)
    }

    /// Returns the knowledge common to `self` and `other`.
    #[must_use]
    pub fn meet<'b>(&self, other: impl Into<Knowledge<'b>>) -> KnowledgeState {
        self.view().meet(other)
    }

    /// Returns whether `self` and `other` contradict each other on some fluent.
    pub fn contradicts<'b>(&self, other: impl Into<Knowledge<'b>>) -> bool {
        self.view().contradicts(other)
    }

    /// Iterates over the known literals, by fluent id.
    pub fn literals(&self) -> impl Iterator<Item = Literal> + '_ {
        self.view().literals()
    }

    /// Returns the number of known literals.
    pub fn known_count(&self) -> usize {
        self.view().known_count()
    }

    /// Returns the raw words (known true, then known false).
    pub fn words(&self) -> &[u64] {
        &self.bits
    }

    /// Returns the raw words to change in place (clause propagation works on whole words).
    /// The caller keeps the state consistent: no fluent with both bits set.
    #[inline]
    pub(crate) fn words_mut(&mut self) -> &mut [u64] {
        &mut self.bits
    }

    /// Returns the size of the state's bitsets in bytes.
    pub fn byte_size(&self) -> usize {
        self.bits.len() * 8
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_overrides_and_forget_clears() {
        let mut s = KnowledgeState::unknown(130);
        let f = FluentId(129);
        assert_eq!(s.truth(f), Truth::Unknown);
        s.set(Literal::pos(f));
        assert_eq!(s.truth(f), Truth::True);
        s.set(Literal::neg(f));
        assert_eq!(s.truth(f), Truth::False);
        assert!(s.knows(Literal::neg(f)));
        s.forget(f);
        assert!(s.is_unknown(f));
    }

    #[test]
    fn a_view_hashes_and_compares_as_its_owner() {
        use std::hash::BuildHasher;
        let mut a = KnowledgeState::unknown(100);
        a.set(Literal::pos(FluentId(70)));
        a.set(Literal::neg(FluentId(3)));
        let words = a.words().to_vec();
        let v = Knowledge::from_words(&words);
        let h = std::collections::hash_map::RandomState::new();
        assert_eq!(h.hash_one(&a), h.hash_one(v));
        assert_eq!(a, v);
        assert_eq!(v, a);
        assert_eq!(v.to_state(), a);
        assert_eq!(
            v.literals().collect::<Vec<_>>(),
            a.literals().collect::<Vec<_>>()
        );
        let mut b = KnowledgeState::unknown(100);
        assert!(b != v);
        b.copy_from(v);
        assert_eq!(b, a);
        b.forget(FluentId(70));
        assert!(b.view().is_entailed_by(v) && !v.is_entailed_by(&b));
    }

    #[test]
    fn entailment_and_meet() {
        let mut a = KnowledgeState::unknown(10);
        let mut b = KnowledgeState::unknown(10);
        a.set(Literal::pos(FluentId(1)));
        b.set(Literal::pos(FluentId(1)));
        b.set(Literal::neg(FluentId(2)));
        assert!(a.is_entailed_by(&b));
        assert!(!b.is_entailed_by(&a));
        assert_eq!(a.meet(&b), a);
        let mut c = KnowledgeState::unknown(10);
        c.set(Literal::pos(FluentId(2)));
        assert!(c.contradicts(&b));
        assert!(!c.contradicts(&a));
    }
}
