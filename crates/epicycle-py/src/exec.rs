//! The executor with Python world models and behaviours, and `run_episodes` on the symbolic
//! world.

use crate::lang::Task;
use crate::plan::Plan;
use crate::to_py;
use epicycle_exec::{
    Behaviour, BehaviourStatus, ExecConfig, ExecStatus, Executor as RustExecutor, ExogenousMode,
    FaultMode, RunConfig, Visibility, WorldModel,
};
use epicycle_plan::Plan as RustPlan;
use epicycle_task::{ActionId, FluentId, Task as RustTask, Truth};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::cell::RefCell;
use std::sync::{Arc, Mutex};

/// The operative context handed to the executor for one call: the Python world object, and
/// the first exception a Python callback raised (re-raised when the call returns).
pub struct Context {
    world: Py<PyAny>,
    task: Arc<RustTask>,
    error: RefCell<Option<PyErr>>,
}

impl Context {
    fn keep(&self, e: PyErr) {
        let mut slot = self.error.borrow_mut();
        if slot.is_none() {
            *slot = Some(e);
        }
    }
}

impl WorldModel for Context {
    fn truth(&self, fluent: FluentId) -> Truth {
        let name = &self.task.fluents[fluent.0 as usize].name;
        Python::attach(|py| {
            let answer = self.world.bind(py).call_method1("truth", (name.as_str(),));
            match answer.and_then(|v| v.extract::<Option<bool>>()) {
                Ok(Some(true)) => Truth::True,
                Ok(Some(false)) => Truth::False,
                Ok(None) => Truth::Unknown,
                Err(e) => {
                    self.keep(e);
                    Truth::Unknown
                }
            }
        })
    }
}

/// A behaviour written in Python: an object with `start(world, now)`, `tick(world, now)` and
/// `halt(world, now)`.
struct PyBehaviour {
    object: Py<PyAny>,
}

impl PyBehaviour {
    fn call(&self, context: &Context, method: &str, now: f64) -> Option<Py<PyAny>> {
        Python::attach(|py| {
            let world = context.world.bind(py);
            match self.object.bind(py).call_method1(method, (world, now)) {
                Ok(v) => Some(v.unbind()),
                Err(e) => {
                    context.keep(e);
                    None
                }
            }
        })
    }
}

impl Behaviour<Context> for PyBehaviour {
    fn start(&mut self, context: &mut Context, now: f64) {
        self.call(context, "start", now);
    }

    fn tick(&mut self, context: &mut Context, now: f64) -> BehaviourStatus {
        let Some(value) = self.call(context, "tick", now) else {
            return BehaviourStatus::Failure;
        };
        Python::attach(|py| {
            let value = value.bind(py);
            if value.is_none() {
                return BehaviourStatus::Running;
            }
            if let Ok(b) = value.extract::<bool>() {
                return if b {
                    BehaviourStatus::Success
                } else {
                    BehaviourStatus::Failure
                };
            }
            match value.extract::<String>().as_deref() {
                Ok("running") => BehaviourStatus::Running,
                Ok("success") => BehaviourStatus::Success,
                Ok("failure") => BehaviourStatus::Failure,
                _ => {
                    context.keep(pyo3::exceptions::PyValueError::new_err(format!(
                        "a behaviour's tick must return 'running', 'success' or 'failure' \
                         (or True/False/None), not {value:?}"
                    )));
                    BehaviourStatus::Failure
                }
            }
        })
    }

    fn halt(&mut self, context: &mut Context, now: f64) {
        self.call(context, "halt", now);
    }
}

/// Makes a Python behaviour for a ground action: `behaviours` is a callable
/// `(action_name) -> behaviour | None`, or a mapping from ground action names (`(go-to r1 l2)`)
/// or schema names (`go-to`) to such callables (`"*"`: every other action).
fn create(
    behaviours: &Py<PyAny>,
    failed: &Mutex<Option<PyErr>>,
    task: &RustTask,
    action: ActionId,
) -> Option<Box<dyn Behaviour<Context>>> {
    let name = task.action(action).name.as_str();
    Python::attach(|py| {
        let b = behaviours.bind(py);
        let maker = match b.cast::<PyDict>() {
            Ok(map) => {
                // The signature names the schema; a task built by hand has none.
                let schema = task
                    .signature
                    .schema_name(action)
                    .unwrap_or_else(|| epicycle_exec::schema_name(name));
                let found = [name, schema, "*"]
                    .iter()
                    .find_map(|k| map.get_item(k).ok().flatten());
                found?
            }
            Err(_) => b.clone(),
        };
        // A failing factory shows as "no behaviour"; `Executor::tick` re-raises its error.
        let made = match maker.call1((name,)) {
            Ok(made) => made,
            Err(e) => {
                failed
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .get_or_insert(e);
                return None;
            }
        };
        (!made.is_none()).then(|| {
            Box::new(PyBehaviour {
                object: made.unbind(),
            }) as Box<_>
        })
    })
}

