//! The signature table: `finalize` marks the fluents it invents as internal when grounding
//! filled the signature in, and leaves a hand-built task's signature alone.

use epicycle_task::{
    Action, Clause, ClauseKind, Condition, ConditionalEffect, FluentId, FluentOrigin, GroundAtom,
    Literal, ObjectId, Outcome, PredicateId, Signature, Task,
};

/// `(at a)`, `(at b)`: exactly one holds initially, and `(go b)` moves: the clause needs a
/// validity fluent.
fn task(with_signature: bool) -> Task {
    let mut task = Task::new("t", vec!["(at a)".into(), "(at b)".into()]);
    if with_signature {
        task.signature = Signature {
            predicates: vec!["at".into()],
            schemas: vec!["go".into()],
            objects: vec!["a".into(), "b".into()],
            fluents: (0..2)
                .map(|o| {
                    FluentOrigin::Atom(GroundAtom {
                        predicate: PredicateId(0),
                        args: vec![ObjectId(o)],
                    })
                })
                .collect(),
            actions: vec![epicycle_task::GroundOperator {
                schema: epicycle_task::SchemaId(0),
                args: vec![ObjectId(1)],
            }],
            events: vec![],
        };
    }
    let (a, b) = (FluentId(0), FluentId(1));
    task.clauses.push(Clause {
        literals: vec![Literal::pos(a), Literal::pos(b)],
        kind: ClauseKind::ExactlyOne,
        validity: None,
    });
    task.actions.push(Action {
        name: "(go b)".into(),
        precondition: Condition::always(),
        outcomes: vec![Outcome {
            effects: vec![ConditionalEffect {
                condition: vec![],
                literals: vec![Literal::pos(b), Literal::neg(a)],
            }],
        }],
        observes: vec![],
        resources: vec![],
    });
    task.finalize().expect("consistent");
    task
}

#[test]
fn finalize_marks_the_validity_fluent_internal() {
    let t = task(true);
    assert_eq!(t.fluents.len(), 3, "a validity fluent was added");
    let v = FluentId(2);
    assert!(t.fluents[2].hidden);
    assert!(t.signature.is_internal(v));
    assert_eq!(t.signature.atom(v), None);
    let at_b = t.signature.atom(FluentId(1)).expect("an atom");
    assert_eq!(t.signature.atom_name(at_b), "(at b)");
    assert_eq!(t.signature.atom_template(at_b, ObjectId(1), "*"), "(at *)");
    assert_eq!(
        t.signature.schema_name(epicycle_task::ActionId(0)),
        Some("go")
    );
}

#[test]
fn a_hand_built_task_keeps_an_empty_signature() {
    let t = task(false);
    assert_eq!(t.fluents.len(), 3);
    assert!(t.signature.fluents.is_empty());
    assert!(!t.signature.is_internal(FluentId(2)));
    assert_eq!(t.signature.atom(FluentId(0)), None);
    assert_eq!(t.signature.schema_name(epicycle_task::ActionId(0)), None);
}

#[test]
fn literals_read_back_by_name() {
    let t = task(false);
    for f in 0..t.fluent_count() {
        for l in [
            Literal::pos(FluentId(f as u32)),
            Literal::neg(FluentId(f as u32)),
        ] {
            assert_eq!(t.literal_by_name(&t.literal_name(l)), Some(l));
        }
    }
    assert_eq!(
        t.literal_by_name(" (not  (at a)) "),
        Some(Literal::neg(FluentId(0)))
    );
    assert_eq!(t.literal_by_name("(at c)"), None);
    assert_eq!(t.literal_by_name("(not (at c))"), None);
}
