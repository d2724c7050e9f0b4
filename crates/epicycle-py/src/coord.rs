//! The coordination module: `run_team` with a Python utility function, and the `Coordinator`
//! and in-process bus to step a team from Python.

use crate::{error, to_py};
use epicycle_coord::{
    run_team, run_team_with, CoordConfig, Coordinator as RustCoordinator, MemoryBus as RustBus,
    MemoryBusConfig, MemoryEndpoint, RobotId, RoleSet, TeamConfig, Transport,
};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

fn role_set(roles: &[String]) -> PyResult<RoleSet> {
    let mut set = RoleSet::new();
    for name in roles {
        let name = name.trim();
        if name.is_empty() || set.find(name).is_some() {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "roles must be distinct non-empty names, got {roles:?}"
            )));
        }
        if set.len() >= epicycle_coord::MAX_ROLES {
            return Err(pyo3::exceptions::PyValueError::new_err("too many roles"));
        }
        set.add(name, true);
    }
    Ok(set)
}

/// Reads utilities returned by Python: a sequence with one value per role (priority order) or a
/// mapping from role names to values (missing roles are 0).
fn utilities(value: &Bound<'_, PyAny>, roles: &RoleSet, out: &mut [f32]) -> PyResult<()> {
    if let Ok(map) = value.cast::<PyDict>() {
        out.fill(0.0);
        for (k, v) in map.iter() {
            let name: String = k.extract()?;
            let role = roles.find(&name).ok_or_else(|| {
                pyo3::exceptions::PyKeyError::new_err(format!("no role named {name:?}"))
            })?;
            out[role.index()] = v.extract()?;
        }
        return Ok(());
    }
    let values: Vec<f32> = value.extract()?;
    if values.len() != out.len() {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "the utility function returned {} values for {} roles",
            values.len(),
            out.len()
        )));
    }
    out.copy_from_slice(&values);
    Ok(())
}

/// Simulates a team of robots `1..=robots` assigning `roles` (priority order, each held by at
/// most one robot) over a seeded lossy bus; returns the report (timeline, kills, latency,
/// duplicate-role and disagreement time, …) as a dict.
///
/// `utility(robot, now)` returns the robot's utility for each role, a sequence in role order
/// or a dict by role name, values in [0, 1]; without it the utilities drift as in
/// `epicycle team`. `kills` are `(robot, seconds)` pairs.
#[pyfunction(name = "run_team")]
#[pyo3(signature = (*, robots = 3, roles = vec!["goalkeeper".to_string(), "defender".to_string(), "attacker".to_string()], utility = None, duration = 30.0, seed = 0, loss = 0.0, delay = 0.02, kills = vec![], hysteresis = true, tick = 0.05))]
#[allow(clippy::too_many_arguments)] // Python keyword arguments, one per TeamConfig field.
fn run_team_py(
    py: Python<'_>,
    robots: u16,
    roles: Vec<String>,
    utility: Option<Bound<'_, PyAny>>,
    duration: f64,
    seed: u64,
    loss: f64,
    delay: f64,
    kills: Vec<(u16, f64)>,
    hysteresis: bool,
    tick: f64,
) -> PyResult<Py<PyAny>> {
    let config = TeamConfig {
        robots,
        roles: role_set(&roles)?,
        loss,
        delay,
        kills: kills.iter().map(|&(r, t)| (RobotId(r), t)).collect(),
        duration,
        seed,
        hysteresis,
        tick,
        ..TeamConfig::default()
    };
    let report = match utility {
        None => py.detach(|| run_team(&config)),
        Some(f) => {
            let mut failed: Option<PyErr> = None;
            let report = run_team_with(&config, |robot, now, out| {
                if failed.is_some() {
                    out.fill(0.0);
                    return;
                }
                let result = f
                    .call1((robot.0, now))
                    .and_then(|v| utilities(&v, &config.roles, out));
                if let Err(e) = result {
                    out.fill(0.0);
                    failed = Some(e);
                }
            });
            if let Some(e) = failed {
                return Err(e);
            }
            report
        }
    };
    match report {
        Ok(r) => to_py(py, &r),
        Err(e) => Err(error(py, "ConfigError", (e.to_string(),))),
    }
}

/// One robot's side of the role assignment: feed it the messages received and its
/// utilities each cycle; it returns the message to broadcast and knows the team's assignment.
#[pyclass(module = "epicycle._native", name = "Coordinator")]
pub struct Coordinator {
    inner: RustCoordinator,
}

#[pymethods]
impl Coordinator {
    #[new]
    #[pyo3(signature = (robot, roles, *, period = 0.2, timeout = 1.0, hysteresis_bonus = 0.1, hold_time = 1.0, failure_penalty_time = 4.0))]
    fn new(
        robot: u16,
        roles: Vec<String>,
        period: f64,
        timeout: f64,
        hysteresis_bonus: f32,
        hold_time: f64,
        failure_penalty_time: f64,
    ) -> PyResult<Self> {
        let roles = role_set(&roles)?;
        if roles.is_empty() {
            return Err(pyo3::exceptions::PyValueError::new_err("no roles"));
        }
        let config = CoordConfig {
            period,
            timeout,
            hysteresis_bonus,
            hold_time,
            failure_penalty_time,
        };
        Ok(Coordinator {
            inner: RustCoordinator::new(RobotId(robot), roles, config),
        })
    }

