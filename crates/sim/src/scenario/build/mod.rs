//! From a [`Scenario`] to the core objects: resolution of defaults and
//! validation of every value before any step.

use std::sync::atomic::AtomicBool;

mod controller;
mod gains;
mod network;
mod plant;
mod robot;
mod scenario_controller;
mod trajectory;

use controller::{Plan, make_controller, make_model_controller, plan_of, resolve_network};
use plant::{m_min_diag, make_noise, make_plant};
use robot::make_robot;
pub use scenario_controller::{AdaptiveController, ScenarioController};
use trajectory::{check_reference, make_trajectory};

use adaptive_ctrl::{
    Controller, Decentralized, NetworkInput, NetworkSpec, NnAdaptive, SlidingGainLaw, SwitchFn,
};
use model_ctrl::{ComputedTorque, PdGravity};
use rbf_net::{
    AnyBasis, AnyLaw, DeadZone, GradientLaw, JointGaussian, Leakage, LearningRate, Projection,
    SeparableGaussian,
};
use robot_model::{
    CylindricalParams, CylindricalRobot, Joint, MassScaled, ModelError, RobotDynamics,
};

use super::validate::{
    check_len, count, each, finite, inconsistent, invalid, non_negative, per_joint, positive,
    sample_count,
};
use super::*;
use crate::SimError;
use crate::plant::{Disturbance, Friction, Noise, PayloadChange, Plant, PlantEffects};
use crate::robot::AnyRobot;
use crate::runner::{
    ContinuousLoop, LoopConfig, Pipeline, RunOutcome, SampledLoop, Setup, TaskSpace, run_continuous,
};
use crate::trajectory::{
    AnyTrajectory, JointSinusoids, MinimumJerk, SinusoidTerm, SumOfSinusoids, TaskSpacePath,
    Trajectory, Wave, paper_path,
};

/// Which loop a run uses (alias of the file's [`RunnerSpec`]).
pub type RunnerKind = RunnerSpec;

/// How [`Built::run_with`] runs a scenario.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunControl<'a> {
    /// The sampled loop on two threads with this pipeline (`None`: one thread).
    pub pipeline: Option<Pipeline>,
    /// End the run before the first sample at which this flag is raised.
    pub stop: Option<&'a AtomicBool>,
}

/// A validated scenario: everything the runner needs, built.
pub struct Built {
    /// The scenario's name (output folder).
    pub name: String,
    /// The plant (robot plus effects).
    pub plant: Plant<AnyRobot>,
    /// The reference.
    pub trajectory: AnyTrajectory,
    /// The controller.
    pub controller: ScenarioController,
    /// Name of each sub-controller, in the order of the controller's
    /// summaries (`eps_hat_<name>`, `theta_norm_<name>` columns).
    pub part_names: Vec<String>,
    /// Measurement noise, if any.
    pub noise: Option<Noise>,
    /// Initial joint positions.
    pub q0: Vec<f64>,
    /// Initial joint velocities.
    pub qd0: Vec<f64>,
    /// Timing of the loop.
    pub loop_cfg: LoopConfig,
    /// Sampled or continuous loop.
    pub runner: RunnerKind,
    /// Time-series row every this many samples (plus the last).
    pub log_every: u64,
    /// First sample of the last-window metrics, `N - round(window / Ts)`
    /// (0 if the window is longer than the run).
    pub window_start_k: u64,
}

impl Built {
    /// What the run simulates (plant, reference, initial state, noise and
    /// the robot's task space for the records), the controller and the
    /// loop's timing: the arguments of the loops of [`runner`](crate::runner).
    pub fn parts(
        &mut self,
    ) -> (
        Setup<'_, AnyRobot, AnyTrajectory>,
        &mut ScenarioController,
        &LoopConfig,
    ) {
        let setup = Setup::new(&self.plant, &self.trajectory, &self.q0, &self.qd0)
            .with_noise(self.noise.as_ref())
            .with_task_space(TaskSpace::forward_kinematics(self.plant.robot()));
        (setup, &mut self.controller, &self.loop_cfg)
    }

    /// Names of the task-space axes of the records.
    pub fn axis_names(&self) -> &[&'static str] {
        robot_model::Kinematics::axis_names(self.plant.robot())
    }

    /// Run the scenario's loop (sampled or continuous) on this thread,
    /// handing every sample to `recorder`.
    pub fn run<Rec: crate::Recorder>(
        &mut self,
        recorder: &mut Rec,
    ) -> Result<RunOutcome, SimError> {
        let runner = self.runner;
        let (setup, controller, cfg) = self.parts();
        match runner {
            RunnerSpec::Sampled => SampledLoop::new(&setup, controller, cfg)?.run(recorder),
            RunnerSpec::Continuous => run_continuous(&setup, controller, cfg, recorder),
        }
    }

