//! The ground task: fluents, actions, rules, constraints, events, initial state and goal.

use crate::constraint::StateConstraint;
use crate::ids::{ActionId, EventId, FluentId, Literal};
use crate::signature::{FluentOrigin, Signature};
use crate::state::{words_for, KnowledgeState};

/// A conjunction of literals.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct Conjunction {
    /// The literals, all of which must hold.
    pub literals: Vec<Literal>,
}

/// A condition in disjunctive normal form: it holds if one of its conjunctions holds.
///
/// `Condition::always()` has one empty conjunction; a condition with no conjunction never holds.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Condition {
    /// The alternatives.
    pub disjuncts: Vec<Conjunction>,
}

impl Condition {
    /// Returns the condition that always holds.
    pub fn always() -> Self {
        Self {
            disjuncts: vec![Conjunction::default()],
        }
    }

    /// Returns the condition that never holds.
    pub fn never() -> Self {
        Self {
            disjuncts: Vec::new(),
        }
    }

    /// Returns a condition of one conjunction.
    pub fn all(literals: Vec<Literal>) -> Self {
        Self {
            disjuncts: vec![Conjunction { literals }],
        }
    }

    /// Returns whether the condition is known to hold in `state`.
    #[inline]
    pub fn known_in(&self, state: &KnowledgeState) -> bool {
        self.disjuncts
            .iter()
            .any(|c| c.literals.iter().all(|&l| state.knows(l)))
    }

    /// Returns whether the condition is known not to hold in `state`.
    #[inline]
    pub fn known_false_in(&self, state: &KnowledgeState) -> bool {
        self.disjuncts
            .iter()
            .all(|c| c.literals.iter().any(|&l| state.knows(l.negated())))
    }

    /// Iterates over every literal the condition mentions.
    pub fn literals(&self) -> impl Iterator<Item = Literal> + '_ {
        self.disjuncts
            .iter()
            .flat_map(|c| c.literals.iter().copied())
    }
}

/// Effect literals that take place when a condition holds before the step.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct ConditionalEffect {
    /// Literals that must be known before the step for the effect to be known to take place.
    pub condition: Vec<Literal>,
    /// The literals made true.
    pub literals: Vec<Literal>,
}

/// One alternative outcome of a nondeterministic (`oneof`) action; deterministic actions have one.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct Outcome {
    /// The effects of this outcome, applied together.
    pub effects: Vec<ConditionalEffect>,
}

/// A ground action.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Action {
    /// The name as PDDL prints it, e.g. `(enter-area r2)`.
    pub name: String,
    /// What must be known before the action can start.
    pub precondition: Condition,
    /// The alternative outcomes; at least one. More than one means the action is nondeterministic.
    pub outcomes: Vec<Outcome>,
    /// Fluents whose value the action observes after its effects (a sensing action).
    pub observes: Vec<FluentId>,
    /// Resources the action occupies; actions sharing one never run in the same step.
    pub resources: Vec<u32>,
}

impl Action {
    /// Returns whether the action senses something.
    pub fn is_sensing(&self) -> bool {
        !self.observes.is_empty()
    }

    /// Returns whether the action has more than one outcome.
    pub fn is_nondeterministic(&self) -> bool {
        self.outcomes.len() > 1
    }
}

/// A causal rule (ramification): when the condition is known, the effect literals are known.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rule {
    /// The rule's ground name.
    pub name: String,
    /// The literals that trigger the rule.
    pub condition: Vec<Literal>,
    /// The literals the rule makes known.
    pub literals: Vec<Literal>,
}

/// How a [`Clause`] constrains its literals.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ClauseKind {
    /// Exactly one literal holds (`oneof` in `:init`).
    ExactlyOne,
    /// At least one literal holds (`or` in `:init`).
    AtLeastOne,
}

/// A state constraint from `:init` (`oneof` or `or`), used to propagate knowledge.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Clause {
    /// The literals.
    pub literals: Vec<Literal>,
    /// Exactly one or at least one.
    pub kind: ClauseKind,
    /// A fluent known true while the clause still holds; `None` when nothing can change it.
    pub validity: Option<FluentId>,
}

