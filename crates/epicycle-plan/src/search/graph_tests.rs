//! Interning and the graph's memory accounting.

use super::*;
use epicycle_task::FluentId;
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
    // outcomes with choices and observations; some lists shrunk, some lazy steps dropped.
    for s in 0..400u32 {
        let k = s as usize % 6;
        for t in 0..k {
            let succ: Vec<StateIndex> = (0..=t as u32).map(|j| (s + j) % 500).collect();
            let outcomes: Vec<StepOutcome> =
                (0..succ.len()).map(|j| outcome(j % 3, t % 2)).collect();
            let step: Vec<ActionId> = (0..t as u32 % 3).map(ActionId).collect();
            let outcomes = graph.share_outcomes(outcomes);
            graph.push_transition(
                s,
                Transition {
                    step: step.into_boxed_slice(),
                    succ: succ.into_boxed_slice(),
                    outcomes,
                    fair: true,
                },
            );
        }
        if s % 3 == 0 {
            graph.shrink_transitions(s);
        }
        let mut lazy = LazySteps::default();
        lazy.actions.extend((0..k as u32).map(ActionId));
        lazy.starts.extend(0..=k as u32);
        lazy.transition = vec![PENDING; k];
        lazy.pending = k;
        graph.set_lazy(s, lazy);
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
    assert_eq!(&*c, &[outcome(1, 0)]);
    assert_eq!(graph.memory(), graph.recount_memory());
}
