//! What each ground fluent, action and event is an instance of: a predicate or schema and its
//! argument objects, with the tables of their names.
//!
//! Grounding fills it in; the planner reads structure from here (which objects a fluent
//! mentions, which action is the image of another under a swap of objects) instead of taking
//! the names apart. Names stay for display: [`Signature::atom_name`] prints the same text
//! grounding gives the fluent.

use crate::ids::{ActionId, EventId, FluentId, ObjectId, PredicateId, SchemaId};

/// A ground atom: a predicate applied to objects.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct GroundAtom {
    /// The predicate.
    pub predicate: PredicateId,
    /// The arguments, in the predicate's parameter order.
    pub args: Vec<ObjectId>,
}

/// A ground operator: an action or event schema applied to objects (its parameters).
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct GroundOperator {
    /// The schema.
    pub schema: SchemaId,
    /// The arguments, in the schema's parameter order.
    pub args: Vec<ObjectId>,
}

/// What a fluent stands for.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum FluentOrigin {
    /// An atom of the source problem.
    Atom(GroundAtom),
    /// Bookkeeping that grounding or [`Task::finalize`](crate::Task::finalize) invented (a
    /// clause's validity fluent `(clause-holds N)`): no atom of the source, not shown to users.
    Internal,
}

/// The signature of a ground task: the names of its predicates, schemas and objects, and for
/// each fluent, action and event what it is an instance of.
///
/// A task built by hand (tests, `epicycle_plan::examples`) may leave it empty, or cover only
/// a prefix of the fluents: whatever reads it treats a missing entry as "no structure known"
/// (the planner then finds no interchangeable objects and no mutex groups).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Signature {
    /// Predicate names, by [`PredicateId`].
    pub predicates: Vec<String>,
    /// Action and event schema names, by [`SchemaId`].
    pub schemas: Vec<String>,
    /// Object names (domain constants, then problem objects), by [`ObjectId`].
    pub objects: Vec<String>,
    /// For each fluent (by [`FluentId`]), what it stands for.
    pub fluents: Vec<FluentOrigin>,
    /// For each action (by [`ActionId`]), its schema and arguments.
    pub actions: Vec<GroundOperator>,
    /// For each event (by [`EventId`]), its schema and arguments.
    pub events: Vec<GroundOperator>,
}

impl Signature {
    /// Returns the atom `fluent` stands for; `None` for an internal fluent or one the
    /// signature does not cover.
    pub fn atom(&self, fluent: FluentId) -> Option<&GroundAtom> {
        match self.fluents.get(fluent.index()) {
            Some(FluentOrigin::Atom(a)) => Some(a),
            _ => None,
        }
    }

    /// Returns whether `fluent` is marked internal (bookkeeping, not an atom of the source).
    pub fn is_internal(&self, fluent: FluentId) -> bool {
        matches!(
            self.fluents.get(fluent.index()),
            Some(FluentOrigin::Internal)
        )
    }

    /// Returns the schema and arguments of `action`, if the signature covers it.
    pub fn action(&self, action: ActionId) -> Option<&GroundOperator> {
        self.actions.get(action.index())
    }

    /// Returns the schema and arguments of `event`, if the signature covers it.
    pub fn event(&self, event: EventId) -> Option<&GroundOperator> {
        self.events.get(event.index())
    }

    /// Returns the schema name of `action` (`go-to` for `(go-to r1 l2)`), if covered.
    pub fn schema_name(&self, action: ActionId) -> Option<&str> {
        self.action(action)
            .map(|o| self.schemas[o.schema.index()].as_str())
    }

    /// Returns the name of an object.
    pub fn object_name(&self, object: ObjectId) -> &str {
        &self.objects[object.index()]
    }

    /// Returns the name of a predicate.
    pub fn predicate_name(&self, predicate: PredicateId) -> &str {
        &self.predicates[predicate.index()]
    }

    /// Prints `atom` as PDDL, `(at r1 l2)`: the name grounding gives its fluent.
    pub fn atom_name(&self, atom: &GroundAtom) -> String {
        self.print(self.predicate_name(atom.predicate), &atom.args, |o| {
            self.object_name(o)
        })
    }

    /// Prints `atom` with `object` replaced by `stand_in` (`(at * l2)` for `r1`): one object's
    /// place in an atom.
    pub fn atom_template(&self, atom: &GroundAtom, object: ObjectId, stand_in: &str) -> String {
        self.print(self.predicate_name(atom.predicate), &atom.args, |o| {
            if o == object {
                stand_in
            } else {
                self.object_name(o)
            }
        })
    }

    /// Prints `operator` as PDDL, `(go-to r1 l2)`: the name grounding gives its action.
    pub fn operator_name(&self, operator: &GroundOperator) -> String {
        self.print(
            &self.schemas[operator.schema.index()],
            &operator.args,
            |o| self.object_name(o),
        )
    }

    fn print<'s>(
        &'s self,
        head: &str,
        args: &[ObjectId],
        name: impl Fn(ObjectId) -> &'s str,
    ) -> String {
        let mut s = String::with_capacity(head.len() + 2 + 8 * args.len());
        s.push('(');
        s.push_str(head);
        for &a in args {
            s.push(' ');
            s.push_str(name(a));
        }
        s.push(')');
        s
    }
}
