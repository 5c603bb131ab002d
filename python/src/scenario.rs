//! Scenarios: the built-ins, loading one with the CLI's edits, its resolved
//! TOML (`sim show`), and [`Scenario`], a validated scenario whose timing,
//! initial state, names, controller, reference and robot Python can read.

use std::path::PathBuf;
use std::sync::Mutex;

use numpy::PyArray1;
use pyo3::exceptions::{PyRuntimeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::PyString;
use robot_model::RobotDynamics;
use sim::scenario::{Built, VariantName};

use crate::convert::{array1, set_exprs, type_name};
use crate::errors::scenario_error;

/// The names of the built-in scenarios, `paper` first (`sim list`).
#[pyfunction]
pub(crate) fn scenarios() -> Vec<&'static str> {
    sim::registry::names()
}

/// The names the `controller` argument takes (`sim run --controller`): the
/// paper's family (`nn`, `nn-plain`, `pd`, `pd-smc`), then the model-based
/// baselines (`pd-g`, `ct`, `ct-mass20`).
#[pyfunction]
pub(crate) fn controllers() -> Vec<&'static str> {
    VariantName::NAMES.to_vec()
}

/// The scenario `scenario` (a built-in name, a path, or a [`Scenario`]) with
/// the CLI's edits in the CLI's order: `controller`, `duration`, then every
/// `set` override. Not yet resolved nor validated.
pub(crate) fn load(
    scenario: &Bound<'_, PyAny>,
    controller: Option<&str>,
    duration: Option<f64>,
    set: Option<&Bound<'_, PyAny>>,
) -> PyResult<sim::Scenario> {
    let mut s = if let Ok(sc) = scenario.cast::<Scenario>() {
        sc.get().edited.clone()
    } else if let Ok(name) = scenario.cast::<PyString>() {
        sim::registry::load(name.to_str()?).map_err(|e| scenario_error(&e))?
    } else if scenario.hasattr("__fspath__")? {
        let path: PathBuf = scenario.extract()?;
        sim::Scenario::from_file(&path).map_err(|e| scenario_error(&e))?
    } else {
        return Err(PyTypeError::new_err(format!(
            "scenario: expected a built-in name or a path (str or os.PathLike) or an nnrobot.Scenario, got {}",
            type_name(scenario)
        )));
    };
    if let Some(c) = controller {
        s = s.with_controller(c.parse::<VariantName>().map_err(|e| scenario_error(&e))?);
    }
    if let Some(d) = duration {
        s = s.with_duration(d);
    }
    let sets = set_exprs(set)?;
    s.with_sets(&sets).map_err(|e| scenario_error(&e))
}

/// The resolved TOML of a scenario, validated (`sim show`).
fn resolved_toml(s: &sim::Scenario) -> PyResult<(sim::Scenario, String)> {
    let resolved = s.resolved().map_err(|e| scenario_error(&e))?;
    resolved.validate().map_err(|e| scenario_error(&e))?;
    let text = resolved.to_toml_string().map_err(|e| scenario_error(&e))?;
    Ok((resolved, text))
}

/// The scenario as resolved TOML, every default explicit: what `sim show`
/// prints, and what `sim run` and `nnrobot.run` accept back. The scenario
/// is validated first.
#[pyfunction]
#[pyo3(signature = (scenario, *, controller=None, duration=None, set=None))]
pub(crate) fn show(
    scenario: &Bound<'_, PyAny>,
    controller: Option<&str>,
    duration: Option<f64>,
    set: Option<&Bound<'_, PyAny>>,
) -> PyResult<String> {
    let s = load(scenario, controller, duration, set)?;
    Ok(resolved_toml(&s)?.1)
}

/// The names and timing of a built scenario.
#[derive(Debug, Clone)]
pub(crate) struct Info {
    pub name: String,
    pub description: String,
    pub joint_names: Vec<String>,
    pub axis_names: Vec<String>,
    pub controller_names: Vec<String>,
    pub q0: Vec<f64>,
    pub qd0: Vec<f64>,
    pub ts: f64,
    pub duration: f64,
    pub n_samples: u64,
    pub log_every: u64,
    pub window_start_k: u64,
    pub substeps: usize,
    pub integrator: &'static str,
    pub runner: &'static str,
    pub divergence_limit: f64,
    pub torque_limit: Option<Vec<f64>>,
}

