//! Declaration order and names carry no meaning (issue #20): permuting the actions, predicates,
//! objects and `:init` facts of a problem, and renaming its symbols, never changes the answer
//! (solved with a guarantee, or unsolvable). Run on the repository's examples and on small
//! problems of the shared benchmarks copied to `tests/data/reorder/`.
//!
//! The files are rewritten by a small s-expression printer here, independent of the parser.

use epicycle_plan::{solve, verify, Guarantee, SearchConfig, SolveOutcome};
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Duration;

#[derive(Clone, Debug)]
enum S {
    Atom(String),
    List(Vec<S>),
}

fn parse(text: &str) -> Vec<S> {
    let mut stack: Vec<Vec<S>> = vec![Vec::new()];
    for line in text.lines() {
        let line = line.split(';').next().unwrap_or("");
        let spaced = line.replace('(', " ( ").replace(')', " ) ");
        for tok in spaced.split_whitespace() {
            match tok {
                "(" => stack.push(Vec::new()),
                ")" => {
                    let list = stack.pop().expect("balanced");
                    stack.last_mut().expect("balanced").push(S::List(list));
                }
                t => stack
                    .last_mut()
                    .expect("balanced")
                    .push(S::Atom(t.to_ascii_lowercase())),
            }
        }
    }
    assert_eq!(stack.len(), 1, "unbalanced parentheses");
    stack.pop().expect("top")
}

fn print(s: &S, out: &mut String) {
    match s {
        S::Atom(a) => out.push_str(a),
        S::List(items) => {
            out.push('(');
            for (i, it) in items.iter().enumerate() {
                if i > 0 {
                    out.push(' ');
                }
                print(it, out);
            }
            out.push_str(")\n");
        }
    }
}

fn head(s: &S) -> Option<&str> {
    match s {
        S::List(items) => match items.first() {
            Some(S::Atom(a)) => Some(a),
            _ => None,
        },
        S::Atom(_) => None,
    }
}

/// A small deterministic shuffler (the seed comes from proptest).
struct Rng(u64);

impl Rng {
    fn below(&mut self, n: usize) -> usize {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 % n as u64) as usize
    }

    fn shuffle<T>(&mut self, v: &mut [T]) {
        for i in (1..v.len()).rev() {
            let j = self.below(i + 1);
            v.swap(i, j);
        }
    }
}

/// Shuffles a typed list `a b - t c - u d`, re-emitting typed names first (untyped ones last,
/// so they keep the default type).
fn shuffle_typed(items: &[S], rng: &mut Rng) -> Vec<S> {
    let (mut typed, mut untyped, mut pending) = (Vec::new(), Vec::new(), Vec::new());
    let mut it = items.iter();
    while let Some(s) = it.next() {
        match s {
            S::Atom(a) if a == "-" => {
                let ty = it.next().expect("a type after `-`").clone();
                typed.extend(pending.drain(..).map(|n| (n, ty.clone())));
            }
            other => pending.push(other.clone()),
        }
    }
    untyped.append(&mut pending);
    rng.shuffle(&mut typed);
    rng.shuffle(&mut untyped);
    let mut out = Vec::new();
    for (n, ty) in typed {
        out.extend([n, S::Atom("-".into()), ty]);
    }
    out.extend(untyped);
    out
}

/// Permutes the declarations of a `(define …)` form in place.
fn permute(def: &mut [S], rng: &mut Rng) {
    // Operators trade places among themselves; other sections stay where they are.
    let ops: Vec<usize> = (0..def.len())
        .filter(|&i| matches!(head(&def[i]), Some(":action" | ":event" | ":sensor")))
        .collect();
    let mut order = ops.clone();
    rng.shuffle(&mut order);
    let taken: Vec<S> = order.iter().map(|&i| def[i].clone()).collect();
    for (&slot, s) in ops.iter().zip(taken) {
        def[slot] = s;
    }
    for section in def.iter_mut() {
        let Some(h) = head(section).map(str::to_owned) else {
            continue;
        };
        let S::List(items) = section else { continue };
        match h.as_str() {
            ":predicates" => rng.shuffle(&mut items[1..]),
            ":objects" | ":constants" => {
                let rest = shuffle_typed(&items[1..], rng);
                items.truncate(1);
                items.extend(rest);
            }
            ":init" => {
                if items.len() == 2 && head(&items[1]) == Some("and") {
                    if let S::List(inner) = &mut items[1] {
                        rng.shuffle(&mut inner[1..]);
                    }
                } else {
                    rng.shuffle(&mut items[1..]);
                }
            }
            _ => {}
        }
    }
}

/// The symbols a domain and problem declare: predicates, operators, objects, constants, types.
fn declared(forms: &[S], out: &mut Vec<String>) {
    for form in forms {
        let S::List(def) = form else { continue };
        for section in def {
            let S::List(items) = section else { continue };
            let atoms = || {
                items[1..].iter().filter_map(|s| match s {
                    S::Atom(a) if a != "-" && a != "object" => Some(a.clone()),
                    _ => None,
                })
            };
            match head(section) {
                Some(":predicates") => {
                    out.extend(items[1..].iter().filter_map(|p| head(p).map(String::from)))
                }
                Some(":action" | ":event" | ":sensor") => out.extend(atoms().take(1)),
                Some(":objects" | ":constants" | ":types") => out.extend(atoms()),
                _ => {}
            }
        }
    }
}