/// A constraint on the initial worlds, as the problem states it: which full assignments the
/// initial belief contains. Unlike [`Clause`]s (used to propagate knowledge while they hold),
/// these keep `oneof`s whose alternatives are conjunctions, and constraints over non-inertial
/// fluents; the executor samples initial worlds from them.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum InitialConstraint {
    /// Exactly one of the conjunctions holds.
    ExactlyOne(Vec<Vec<Literal>>),
    /// At least one of the literals holds.
    AtLeastOne(Vec<Literal>),
}

impl InitialConstraint {
    /// Returns whether the constraint holds in a world where `holds` tells each literal's value.
    pub fn holds_in(&self, holds: impl Fn(Literal) -> bool) -> bool {
        match self {
            InitialConstraint::ExactlyOne(alternatives) => {
                alternatives
                    .iter()
                    .filter(|c| c.iter().all(|&l| holds(l)))
                    .count()
                    == 1
            }
            InitialConstraint::AtLeastOne(literals) => literals.iter().any(|&l| holds(l)),
        }
    }

    fn of_clause(c: &Clause) -> Self {
        match c.kind {
            ClauseKind::ExactlyOne => {
                InitialConstraint::ExactlyOne(c.literals.iter().map(|&l| vec![l]).collect())
            }
            ClauseKind::AtLeastOne => InitialConstraint::AtLeastOne(c.literals.clone()),
        }
    }
}

/// A ground exogenous event: the robot does not control it; the planner treats the fluents it
/// touches as non-inertial, and the executor uses it to explain observations.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Event {
    /// The name as PDDL prints it.
    pub name: String,
    /// When the event can happen.
    pub precondition: Condition,
    /// Its alternative outcomes.
    pub outcomes: Vec<Outcome>,
}

/// A ground fluent.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Fluent {
    /// The atom as PDDL prints it, e.g. `(in-area r1)`.
    pub name: String,
    /// Internal bookkeeping fluents (clause validity) are not shown to users.
    pub hidden: bool,
}

/// A ground planning task over knowledge states. Built by `epicycle-lang`'s grounding, read by
/// the planner, the verifier and the executor.
///
/// Call [`Task::finalize`] after filling the fields; it computes derived data and closes the
/// initial state.
#[derive(Clone, Debug)]
pub struct Task {
    /// The problem's name.
    pub name: String,
    /// The ground fluents.
    pub fluents: Vec<Fluent>,
    /// The ground actions.
    pub actions: Vec<Action>,
    /// The causal rules.
    pub rules: Vec<Rule>,
    /// The state constraints from `:init`.
    pub clauses: Vec<Clause>,
    /// Every constraint on the initial worlds (`finalize` adds those of the clauses).
    pub initial_constraints: Vec<InitialConstraint>,
    /// The exogenous events.
    pub events: Vec<Event>,
    /// The declared state constraints `(always ψ)` (see [`StateConstraint`]).
    pub constraints: Vec<StateConstraint>,
    /// Fluents declared non-inertial (the event-touched ones are added by `finalize`).
    pub non_inertial: Vec<FluentId>,
    /// When true, `oneof` outcomes are not observed.
    pub partial_observability: bool,
    /// When true, the task only approximates its source (a multi-valued sensing model read as
    /// observing the fluents of its conditions): a plan assumes what the approximation senses,
    /// and finding no plan proves nothing.
    pub approximate: bool,
    /// What is known initially.
    pub initial: KnowledgeState,
    /// The goal; plans end where it is known to hold.
    pub goal: Condition,
    /// What each fluent, action and event is an instance of (filled in by grounding; empty
    /// for a task built by hand).
    pub signature: Signature,
    /// Bit mask of non-inertial fluents (derived).
    pub(crate) non_inertial_mask: Vec<u64>,
    /// For each fluent, the clauses that mention it (derived).
    pub(crate) clauses_of: Vec<Vec<u32>>,
    /// The clauses as word masks, for propagation (derived).
    pub(crate) clause_masks: crate::clauses::ClauseMasks,
    /// For each fluent, the rules whose condition mentions it (derived).
    pub(crate) rules_of: Vec<Vec<u32>>,
    /// For each literal fact (`2f` true, `2f+1` false), the actions watching it: an action is
    /// only checked when its watched literal is known (derived).
    pub(crate) watch: Vec<Vec<ActionId>>,
    /// Actions with no single literal to watch (disjunctive or empty preconditions; derived).
    pub(crate) unwatched: Vec<ActionId>,
}