impl Info {
    /// What `built` (of the resolved scenario `resolved`) says.
    pub(crate) fn of(built: &Built, resolved: &sim::Scenario) -> Self {
        let robot = built.plant.robot();
        Self {
            name: built.name.clone(),
            description: resolved.description.clone(),
            joint_names: robot
                .joints()
                .iter()
                .map(|j| j.name().to_string())
                .collect(),
            axis_names: built.axis_names().iter().map(|a| a.to_string()).collect(),
            controller_names: built.part_names.clone(),
            q0: built.q0.clone(),
            qd0: built.qd0.clone(),
            ts: built.loop_cfg.ts,
            duration: built.loop_cfg.duration(),
            n_samples: built.loop_cfg.n_samples,
            log_every: built.log_every,
            window_start_k: built.window_start_k,
            substeps: built.loop_cfg.substeps,
            integrator: built.loop_cfg.integrator.name(),
            runner: match built.runner {
                sim::scenario::RunnerKind::Sampled => "sampled",
                sim::scenario::RunnerKind::Continuous => "continuous",
            },
            divergence_limit: built.loop_cfg.divergence_limit,
            torque_limit: built.plant.effects().torque_limit.clone(),
        }
    }
}

/// A scenario resolved and validated, with its edits applied: its timing,
/// initial state and names, and the objects a loop written in Python needs
/// (`controller()`, `reference()`, `robot()`).
///
/// `Scenario(scenario, *, controller=None, duration=None, set=None)`:
/// `scenario` is a built-in name (`nnrobot.scenarios()`), a scenario TOML
/// file (str or os.PathLike) or another `Scenario`; `controller` replaces
/// the controller by a named one (`nnrobot.controllers()`), `duration` the
/// run length (s), and `set` applies `{dotted.path: value}` overrides, as
/// `sim run --controller/--duration/--set` do, in that order. Raises
/// `ScenarioError` naming the field when the scenario is refused.
#[pyclass(module = "nnrobot", frozen)]
pub struct Scenario {
    /// The scenario with the edits, unresolved (what a run is built from).
    pub(crate) edited: sim::Scenario,
    /// `sim show`'s text.
    toml: String,
    /// The built scenario, never run: its parts are cloned for Python.
    pub(crate) built: Mutex<Built>,
    /// Its names and timing.
    pub(crate) info: Info,
}

impl Scenario {
    /// Load, edit, resolve and build.
    pub(crate) fn build(
        scenario: &Bound<'_, PyAny>,
        controller: Option<&str>,
        duration: Option<f64>,
        set: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let edited = load(scenario, controller, duration, set)?;
        // Built (so validated) once; its TOML is then `sim show`'s.
        let resolved = edited.resolved().map_err(|e| scenario_error(&e))?;
        let built = resolved.build().map_err(|e| scenario_error(&e))?;
        let toml = resolved.to_toml_string().map_err(|e| scenario_error(&e))?;
        let info = Info::of(&built, &resolved);
        Ok(Self {
            edited,
            toml,
            built: Mutex::new(built),
            info,
        })
    }

    /// `scenario` itself when it is a `Scenario` without edits, else a new
    /// one built from it with the edits.
    pub(crate) fn from_arg<'py>(
        scenario: &Bound<'py, PyAny>,
        controller: Option<&str>,
        duration: Option<f64>,
        set: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, Scenario>> {
        let no_edits =
            controller.is_none() && duration.is_none() && set.is_none_or(|s| s.is_none());
        match scenario.cast::<Scenario>() {
            Ok(s) if no_edits => Ok(s.clone()),
            _ => Bound::new(
                scenario.py(),
                Self::build(scenario, controller, duration, set)?,
            ),
        }
    }

    /// Run `f` on the built scenario.
    pub(crate) fn with_built<T>(&self, f: impl FnOnce(&Built) -> T) -> PyResult<T> {
        let built = self
            .built
            .lock()
            .map_err(|_| PyRuntimeError::new_err("the scenario's lock is poisoned"))?;
        Ok(f(&built))
    }
}

