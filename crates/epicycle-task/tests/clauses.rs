//! Closing states under the `:init` clauses: the closure is the plain fixpoint of unit
//! propagation by full passes (checked on random clause sets, seeded), and a successor's
//! closure does not revisit every clause.

use epicycle_task::{
    clause_visits, Action, ActionId, Clause, ClauseKind, Condition, ConditionalEffect, FluentId,
    KnowledgeState, Literal, Outcome, Task,
};

/// A small seeded generator (xorshift64*), so that a failure replays.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }

    fn literal(&mut self, fluents: u64) -> Literal {
        Literal {
            fluent: FluentId(self.below(fluents) as u32),
            positive: self.below(2) == 0,
        }
    }
}

/// The closure by definition: full passes over the clauses, literal by literal, until one
/// changes nothing (the propagation the planner used before the word masks).
fn oracle(task: &Task, state: &KnowledgeState) -> Option<KnowledgeState> {
    let mut s = state.clone();
    loop {
        let mut changed = false;
        for c in &task.clauses {
            if c.validity.is_some_and(|v| !s.knows(Literal::pos(v))) {
                continue;
            }
            let t = c.literals.iter().filter(|&&l| s.knows(l)).count();
            let open: Vec<Literal> = c
                .literals
                .iter()
                .copied()
                .filter(|&l| !s.knows(l) && !s.knows(l.negated()))
                .collect();
            let exactly_one = c.kind == ClauseKind::ExactlyOne;
            if (exactly_one && t > 1) || (t == 0 && open.is_empty()) {
                return None;
            }
            if exactly_one && t == 1 && !open.is_empty() {
                for &l in &c.literals {
                    if !s.knows(l) {
                        s.set(l.negated());
                    }
                }
                changed = true;
            } else if t == 0 && open.len() == 1 {
                s.set(open[0]);
                changed = true;
            }
        }
        if !changed {
            return Some(s);
        }
    }
}

/// A random task over `fluents` fluents: random clauses (some with a repeated fluent), one
/// sensing action per fluent and a few actions with unconditional effects (whose fluents'
/// clauses get validity fluents).
fn random_task(rng: &mut Rng, fluents: u64) -> Task {
    let mut task = Task::new("random", (0..fluents).map(|i| format!("(f{i})")).collect());
    for _ in 0..rng.below(3 * fluents) + 1 {
        let len = rng.below(4) + 1;
        task.clauses.push(Clause {
            literals: (0..len).map(|_| rng.literal(fluents)).collect(),
            kind: if rng.below(3) == 0 {
                ClauseKind::ExactlyOne
            } else {
                ClauseKind::AtLeastOne
            },
            validity: None,
        });
    }
    for f in 0..fluents as u32 {
        task.actions.push(Action {
            name: format!("(sense f{f})"),
            precondition: Condition::always(),
            outcomes: vec![Outcome::default()],
            observes: vec![FluentId(f)],
            resources: vec![],
        });
    }
    for k in 0..rng.below(3) {
        let effect = ConditionalEffect {
            condition: vec![],
            literals: (0..rng.below(2) + 1)
                .map(|_| rng.literal(fluents))
                .collect(),
        };
        task.actions.push(Action {
            name: format!("(act {k})"),
            precondition: Condition::always(),
            outcomes: vec![Outcome {
                effects: vec![effect],
            }],
            observes: vec![],
            resources: vec![],
        });
    }
    for _ in 0..rng.below(fluents / 2 + 1) {
        task.initial.set(rng.literal(fluents));
    }
    task
}

/// A random partial assignment of the task's visible fluents over its initial state.
fn random_state(rng: &mut Rng, task: &Task, fluents: u64) -> KnowledgeState {
    let mut s = task.initial.clone();
    for _ in 0..rng.below(fluents) {
        s.set(rng.literal(fluents));
    }
    s
}

#[test]
fn the_closure_is_the_fixpoint_of_full_passes_on_random_clause_sets() {
    let mut rng = Rng(0x005e_edc1_a5e5);
    let mut checked = (0, 0, 0);
    for round in 0..1500 {
        let fluents = 3 + rng.below(if round % 4 == 0 { 70 } else { 9 });
        let mut task = random_task(&mut rng, fluents);
        if task.finalize().is_err() {
            continue;
        }
        // Any state, closed or not.
        let s = random_state(&mut rng, &task, fluents);
        assert_eq!(task.closure(&s), oracle(&task, &s), "round {round}: {s:?}");
        checked.0 += 1;
        // Successors of a closed state: its closure starts from what the step changed.
        let Some(parent) = task.closure(&s) else {
            continue;
        };
        for a in 0..task.actions.len() {
            let action = task.action(ActionId(a as u32));
            let mut after = parent.clone();
            for positive in [false, true] {
                for e in action.outcomes[0].effects.iter() {
                    for &l in e.literals.iter().filter(|l| l.positive == positive) {
                        after.set(l);
                    }
                }
            }
            let mut expected: Vec<KnowledgeState> = Vec::new();
            match action.observes.first() {
                Some(&f) if after.is_unknown(f) => {
                    // The sensing outcomes, in the successor function's order: false first.
                    for positive in [false, true] {
                        let mut t = after.clone();
                        t.set(Literal {
                            fluent: f,
                            positive,
                        });
                        expected.extend(oracle(&task, &t));
                    }
                    checked.1 += 1;
                }
                _ => {
                    expected.extend(oracle(&task, &after));
                    checked.2 += 1;
                }
            }
            let got: Vec<KnowledgeState> = match task.successors(&parent, &[ActionId(a as u32)]) {
                Ok(succ) => succ.items.into_iter().map(|i| i.state).collect(),
                Err(_) => Vec::new(),
            };
            assert_eq!(got, expected, "round {round}, action {}", action.name);
        }
    }
    // The generator reached every kind of case many times.
    assert!(
        checked.0 > 300 && checked.1 > 300 && checked.2 > 300,
        "{checked:?}"
    );
}

