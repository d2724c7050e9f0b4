//! Closing a state under the `:init` clauses: the task's entry points, and the plain
//! definition (full passes, literal by literal) that the word masks of `clauses.rs` are
//! checked against.

use crate::clauses::{clause_visits, count_visits, set_clause_visits};
use crate::ids::Literal;
use crate::state::KnowledgeState;
use crate::task::{Clause, ClauseKind};

/// Unit-propagates `clauses` on `state` to a fixpoint by full passes, literal by literal.
/// Returns false on a contradiction. The plain definition of the closure: the initial state
/// uses it (with the clauses that only hold initially), and debug builds check
/// `ClauseMasks::propagate` (clauses.rs) against it.
pub(crate) fn propagate_reference(state: &mut KnowledgeState, clauses: &[Clause]) -> bool {
    let mut visits = 0u64;
    let result = loop {
        let mut changed = false;
        let mut failed = false;
        for c in clauses {
            if let Some(v) = c.validity {
                if !state.knows(Literal::pos(v)) {
                    continue;
                }
            }
            visits += 1;
            let mut true_count = 0;
            let mut open: Option<Literal> = None;
            let mut open_count = 0;
            for &l in &c.literals {
                if state.knows(l) {
                    true_count += 1;
                } else if !state.knows(l.negated()) {
                    open_count += 1;
                    open = Some(l);
                }
            }
            match c.kind {
                ClauseKind::ExactlyOne => {
                    if true_count > 1 || (true_count == 0 && open_count == 0) {
                        failed = true;
                        break;
                    }
                    if true_count == 1 && open_count > 0 {
                        for &l in &c.literals {
                            if !state.knows(l) {
                                state.set(l.negated());
                            }
                        }
                        changed = true;
                    } else if true_count == 0 && open_count == 1 {
                        state.set(open.expect("one open literal"));
                        changed = true;
                    }
                }
                ClauseKind::AtLeastOne => {
                    if true_count == 0 && open_count == 0 {
                        failed = true;
                        break;
                    }
                    if true_count == 0 && open_count == 1 {
                        state.set(open.expect("one open literal"));
                        changed = true;
                    }
                }
            }
        }
        if failed {
            break false;
        }
        if !changed {
            break true;
        }
    };
    count_visits(visits);
    result
}

impl crate::task::Task {
    /// Returns `state` closed under the causal rules and the `:init` clauses, as every
    /// successor is, or `None` when it contradicts them.
    pub fn closure(&self, state: &KnowledgeState) -> Option<KnowledgeState> {
        let mut s = state.clone();
        self.close(&mut s, None).then_some(s)
    }

    /// Whether the compiled masks are those of `self.clauses` (a task whose clauses were
    /// changed after `finalize` falls back to the literal-by-literal passes).
    fn masks_current(&self) -> bool {
        self.clause_masks.len() == self.clauses.len()
    }

    /// Returns whether `state` is closed under the clauses (no valid clause unit or violated).
    pub(crate) fn clauses_closed(&self, state: &KnowledgeState) -> bool {
        !self.clauses.is_empty()
            && self.masks_current()
            && self.clause_masks.is_closed(state, &self.clauses)
    }

    /// Unit-propagates the clauses on `state` to a fixpoint (false on a contradiction); with
    /// `seed`, starting from those fluents (see `ClauseMasks::propagate` (clauses.rs)). Debug builds
    /// check the result against [`propagate_reference`].
    pub(crate) fn propagate_clauses(
        &self,
        state: &mut KnowledgeState,
        seed: Option<Vec<u64>>,
    ) -> bool {
        if !self.masks_current() {
            return propagate_reference(state, &self.clauses);
        }
        let before = cfg!(debug_assertions).then(|| state.clone());
        let ok = self.clause_masks.propagate(state, &self.clauses, seed);
        if let Some(mut expected) = before {
            // Not counted: the check is no work of the closure's.
            let visits = clause_visits();
            let expected_ok = propagate_reference(&mut expected, &self.clauses);
            set_clause_visits(visits);
            assert_eq!(
                ok, expected_ok,
                "clause propagation disagrees with the full passes"
            );
            if ok {
                assert_eq!(
                    *state, expected,
                    "clause propagation disagrees with the full passes"
                );
            }
        }
        ok
    }
}