/// Why [`Task::finalize`] rejected a task.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TaskError {
    /// The initial state contradicts the rules or the `:init` constraints.
    InconsistentInitialState,
}

impl std::fmt::Display for TaskError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TaskError::InconsistentInitialState => {
                f.write_str("the initial state contradicts the rules or the :init constraints")
            }
        }
    }
}

impl std::error::Error for TaskError {}

impl Task {
    /// Returns an empty task with `fluent_names` as fluents; fill the rest, then `finalize`.
    pub fn new(name: impl Into<String>, fluent_names: Vec<String>) -> Self {
        let n = fluent_names.len();
        Task {
            name: name.into(),
            fluents: fluent_names
                .into_iter()
                .map(|name| Fluent {
                    name,
                    hidden: false,
                })
                .collect(),
            actions: Vec::new(),
            rules: Vec::new(),
            clauses: Vec::new(),
            initial_constraints: Vec::new(),
            events: Vec::new(),
            constraints: Vec::new(),
            non_inertial: Vec::new(),
            partial_observability: false,
            approximate: false,
            initial: KnowledgeState::unknown(n),
            goal: Condition::always(),
            signature: Signature::default(),
            non_inertial_mask: Vec::new(),
            clauses_of: Vec::new(),
            clause_masks: Default::default(),
            rules_of: Vec::new(),
            watch: Vec::new(),
            unwatched: Vec::new(),
        }
    }

    /// Adds a fluent and returns its id. Call before `finalize`. A hidden fluent is marked
    /// internal in the signature when the signature covers the fluents before it; a visible
    /// one has no signature entry (and neither has any fluent after it).
    pub fn add_fluent(&mut self, name: String, hidden: bool) -> FluentId {
        let id = FluentId(self.fluents.len() as u32);
        self.fluents.push(Fluent { name, hidden });
        if hidden && self.signature.fluents.len() == id.index() {
            self.signature.fluents.push(FluentOrigin::Internal);
        }
        // The bitsets grow a word at a time: copy only when a new word is needed.
        if words_for(self.fluents.len()) != self.initial.words().len() / 2 {
            let mut grown = KnowledgeState::unknown(self.fluents.len());
            for l in self.initial.literals() {
                grown.set(l);
            }
            self.initial = grown;
        }
        id
    }

    /// Computes derived data (non-inertial mask including event-touched fluents, clause validity
    /// fluents, indexes) and closes the initial state under the rules and constraints.
    pub fn finalize(&mut self) -> Result<(), TaskError> {
        // Every fluent an event can change is non-inertial.
        let mut touched: Vec<FluentId> = Vec::new();
        for e in &self.events {
            for o in &e.outcomes {
                for eff in &o.effects {
                    touched.extend(eff.literals.iter().map(|l| l.fluent));
                }
            }
        }
        self.non_inertial.extend(touched);
        self.non_inertial.sort();
        self.non_inertial.dedup();
        let initial_only = self.split_clauses();
        self.index();

        // The initial state: closed under the constraints (including the ones that only hold
        // initially) and the rules.
        let mut init = self.initial.clone();
        let all_clauses: Vec<Clause> = self.clauses.iter().cloned().chain(initial_only).collect();
        if !crate::closure::propagate_reference(&mut init, &all_clauses)
            || !self.close(&mut init, None)
        {
            return Err(TaskError::InconsistentInitialState);
        }
        self.initial = init;
        Ok(())
    }

