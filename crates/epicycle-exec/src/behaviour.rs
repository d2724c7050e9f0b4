//! The operative level's side of execution: behaviours that carry out primitive actions, and
//! the factory that maps a ground action to its behaviour.

use epicycle_task::{ActionId, Task};
use serde::Serialize;
use std::collections::HashMap;

/// What a behaviour reports when ticked.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BehaviourStatus {
    /// Still working; tick again.
    Running,
    /// Finished and believes it did its job (the executor checks the world anyway).
    Success,
    /// Gave up.
    Failure,
}

/// A behaviour of the reactive layer (go-to, kick, look-for-ball…) carrying out one primitive
/// action. `C` is the operative context the executor passes through on every call: the robot's
/// world model and whatever the behaviour commands (motors, a blackboard, a simulated world).
///
/// The executor calls [`start`](Behaviour::start) once, then [`tick`](Behaviour::tick) once per
/// executor tick (not in the tick that started it) until it returns something other than
/// [`BehaviourStatus::Running`], or [`halt`](Behaviour::halt) instead when the step is
/// abandoned.
///
/// IMPORTANT: `tick` must return quickly. A behaviour that waits for something (a motion to
/// finish, a perception to settle) returns `Running` and looks again at the next tick; blocking
/// inside `tick` blocks the whole executor, including [`halt`](crate::Executor::halt).
pub trait Behaviour<C: ?Sized> {
    /// Begins the action at time `now` (seconds, from the caller's clock).
    fn start(&mut self, context: &mut C, now: f64);

    /// Advances the action and reports whether it is still running.
    fn tick(&mut self, context: &mut C, now: f64) -> BehaviourStatus;

    /// Stops the action cleanly (e.g. stops the motors). Called at most once, only while
    /// running; the behaviour is dropped afterwards.
    fn halt(&mut self, context: &mut C, now: f64);
}

/// Makes the behaviour that carries out a ground action.
///
/// Closures `FnMut(&Task, ActionId) -> Option<Box<dyn Behaviour<C>>>` are factories too.
pub trait BehaviourFactory<C: ?Sized> {
    /// Returns a fresh behaviour for `action`, or `None` when the robot has none (the executor
    /// then reports [`FailureReason::NoBehaviour`](crate::FailureReason::NoBehaviour)).
    fn create(&mut self, task: &Task, action: ActionId) -> Option<Box<dyn Behaviour<C>>>;
}

impl<C: ?Sized, F> BehaviourFactory<C> for F
where
    F: FnMut(&Task, ActionId) -> Option<Box<dyn Behaviour<C>>>,
{
    fn create(&mut self, task: &Task, action: ActionId) -> Option<Box<dyn Behaviour<C>>> {
        self(task, action)
    }
}

/// A function that makes a behaviour for a ground action.
pub type BehaviourCreator<C> = Box<dyn FnMut(&Task, ActionId) -> Box<dyn Behaviour<C>>>;

/// A [`BehaviourFactory`] that looks behaviours up by ground action name (`(go-to r1 l2)`),
/// then by schema name (`go-to`), then falls back to a default, if one is set.
pub struct BehaviourRegistry<C: ?Sized> {
    by_action: HashMap<String, BehaviourCreator<C>>,
    by_schema: HashMap<String, BehaviourCreator<C>>,
    fallback: Option<BehaviourCreator<C>>,
}

impl<C: ?Sized> Default for BehaviourRegistry<C> {
    fn default() -> Self {
        Self {
            by_action: HashMap::new(),
            by_schema: HashMap::new(),
            fallback: None,
        }
    }
}

impl<C: ?Sized> BehaviourRegistry<C> {
    /// Returns an empty registry.
    pub fn new() -> Self {
        Self::default()
    }

    /// Registers the behaviour of one ground action, named as PDDL prints it: `(go-to r1 l2)`.
    pub fn register_action(
        &mut self,
        name: &str,
        create: impl FnMut(&Task, ActionId) -> Box<dyn Behaviour<C>> + 'static,
    ) -> &mut Self {
        self.by_action.insert(name.to_string(), Box::new(create));
        self
    }