#[test]
fn conditional_effects_keep_the_closure_of_full_passes() {
    // A step whose effect may fire makes its fluents unknown: the closure then starts from
    // forgotten literals too. Debug builds check every propagation against full passes
    // inside the successor function; this drives it through such steps.
    if !cfg!(debug_assertions) {
        return;
    }
    let mut rng = Rng(0xc0de_f1a9);
    let mut steps = 0;
    for _ in 0..600 {
        let fluents = 3 + rng.below(8);
        let mut task = random_task(&mut rng, fluents);
        for k in 0..3 {
            let effect = ConditionalEffect {
                condition: vec![rng.literal(fluents)],
                literals: (0..rng.below(3) + 1)
                    .map(|_| rng.literal(fluents))
                    .collect(),
            };
            task.actions.push(Action {
                name: format!("(maybe {k})"),
                precondition: Condition::always(),
                outcomes: vec![Outcome {
                    effects: vec![effect],
                }],
                observes: vec![rng.below(fluents) as u32]
                    .into_iter()
                    .map(FluentId)
                    .collect(),
                resources: vec![],
            });
        }
        if task.finalize().is_err() {
            continue;
        }
        let s = random_state(&mut rng, &task, fluents);
        let Some(parent) = task.closure(&s) else {
            continue;
        };
        for a in 0..task.actions.len() {
            if let Ok(succ) = task.successors(&parent, &[ActionId(a as u32)]) {
                for item in &succ.items {
                    assert_eq!(task.closure(&item.state).as_ref(), Some(&item.state));
                }
                steps += 1;
            }
        }
    }
    assert!(steps > 1000, "{steps} steps");
}

/// Blocksworld-like clauses: `n` blocks, each on exactly one other block or the table, and
/// no two blocks on one; plus one clause per pair against 2-cycles.
fn blocks(n: u32) -> Task {
    let on = |a: u32, b: u32| FluentId(a * n + b);
    let table = |a: u32| FluentId(n * n + a);
    let mut task = Task::new(
        "blocks",
        (0..n * n + n).map(|i| format!("(f{i})")).collect(),
    );
    for a in 0..n {
        let mut lits: Vec<Literal> = (0..n)
            .filter(|&b| b != a)
            .map(|b| Literal::pos(on(a, b)))
            .collect();
        lits.push(Literal::pos(table(a)));
        task.clauses.push(Clause {
            literals: lits,
            kind: ClauseKind::ExactlyOne,
            validity: None,
        });
        for b in 0..n {
            task.initial.set(Literal::neg(on(a, a)));
            for c in 0..n {
                if a != b && b != c && a != c {
                    task.clauses.push(Clause {
                        literals: vec![Literal::neg(on(b, a)), Literal::neg(on(c, a))],
                        kind: ClauseKind::AtLeastOne,
                        validity: None,
                    });
                }
            }
            if a < b {
                task.clauses.push(Clause {
                    literals: vec![Literal::neg(on(a, b)), Literal::neg(on(b, a))],
                    kind: ClauseKind::AtLeastOne,
                    validity: None,
                });
            }
        }
    }
    for f in 0..n * n + n {
        task.actions.push(Action {
            name: format!("(sense f{f})"),
            precondition: Condition::always(),
            outcomes: vec![Outcome::default()],
            observes: vec![FluentId(f)],
            resources: vec![],
        });
    }
    task.finalize().expect("consistent");
    task
}

#[test]
fn sensing_one_fluent_does_not_pass_over_every_clause_each_time() {
    let task = blocks(9);
    let n = task.clauses.len() as u64;
    assert!(n > 300, "{n} clauses");
    // Sense `(on b0 b1)` and then `(on b2 b3)` in the initial state: two successors each.
    let before = clause_visits();
    for f in [1u32, 2 * 9 + 3] {
        let succ = task
            .successors(&task.initial, &[ActionId(f)])
            .expect("applicable");
        assert_eq!(succ.items.len(), 2);
    }
    let visits = clause_visits() - before;
    // Full passes visit every clause at least once for the step and twice for each outcome
    // (one pass that sets, one that finds nothing left): 10 n here. Starting from the sensed
    // fluent visits the clauses that mention what changed, and the parent is checked once.
    assert!(visits < 2 * n, "{visits} clause visits for {n} clauses");
}
