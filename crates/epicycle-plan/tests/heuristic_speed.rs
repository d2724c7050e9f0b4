//! The relaxed exploration's cost (issue #16, blocksworld-new p38/p50): an evaluation pays
//! for the operators it reaches, not for every operator of the task.

use epicycle_plan::examples::TaskBuilder;
use epicycle_plan::heuristics::AdditiveHeuristic;

#[test]
fn an_exploration_initialises_only_the_operators_it_reaches() {
    // The goal `q` costs 1; eighty operators wait behind a chain `m1 -> m2 -> m3` that the
    // exploration never settles before the goal (cost 3), so it need not reset them.
    let wide: Vec<String> = (0..40).map(|i| format!("w{i}")).collect();
    let mut fluents = vec!["p", "q", "m1", "m2", "m3"];
    fluents.extend(wide.iter().map(String::as_str));
    let mut init = vec!["p", "-q", "-m1", "-m2", "-m3"];
    let negated: Vec<String> = wide.iter().map(|w| format!("-{w}")).collect();
    init.extend(negated.iter().map(String::as_str));
    let mut b = TaskBuilder::new("wide", &fluents)
        .init(&init)
        .action("a", &["p"], &[&["q"]], &[])
        .action("b", &["p"], &[&["m1"]], &[])
        .action("c", &["m1"], &[&["m2"]], &[])
        .action("d", &["m2"], &[&["m3"]], &[]);
    for w in &wide {
        // `use-w` reads `w`, so the relaxation keeps `make-w`.
        b = b
            .action(&format!("make-{w}"), &["m3"], &[&[w.as_str()]], &[])
            .action(&format!("use-{w}"), &[w.as_str()], &[&["q"]], &[]);
    }
    let task = b.goal(&["q"]).build();
    let mut h = AdditiveHeuristic::new(&task);
    assert!(h.operator_count() >= 84, "{} operators", h.operator_count());
    assert_eq!(h.evaluate(&task.initial), 1);
    // `a` and `b` (needing `p`), perhaps `c` (if `m1` is settled before `q`): never the
    // eighty behind `m3`.
    let touched = h.operators_initialised();
    assert!(
        touched <= 3,
        "{touched} of {} operators initialised",
        h.operator_count()
    );
    // The next evaluation costs the same again, not the whole task.
    assert_eq!(h.evaluate(&task.initial), 1);
    assert!(h.operators_initialised() <= 2 * touched);
}
