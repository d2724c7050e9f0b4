//! The all-but-one groups (`groups.rs`) against the exploration that counts every
//! precondition: the same costs and supporters for every fact on random walks, so the same
//! h-add, h-FF and helpful actions, with fewer counter updates.

use super::{AdditiveHeuristic, Requirement, Work};
use crate::heuristics::INFINITE;
use epicycle_task::{ActionId, KnowledgeState, Task};

/// The CLG colorballs domain (as in `tests/idle_sensing.rs`).
const DOMAIN: &str = include_str!("../../tests/data/colorballs-domain.pddl");

/// Colorballs on a `side`×`side` grid with `balls` balls at unknown cells and of unknown
/// colours (three colours, so each ball's colour is a `oneof` of three, a group too).
fn colorballs(side: usize, balls: usize) -> Task {
    let pos: Vec<String> = (1..=side)
        .flat_map(|r| (1..=side).map(move |c| format!("p{r}-{c}")))
        .collect();
    let mut init = format!(
        "(at p1-1) (garbage-at t1 p1-1) (garbage-at t2 p{side}-{side}) (garbage-at t3 p1-{side}) \
         (garbage-color t1 red) (garbage-color t2 blue) (garbage-color t3 green)"
    );
    for r in 1..=side {
        for c in 1..=side {
            if r < side {
                init += &format!(
                    " (adj p{r}-{c} p{}-{c}) (adj p{}-{c} p{r}-{c})",
                    r + 1,
                    r + 1
                );
            }
            if c < side {
                init += &format!(
                    " (adj p{r}-{c} p{r}-{}) (adj p{r}-{} p{r}-{c})",
                    c + 1,
                    c + 1
                );
            }
        }
    }
    let obs: Vec<String> = (1..=balls).map(|b| format!("o{b}")).collect();
    for b in &obs {
        let cells: Vec<String> = pos.iter().map(|p| format!("(obj-at {b} {p})")).collect();
        init += &format!(
            " (oneof {}) (oneof (color {b} red) (color {b} blue) (color {b} green))",
            cells.join(" ")
        );
    }
    let goal: Vec<String> = obs.iter().map(|b| format!("(trashed {b})")).collect();
    let problem = format!(
        "(define (problem cb) (:domain colorballs)
           (:objects {} - obj {} - pos red blue green - col t1 t2 t3 - gar)
           (:init (and {init})) (:goal (and {})))",
        obs.join(" "),
        pos.join(" "),
        goal.join(" ")
    );
    epicycle_lang::load_str(DOMAIN, "d.pddl", &problem, "p.pddl")
        .expect("colorballs loads")
        .task
}

/// The states of a random walk from the initial state (a fixed linear congruential sequence).
fn walk(task: &Task, steps: usize, seed: u64) -> Vec<KnowledgeState> {
    let mut rng = seed;
    let mut next = move |n: usize| {
        rng = rng
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (rng >> 33) as usize % n
    };
    let mut s = task.initial.clone();
    let mut states = vec![s.clone()];
    let mut actions = Vec::new();
    for _ in 0..steps {
        actions.clear();
        task.applicable_actions(&s, &mut actions);
        if actions.is_empty() {
            break;
        }
        let a = actions[next(actions.len())];
        let Ok(succ) = task.successors(&s, &[a]) else {
            continue;
        };
        if succ.items.is_empty() {
            continue;
        }
        s = succ.items[next(succ.items.len())].state.clone();
        states.push(s.clone());
    }
    states
}

/// Asserts the grouped exploration equals the counted one on `states` and returns the work of
/// both.
fn same_as_counted(
    task: &Task,
    required: &[Requirement],
    states: &[KnowledgeState],
) -> (Work, Work) {
    let mut grouped = AdditiveHeuristic::build(task, required, true);
    let mut counted = AdditiveHeuristic::build(task, required, false);
    assert!(grouped.size().2 > 0, "the task has groups");
    assert_eq!(counted.size().2, 0);
    let (mut hg, mut hc) = (Vec::new(), Vec::new());
    for (i, s) in states.iter().enumerate() {
        let eg = grouped.evaluate_helpful(s, &mut hg);
        let ec = counted.evaluate_helpful(s, &mut hc);
        assert_eq!(eg, ec, "estimates of state {i}");
        assert_eq!(hg, hc, "helpful actions of state {i}");
        let (cg, sg) = grouped.explored();
        let (cc, sc) = counted.explored();
        assert_eq!(cg, cc, "costs of state {i}");
        for f in 0..cc.len() {
            if cc[f] != INFINITE {
                assert_eq!(sg[f], sc[f], "supporter of fact {f} in state {i}");
            }
        }
    }
    (grouped.work(), counted.work())
}

#[test]
fn groups_explore_exactly_as_counting_each_precondition() {
    for (side, balls, seed) in [(3, 1, 1), (3, 2, 7), (4, 2, 11), (5, 3, 3)] {
        let task = colorballs(side, balls);
        let states = walk(&task, 80, seed);
        assert!(states.len() > 20);
        let (grouped, counted) = same_as_counted(&task, &[], &states);
        if side >= 4 {
            // A ball's position is a clause over 16 or 25 cells: counting each complement
            // costs n(n - 1) updates per clause and exploration, a group about 3n.
            // Likewise the exactly-one clause's other half: n(n - 1) effect checks, about 2n
            // (the actions' effects are checked as before).
            assert!(
                grouped.counter_updates * 2 < counted.counter_updates
                    && grouped.effect_checks * 3 < counted.effect_checks * 2,
                "{side}x{side}: {grouped:?} grouped, {counted:?} counted"
            );
        }
    }
}

#[test]
fn groups_explore_exactly_with_learned_requirements() {
    // Requirements add preconditions and auxiliary facts (a choice of two literals) to actions,
    // and leave one action out; the clauses' groups are built the same.
    let task = colorballs(4, 2);
    let lit = |i: usize| epicycle_task::Literal::neg(epicycle_task::FluentId(i as u32));
    let required: Vec<Requirement> = vec![
        (ActionId(0), vec![lit(3), lit(5)]),
        (ActionId(7), vec![lit(1)]),
        (ActionId(11), vec![]),
    ];
    same_as_counted(&task, &required, &walk(&task, 60, 9));
}

#[test]
fn dead_end_generalisation_is_unchanged() {
    // Without its `trash` actions o1 cannot be trashed: every state is a dead end, generalised
    // by greedy explorations from partial states, through the groups.
    let task = colorballs(3, 2);
    let required: Vec<Requirement> = task
        .actions
        .iter()
        .enumerate()
        .filter(|(_, a)| a.name.starts_with("(trash o1 "))
        .map(|(i, _)| (ActionId(i as u32), vec![]))
        .collect();
    assert!(!required.is_empty());
    let mut grouped = AdditiveHeuristic::build(&task, &required, true);
    let mut counted = AdditiveHeuristic::build(&task, &required, false);
    let mut dead = 0;
    for s in walk(&task, 60, 5) {
        let g = grouped.generalize_dead_end(&s, None);
        assert_eq!(g, counted.generalize_dead_end(&s, None));
        dead += usize::from(g.is_some());
    }
    assert!(dead > 0, "no dead end met");
}
