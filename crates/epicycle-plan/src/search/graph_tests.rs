//! Interning and the graph's memory accounting.

use super::*;
use epicycle_task::{FluentId, Literal};
use proptest::prelude::*;

/// A state of `fluents` fluents from a list of (fluent, value) pairs; a later pair overrides.
fn state_of(fluents: usize, literals: &[(u16, bool)]) -> KnowledgeState {
    let mut s = KnowledgeState::unknown(fluents);
    for &(f, v) in literals {
        let f = FluentId(u32::from(f) % fluents as u32);
        s.set(if v { Literal::pos(f) } else { Literal::neg(f) });
    }
    s
}

proptest! {
    /// Equal states get the same index and distinct states distinct ones, whatever the order
    /// (checked against a plain map of owned states), and every index reads back its state.
    #[test]
    fn interning_is_a_bijection(
        fluents in 1usize..200,
        states in prop::collection::vec(prop::collection::vec((any::<u16>(), any::<bool>()), 0..12), 1..300),
    ) {
        let mut graph = SearchGraph::default();
        let mut reference: std::collections::HashMap<KnowledgeState, StateIndex> = Default::default();
        for lits in &states {
            let s = state_of(fluents, lits);
            let expected = reference.get(&s).copied();
            let (i, new) = graph.intern(s.clone());
            prop_assert_eq!(new, expected.is_none());
            if let Some(e) = expected {
                prop_assert_eq!(i, e);
            } else {
                prop_assert_eq!(i as usize, reference.len());
                reference.insert(s.clone(), i);
            }
            prop_assert_eq!(graph.find(&s), Some(i));
            prop_assert_eq!(graph.state(i), s.view());
        }
        prop_assert_eq!(graph.len(), reference.len());
        for (s, &i) in &reference {
            prop_assert_eq!(graph.state(i).to_state(), s.clone());
        }
        // A state never interned is not found (unless it happens to be one of them).
        let fresh = state_of(fluents, &[(0, true), (1, false), (2, true), (3, true)]);
        prop_assert_eq!(graph.find(&fresh), reference.get(&fresh).copied());
    }
}

fn outcome(choices: usize, observed: usize) -> StepOutcome {
    StepOutcome {
        choices: (0..choices as u16).collect(),
        observed: (0..observed as u32)
            .map(|f| Literal::pos(FluentId(f)))
            .collect(),
    }
}

#[test]
fn accounting_matches_the_real_capacities() {
    let mut graph = SearchGraph::default();
    assert_eq!(graph.memory(), graph.recount_memory());
    let fluents = 300;
    for i in 0..500u16 {
        graph.intern(state_of(fluents, &[(i, true), (i / 7, false)]));
    }
    // Transitions of every shape: the forget transition, single and parallel steps, several
    // outcomes with choices and observations, more successors than fit inline; shared and
    // unshared step lists, some lazy steps dropped.
    for s in 0..400u32 {
        let k = s as usize % 6;
        for t in 0..k {
            let succ: Vec<StateIndex> = (0..=2 * t as u32).map(|j| (s + j) % 500).collect();
            let outcomes: Vec<StepOutcome> =
                (0..succ.len()).map(|j| outcome(j % 3, t % 2)).collect();
            let step: Vec<ActionId> = (0..t as u32 % 3).map(ActionId).collect();
            let outcomes = graph.share_outcomes(outcomes);
            graph.push_transition(
                s,
                Transition {
                    step: step.into(),
                    succ: succ.into(),
                    outcomes,
                    fair: true,
                },
            );
        }
        // Steps of one action (shared in some states, not in others) and parallel steps.
        let steps: Vec<Vec<ActionId>> = (0..k as u32)
            .map(|a| (0..=(a * (s % 2)) % 3).map(|b| ActionId(a + b)).collect())
            .collect();
        let list = StepList::new(&steps);
        let list = if s % 5 == 0 {
            Arc::new(list)
        } else {
            graph.share_steps(list)
        };
        graph.set_lazy(s, LazySteps::new(list));
        if s % 4 == 0 {
            graph.drop_lazy(s);
        }
    }
    let memory = graph.memory();
    assert_eq!(memory, graph.recount_memory());
    assert_eq!(graph.approximate_bytes(), memory.total());
    // The parts are what they should be, independently of the accounting's own code.
    assert_eq!(memory.states, graph.states.words.capacity() * 8);
    assert!(graph.states.words.len() == 500 * 2 * epicycle_task::words_for(fluents));
    assert!(memory.index >= 500 * size_of::<StateIndex>());
    assert_eq!(memory.info, graph.info.capacity() * size_of::<StateInfo>());
    assert_eq!(
        graph.transition_count,
        (0..400).map(|s| s % 6).sum::<usize>()
    );
    assert!(memory.transitions >= graph.transition_count * size_of::<Transition>());
}

