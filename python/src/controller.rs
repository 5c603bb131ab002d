//! A scenario's controller and reference, stepped from Python.
//!
//! [`Controller::step`] is one sample of the sampled loop's control part
//! (`sim::runner`, steps 4 and 7): `Controller::evaluate_and_step` with the
//! `Sample { t, ts, meas: { q, qd }, reference: { q_d, qd_d, qdd_d } }` the
//! loop builds, into buffers allocated once, so a Python loop that feeds it
//! the plant state and [`Reference::sample`] at `t_k = k * ts` and
//! integrates the plant with the torque held computes what `sim run` does.

use adaptive_ctrl::{AdaptiveSummary, Controller as _, Measurement, Sample};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use robot_model::Kinematics;
use sim::robot::AnyRobot;
use sim::scenario::ScenarioController;
use sim::trajectory::{AnyTrajectory, Trajectory};

use crate::convert::{array1, finite, read_vec};
use crate::errors::sim_error;
use crate::scenario::Scenario;

/// A scenario's controller with its adaptive state, stepped one sample at a
/// time exactly as the sampled loop steps it.
///
/// `Controller.from_scenario(scenario, *, controller=None, duration=None,
/// set=None)` (or `Scenario.controller()`). `step(t, q, qd, q_d, qd_d,
/// qdd_d)` returns the torque `u_k` (a new float64 array of shape
/// `(dof,)`) and advances the adaptive state by one forward-Euler step of
/// `ts` (with its projection), as `Controller::evaluate_and_step` does in
/// `sim run`. The plant's torque limit, if the scenario has one, is the
/// plant's business: clamp `u` yourself (`Scenario.torque_limit`).
#[pyclass(module = "nnrobot")]
pub struct Controller {
    ctrl: ScenarioController,
    init: Vec<f64>,
    state: Vec<f64>,
    rate: Vec<f64>,
    torque: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    q_d: Vec<f64>,
    qd_d: Vec<f64>,
    qdd_d: Vec<f64>,
    summaries: Vec<AdaptiveSummary>,
    ts: f64,
    names: Vec<String>,
}

impl Controller {
    /// A fresh copy of `scenario`'s controller, at its initial state.
    pub(crate) fn of(scenario: &Scenario) -> PyResult<Self> {
        let ctrl = scenario.with_built(|b| b.controller.clone())?;
        let dof = ctrl.dof();
        let mut init = vec![0.0; ctrl.state_len()];
        ctrl.init_state(&mut init);
        Ok(Self {
            state: init.clone(),
            rate: vec![0.0; init.len()],
            init,
            torque: vec![0.0; dof],
            q: vec![0.0; dof],
            qd: vec![0.0; dof],
            q_d: vec![0.0; dof],
            qd_d: vec![0.0; dof],
            qdd_d: vec![0.0; dof],
            summaries: vec![AdaptiveSummary::default(); ctrl.n_summaries()],
            ts: scenario.info.ts,
            names: scenario.info.controller_names.clone(),
            ctrl,
        })
    }
}

#[pymethods]
impl Controller {
    /// The controller of `scenario` (a built-in name, a path or an
    /// `nnrobot.Scenario`), with the CLI's edits (`controller`, `duration`,
    /// `set`), at its initial adaptive state.
    #[staticmethod]
    #[pyo3(signature = (scenario, *, controller=None, duration=None, set=None))]
    fn from_scenario(
        scenario: &Bound<'_, PyAny>,
        controller: Option<&str>,
        duration: Option<f64>,
        set: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let s = Scenario::from_arg(scenario, controller, duration, set)?;
        Self::of(s.get())
    }

    /// Number of joints (the length of every vector argument and of `u`).
    #[getter]
    fn dof(&self) -> usize {
        self.torque.len()
    }

    /// The sample period `Ts` (s) of the adaptive update.
    #[getter]
    fn ts(&self) -> f64 {
        self.ts
    }

    /// Length of the flat adaptive state (`Theta_hat` column-major, then
    /// `eps_hat`, per sub-controller).
    #[getter]
    fn state_len(&self) -> usize {
        self.state.len()
    }

    /// The sub-controllers' names (the entries of `summary()`).
    #[getter]
    fn names(&self) -> Vec<String> {
        self.names.clone()
    }

    /// Put the adaptive state back at its initial value.
    fn reset(&mut self) {
        self.state.copy_from_slice(&self.init);
    }