    /// Registers the behaviour of every ground action of a schema: `go-to` serves
    /// `(go-to r1 l2)` and `(go-to r2 l1)`; `create` reads the arguments from the action name.
    pub fn register_schema(
        &mut self,
        schema: &str,
        create: impl FnMut(&Task, ActionId) -> Box<dyn Behaviour<C>> + 'static,
    ) -> &mut Self {
        self.by_schema.insert(schema.to_string(), Box::new(create));
        self
    }

    /// Sets the behaviour used for actions with no registered behaviour.
    pub fn fallback(
        &mut self,
        create: impl FnMut(&Task, ActionId) -> Box<dyn Behaviour<C>> + 'static,
    ) -> &mut Self {
        self.fallback = Some(Box::new(create));
        self
    }
}

/// Returns the schema name of a ground action name: `go-to` for `(go-to r1 l2)`. Prefer
/// [`Signature::schema_name`](epicycle_task::Signature::schema_name) where the task has a
/// signature (every grounded task has); this is for names alone.
pub fn schema_name(action_name: &str) -> &str {
    let inner = action_name
        .trim()
        .trim_start_matches('(')
        .trim_end_matches(')');
    inner.split_whitespace().next().unwrap_or("")
}

impl<C: ?Sized> BehaviourFactory<C> for BehaviourRegistry<C> {
    fn create(&mut self, task: &Task, action: ActionId) -> Option<Box<dyn Behaviour<C>>> {
        let name = &task.action(action).name;
        if let Some(create) = self.by_action.get_mut(name.as_str()) {
            return Some(create(task, action));
        }
        // The signature names the schema; a task built by hand has none, and then the name
        // is all there is.
        let schema = task
            .signature
            .schema_name(action)
            .unwrap_or_else(|| schema_name(name));
        if let Some(create) = self.by_schema.get_mut(schema) {
            return Some(create(task, action));
        }
        self.fallback.as_mut().map(|create| create(task, action))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Nop;
    impl Behaviour<()> for Nop {
        fn start(&mut self, _: &mut (), _: f64) {}
        fn tick(&mut self, _: &mut (), _: f64) -> BehaviourStatus {
            BehaviourStatus::Success
        }
        fn halt(&mut self, _: &mut (), _: f64) {}
    }

    #[test]
    fn schema_name_strips_parentheses_and_arguments() {
        assert_eq!(schema_name("(go-to r1 l2)"), "go-to");
        assert_eq!(schema_name("(sense-free-area)"), "sense-free-area");
    }

    #[test]
    fn the_schema_comes_from_the_signature_when_there_is_one() {
        let mut task = epicycle_plan::examples::goalkeeper();
        // A signature naming another schema than the action's name: the signature wins.
        task.signature.schemas = vec!["defend".into()];
        task.signature.actions = (0..task.actions.len())
            .map(|_| epicycle_task::GroundOperator {
                schema: epicycle_task::SchemaId(0),
                args: vec![],
            })
            .collect();
        let mut registry: BehaviourRegistry<()> = BehaviourRegistry::new();
        registry.register_schema("go-near-area", |_, _| Box::new(Nop));
        assert!(registry.create(&task, ActionId(0)).is_none());
        registry.register_schema("defend", |_, _| Box::new(Nop));
        assert!(registry.create(&task, ActionId(0)).is_some());
    }

    #[test]
    fn registry_prefers_action_then_schema_then_fallback() {
        let task = epicycle_plan::examples::goalkeeper();
        let mut registry: BehaviourRegistry<()> = BehaviourRegistry::new();
        assert!(registry.create(&task, ActionId(0)).is_none());
        registry.register_schema("go-near-area", |_, _| Box::new(Nop));
        assert!(registry.create(&task, ActionId(0)).is_some());
        assert!(registry.create(&task, ActionId(1)).is_none());
        registry.fallback(|_, _| Box::new(Nop));
        assert!(registry.create(&task, ActionId(1)).is_some());
    }
}