struct Owner {
    task: Arc<RustTask>,
    plan: Arc<RustPlan>,
}

type Exec<'a> = RustExecutor<'a, Context>;

self_cell::self_cell!(
    struct ExecCell {
        owner: Owner,
        #[not_covariant]
        dependent: Exec,
    }
);

fn status_name(status: ExecStatus) -> &'static str {
    match status {
        ExecStatus::Idle => "idle",
        ExecStatus::Running => "running",
        ExecStatus::Succeeded => "succeeded",
        ExecStatus::Failed(_) => "failed",
        ExecStatus::Halted => "halted",
    }
}

/// Runs a plan one tick at a time with a Python world model and Python behaviours; monitors,
/// recovers within the plan and reports failures, exactly as the Rust executor.
#[pyclass(unsendable, module = "epicycle._native", name = "Executor")]
pub struct Executor {
    cell: ExecCell,
    task: Arc<RustTask>,
    factory_error: Arc<Mutex<Option<PyErr>>>,
}

impl Executor {
    fn context(&self, world: &Bound<'_, PyAny>) -> Context {
        Context {
            world: world.clone().unbind(),
            task: self.task.clone(),
            error: RefCell::new(None),
        }
    }
}

#[pymethods]
impl Executor {
    #[new]
    #[pyo3(signature = (task, plan, behaviours, *, max_loop_iterations = 50, max_loop_seconds = f64::INFINITY, max_step_failures = 3, step_timeout = None, strict_recovery = false))]
    #[allow(clippy::too_many_arguments)] // Python keyword arguments, one per ExecConfig field.
    fn new(
        task: &Task,
        plan: &Plan,
        behaviours: Py<PyAny>,
        max_loop_iterations: u32,
        max_loop_seconds: f64,
        max_step_failures: u32,
        step_timeout: Option<f64>,
        strict_recovery: bool,
    ) -> PyResult<Self> {
        if !Arc::ptr_eq(&task.task, &plan.task) {
            return Err(pyo3::exceptions::PyValueError::new_err(
                "the plan was not made for this task object (use Plan.from_json(task, plan.to_json()))",
            ));
        }
        let config = ExecConfig {
            max_loop_iterations,
            max_loop_seconds,
            max_step_failures,
            step_timeout,
            strict_recovery,
        };
        let owner = Owner {
            task: task.task.clone(),
            plan: plan.plan.clone(),
        };
        let factory_error: Arc<Mutex<Option<PyErr>>> = Arc::default();
        let failed = factory_error.clone();
        let cell = ExecCell::new(owner, |o| {
            let factory = move |t: &RustTask, a: ActionId| create(&behaviours, &failed, t, a);
            RustExecutor::new(&o.task, &o.plan, factory, config)
        });
        Ok(Executor {
            cell,
            task: task.task.clone(),
            factory_error,
        })
    }

    /// Advances execution by one tick at time `now` (seconds, non-decreasing); returns the
    /// status: `idle`, `running`, `succeeded`, `failed` or `halted`. An exception raised by the
    /// world model or a behaviour is re-raised here (the executor should then be discarded).
    fn tick(&mut self, world: &Bound<'_, PyAny>, now: f64) -> PyResult<&'static str> {
        let mut context = self.context(world);
        let status = self
            .cell
            .with_dependent_mut(|_, e| e.tick(&mut context, now));
        let factory = self
            .factory_error
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take();
        match context.error.into_inner().or(factory) {
            Some(e) => Err(e),
            None => Ok(status_name(status)),
        }
    }

    /// Stops the running step's behaviours (their `halt`) and ends execution.
    fn halt(&mut self, world: &Bound<'_, PyAny>, now: f64) -> PyResult<()> {
        let mut context = self.context(world);
        self.cell
            .with_dependent_mut(|_, e| e.halt(&mut context, now));
        match context.error.into_inner() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Ticks until the executor stops or `max_ticks` ticks have run, at times `0, dt, 2 dt, …`
    /// (from `start`); `between(now)` is called after every tick (e.g. to move the world on).
    /// Returns the last status.
    #[pyo3(signature = (world, *, dt = 0.1, max_ticks = 10_000, start = 0.0, between = None))]
    fn run(
        &mut self,
        world: &Bound<'_, PyAny>,
        dt: f64,
        max_ticks: u64,
        start: f64,
        between: Option<Bound<'_, PyAny>>,
    ) -> PyResult<&'static str> {
        let mut status = status_name(self.cell.borrow_dependent_status());
        for i in 0..max_ticks {
            let now = start + i as f64 * dt;
            status = self.tick(world, now)?;
            if let Some(f) = &between {
                f.call1((now,))?;
            }
            if matches!(status, "succeeded" | "failed" | "halted") {
                break;
            }
        }
        Ok(status)
    }

    /// `idle`, `running`, `succeeded`, `failed` or `halted`.
    #[getter]
    fn status(&self) -> &'static str {
        status_name(self.cell.borrow_dependent_status())
    }