    /// [`run`](Self::run) as `control` says: the sampled loop's references
    /// and recording on a worker thread when it gives a pipeline
    /// ([`SampledLoop::run_pipelined`]: the same records, outcome and
    /// errors; the continuous loop evaluates the reference inside the
    /// integrator's stages and runs on this thread alone), and an end with
    /// [`RunStatus::Interrupted`](crate::runner::RunStatus::Interrupted)
    /// once its stop flag is raised.
    pub fn run_with<Rec: crate::Recorder + Send>(
        &mut self,
        recorder: &mut Rec,
        control: &RunControl<'_>,
    ) -> Result<RunOutcome, SimError> {
        let runner = self.runner;
        let (setup, controller, cfg) = self.parts();
        match runner {
            RunnerSpec::Sampled => {
                let mut lp = SampledLoop::new(&setup, controller, cfg)?;
                if let Some(flag) = control.stop {
                    lp.stop_when(flag);
                }
                match &control.pipeline {
                    Some(p) => lp.run_pipelined(recorder, p),
                    None => lp.run(recorder),
                }
            }
            RunnerSpec::Continuous => {
                let mut lp = ContinuousLoop::new(&setup, controller, cfg)?;
                if let Some(flag) = control.stop {
                    lp.stop_when(flag);
                }
                lp.run(recorder)
            }
        }
    }

    /// Number of samples `N`.
    pub fn n_samples(&self) -> u64 {
        self.loop_cfg.n_samples
    }
}

impl std::fmt::Debug for Built {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Built")
            .field("name", &self.name)
            .field("part_names", &self.part_names)
            .field("q0", &self.q0)
            .field("qd0", &self.qd0)
            .field("loop_cfg", &self.loop_cfg)
            .field("runner", &self.runner)
            .field("log_every", &self.log_every)
            .field("window_start_k", &self.window_start_k)
            .finish_non_exhaustive()
    }
}

fn rejected(field: &str, e: impl std::fmt::Display) -> ScenarioError {
    ScenarioError::Rejected {
        field: field.to_string(),
        message: e.to_string(),
    }
}

/// The paper's initial state for the cylindrical robot.
const PAPER_Q0: [f64; 3] = [0.3, 0.7, 0.1];

fn default_q0(s: &Scenario) -> Result<Vec<f64>, ScenarioError> {
    match (&s.robot, &s.trajectory) {
        (RobotSpec::Cylindrical(_), _) => Ok(PAPER_Q0.to_vec()),
        _ => {
            let traj = make_trajectory(s)?;
            let (dof, task) = (traj.dof(), traj.task_dim());
            let (mut q, mut qd, mut qdd, mut p) = (
                vec![0.0; dof],
                vec![0.0; dof],
                vec![0.0; dof],
                vec![0.0; task],
            );
            traj.sample(0.0, &mut q, &mut qd, &mut qdd, &mut p)
                .map_err(|e| ScenarioError::BadReference {
                    field: "trajectory".into(),
                    t: 0.0,
                    reason: e.to_string(),
                })?;
            Ok(q)
        }
    }
}

pub(super) fn resolve(s: &Scenario) -> Result<Scenario, ScenarioError> {
    let mut r = s.clone();
    // A resolved scenario runs the same from any folder.
    r.for_each_urdf_path(|p| {
        if let Ok(a) = std::path::absolute(&*p) {
            *p = a.display().to_string();
        }
    });
    if let RobotSpec::Cylindrical(c) = &mut r.robot {
        let d = CylindricalParams::paper();
        c.min_radius.get_or_insert(d.min_radius);
        c.reach_max.get_or_insert(d.reach_max);
    }
    if let Some(PayloadSpec {
        robot: Some(RobotSpec::Cylindrical(c)),
        ..
    }) = &mut r.plant.payload
    {
        let d = CylindricalParams::paper();
        c.min_radius.get_or_insert(d.min_radius);
        c.reach_max.get_or_insert(d.reach_max);
    }
    if let RobotSpec::TwoLink(t) = &mut r.robot {
        t.min_abs_sin_q2
            .get_or_insert(robot_model::TwoLinkParams::default().min_abs_sin_q2);
    }
    r.controller = match plan_of(s)? {
        Plan::Parts(parts) => ControllerSpec {
            parts: parts
                .into_iter()
                .map(|(n, mut p)| {
                    p.network = p.network.map(resolve_network);
                    (n, p)
                })
                .collect(),
            ..ControllerSpec::default()
        },
        Plan::Model(m) => ControllerSpec {
            model_based: Some(m),
            ..ControllerSpec::default()
        },
    };
    r.controller.sort_parts();
    if r.q0.is_none() {
        r.q0 = Some(default_q0(s)?);
    }
    if r.qd0.is_none() {
        r.qd0 = Some(vec![0.0; make_robot(&s.robot, "robot")?.dof()]);
    }
    Ok(r)
}

