//! The lifted model: a checked domain and problem with every name resolved to an index.
//! Built by [`lower`](crate::lower), read by [`ground`](crate::ground).

/// A type with its direct parents (`object` is type 0 and has none).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TypeInfo {
    /// The name.
    pub name: String,
    /// Direct parent types.
    pub parents: Vec<u32>,
}

/// A predicate.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PredicateInfo {
    /// The name.
    pub name: String,
    /// For each parameter, the objects its type admits.
    pub params: Vec<Vec<u32>>,
}

/// A variable in a schema's scope.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VarInfo {
    /// The name, with its `?`.
    pub name: String,
    /// The objects it ranges over.
    pub domain: Vec<u32>,
}

/// The variables of a schema: its parameters first, then quantified variables.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Scope {
    /// All variables.
    pub vars: Vec<VarInfo>,
    /// How many of them are parameters.
    pub params: usize,
}

/// A term: a variable of the scope or an object.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MTerm {
    /// Variable index in the scope.
    Var(u32),
    /// Object index.
    Obj(u32),
}

/// A lifted atom.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct MAtom {
    /// Predicate index.
    pub predicate: u32,
    /// Arguments.
    pub args: Vec<MTerm>,
}

/// A ground atom: predicate and object indices.
pub type GroundAtom = (u32, Vec<u32>);

/// A lifted condition (`imply` is lowered to `or`).
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum MFormula {
    /// Always holds (also numeric comparisons, which are ignored).
    #[default]
    True,
    /// An atom.
    Atom(MAtom),
    /// Equality of two terms.
    Equal(MTerm, MTerm),
    /// Negation.
    Not(Box<MFormula>),
    /// Conjunction.
    And(Vec<MFormula>),
    /// Disjunction.
    Or(Vec<MFormula>),
    /// Universal quantification over scope variables.
    Forall(Vec<u32>, Box<MFormula>),
    /// Existential quantification over scope variables.
    Exists(Vec<u32>, Box<MFormula>),
}

/// A lifted effect.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum MEffect {
    /// Conjunction.
    And(Vec<MEffect>),
    /// A literal made true.
    Literal(MAtom, bool),
    /// A conditional effect.
    When(MFormula, Box<MEffect>),
    /// For every value of the variables.
    Forall(Vec<u32>, Box<MEffect>),
    /// Exactly one alternative.
    OneOf(Vec<MEffect>),
}

/// An action, sensor or event schema.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Schema {
    /// The name.
    pub name: String,
    /// Parameters and quantified variables.
    pub scope: Scope,
    /// The precondition.
    pub precondition: MFormula,
    /// The effect.
    pub effect: MEffect,
    /// Observed atoms (possibly under `forall`).
    pub observe: Vec<MFormula>,
    /// A multi-valued-variable sensing model.
    pub sensing_model: Option<MEffect>,
    /// Resource names or parameters.
    pub resources: Vec<ResourceTerm>,
}

/// A resource of an action: a fixed name or a parameter whose object names the resource.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ResourceTerm {
    /// A fixed name.
    Name(String),
    /// A parameter.
    Var(u32),
}

/// A causal rule schema.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RuleSchema {
    /// The name.
    pub name: String,
    /// Parameters and quantified variables.
    pub scope: Scope,
    /// The condition.
    pub condition: MFormula,
    /// The literals it makes known.
    pub literals: Vec<(MAtom, bool)>,
}

/// A multi-valued variable: for each value of the parameters, exactly one of the atoms holds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MVariable {
    /// The name.
    pub name: String,
    /// Whether it is an observation variable.
    pub observation: bool,
    /// Parameters and quantified variables.
    pub scope: Scope,
    /// The value atoms.
    pub values: MEffect,
}

/// One lowered `:init` element.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum MInit {
    /// A known literal.
    Known(GroundAtom, bool),
    /// An unknown atom.
    Unknown(GroundAtom),
    /// Exactly one alternative holds; each alternative is a conjunction of literals.
    OneOf(Vec<Vec<(GroundAtom, bool)>>),
    /// At least one alternative holds.
    Or(Vec<Vec<(GroundAtom, bool)>>),
}

/// The lifted model of a domain and a problem.
#[derive(Clone, Debug, Default)]
pub struct Model {
    /// The domain's name.
    pub domain_name: String,
    /// The problem's name.
    pub problem_name: String,
    /// Every requirement flag of the domain and the problem.
    pub requirements: Vec<String>,
    /// Types; 0 is `object`.
    pub types: Vec<TypeInfo>,
    /// Objects (domain constants, then problem objects).
    pub objects: Vec<String>,
    /// Predicates.
    pub predicates: Vec<PredicateInfo>,
    /// Action and sensor schemas.
    pub actions: Vec<Schema>,
    /// Event schemas.
    pub events: Vec<Schema>,
    /// Rule schemas.
    pub rules: Vec<RuleSchema>,
    /// Non-inertial atom schemas with their scopes.
    pub non_inertial: Vec<(Scope, MAtom)>,
    /// Multi-valued variables.
    pub variables: Vec<MVariable>,
    /// The default sensing model (applies to actions without their own).
    pub default_sensing_model: Option<(Scope, MEffect)>,
    /// The initial state description.
    pub init: Vec<MInit>,
    /// The goal and its scope.
    pub goal: (Scope, MFormula),
    /// The `(always ψ)` constraints of the domain and the problem, each ψ with its scope.
    pub constraints: Vec<(Scope, MFormula)>,
    /// The `:hidden` states: each a list of true atoms printed as PDDL.
    pub hidden: Vec<Vec<String>>,
    /// Whether `:partial-observability` is required.
    pub partial_observability: bool,
    /// Whether a sensing model was approximated (see [`epicycle_task::Task::approximate`]).
    pub approximate_sensing: bool,
}

impl Model {
    /// Returns a ground atom printed as PDDL, lower case: `(at r1 l2)`.
    pub fn atom_name(&self, predicate: u32, args: &[u32]) -> String {
        let mut s = String::from("(");
        s.push_str(&self.predicates[predicate as usize].name);
        for &a in args {
            s.push(' ');
            s.push_str(&self.objects[a as usize]);
        }
        s.push(')');
        s
    }
}