    /// One sample at time `t` (s): the torque `u_k` from the measured `q`,
    /// `qd` and the reference `q_d`, `qd_d`, `qdd_d` (each of shape
    /// `(dof,)`), then the adaptive update over `ts`. Returns `u_k`, a new
    /// array. A float64 array is read in place (any strides); integer and
    /// float32 arrays, lists and tuples are converted. Raises ValueError,
    /// naming the argument and the expected shape, for a non-finite `t`, a
    /// vector of another shape, a dtype that is not real numbers (bool,
    /// complex, object, str) or a NaN or infinite entry; the state is then
    /// unchanged.
    #[pyo3(signature = (t, q, qd, q_d, qd_d, qdd_d))]
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        q_d: &Bound<'py, PyAny>,
        qd_d: &Bound<'py, PyAny>,
        qdd_d: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = finite("t", t)?;
        read_vec("q", q, &mut self.q)?;
        read_vec("qd", qd, &mut self.qd)?;
        read_vec("q_d", q_d, &mut self.q_d)?;
        read_vec("qd_d", qd_d, &mut self.qd_d)?;
        read_vec("qdd_d", qdd_d, &mut self.qdd_d)?;
        let sample = Sample {
            t,
            ts: self.ts,
            meas: Measurement {
                q: &self.q,
                qd: &self.qd,
            },
            reference: adaptive_ctrl::Reference {
                q: &self.q_d,
                qd: &self.qd_d,
                qdd: &self.qdd_d,
            },
        };
        self.ctrl
            .evaluate_and_step(&sample, &mut self.state, &mut self.torque, &mut self.rate);
        Ok(array1(py, &self.torque))
    }

    /// A copy of the flat adaptive state.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.state)
    }

    /// Replace the adaptive state by `state` (shape `(state_len,)`, finite),
    /// e.g. one saved from `state`.
    fn set_state(&mut self, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let mut new = vec![0.0; self.state.len()];
        read_vec("state", state, &mut new)?;
        self.state = new;
        Ok(())
    }

    /// Per sub-controller, of the current adaptive state: a list of dicts
    /// `{"name": str, "eps_hat": float, "weight_norm": float}` (the sliding
    /// gain estimate and `|Theta_hat|_F`); empty for a controller without
    /// adaptation.
    fn summary<'py>(&mut self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.ctrl.summarize(&self.state, &mut self.summaries);
        self.summaries
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let d = PyDict::new(py);
                let name = self.names.get(i).cloned().unwrap_or_else(|| i.to_string());
                d.set_item("name", name)?;
                d.set_item("eps_hat", s.eps_hat)?;
                d.set_item("weight_norm", s.weight_norm)?;
                Ok(d)
            })
            .collect()
    }

    fn __repr__(&self) -> String {
        format!(
            "Controller({} joints, ts = {} s, state of {}, sub-controllers {:?})",
            self.torque.len(),
            self.ts,
            self.state.len(),
            self.names
        )
    }
}

/// A scenario's reference: at time `t`, the desired joint position,
/// velocity and acceleration and the desired task-space point.
///
/// `Reference.from_scenario(scenario, *, controller=None, duration=None,
/// set=None)` (or `Scenario.reference()`). `sample(t)` returns `(q_d, qd_d,
/// qdd_d, p_d)`, new arrays of shapes `(dof,)` and `(task_dim,)`: the
/// reference's own point for a task-space path, else the forward
/// kinematics of `q_d` on the scenario's robot, as a run records `p_d`.
/// A URDF arm's task-space path follows its numerical inverse kinematics
/// from the previous sample's answer, so sample it in time order, as a run
/// does.
#[pyclass(module = "nnrobot")]
pub struct Reference {
    traj: AnyTrajectory,
    robot: AnyRobot,
    axis_names: Vec<String>,
    q_d: Vec<f64>,
    qd_d: Vec<f64>,
    qdd_d: Vec<f64>,
    /// The reference's own task-space point (empty for a joint-space one).
    p_own: Vec<f64>,
    /// The forward kinematics of `q_d`.
    p_fk: Vec<f64>,
}

impl Reference {
    /// A fresh copy of `scenario`'s reference.
    pub(crate) fn of(scenario: &Scenario) -> PyResult<Self> {
        let (traj, robot) =
            scenario.with_built(|b| (b.trajectory.clone(), b.plant.robot().clone()))?;
        let dof = traj.dof();
        let task_dim = robot.task_dim();
        Ok(Self {
            robot,
            axis_names: scenario.info.axis_names.clone(),
            q_d: vec![0.0; dof],
            qd_d: vec![0.0; dof],
            qdd_d: vec![0.0; dof],
            p_own: vec![0.0; traj.task_dim()],
            p_fk: vec![0.0; task_dim],
            traj,
        })
    }
}

#[pymethods]
impl Reference {
    /// The reference of `scenario` (a built-in name, a path or an
    /// `nnrobot.Scenario`), with the CLI's edits.
    #[staticmethod]
    #[pyo3(signature = (scenario, *, controller=None, duration=None, set=None))]
    fn from_scenario(
        scenario: &Bound<'_, PyAny>,
        controller: Option<&str>,
        duration: Option<f64>,
        set: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let s = Scenario::from_arg(scenario, controller, duration, set)?;
        Self::of(s.get())
    }

    /// Number of joints of `q_d`.
    #[getter]
    fn dof(&self) -> usize {
        self.q_d.len()
    }

    /// Dimension of `p_d`.
    #[getter]
    fn task_dim(&self) -> usize {
        self.p_fk.len()
    }

    /// Names of the task-space axes of `p_d`.
    #[getter]
    fn axis_names(&self) -> Vec<String> {
        self.axis_names.clone()
    }

    /// `(q_d, qd_d, qdd_d, p_d)` at time `t` (s). Raises ModelError when the
    /// inverse kinematics refuse the point, ValueError for a non-finite `t`.
    #[allow(clippy::type_complexity)]
    fn sample<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let t = finite("t", t)?;
        self.traj
            .sample(
                t,
                &mut self.q_d,
                &mut self.qd_d,
                &mut self.qdd_d,
                &mut self.p_own,
            )
            .map_err(|e| sim_error(&e))?;
        let p_d = if self.p_own.is_empty() {
            self.robot.forward_kinematics(&self.q_d, &mut self.p_fk);
            &self.p_fk
        } else {
            &self.p_own
        };
        Ok((
            array1(py, &self.q_d),
            array1(py, &self.qd_d),
            array1(py, &self.qdd_d),
            array1(py, p_d),
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "Reference({} joints, task axes {:?})",
            self.q_d.len(),
            self.axis_names
        )
    }
}