/// A name must be usable as one folder name: `[A-Za-z0-9_.-]`, not starting
/// with `.`, at most 100 characters.
fn check_name(name: &str) -> Result<(), ScenarioError> {
    let ok = !name.is_empty()
        && name.len() <= 100
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
    if ok {
        Ok(())
    } else {
        Err(inconsistent(
            "name",
            format!(
                "`{name}` is not a valid scenario name (letters, digits, `_`, `-`, `.`; not starting with `.`)"
            ),
        ))
    }
}

pub(super) fn build(s: &Scenario) -> Result<Built, ScenarioError> {
    check_name(s.display_name())?;
    // Discretization first: every later check may need N.
    let sim = &s.sim;
    let ts = positive("sim.ts", sim.ts)?;
    let duration = positive("sim.duration", sim.duration)?;
    let substeps = count("sim.substeps", sim.substeps as u64, 1, MAX_SUBSTEPS as u64)? as usize;
    let log_every = count("sim.log_every", sim.log_every, 1, u64::MAX)?;
    let window = positive("sim.window", sim.window)?;
    let divergence_limit = positive("sim.divergence_limit", sim.divergence_limit)?;
    if divergence_limit > MAX_DIVERGENCE_LIMIT {
        return Err(invalid(
            "sim.divergence_limit",
            divergence_limit,
            "must be <= 1e100 so that sums of squares over a run stay finite",
        ));
    }
    let n_samples = sample_count(duration, ts)?;
    if (window / ts).round() < 1.0 {
        return Err(invalid(
            "sim.window",
            window,
            "must cover at least one sample of sim.ts",
        ));
    }
    let window_start_k = crate::metrics::window_start_k(n_samples, ts, window);

    let robot = make_robot(&s.robot, "robot")?;
    let dof = robot.dof();
    let trajectory = make_trajectory(s)?;
    let plant = make_plant(s, robot)?;
    let (controller, part_names, gains) = match plan_of(s)? {
        Plan::Parts(parts) => {
            let (c, names, gains) = make_controller(plant.robot(), &parts)?;
            (ScenarioController::Adaptive(c), names, gains)
        }
        Plan::Model(m) => {
            let (c, gains) = make_model_controller(s, &m)?;
            (c, Vec::new(), gains)
        }
    };
    let noise = make_noise(s, dof)?;

    let q0 = match &s.q0 {
        Some(q) => q.clone(),
        None => default_q0(s)?,
    };
    check_len("q0", dof, q0.len())?;
    each("q0", &q0, finite)?;
    let qd0 = s.qd0.clone().unwrap_or_else(|| vec![0.0; dof]);
    check_len("qd0", dof, qd0.len())?;
    each("qd0", &qd0, finite)?;

    // The sampled-data stability bound Ts K_i / M_min,i < 2, per joint.
    if sim.runner == RunnerSpec::Sampled && !sim.allow_unstable_sampling {
        let m_min_diag = m_min_diag(&plant);
        for g in &gains {
            for (i, (&k, &joint)) in g.k.iter().zip(&g.joints).enumerate() {
                let m_min = m_min_diag[joint];
                let ratio = ts * k / m_min;
                if ratio >= 2.0 || ratio.is_nan() {
                    return Err(ScenarioError::UnstableSampling {
                        field: g.k_spec.entry_path(&g.path, i),
                        joint,
                        k,
                        ts,
                        m_min,
                        ratio,
                        max_ts: 2.0 * m_min / k,
                        max_k: 2.0 * m_min / ts,
                    });
                }
            }
        }
    }

    // On a copy: a numerical inverse kinematics starts from the previous
    // answer, and the run's reference must start where the scenario says.
    check_reference(s, &trajectory.clone(), plant.robot(), n_samples)?;

    let loop_cfg = LoopConfig {
        ts,
        substeps,
        n_samples,
        integrator: sim.integrator.into(),
        divergence_limit,
    };
    loop_cfg.validate().map_err(|e| rejected("sim", e))?;
    Ok(Built {
        name: s.display_name().to_string(),
        plant,
        trajectory,
        controller,
        part_names,
        noise,
        q0,
        qd0,
        loop_cfg,
        runner: sim.runner,
        log_every,
        window_start_k,
    })
}