    /// Records every clause among the initial constraints; keeps as clauses those over inertial
    /// fluents, giving a validity fluent to each that actions can break; returns the others
    /// (which only hold initially).
    fn split_clauses(&mut self) -> Vec<Clause> {
        // A clause over fluents that actions can change holds only until one of them changes:
        // give it a validity fluent that every such effect falsifies.
        let mut changed = vec![false; self.fluents.len()];
        for a in &self.actions {
            for o in &a.outcomes {
                for eff in &o.effects {
                    for l in &eff.literals {
                        changed[l.fluent.index()] = true;
                    }
                }
            }
        }
        let mut non_inertial = vec![false; self.fluents.len()];
        for f in &self.non_inertial {
            non_inertial[f.index()] = true;
        }
        let mut clauses = std::mem::take(&mut self.clauses);
        // The initial worlds obey every clause, including those that stop holding later.
        let mut known: std::collections::HashSet<InitialConstraint> =
            self.initial_constraints.iter().cloned().collect();
        for c in &clauses {
            let ic = InitialConstraint::of_clause(c);
            if known.insert(ic.clone()) {
                self.initial_constraints.push(ic);
            }
        }
        let mut initial_only = Vec::new();
        clauses.retain(|c| {
            if c.literals.iter().any(|l| non_inertial[l.fluent.index()]) {
                initial_only.push(c.clone());
                false
            } else {
                true
            }
        });
        // The effects that touch each fluent, as (action, outcome, effect) indexes: looking
        // them up per clause instead of scanning every effect for every clause (p7 of
        // unknown-blocksworld: 2 486 clauses × 350 actions, most of its grounding time).
        let mut touching: Vec<Vec<(u32, u32, u32)>> = vec![Vec::new(); self.fluents.len()];
        for (ai, a) in self.actions.iter().enumerate() {
            for (oi, o) in a.outcomes.iter().enumerate() {
                for (ei, eff) in o.effects.iter().enumerate() {
                    for l in &eff.literals {
                        let list = &mut touching[l.fluent.index()];
                        let at = (ai as u32, oi as u32, ei as u32);
                        if list.last() != Some(&at) {
                            list.push(at);
                        }
                    }
                }
            }
        }
        let mut effects: Vec<(u32, u32, u32)> = Vec::new();
        for (ci, c) in clauses.iter_mut().enumerate() {
            if c.validity.is_none() && c.literals.iter().any(|l| changed[l.fluent.index()]) {
                let v = self.add_fluent(format!("(clause-holds {ci})"), true);
                self.initial.set(Literal::pos(v));
                c.validity = Some(v);
                effects.clear();
                for l in &c.literals {
                    effects.extend_from_slice(&touching[l.fluent.index()]);
                }
                // In the order of the effects (as the scan over every action added them).
                effects.sort_unstable();
                effects.dedup();
                for &(a, o, e) in &effects {
                    self.actions[a as usize].outcomes[o as usize].effects[e as usize]
                        .literals
                        .push(Literal::neg(v));
                }
            }
        }
        self.clauses = clauses;
        initial_only
    }

    /// Builds the derived indexes: the non-inertial mask, the clauses and rules of each
    /// fluent, and the applicability index.
    fn index(&mut self) {
        let n = self.fluents.len();
        let mut mask = vec![0u64; words_for(n)];
        for f in &self.non_inertial {
            mask[f.index() / 64] |= 1 << (f.index() % 64);
        }
        self.non_inertial_mask = mask;
        self.clauses_of = vec![Vec::new(); n];
        for (i, c) in self.clauses.iter().enumerate() {
            for l in &c.literals {
                self.clauses_of[l.fluent.index()].push(i as u32);
            }
            if let Some(v) = c.validity {
                self.clauses_of[v.index()].push(i as u32);
            }
        }
        self.clause_masks = crate::clauses::ClauseMasks::compile(&self.clauses, words_for(n));
        self.rules_of = vec![Vec::new(); n];
        for (i, r) in self.rules.iter().enumerate() {
            for l in &r.condition {
                self.rules_of[l.fluent.index()].push(i as u32);
            }
        }

        // Applicability index: watch one literal of each action, positive where possible (far
        // fewer fluents are known true than known false under the closed world).
        self.watch = vec![Vec::new(); 2 * n];
        self.unwatched.clear();
        // Watch the rarest literal of each precondition, positive ones first.
        let mut uses = vec![0u32; 2 * n];
        for a in &self.actions {
            for l in a.precondition.literals() {
                uses[2 * l.fluent.index() + usize::from(!l.positive)] += 1;
            }
        }
        for (i, a) in self.actions.iter().enumerate() {
            let id = ActionId(i as u32);
            match a.precondition.disjuncts.as_slice() {
                [only] if !only.literals.is_empty() => {
                    let l = only
                        .literals
                        .iter()
                        .min_by_key(|l| {
                            (
                                !l.positive,
                                uses[2 * l.fluent.index() + usize::from(!l.positive)],
                            )
                        })
                        .expect("non-empty");
                    self.watch[2 * l.fluent.index() + usize::from(!l.positive)].push(id);
                }
                _ => self.unwatched.push(id),
            }
        }
    }