#[pymethods]
impl Scenario {
    #[new]
    #[pyo3(signature = (scenario, *, controller=None, duration=None, set=None))]
    fn py_new(
        scenario: &Bound<'_, PyAny>,
        controller: Option<&str>,
        duration: Option<f64>,
        set: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        Self::build(scenario, controller, duration, set)
    }

    /// The scenario's name (the output folder `out/<name>` of `sim run`).
    #[getter]
    fn name(&self) -> &str {
        &self.info.name
    }

    /// One line saying what the scenario shows.
    #[getter]
    fn description(&self) -> &str {
        &self.info.description
    }

    /// The resolved scenario as TOML (what `nnrobot.show` and `sim show` print).
    #[getter]
    fn toml(&self) -> &str {
        &self.toml
    }

    /// The robot's joint names, in state order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.info.joint_names.clone()
    }

    /// The task-space axis names (`p`, `p_d` of a run).
    #[getter]
    fn axis_names(&self) -> Vec<String> {
        self.info.axis_names.clone()
    }

    /// The adaptive sub-controllers' names (`eps_hat`, `weight_norm` of a
    /// run); empty for the model-based controllers.
    #[getter]
    fn controller_names(&self) -> Vec<String> {
        self.info.controller_names.clone()
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.info.joint_names.len()
    }

    /// Initial joint positions `q(0)`.
    #[getter]
    fn q0<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.info.q0)
    }

    /// Initial joint velocities `qd(0)`.
    #[getter]
    fn qd0<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.info.qd0)
    }

    /// The sample period `Ts` (s).
    #[getter]
    fn ts(&self) -> f64 {
        self.info.ts
    }

    /// The run length `N Ts` (s).
    #[getter]
    fn duration(&self) -> f64 {
        self.info.duration
    }

    /// The number of samples `N`; sample `k` is at `t_k = k * ts`.
    #[getter]
    fn n_samples(&self) -> u64 {
        self.info.n_samples
    }

    /// A time-series row every this many samples (plus the last sample).
    #[getter]
    fn log_every(&self) -> u64 {
        self.info.log_every
    }

    /// The first sample of the final window of the `*_window` metrics,
    /// `N - round(window / Ts)` (0 when the run is shorter than the window).
    #[getter]
    fn window_start_k(&self) -> u64 {
        self.info.window_start_k
    }

    /// Plant integrator steps per sample.
    #[getter]
    fn substeps(&self) -> usize {
        self.info.substeps
    }

    /// The plant integrator: `"rk4"` or `"euler"`.
    #[getter]
    fn integrator(&self) -> &'static str {
        self.info.integrator
    }

    /// The loop: `"sampled"` (zero-order hold at Ts) or `"continuous"`.
    #[getter]
    fn runner(&self) -> &'static str {
        self.info.runner
    }

    /// A run diverges once any `|q|`, `|qd|`, `|u|`, `eps_hat` or
    /// `|Theta_hat|_F` passes this.
    #[getter]
    fn divergence_limit(&self) -> f64 {
        self.info.divergence_limit
    }

    /// The actuators' torque limits per joint (the plant clamps `u` to
    /// `[-limit, limit]` after the controller), or None.
    #[getter]
    fn torque_limit<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.info.torque_limit.as_deref().map(|l| array1(py, l))
    }

    /// A fresh controller of this scenario, its adaptive state at the
    /// initial value (`nnrobot.Controller`).
    fn controller(&self) -> PyResult<crate::controller::Controller> {
        crate::controller::Controller::of(self)
    }

    /// This scenario's reference (`nnrobot.Reference`).
    fn reference(&self) -> PyResult<crate::controller::Reference> {
        crate::controller::Reference::of(self)
    }

    /// The plant's robot at the start of the run (`nnrobot.Robot`).
    fn robot(&self) -> PyResult<crate::robot::Robot> {
        self.with_built(|b| crate::robot::Robot::new(b.plant.robot().clone()))
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}: {} joints, {} samples of {} s, controllers {:?})",
            self.info.name,
            self.info.joint_names.len(),
            self.info.n_samples,
            self.info.ts,
            self.info.controller_names
        )
    }
}