#[test]
fn a_state_is_stored_once() {
    let mut graph = SearchGraph::default();
    let s = state_of(640, &[(3, true)]);
    for _ in 0..10 {
        graph.intern(s.clone());
    }
    assert_eq!(graph.len(), 1);
    assert_eq!(graph.states.words.len(), s.words().len());
}

#[test]
fn equal_outcome_lists_are_shared() {
    let mut graph = SearchGraph::default();
    let a = graph.share_outcomes(vec![outcome(1, 0), outcome(2, 1)]);
    let b = graph.share_outcomes(vec![outcome(1, 0), outcome(2, 1)]);
    let c = graph.share_outcomes(vec![outcome(1, 0)]);
    assert!(Arc::ptr_eq(&a, &b));
    assert!(!Arc::ptr_eq(&a, &c));
    assert_eq!(**c, [outcome(1, 0)]);
    assert_eq!(graph.memory(), graph.recount_memory());
}

#[test]
fn the_records_stay_small() {
    // The sizes the layout was chosen for (see `compact.rs`): a regression here costs
    // bytes on every state or transition of every search.
    assert_eq!(size_of::<Step>(), 16);
    assert_eq!(size_of::<Succ>(), 24);
    assert_eq!(size_of::<Outcomes>(), 8);
    assert_eq!(size_of::<Transition>(), 56);
    assert_eq!(size_of::<StateInfo>(), 40);
    assert_eq!(size_of::<LazySteps>(), 32);
}

/// A transition as pushed: its step, its successors and its number of outcomes.
type Pushed = (Vec<ActionId>, Vec<StateIndex>, usize);