fn rename(s: &mut S, map: &std::collections::HashMap<String, String>) {
    match s {
        S::Atom(a) => {
            if let Some(n) = map.get(a.as_str()) {
                *a = n.clone();
            }
        }
        S::List(items) => items.iter_mut().for_each(|i| rename(i, map)),
    }
}

/// Rewrites a domain and problem: permuted, and renamed when `renamed`.
fn rewrite(domain: &str, problem: &str, seed: u64, renamed: bool) -> (String, String) {
    let mut rng = Rng(seed | 1);
    let (mut d, mut p) = (parse(domain), parse(problem));
    for form in d.iter_mut().chain(p.iter_mut()) {
        if let S::List(def) = form {
            permute(def, &mut rng);
        }
    }
    if renamed {
        let mut names = Vec::new();
        declared(&d, &mut names);
        declared(&p, &mut names);
        names.sort();
        names.dedup();
        let mut fresh: Vec<usize> = (0..names.len()).collect();
        rng.shuffle(&mut fresh);
        let map = names
            .into_iter()
            .zip(fresh)
            .map(|(n, k)| (n, format!("zq{k}-sym")))
            .collect();
        for form in d.iter_mut().chain(p.iter_mut()) {
            rename(form, &map);
        }
    }
    let text = |forms: &[S]| {
        let mut out = String::new();
        forms.iter().for_each(|f| print(f, &mut out));
        out
    };
    (text(&d), text(&p))
}

/// What the planner answers: a verified plan with its guarantee (and whether a strong plan was
/// proved not to exist), unsolvable, or nothing within the time limit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Answer {
    Plan(Guarantee, bool),
    Unsolvable,
    Undecided,
}

fn answer(domain: &str, problem: &str) -> Answer {
    let loaded = epicycle_lang::load_str(domain, "d.pddl", problem, "p.pddl")
        .unwrap_or_else(|e| panic!("{}\n{domain}\n{problem}", e.render()));
    let config = SearchConfig {
        budget: epicycle_task::Budget::unlimited().with_time_limit(Duration::from_secs(20)),
        ..SearchConfig::default()
    };
    let result = solve(&loaded.task, &config);
    match result.outcome {
        SolveOutcome::Solved(plan) => {
            verify(&loaded.task, &plan).expect("the plan verifies");
            Answer::Plan(plan.guarantee, result.stats.strong_impossible)
        }
        SolveOutcome::Unsolvable => Answer::Unsolvable,
        _ => Answer::Undecided,
    }
}

/// Whether two answers to the same problem agree: never a plan against "unsolvable", and the
/// same guarantee unless one search gave up on strong plans without proving there is none.
fn agree(a: Answer, b: Answer) -> bool {
    match (a, b) {
        (Answer::Undecided, _) | (_, Answer::Undecided) => true,
        (Answer::Plan(g, gp), Answer::Plan(h, hp)) => {
            g == h
                || (g == Guarantee::StrongCyclic && !gp && h == Guarantee::Strong)
                || (h == Guarantee::StrongCyclic && !hp && g == Guarantee::Strong)
        }
        (x, y) => x == y,
    }
}

fn problems() -> Vec<(String, PathBuf, PathBuf)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = Vec::new();
    let examples = root.join("../../examples");
    for d in [
        "goalkeeper",
        "office",
        "diagnosis",
        "soccer/defender",
        "soccer/goalkeeper",
        "soccer/goalkeeper-no-sensing",
    ] {
        let dir = examples.join(d);
        out.push((
            d.to_string(),
            dir.join("domain.pddl"),
            dir.join("problem.pddl"),
        ));
    }
    let data = root.join("tests/data/reorder");
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(&data)
        .expect("fixtures")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    for dir in dirs {
        let name = dir
            .file_name()
            .expect("name")
            .to_string_lossy()
            .into_owned();
        out.push((name, dir.join("domain.pddl"), dir.join("problem.pddl")));
    }
    out
}

#[test]
fn the_rewriter_keeps_a_problem_loadable_and_changes_it() {
    let (_, d, p) = &problems()[0];
    let (d, p) = (
        std::fs::read_to_string(d).unwrap(),
        std::fs::read_to_string(p).unwrap(),
    );
    let (d2, p2) = rewrite(&d, &p, 7, true);
    assert!(d2.contains("zq") && p2.contains("zq"), "{d2}\n{p2}");
    epicycle_lang::load_str(&d2, "d.pddl", &p2, "p.pddl")
        .unwrap_or_else(|e| panic!("{}", e.render()));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn permuting_and_renaming_never_changes_the_answer(seed in any::<u64>(), renamed in any::<bool>()) {
        for (name, d, p) in problems() {
            let domain = std::fs::read_to_string(&d).expect("domain");
            let problem = std::fs::read_to_string(&p).expect("problem");
            let base = answer(&domain, &problem);
            prop_assert!(base != Answer::Undecided, "{name}: the fixture must be decided quickly");
            let (d2, p2) = rewrite(&domain, &problem, seed, renamed);
            let other = answer(&d2, &p2);
            prop_assert!(
                agree(base, other),
                "{name} (seed {seed}, renamed {renamed}): {base:?} before, {other:?} after\n{d2}\n{p2}"
            );
        }
    }
}