    /// The node the executor is at.
    #[getter]
    fn current_node(&mut self) -> u32 {
        self.cell.with_dependent_mut(|_, e| e.current_node().0)
    }

    /// The actions whose behaviours are running.
    #[getter]
    fn running_actions(&mut self) -> Vec<String> {
        let task = self.task.clone();
        self.cell.with_dependent_mut(|_, e| {
            let running = e.running_actions();
            running
                .iter()
                .map(|&a| task.action(a).name.clone())
                .collect()
        })
    }

    /// Iterations of the current loop.
    #[getter]
    fn loop_iterations(&mut self) -> u32 {
        self.cell.with_dependent_mut(|_, e| e.loop_iterations())
    }

    /// The counters: ticks, steps started/succeeded/failed, recoveries, loop iterations, …
    #[getter]
    fn counters(&mut self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let counters = self.cell.with_dependent_mut(|_, e| e.counters());
        to_py(py, &counters)
    }

    /// The failure report (`reason`, `node`, `at`, `detail`) after a failure, else `None`.
    #[getter]
    fn failure(&mut self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let failure = self.cell.with_dependent_mut(|_, e| e.failure().cloned());
        to_py(py, &failure)
    }

    /// Returns and clears the events recorded so far (started, succeeded, transition,
    /// recovered, failed, …), as dicts in the JSON-lines format.
    fn take_events(&mut self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let events = self.cell.with_dependent_mut(|_, e| e.take_events());
        to_py(py, &events)
    }
}

trait StatusOf {
    fn borrow_dependent_status(&self) -> ExecStatus;
}

impl StatusOf for ExecCell {
    fn borrow_dependent_status(&self) -> ExecStatus {
        self.with_dependent(|_, e| e.status())
    }
}

fn parse_enum<T>(value: &str, what: &str, options: &[(&str, T)]) -> PyResult<T>
where
    T: Copy,
{
    options
        .iter()
        .find(|(n, _)| *n == value)
        .map(|(_, v)| *v)
        .ok_or_else(|| {
            let names: Vec<&str> = options.iter().map(|(n, _)| *n).collect();
            pyo3::exceptions::PyValueError::new_err(format!(
                "{what} must be one of {}, not {value:?}",
                names.join(", ")
            ))
        })
}

/// Executes `plan` in the seeded symbolic world (the task's own semantics, with injected
/// faults and exogenous events) `episodes` times, as `epicycle run` does; returns the report
/// (`summary` and one entry per episode) as a dict. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (task, plan, *, episodes = 100, seed = 0, fail_prob = 0.0, event_prob = 0.0, max_loops = 50, max_seconds = 600.0, max_ticks = 100_000, tick_seconds = 0.1, behaviour_ticks = 3, fault = "report-failure", exogenous = "model", visibility = "plan", max_step_failures = 3))]
#[allow(clippy::too_many_arguments)] // Python keyword arguments, one per RunConfig field.
fn run_episodes(
    py: Python<'_>,
    task: &Task,
    plan: &Plan,
    episodes: u32,
    seed: u64,
    fail_prob: f64,
    event_prob: f64,
    max_loops: u32,
    max_seconds: f64,
    max_ticks: u64,
    tick_seconds: f64,
    behaviour_ticks: u32,
    fault: &str,
    exogenous: &str,
    visibility: &str,
    max_step_failures: u32,
) -> PyResult<Py<PyAny>> {
    for (name, p) in [("fail_prob", fail_prob), ("event_prob", event_prob)] {
        if !(0.0..=1.0).contains(&p) {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "{name} must be in [0, 1]"
            )));
        }
    }
    let config = RunConfig {
        episodes,
        seed,
        fail_prob,
        event_prob,
        max_loops,
        max_seconds,
        max_ticks,
        tick_seconds,
        behaviour_ticks,
        fault: parse_enum(
            fault,
            "fault",
            &[
                ("report-failure", FaultMode::ReportFailure),
                ("silent-no-effect", FaultMode::SilentNoEffect),
            ],
        )?,
        exogenous: parse_enum(
            exogenous,
            "exogenous",
            &[
                ("model", ExogenousMode::Model),
                ("any-fluent", ExogenousMode::AnyFluent),
            ],
        )?,
        visibility: parse_enum(
            visibility,
            "visibility",
            &[("plan", Visibility::Plan), ("all", Visibility::All)],
        )?,
        max_step_failures,
    };
    if !Arc::ptr_eq(&task.task, &plan.task) {
        return Err(pyo3::exceptions::PyValueError::new_err(
            "the plan was not made for this task object",
        ));
    }
    let (t, p) = (task.task.clone(), plan.plan.clone());
    let report = py
        .detach(|| epicycle_exec::run_episodes(&t, &p, &config))
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    to_py(py, &report)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Executor>()?;
    m.add_function(wrap_pyfunction!(run_episodes, m)?)?;
    Ok(())
}
