//! Drawing initial worlds from the initial belief: full assignments that keep what the task
//! knows initially, satisfy every `:init` constraint (`oneof`, `or`, `invariant`, multi-valued
//! variables) and are closed under the causal rules. A world outside the belief is one the plan
//! was never meant for; running it would report a correct plan as failing.

use crate::rng::SplitMix64;
use epicycle_task::{FluentId, InitialConstraint, Literal, Task, Truth};
use serde::Serialize;

/// Enumerate the initial worlds exactly when at most this many fluents are unknown.
pub const EXACT_UNKNOWN_LIMIT: usize = 16;

/// Proposals tried per world when sampling by rejection.
pub const REJECTION_TRIES: u32 = 10_000;

/// How the initial worlds of a run were drawn.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "method")]
pub enum Sampling {
    /// Every world of the belief was enumerated; episodes draw uniformly among them.
    Exact {
        /// Worlds in the belief.
        worlds: usize,
    },
    /// Proposals (one alternative of each `oneof` at random, a fair coin for the other unknown
    /// fluents) are drawn until one satisfies every constraint: each world of the belief can
    /// be drawn, not all equally often.
    Rejection {
        /// Unknown fluents.
        unknown: usize,
        /// The bound on proposals per world.
        tries_per_world: u32,
    },
}

impl std::fmt::Display for Sampling {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Sampling::Exact { worlds } => {
                write!(
                    f,
                    "exact: uniform over the {worlds} world(s) of the initial belief"
                )
            }
            Sampling::Rejection {
                unknown,
                tries_per_world,
            } => write!(
                f,
                "rejection: {unknown} unknown fluents, at most {tries_per_world} proposals per \
                 world (every world drawn is in the initial belief; not uniform)"
            ),
        }
    }
}

/// Why no initial world could be drawn.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SampleError {
    /// The constraints admit no world at all.
    #[error("the initial belief is empty: no assignment satisfies the `:init` constraints")]
    Empty,
    /// Rejection sampling found no world within its bound.
    #[error(
        "no initial world satisfying the `:init` constraints was found in {tries} proposals \
         ({unknown} unknown fluents): the belief is too tight to sample by rejection"
    )]
    TooTight {
        /// Proposals tried.
        tries: u32,
        /// Unknown fluents.
        unknown: usize,
    },
}

/// Draws initial worlds of one task (built once per run).
#[derive(Clone, Debug)]
pub struct InitialWorlds<'t> {
    task: &'t Task,
    unknown: Vec<FluentId>,
    /// The belief, when it was enumerated.
    worlds: Option<Vec<Vec<bool>>>,
}

impl<'t> InitialWorlds<'t> {
    /// Prepares to draw the initial worlds of `task`: enumerates them when at most
    /// [`EXACT_UNKNOWN_LIMIT`] fluents are unknown.
    pub fn new(task: &'t Task) -> Result<Self, SampleError> {
        let unknown: Vec<FluentId> = (0..task.fluent_count())
            .map(|i| FluentId(i as u32))
            .filter(|&f| task.initial.truth(f) == Truth::Unknown)
            .collect();
        let mut me = Self {
            task,
            unknown,
            worlds: None,
        };
        if me.unknown.len() <= EXACT_UNKNOWN_LIMIT {
            let mut worlds = Vec::new();
            let mut seen = std::collections::HashSet::new();
            for bits in 0..1u64 << me.unknown.len() {
                let mut w = me.base();
                for (k, f) in me.unknown.iter().enumerate() {
                    w[f.index()] = bits >> k & 1 == 1;
                }
                if let Some(w) = me.accept(w) {
                    if seen.insert(w.clone()) {
                        worlds.push(w);
                    }
                }
            }
            if worlds.is_empty() {
                return Err(SampleError::Empty);
            }
            me.worlds = Some(worlds);
        }
        Ok(me)
    }

    /// Returns how worlds are drawn.
    pub fn sampling(&self) -> Sampling {
        match &self.worlds {
            Some(w) => Sampling::Exact { worlds: w.len() },
            None => Sampling::Rejection {
                unknown: self.unknown.len(),
                tries_per_world: REJECTION_TRIES,
            },
        }
    }

    /// Returns the enumerated worlds, if the belief was small enough to enumerate.
    pub fn worlds(&self) -> Option<&[Vec<bool>]> {
        self.worlds.as_deref()
    }

    /// Draws one world of the initial belief (one value per fluent).
    pub fn draw(&self, rng: &mut SplitMix64) -> Result<Vec<bool>, SampleError> {
        if let Some(worlds) = &self.worlds {
            return Ok(worlds[rng.below(worlds.len())].clone());
        }
        for _ in 0..REJECTION_TRIES {
            let mut w = self.base();
            for f in &self.unknown {
                w[f.index()] = rng.chance(0.5);
            }
            // Proposals that satisfy the `oneof`s by construction: rejection is then rare
            // unless they overlap.
            for c in &self.task.initial_constraints {
                if let InitialConstraint::ExactlyOne(alternatives) = c {
                    if alternatives.is_empty() {
                        continue;
                    }
                    let pick = rng.below(alternatives.len());
                    for (k, alt) in alternatives.iter().enumerate() {
                        if k == pick {
                            alt.iter().for_each(|l| w[l.fluent.index()] = l.positive);
                        } else if let [l] = alt.as_slice() {
                            w[l.fluent.index()] = !l.positive;
                        }
                    }
                }
            }
            if let Some(w) = self.accept(w) {
                return Ok(w);
            }
        }
        Err(SampleError::TooTight {
            tries: REJECTION_TRIES,
            unknown: self.unknown.len(),
        })
    }

    /// The known initial values; unknown fluents false.
    fn base(&self) -> Vec<bool> {
        (0..self.task.fluent_count())
            .map(|i| self.task.initial.knows(Literal::pos(FluentId(i as u32))))
            .collect()
    }

    /// Closes `w` under the rules; returns it if it is a world of the initial belief.
    fn accept(&self, mut w: Vec<bool>) -> Option<Vec<bool>> {
        close_rules(self.task, &mut w);
        let holds = |l: Literal| w[l.fluent.index()] == l.positive;
        let belief = self.task.initial.literals().all(holds)
            && self
                .task
                .initial_constraints
                .iter()
                .all(|c| c.holds_in(holds));
        belief.then_some(w)
    }
}

/// Applies the causal rules to a fixpoint (bounded: rules that fight each other stop).
pub(crate) fn close_rules(task: &Task, w: &mut [bool]) {
    for _ in 0..=task.fluent_count() {
        let mut changed = false;
        for r in &task.rules {
            if r.condition
                .iter()
                .all(|l| w[l.fluent.index()] == l.positive)
            {
                for l in &r.literals {
                    if w[l.fluent.index()] != l.positive {
                        w[l.fluent.index()] = l.positive;
                        changed = true;
                    }
                }
            }
        }
        if !changed {
            return;
        }
    }
}