    /// Appends to `out` every action whose precondition is known in `state`, in id order.
    pub fn applicable_actions(&self, state: &KnowledgeState, out: &mut Vec<ActionId>) {
        let start = out.len();
        for &a in &self.unwatched {
            if self.actions[a.index()].precondition.known_in(state) {
                out.push(a);
            }
        }
        for l in state.literals() {
            let f = 2 * l.fluent.index() + usize::from(!l.positive);
            if let Some(list) = self.watch.get(f) {
                for &a in list {
                    if self.actions[a.index()].precondition.known_in(state) {
                        out.push(a);
                    }
                }
            }
        }
        out[start..].sort_unstable();
    }

    /// Returns the number of fluents.
    pub fn fluent_count(&self) -> usize {
        self.fluents.len()
    }

    /// Returns the action with id `id`.
    pub fn action(&self, id: ActionId) -> &Action {
        &self.actions[id.index()]
    }

    /// Returns the event with id `id`.
    pub fn event(&self, id: EventId) -> &Event {
        &self.events[id.index()]
    }

    /// Returns whether `fluent` is non-inertial (its knowledge does not persist across a step).
    pub fn is_non_inertial(&self, fluent: FluentId) -> bool {
        self.non_inertial_mask
            .get(fluent.index() / 64)
            .is_some_and(|w| w >> (fluent.index() % 64) & 1 == 1)
    }

    /// Returns the bit mask of non-inertial fluents.
    pub fn non_inertial_mask(&self) -> &[u64] {
        &self.non_inertial_mask
    }

    /// Returns whether the goal is known to hold in `state`.
    pub fn is_goal(&self, state: &KnowledgeState) -> bool {
        self.goal.known_in(state)
    }

    /// Returns `literal` printed as PDDL: `(at r1 l2)` or `(not (at r1 l2))`.
    pub fn literal_name(&self, literal: Literal) -> String {
        let name = &self.fluents[literal.fluent.index()].name;
        if literal.positive {
            name.clone()
        } else {
            format!("(not {name})")
        }
    }

    /// Returns the visible known literals of `state`, printed as PDDL.
    pub fn describe(&self, state: &KnowledgeState) -> Vec<String> {
        state
            .literals()
            .filter(|l| {
                l.fluent.index() < self.fluents.len() && !self.fluents[l.fluent.index()].hidden
            })
            .map(|l| self.literal_name(l))
            .collect()
    }

    /// Returns the id of the fluent printed as `name`, if any.
    pub fn fluent_by_name(&self, name: &str) -> Option<FluentId> {
        self.fluents
            .iter()
            .position(|f| f.name == name)
            .map(|i| FluentId(i as u32))
    }

    /// Returns the literal printed as `text` (`(at r1 l2)` or `(not (at r1 l2))`, as
    /// [`Task::literal_name`] prints it), if its fluent exists.
    pub fn literal_by_name(&self, text: &str) -> Option<Literal> {
        let text = text.trim();
        match text.strip_prefix("(not ").and_then(|r| r.strip_suffix(')')) {
            Some(inner) => self.fluent_by_name(inner.trim()).map(Literal::neg),
            None => self.fluent_by_name(text).map(Literal::pos),
        }
    }

    /// Returns the id of the action printed as `name`, if any.
    pub fn action_by_name(&self, name: &str) -> Option<ActionId> {
        self.actions
            .iter()
            .position(|a| a.name == name)
            .map(|i| ActionId(i as u32))
    }
}