proptest! {
    /// A step and a successor list read back as the vector they were made from, whatever
    /// their length (inline or not).
    #[test]
    fn compact_lists_read_back(ids in prop::collection::vec(any::<u32>(), 0..12)) {
        let step = Step::from(ids.iter().map(|&a| ActionId(a)).collect::<Vec<_>>());
        prop_assert_eq!(&*step, &ids.iter().map(|&a| ActionId(a)).collect::<Vec<_>>()[..]);
        prop_assert_eq!(step.heap_bytes() == 0, ids.len() <= 1); // an empty box allocates nothing
        let succ = Succ::from(ids.clone());
        prop_assert_eq!(&*succ, &ids[..]);
        prop_assert_eq!(&*Succ::from(&ids[..]), &ids[..]);
        prop_assert_eq!(succ.heap_bytes() == 0, ids.len() <= super::super::compact::INLINE_SUCC);
    }

    /// A step list gives back every step, in order, in both of its forms.
    #[test]
    fn step_lists_read_back(
        steps in prop::collection::vec(prop::collection::vec(any::<u32>(), 1..4), 0..20),
    ) {
        let steps: Vec<Vec<ActionId>> =
            steps.into_iter().map(|s| s.into_iter().map(ActionId).collect()).collect();
        let list = StepList::new(&steps);
        prop_assert_eq!(list.len(), steps.len());
        for (k, step) in steps.iter().enumerate() {
            prop_assert_eq!(list.step(k), &step[..]);
        }
        let lazy = LazySteps::new(Arc::new(list));
        prop_assert_eq!(lazy.len(), steps.len());
        prop_assert_eq!(lazy.pending as usize, steps.len());
        prop_assert!(lazy.transition.iter().all(|&t| t == PENDING));
    }

    /// Transitions pushed to one state in any interleaving with other states' keep their
    /// steps, successors and outcomes, and come back in the order they were pushed.
    #[test]
    fn transitions_are_unchanged_by_later_pushes(
        pushes in prop::collection::vec((0u32..6, prop::collection::vec(0u32..50, 1..8), 0u32..4), 1..80),
    ) {
        let mut graph = SearchGraph::default();
        for i in 0..50u16 {
            graph.intern(state_of(64, &[(i, true)]));
        }
        let mut expected: Vec<Vec<Pushed>> = vec![Vec::new(); 6];
        for (s, succ, a) in &pushes {
            let step: Vec<ActionId> = (0..*a).map(ActionId).collect();
            let outcomes = graph.share_outcomes(succ.iter().map(|&c| outcome(c as usize % 2, 0)).collect());
            let t = graph.push_transition(*s, Transition {
                step: step.clone().into(),
                succ: succ.clone().into(),
                outcomes,
                fair: true,
            });
            let list = &mut expected[*s as usize];
            prop_assert_eq!(t as usize, list.len());
            list.push((step, succ.clone(), succ.len()));
            for (x, want) in expected.iter().enumerate() {
                let got = &graph.info[x].transitions;
                prop_assert_eq!(got.len(), want.len());
                for (tr, (step, succ, n)) in got.iter().zip(want) {
                    prop_assert_eq!(&*tr.step, &step[..]);
                    prop_assert_eq!(&*tr.succ, &succ[..]);
                    prop_assert_eq!(tr.outcomes.len(), *n);
                }
            }
        }
        prop_assert_eq!(graph.transition_count, pushes.len());
        prop_assert_eq!(graph.memory(), graph.recount_memory());
    }
}

#[test]
fn equal_step_lists_are_shared_and_counted_once() {
    let mut graph = SearchGraph::default();
    for i in 0..3u16 {
        graph.intern(state_of(64, &[(i, true)]));
    }
    let steps = vec![vec![ActionId(1)], vec![ActionId(2)], vec![ActionId(3)]];
    let a = graph.share_steps(StepList::new(&steps));
    let before = graph.memory().lazy;
    let b = graph.share_steps(StepList::new(&steps));
    assert!(Arc::ptr_eq(&a, &b));
    assert_eq!(
        graph.memory().lazy,
        before,
        "a shared list is not counted again"
    );
    graph.set_lazy(0, LazySteps::new(a));
    graph.set_lazy(1, LazySteps::new(b));
    // An unshared list is counted with the state that holds it, and goes with it.
    graph.set_lazy(2, LazySteps::new(Arc::new(StepList::new(&steps))));
    assert_eq!(graph.memory(), graph.recount_memory());
    let with = graph.memory().lazy;
    graph.drop_lazy(2);
    assert!(graph.memory().lazy < with);
    assert_eq!(graph.memory(), graph.recount_memory());
}

#[test]
fn helpful_actions_are_kept_per_state_and_shared() {
    use super::super::compact::HelpfulActions;
    let mut helpful = HelpfulActions::default();
    let (a, b) = ([ActionId(1), ActionId(4)], [ActionId(2)]);
    assert!(helpful.get(&0).is_none());
    helpful.insert(7, &a);
    helpful.insert(3, &b);
    helpful.insert(9, &a);
    // States never given a list, below and beyond the largest slot, have none.
    assert!(helpful.get(&0).is_none() && helpful.get(&8).is_none() && helpful.get(&100).is_none());
    assert_eq!(**helpful.get(&7).unwrap(), a);
    assert_eq!(**helpful.get(&3).unwrap(), b);
    assert!(Arc::ptr_eq(
        helpful.get(&7).unwrap(),
        helpful.get(&9).unwrap()
    ));
    assert_eq!(helpful.distinct(), 2);
    // Replacing one state's list leaves the others'.
    helpful.insert(7, &b);
    assert_eq!(**helpful.get(&7).unwrap(), b);
    assert_eq!(**helpful.get(&9).unwrap(), a);
    assert_eq!(helpful.distinct(), 2);
}
