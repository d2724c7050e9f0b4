//! Index newtypes and literals.

use std::fmt;

macro_rules! index_type {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub struct $name(pub u32);

        impl $name {
            /// Returns the id as an index into the owning vector.
            #[inline]
            pub fn index(self) -> usize {
                self.0 as usize
            }
        }
    };
}

index_type!(
    /// A ground fluent (atom) of a [`Task`](crate::Task).
    FluentId
);
index_type!(
    /// A ground action of a [`Task`](crate::Task).
    ActionId
);
index_type!(
    /// A ground exogenous event of a [`Task`](crate::Task).
    EventId
);
index_type!(
    /// An object of a task's [`Signature`](crate::Signature).
    ObjectId
);
index_type!(
    /// A predicate of a task's [`Signature`](crate::Signature).
    PredicateId
);
index_type!(
    /// An action or event schema of a task's [`Signature`](crate::Signature).
    SchemaId
);

/// A fluent or its negation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Literal {
    /// The fluent.
    pub fluent: FluentId,
    /// `true` for the fluent itself, `false` for its negation.
    pub positive: bool,
}

impl Literal {
    /// Returns the positive literal of `fluent`.
    pub fn pos(fluent: FluentId) -> Self {
        Self {
            fluent,
            positive: true,
        }
    }

    /// Returns the negative literal of `fluent`.
    pub fn neg(fluent: FluentId) -> Self {
        Self {
            fluent,
            positive: false,
        }
    }

    /// Returns the complementary literal.
    #[must_use]
    pub fn negated(self) -> Self {
        Self {
            fluent: self.fluent,
            positive: !self.positive,
        }
    }
}

/// What is known of one fluent.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Truth {
    /// Known to hold.
    True,
    /// Known not to hold.
    False,
    /// Neither.
    Unknown,
}

impl fmt::Display for Truth {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Truth::True => "true",
            Truth::False => "false",
            Truth::Unknown => "unknown",
        })
    }
}
