//! The knowledge state: two packed bitsets, known true and known false.

use crate::ids::{FluentId, Literal, Truth};

/// What the robot knows: for each fluent, known true, known false or unknown.
///
/// Stored as one boxed slice of `2 * words` 64-bit words: the known-true bits, then the
/// known-false bits. A consistent state never has both bits of a fluent set.
#[derive(Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct KnowledgeState {
    bits: Box<[u64]>,
}

impl std::fmt::Debug for KnowledgeState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let lits: Vec<String> = self
            .literals()
            .map(|l| format!("{}{}", if l.positive { "" } else { "-" }, l.fluent.0))
            .collect();
        write!(f, "{{{}}}", lits.join(" "))
    }
}

/// Returns the number of 64-bit words needed for `fluents` bits.
#[inline]
pub fn words_for(fluents: usize) -> usize {
    fluents.div_ceil(64).max(1)
}

impl KnowledgeState {
    /// Returns the state where nothing is known, for a task with `fluents` fluents.
    pub fn unknown(fluents: usize) -> Self {
        Self {
            bits: vec![0; 2 * words_for(fluents)].into_boxed_slice(),
        }
    }

    #[inline]
    fn half(&self) -> usize {
        self.bits.len() / 2
    }

    /// Returns what is known of `fluent`.
    #[inline]
    pub fn truth(&self, fluent: FluentId) -> Truth {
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
    pub fn knows(&self, literal: Literal) -> bool {
        let i = literal.fluent.index();
        let off = if literal.positive { 0 } else { self.half() };
        self.bits[off + i / 64] >> (i % 64) & 1 == 1
    }

    /// Returns whether `fluent` is unknown.
    #[inline]
    pub fn is_unknown(&self, fluent: FluentId) -> bool {
        self.truth(fluent) == Truth::Unknown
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
    pub fn is_entailed_by(&self, other: &KnowledgeState) -> bool {
        self.bits
            .iter()
            .zip(other.bits.iter())
            .all(|(a, b)| a & !b == 0)
    }

    /// Returns the knowledge common to `self` and `other`.
    #[must_use]
    pub fn meet(&self, other: &KnowledgeState) -> KnowledgeState {
        let bits = self
            .bits
            .iter()
            .zip(other.bits.iter())
            .map(|(a, b)| a & b)
            .collect();
        KnowledgeState { bits }
    }

    /// Returns whether `self` and `other` contradict each other on some fluent.
    pub fn contradicts(&self, other: &KnowledgeState) -> bool {
        let h = self.half();
        (0..h)
            .any(|w| self.bits[w] & other.bits[h + w] != 0 || self.bits[h + w] & other.bits[w] != 0)
    }

    /// Iterates over the known literals, by fluent id.
    pub fn literals(&self) -> impl Iterator<Item = Literal> + '_ {
        let h = self.half();
        (0..h).flat_map(move |w| {
            let mut bits = self.bits[w] | self.bits[h + w];
            let positive = self.bits[w];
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
    pub fn known_count(&self) -> usize {
        self.bits.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// Returns the raw words (known true, then known false).
    pub fn words(&self) -> &[u64] {
        &self.bits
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