    /// This robot's id.
    #[getter]
    fn robot(&self) -> u16 {
        self.inner.id().0
    }

    /// The role names, in priority order.
    #[getter]
    fn roles(&self) -> Vec<String> {
        let roles = self.inner.roles();
        roles.iter().map(|(_, spec)| spec.name.clone()).collect()
    }

    /// Runs one control cycle at time `now` with this robot's utilities (a sequence in role
    /// order, or a dict by role name); returns the message to broadcast, or `None` when it is
    /// not time to send.
    fn tick<'py>(
        &mut self,
        py: Python<'py>,
        now: f64,
        utilities: &Bound<'py, PyAny>,
    ) -> PyResult<Option<Bound<'py, PyBytes>>> {
        let mut values = vec![0.0f32; self.inner.roles().len()];
        self::utilities(utilities, self.inner.roles(), &mut values)?;
        Ok(self
            .inner
            .tick(now, &values)
            .map(|m| PyBytes::new(py, &m.encode())))
    }

    /// Takes in a teammate's message; returns False (and ignores it) when it is malformed,
    /// stale or this robot's own.
    fn receive(&mut self, message: &[u8], now: f64) -> bool {
        self.inner.receive_bytes(message, now).is_ok()
    }

    /// Reports that this robot failed in `role` (its plan failed): it bids nothing for it for a while.
    fn report_failure(&mut self, role: &str, now: f64) -> PyResult<()> {
        let id = self.inner.roles().find(role).ok_or_else(|| {
            pyo3::exceptions::PyKeyError::new_err(format!("no role named {role:?}"))
        })?;
        self.inner.report_failure(id, now);
        Ok(())
    }

    /// This robot's role, or `None`.
    #[getter]
    fn role(&self) -> Option<String> {
        let roles = self.inner.roles();
        self.inner.my_role().map(|r| roles.name(r).to_string())
    }

    /// The assignment this robot computes: robot id → role name (or `None`).
    #[getter]
    fn assignment(&self) -> Vec<(u16, Option<String>)> {
        let roles = self.inner.roles();
        let entries = self.inner.assignment().iter();
        entries
            .map(|(r, role)| (r.0, role.map(|x| roles.name(x).to_string())))
            .collect()
    }

    /// The teammates heard from recently.
    #[getter]
    fn teammates(&self) -> Vec<u16> {
        self.inner.teammates().map(|r| r.0).collect()
    }
}

/// A seeded in-process message bus with loss and delay, in simulated time.
#[pyclass(module = "epicycle._native", name = "MemoryBus")]
pub struct MemoryBus {
    bus: RustBus,
}

#[pymethods]
impl MemoryBus {
    #[new]
    #[pyo3(signature = (*, loss = 0.0, delay = 0.0, jitter = 0.0, seed = 0))]
    fn new(loss: f64, delay: f64, jitter: f64, seed: u64) -> PyResult<Self> {
        if !(0.0..=1.0).contains(&loss) {
            return Err(pyo3::exceptions::PyValueError::new_err(
                "loss must be in [0, 1]",
            ));
        }
        Ok(MemoryBus {
            bus: RustBus::new(MemoryBusConfig {
                loss,
                delay,
                jitter,
                seed,
            }),
        })
    }

    /// Connects robot `robot` to the bus.
    fn endpoint(&self, robot: u16) -> Endpoint {
        Endpoint {
            endpoint: self.bus.endpoint(RobotId(robot)),
        }
    }

    /// Sets the bus's clock (messages are delivered after their delay).
    fn set_now(&self, now: f64) {
        self.bus.set_now(now);
    }

    /// Disconnects a robot (it neither sends nor receives).
    fn disconnect(&self, robot: u16) {
        self.bus.disconnect(RobotId(robot));
    }
}

/// One robot's connection to a `MemoryBus`.
#[pyclass(module = "epicycle._native", name = "Endpoint")]
pub struct Endpoint {
    endpoint: MemoryEndpoint,
}

#[pymethods]
impl Endpoint {
    /// Broadcasts a message to the other robots.
    fn send(&mut self, py: Python<'_>, message: &[u8]) -> PyResult<()> {
        self.endpoint
            .send(message)
            .map_err(|e| error(py, "EpicycleError", (e.to_string(),)))
    }

    /// Returns every message that arrived since the last call, oldest first.
    fn receive<'py>(&mut self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyBytes>>> {
        let messages = self
            .endpoint
            .receive()
            .map_err(|e| error(py, "EpicycleError", (e.to_string(),)))?;
        Ok(messages.iter().map(|m| PyBytes::new(py, m)).collect())
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Coordinator>()?;
    m.add_class::<MemoryBus>()?;
    m.add_class::<Endpoint>()?;
    m.add_function(wrap_pyfunction!(run_team_py, m)?)?;
    Ok(())
}
