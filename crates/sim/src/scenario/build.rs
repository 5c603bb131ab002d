//! From a [`Scenario`] to the core objects: resolution of defaults and
//! validation of every value before any step.

use adaptive_ctrl::{
    Controller, Decentralized, NetworkInput, NetworkSpec, NnAdaptive, SlidingGainLaw, SwitchFn,
};
use rbf_net::{
    AnyBasis, AnyLaw, DeadZone, GradientLaw, JointGaussian, Leakage, LearningRate, Projection,
    SeparableGaussian,
};
use robot_model::{CylindricalParams, CylindricalRobot, ModelError, RobotDynamics};

use super::validate::{
    check_len, count, each, finite, inconsistent, invalid, non_negative, per_joint, positive,
    sample_count,
};
use super::*;
use crate::SimError;
use crate::plant::{Disturbance, Friction, Noise, PayloadChange, Plant, PlantEffects};
use crate::robot::AnyRobot;
use crate::runner::LoopConfig;
use crate::trajectory::{
    AnyTrajectory, JointSinusoids, MinimumJerk, SinusoidTerm, SumOfSinusoids, TaskSpacePath,
    Trajectory, Wave, paper_path,
};

/// The controller type every scenario builds: decentralized sub-controllers
/// with run-time chosen basis and law.
pub type ScenarioController = Decentralized<NnAdaptive<AnyBasis, AnyLaw>>;

/// Which loop a run uses (alias of the file's [`RunnerSpec`]).
pub type RunnerKind = RunnerSpec;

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
    /// Run the scenario's loop (sampled or continuous), handing every sample
    /// to `recorder`.
    pub fn run<Rec: crate::Recorder>(
        &mut self,
        recorder: &mut Rec,
    ) -> Result<crate::runner::RunOutcome, SimError> {
        match self.runner {
            RunnerSpec::Sampled => self.sampled_loop()?.run(recorder),
            RunnerSpec::Continuous => crate::runner::run_continuous(
                &self.plant,
                &mut self.controller,
                &self.trajectory,
                self.noise.as_ref(),
                &self.q0,
                &self.qd0,
                &self.loop_cfg,
                recorder,
            ),
        }
    }

    /// [`run`](Self::run), with the sampled loop's references and recording
    /// on a worker thread ([`SampledLoop::run_pipelined`](crate::runner::SampledLoop::run_pipelined):
    /// the same records, outcome and errors). The continuous loop evaluates
    /// the reference inside the integrator's stages and runs on the calling
    /// thread alone.
    pub fn run_pipelined<Rec: crate::Recorder + Send>(
        &mut self,
        recorder: &mut Rec,
        pipeline: &crate::runner::Pipeline,
    ) -> Result<crate::runner::RunOutcome, SimError> {
        match self.runner {
            RunnerSpec::Sampled => self.sampled_loop()?.run_pipelined(recorder, pipeline),
            RunnerSpec::Continuous => self.run(recorder),
        }
    }

    /// The scenario's sampled-data loop, at its start.
    fn sampled_loop(
        &mut self,
    ) -> Result<crate::runner::SampledLoop<'_, AnyRobot, ScenarioController, AnyTrajectory>, SimError>
    {
        crate::runner::SampledLoop::new(
            &self.plant,
            &mut self.controller,
            &self.trajectory,
            self.noise.as_ref(),
            &self.q0,
            &self.qd0,
            &self.loop_cfg,
        )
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

// ---------------------------------------------------------------------------
// Robot
// ---------------------------------------------------------------------------

fn cylindrical_params(c: &CylindricalSpec, path: &str) -> Result<CylindricalParams, ScenarioError> {
    let d = CylindricalParams::paper();
    let p = CylindricalParams {
        m_r: positive(&format!("{path}.m_r"), c.m_r)?,
        m_b: positive(&format!("{path}.m_b"), c.m_b)?,
        l: positive(&format!("{path}.l"), c.l)?,
        r_b: non_negative(&format!("{path}.r_b"), c.r_b)?,
        g: finite(&format!("{path}.g"), c.g)?,
        min_radius: positive(
            &format!("{path}.min_radius"),
            c.min_radius.unwrap_or(d.min_radius),
        )?,
        reach_max: positive(
            &format!("{path}.reach_max"),
            c.reach_max.unwrap_or(d.reach_max),
        )?,
    };
    if p.reach_max <= p.min_radius {
        return Err(invalid(
            &format!("{path}.reach_max"),
            p.reach_max,
            &format!("must exceed min_radius = {}", p.min_radius),
        ));
    }
    Ok(p)
}

pub(super) fn make_robot(spec: &RobotSpec, path: &str) -> Result<AnyRobot, ScenarioError> {
    match spec {
        RobotSpec::Cylindrical(c) => {
            let p = cylindrical_params(c, path)?;
            CylindricalRobot::new(p)
                .map(AnyRobot::Cylindrical)
                .map_err(|e| rejected(path, e))
        }
        RobotSpec::TwoLink(t) => two_link::make(t, path),
    }
}

mod two_link {
    //! The two-link arm (robot-model's `TwoLinkPlanar`).
    use super::*;
    use robot_model::{Elbow, LinkMassModel, TwoLinkParams, TwoLinkPlanar};

    pub(super) fn make(t: &TwoLinkSpec, path: &str) -> Result<AnyRobot, ScenarioError> {
        let min_abs_sin_q2 = t
            .min_abs_sin_q2
            .unwrap_or(TwoLinkParams::default().min_abs_sin_q2);
        if !(min_abs_sin_q2 > 0.0 && min_abs_sin_q2 < 1.0) {
            return Err(invalid(
                &format!("{path}.min_abs_sin_q2"),
                min_abs_sin_q2,
                "must lie in (0, 1)",
            ));
        }
        let params = TwoLinkParams {
            m1: positive(&format!("{path}.m1"), t.m1)?,
            m2: positive(&format!("{path}.m2"), t.m2)?,
            l1: positive(&format!("{path}.l1"), t.l1)?,
            l2: positive(&format!("{path}.l2"), t.l2)?,
            g: finite(&format!("{path}.g"), t.g)?,
            mass_model: match t.mass_model {
                MassModelSpec::PointMass => LinkMassModel::PointMass,
                MassModelSpec::UniformRod => LinkMassModel::UniformRod,
            },
            min_abs_sin_q2,
        };
        let elbow = match t.elbow {
            ElbowSpec::Up => Elbow::Up,
            ElbowSpec::Down => Elbow::Down,
        };
        TwoLinkPlanar::new(params, elbow)
            .map(AnyRobot::TwoLink)
            .map_err(|e| rejected(path, e))
    }
}

/// Smallest and largest horizontal radius the robot's kinematics allow, if
/// it has such a limit (the cylindrical robot).
fn workspace_radii(spec: &RobotSpec) -> Option<(f64, f64)> {
    match spec {
        RobotSpec::Cylindrical(c) => {
            let d = CylindricalParams::paper();
            Some((
                c.min_radius.unwrap_or(d.min_radius),
                c.reach_max.unwrap_or(d.reach_max),
            ))
        }
        RobotSpec::TwoLink(_) => None,
    }
}

// ---------------------------------------------------------------------------
// Trajectory
// ---------------------------------------------------------------------------

fn sum_of_sinusoids(s: &SumOfSinusoidsSpec, path: &str) -> Result<SumOfSinusoids, ScenarioError> {
    let offset = finite(&format!("{path}.offset"), s.offset)?;
    let mut terms = Vec::with_capacity(s.terms.len());
    for (j, t) in s.terms.iter().enumerate() {
        let p = format!("{path}.terms[{j}]");
        let amplitude = finite(&format!("{p}.amplitude"), t.amplitude)?;
        let period = positive(&format!("{p}.period"), t.period)?;
        let phase = finite(&format!("{p}.phase"), t.phase)?;
        // The second derivative is amplitude (2 pi / period)^2: it must stay finite.
        let w = std::f64::consts::TAU / period;
        if !(amplitude * w * w).is_finite() {
            return Err(invalid(
                &format!("{p}.period"),
                period,
                "too short for the amplitude: the reference's acceleration overflows",
            ));
        }
        terms.push(SinusoidTerm {
            amplitude,
            period,
            phase,
            kind: match t.wave {
                WaveSpec::Sin => Wave::Sin,
                WaveSpec::Cos => Wave::Cos,
            },
        });
    }
    Ok(SumOfSinusoids { offset, terms })
}

pub(super) fn make_trajectory(s: &Scenario) -> Result<AnyTrajectory, ScenarioError> {
    let robot = make_robot(&s.robot, "robot")?;
    let (dof, task_dim) = (s.robot.dof(), s.robot.task_dim());
    let traj = match &s.trajectory {
        TrajectorySpec::Paper {} => {
            if !matches!(s.robot, RobotSpec::Cylindrical(_)) {
                return Err(inconsistent(
                    "trajectory.kind",
                    "the paper path (eqs. 32-34) is for the cylindrical robot; use kind = \"task\" or \"joint\"",
                ));
            }
            AnyTrajectory::Task(paper_path(robot))
        }
        TrajectorySpec::Task { axes } => {
            check_len("trajectory.axes", task_dim, axes.len())?;
            let axes = axes
                .iter()
                .enumerate()
                .map(|(i, a)| sum_of_sinusoids(a, &format!("trajectory.axes[{i}]")))
                .collect::<Result<Vec<_>, _>>()?;
            // Not `TaskSpacePath::new`: it probes only t = 0; `check_reference`
            // samples the whole run and reports the workspace violation.
            AnyTrajectory::Task(TaskSpacePath {
                kinematics: robot,
                axes,
            })
        }
        TrajectorySpec::Joint { joints } => {
            check_len("trajectory.joints", dof, joints.len())?;
            let joints = joints
                .iter()
                .enumerate()
                .map(|(i, a)| sum_of_sinusoids(a, &format!("trajectory.joints[{i}]")))
                .collect::<Result<Vec<_>, _>>()?;
            AnyTrajectory::Joint(
                JointSinusoids::new(robot, joints).map_err(|e| rejected("trajectory", e))?,
            )
        }
        TrajectorySpec::MinJerk {
            q0,
            q1,
            t0,
            duration,
        } => {
            check_len("trajectory.q0", dof, q0.len())?;
            check_len("trajectory.q1", dof, q1.len())?;
            each("trajectory.q0", q0, finite)?;
            each("trajectory.q1", q1, finite)?;
            finite("trajectory.t0", *t0)?;
            positive("trajectory.duration", *duration)?;
            AnyTrajectory::MinJerk(
                MinimumJerk::new(robot, q0.clone(), q1.clone(), *t0, *duration)
                    .map_err(|e| rejected("trajectory", e))?,
            )
        }
    };
    Ok(traj)
}

/// Sample the reference over `[0, duration]` and refuse it if it leaves the
/// workspace, fails, or is not finite.
fn check_reference(
    s: &Scenario,
    traj: &AnyTrajectory,
    n_samples: u64,
) -> Result<(), ScenarioError> {
    let (dof, task_dim) = (traj.dof(), traj.task_dim());
    let duration = s.sim.duration;
    // At least every millisecond of the run and every sample of short runs,
    // at most 100,000 points (a few ms of work).
    let points = n_samples.min(((duration / 1e-3).ceil() as u64).clamp(1000, 100_000));
    let radii = workspace_radii(&s.robot);
    let (mut q, mut qd, mut qdd, mut p) = (
        vec![0.0; dof],
        vec![0.0; dof],
        vec![0.0; dof],
        vec![0.0; task_dim],
    );
    for j in 0..=points {
        let t = duration * (j as f64 / points as f64);
        match traj.sample(t, &mut q, &mut qd, &mut qdd, &mut p) {
            Ok(()) => {}
            Err(SimError::Kinematics {
                source: ModelError::TooCloseToAxis { radius, .. },
                ..
            }) if radii.is_some() => {
                let (min_radius, max_radius) = radii.unwrap_or_default();
                return Err(ScenarioError::PathOutsideWorkspace {
                    field: "trajectory".into(),
                    t,
                    radius,
                    min_radius,
                    max_radius,
                });
            }
            Err(e) => {
                return Err(ScenarioError::BadReference {
                    field: "trajectory".into(),
                    t,
                    reason: e.to_string(),
                });
            }
        }
        if let Some(bad) = q
            .iter()
            .chain(&qd)
            .chain(&qdd)
            .chain(&p)
            .find(|v| !v.is_finite())
        {
            return Err(ScenarioError::BadReference {
                field: "trajectory".into(),
                t,
                reason: format!("a reference value is {bad}"),
            });
        }
        if let Some((min_radius, max_radius)) = radii {
            let radius = libm::hypot(p[0], p[1]);
            if !(radius >= min_radius && radius <= max_radius) {
                return Err(ScenarioError::PathOutsideWorkspace {
                    field: "trajectory".into(),
                    t,
                    radius,
                    min_radius,
                    max_radius,
                });
            }
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// Controller
// ---------------------------------------------------------------------------

/// The paper's joint groups for a robot (NN1 on gamma, psi; NN2 on z), or one
/// group with every joint for other robots.
fn paper_groups(robot: &RobotSpec) -> Vec<Vec<usize>> {
    match robot {
        RobotSpec::Cylindrical(_) => vec![vec![0, 1], vec![2]],
        RobotSpec::TwoLink(_) => vec![vec![0, 1]],
    }
}

/// The explicit sub-controllers of a paper variant for `robot`, with the
/// gains of `docs/paper-scenario.md`.
pub(super) fn variant_parts(variant: VariantName, robot: &RobotSpec) -> Vec<(String, PartSpec)> {
    let prefix = match variant {
        VariantName::Nn | VariantName::NnPlain => "nn",
        VariantName::Pd => "pd",
        VariantName::PdSmc => "smc",
    };
    paper_groups(robot)
        .into_iter()
        .enumerate()
        .map(|(i, joints)| {
            let m = joints.len();
            let network = match variant {
                VariantName::Nn => Some(NetworkSpecToml::default()),
                VariantName::NnPlain => Some(NetworkSpecToml {
                    law: LawSpec::new(LawKind::Gradient, 0.109),
                    ..NetworkSpecToml::default()
                }),
                VariantName::Pd | VariantName::PdSmc => None,
            };
            let sliding = match variant {
                VariantName::Pd => None,
                _ => Some(SlidingSpec::default()),
            };
            let part = PartSpec {
                joints,
                lambda: PerJoint::Each(vec![10.0; m]),
                k: PerJoint::Each(vec![100.0; m]),
                sliding,
                network: network.map(resolve_network),
            };
            (format!("{prefix}{}", i + 1), part)
        })
        .collect()
}

fn resolve_network(mut n: NetworkSpecToml) -> NetworkSpecToml {
    let law = &mut n.law;
    match law.kind {
        LawKind::Gradient => {}
        LawKind::EMod => {
            law.delta.get_or_insert(LawSpec::DEFAULT_LEAKAGE);
        }
        LawKind::SigmaMod => {
            law.sigma.get_or_insert(LawSpec::DEFAULT_LEAKAGE);
        }
    }
    match &mut n.basis {
        BasisSpec::Separable(b) if b.means.is_none() => {
            b.lo.get_or_insert(-5.0);
            b.hi.get_or_insert(5.0);
            b.n_per_input.get_or_insert(11);
            b.s.get_or_insert(3.0);
        }
        BasisSpec::Joint(b) if b.centers.is_none() => {
            b.lo.get_or_insert(-5.0);
            b.hi.get_or_insert(5.0);
            b.n_per_input.get_or_insert(3);
            b.s.get_or_insert(3.0);
        }
        _ => {}
    }
    n
}

/// The sub-controllers of a scenario: explicit ones, or the expansion of the
/// variant (default `nn`).
fn parts_of(s: &Scenario) -> Result<Vec<(String, PartSpec)>, ScenarioError> {
    match (&s.controller.variant, s.controller.parts.is_empty()) {
        (Some(_), false) => Err(inconsistent(
            "controller.variant",
            "give either the variant shortcut or explicit sub-controllers, not both",
        )),
        (v, true) => Ok(variant_parts(v.unwrap_or_default(), &s.robot)),
        (None, false) => Ok(s.controller.parts.clone()),
    }
}

fn n_per_input_count(field: &str, n: usize) -> Result<usize, ScenarioError> {
    count(field, n as u64, 1, MAX_BASIS as u64).map(|n| n as usize)
}

fn make_basis(b: &BasisSpec, n_inputs: usize, path: &str) -> Result<AnyBasis, ScenarioError> {
    match b {
        BasisSpec::Separable(sb) => {
            if let Some(means) = &sb.means {
                for k in ["lo", "hi", "n_per_input"] {
                    let given = match k {
                        "lo" => sb.lo.is_some(),
                        "hi" => sb.hi.is_some(),
                        _ => sb.n_per_input.is_some(),
                    };
                    if given {
                        return Err(inconsistent(
                            &format!("{path}.{k}"),
                            "a grid parameter cannot be combined with explicit means",
                        ));
                    }
                }
                if means.len() != 1 && means.len() != n_inputs {
                    return Err(ScenarioError::WrongLength {
                        field: format!("{path}.means"),
                        expected: n_inputs,
                        found: means.len(),
                    });
                }
                let mut total = 0usize;
                for (i, row) in means.iter().enumerate() {
                    if row.is_empty() {
                        return Err(inconsistent(
                            &format!("{path}.means[{i}]"),
                            "needs at least one mean",
                        ));
                    }
                    each(&format!("{path}.means[{i}]"), row, finite)?;
                    total = total.saturating_add(row.len());
                }
                let rows = if means.len() == 1 { n_inputs } else { 1 };
                if total.saturating_mul(rows) > MAX_BASIS {
                    return Err(ScenarioError::InvalidCount {
                        field: format!("{path}.means"),
                        value: total.saturating_mul(rows) as u64,
                        reason: format!("at most {MAX_BASIS} basis functions"),
                    });
                }
                let widths: Vec<Vec<f64>> = match (&sb.widths, sb.s) {
                    (Some(_), Some(_)) => {
                        return Err(inconsistent(
                            &format!("{path}.s"),
                            "give either s or widths, not both",
                        ));
                    }
                    (Some(w), None) => {
                        check_len(&format!("{path}.widths"), means.len(), w.len())?;
                        for (i, (wr, mr)) in w.iter().zip(means).enumerate() {
                            check_len(&format!("{path}.widths[{i}]"), mr.len(), wr.len())?;
                            each(&format!("{path}.widths[{i}]"), wr, positive)?;
                        }
                        w.clone()
                    }
                    (None, s) => {
                        let s = positive(&format!("{path}.s"), s.unwrap_or(3.0))?;
                        means.iter().map(|r| vec![s; r.len()]).collect()
                    }
                };
                let (means, widths) = if means.len() == 1 {
                    (
                        vec![means[0].clone(); n_inputs],
                        vec![widths[0].clone(); n_inputs],
                    )
                } else {
                    (means.clone(), widths)
                };
                SeparableGaussian::new(means, widths)
                    .map(AnyBasis::Separable)
                    .map_err(|e| rejected(path, e))
            } else {
                if sb.widths.is_some() {
                    return Err(inconsistent(
                        &format!("{path}.widths"),
                        "explicit widths need explicit means",
                    ));
                }
                let lo = finite(&format!("{path}.lo"), sb.lo.unwrap_or(-5.0))?;
                let hi = finite(&format!("{path}.hi"), sb.hi.unwrap_or(5.0))?;
                let n = n_per_input_count(
                    &format!("{path}.n_per_input"),
                    sb.n_per_input.unwrap_or(11),
                )?;
                let s = positive(&format!("{path}.s"), sb.s.unwrap_or(3.0))?;
                if n > 1 && hi <= lo {
                    return Err(invalid(
                        &format!("{path}.hi"),
                        hi,
                        &format!("must exceed lo = {lo}"),
                    ));
                }
                if n.saturating_mul(n_inputs) > MAX_BASIS {
                    return Err(ScenarioError::InvalidCount {
                        field: format!("{path}.n_per_input"),
                        value: n as u64,
                        reason: format!(
                            "{n_inputs} inputs x {n} exceeds {MAX_BASIS} basis functions"
                        ),
                    });
                }
                SeparableGaussian::uniform_grid(n_inputs, lo, hi, n, s)
                    .map(AnyBasis::Separable)
                    .map_err(|e| rejected(path, e))
            }
        }
        BasisSpec::Joint(jb) => {
            if let Some(centers) = &jb.centers {
                for (k, given) in [
                    ("lo", jb.lo.is_some()),
                    ("hi", jb.hi.is_some()),
                    ("n_per_input", jb.n_per_input.is_some()),
                ] {
                    if given {
                        return Err(inconsistent(
                            &format!("{path}.{k}"),
                            "a grid parameter cannot be combined with explicit centers",
                        ));
                    }
                }
                if centers.is_empty() || centers.len() > MAX_BASIS {
                    return Err(ScenarioError::InvalidCount {
                        field: format!("{path}.centers"),
                        value: centers.len() as u64,
                        reason: format!("must have 1..={MAX_BASIS} nodes"),
                    });
                }
                for (i, c) in centers.iter().enumerate() {
                    check_len(&format!("{path}.centers[{i}]"), n_inputs, c.len())?;
                    each(&format!("{path}.centers[{i}]"), c, finite)?;
                }
                let widths = match (&jb.widths, jb.s) {
                    (Some(_), Some(_)) => {
                        return Err(inconsistent(
                            &format!("{path}.s"),
                            "give either s or widths, not both",
                        ));
                    }
                    (Some(w), None) => {
                        check_len(&format!("{path}.widths"), centers.len(), w.len())?;
                        each(&format!("{path}.widths"), w, positive)?;
                        w.clone()
                    }
                    (None, s) => {
                        vec![positive(&format!("{path}.s"), s.unwrap_or(3.0))?; centers.len()]
                    }
                };
                JointGaussian::new(centers.clone(), widths)
                    .map(AnyBasis::Joint)
                    .map_err(|e| rejected(path, e))
            } else {
                if jb.widths.is_some() {
                    return Err(inconsistent(
                        &format!("{path}.widths"),
                        "explicit widths need explicit centers",
                    ));
                }
                let lo = finite(&format!("{path}.lo"), jb.lo.unwrap_or(-5.0))?;
                let hi = finite(&format!("{path}.hi"), jb.hi.unwrap_or(5.0))?;
                let n =
                    n_per_input_count(&format!("{path}.n_per_input"), jb.n_per_input.unwrap_or(3))?;
                let s = positive(&format!("{path}.s"), jb.s.unwrap_or(3.0))?;
                if n > 1 && hi <= lo {
                    return Err(invalid(
                        &format!("{path}.hi"),
                        hi,
                        &format!("must exceed lo = {lo}"),
                    ));
                }
                let nodes = u32::try_from(n_inputs)
                    .ok()
                    .and_then(|e| n.checked_pow(e))
                    .filter(|&m| m <= MAX_BASIS);
                if nodes.is_none() {
                    return Err(ScenarioError::InvalidCount {
                        field: format!("{path}.n_per_input"),
                        value: n as u64,
                        reason: format!("{n}^{n_inputs} grid nodes exceed {MAX_BASIS}"),
                    });
                }
                JointGaussian::grid(n_inputs, lo, hi, n, s)
                    .map(AnyBasis::Joint)
                    .map_err(|e| rejected(path, e))
            }
        }
    }
}

fn make_rate(eta: &EtaSpec, n_basis: usize, path: &str) -> Result<LearningRate, ScenarioError> {
    match eta {
        EtaSpec::Scalar(v) => Ok(LearningRate::Scalar(positive(path, *v)?)),
        EtaSpec::Diagonal(v) => {
            check_len(path, n_basis, v.len())?;
            each(path, v, positive)?;
            Ok(LearningRate::Diagonal(v.clone()))
        }
    }
}

fn make_law(l: &LawSpec, n_basis: usize, path: &str) -> Result<AnyLaw, ScenarioError> {
    let rate = make_rate(&l.eta, n_basis, &format!("{path}.eta"))?;
    let only = |field: &str, given: Option<f64>, kind: &str| match given {
        Some(v) => Err(inconsistent(
            &format!("{path}.{field}"),
            format!("{field} = {v} is given, but only kind = \"{kind}\" has a `{field}`"),
        )),
        None => Ok(()),
    };
    let leakage = match l.kind {
        LawKind::Gradient => {
            only("delta", l.delta, "e-mod")?;
            only("sigma", l.sigma, "sigma-mod")?;
            Leakage::None
        }
        LawKind::EMod => {
            only("sigma", l.sigma, "sigma-mod")?;
            let delta = l.delta.unwrap_or(LawSpec::DEFAULT_LEAKAGE);
            Leakage::EMod {
                delta: non_negative(&format!("{path}.delta"), delta)?,
            }
        }
        LawKind::SigmaMod => {
            only("delta", l.delta, "e-mod")?;
            let sigma = l.sigma.unwrap_or(LawSpec::DEFAULT_LEAKAGE);
            Leakage::Sigma {
                sigma: non_negative(&format!("{path}.sigma"), sigma)?,
            }
        }
    };
    let mut law = AnyLaw::Gradient(GradientLaw::new(rate, leakage).map_err(|e| rejected(path, e))?);
    if let Some(d0) = l.dead_zone {
        let d0 = non_negative(&format!("{path}.dead_zone"), d0)?;
        law = AnyLaw::DeadZone(Box::new(
            DeadZone::new(law, d0).map_err(|e| rejected(path, e))?,
        ));
    }
    if let Some(bound) = l.projection {
        let bound = positive(&format!("{path}.projection"), bound)?;
        law = AnyLaw::Projection(Box::new(
            Projection::new(law, bound).map_err(|e| rejected(path, e))?,
        ));
    }
    Ok(law)
}

fn make_sliding(s: &SlidingSpec, path: &str) -> Result<SlidingGainLaw, ScenarioError> {
    let eta_eps = positive(&format!("{path}.eta_eps"), s.eta_eps)?;
    let sigma = non_negative(&format!("{path}.sigma"), s.sigma)?;
    let eps_0 = non_negative(&format!("{path}.eps_0"), s.eps_0)?;
    let eps_init = non_negative(&format!("{path}.eps_init"), s.eps_init)?;
    let switch = match (s.switch, s.phi) {
        (SwitchSpec::Sign, None) => SwitchFn::Sign,
        (SwitchSpec::Sign, Some(_)) => {
            return Err(inconsistent(
                &format!("{path}.phi"),
                "a boundary layer is only used by switch = \"sat\" or \"tanh\"",
            ));
        }
        (SwitchSpec::Sat | SwitchSpec::Tanh, None) => {
            return Err(inconsistent(
                &format!("{path}.phi"),
                "switch = \"sat\" or \"tanh\" needs the boundary-layer width phi",
            ));
        }
        (SwitchSpec::Sat, Some(phi)) => SwitchFn::Sat {
            phi: positive(&format!("{path}.phi"), phi)?,
        },
        (SwitchSpec::Tanh, Some(phi)) => SwitchFn::Tanh {
            phi: positive(&format!("{path}.phi"), phi)?,
        },
    };
    SlidingGainLaw::new(eta_eps, sigma, eps_0, switch)
        .and_then(|l| l.with_eps_init(eps_init))
        .map_err(|e| rejected(path, e))
}

/// The validated gains of one part: `(name, path, spec, k)`.
struct PartGains {
    path: String,
    k_spec: PerJoint,
    k: Vec<f64>,
    /// The joint of each gain.
    joints: Vec<usize>,
}

fn make_controller(
    s: &Scenario,
    parts: &[(String, PartSpec)],
) -> Result<(ScenarioController, Vec<String>, Vec<PartGains>), ScenarioError> {
    let dof = s.robot.dof();
    if parts.is_empty() {
        return Err(inconsistent(
            "controller",
            "needs at least one sub-controller",
        ));
    }
    let mut owner: Vec<Option<&str>> = vec![None; dof];
    let mut built = Vec::with_capacity(parts.len());
    let mut gains = Vec::with_capacity(parts.len());
    let joint_names = joint_names(&s.robot);
    for (name, p) in parts {
        let path = format!("controller.{name}");
        if p.joints.is_empty() {
            return Err(inconsistent(
                &format!("{path}.joints"),
                "needs at least one joint",
            ));
        }
        for (i, &j) in p.joints.iter().enumerate() {
            if j >= dof {
                return Err(ScenarioError::InvalidCount {
                    field: format!("{path}.joints[{i}]"),
                    value: j as u64,
                    reason: format!("the robot has joints 0..={}", dof - 1),
                });
            }
            if let Some(other) = owner[j] {
                return Err(inconsistent(
                    &format!("{path}.joints[{i}]"),
                    format!(
                        "joint {j} ({}) is already driven by controller.{other}",
                        joint_names[j]
                    ),
                ));
            }
            owner[j] = Some(name);
        }
        let m = p.joints.len();
        let lambda = per_joint(&format!("{path}.lambda"), &p.lambda, m, positive)?;
        let k = per_joint(&format!("{path}.k"), &p.k, m, positive)?;
        let sliding = p
            .sliding
            .as_ref()
            .map(|sl| make_sliding(sl, &format!("{path}.sliding")))
            .transpose()?;
        let network = match &p.network {
            None => None,
            Some(n) => {
                let npath = format!("{path}.network");
                let input = match n.input {
                    NetworkInputSpec::Paper => NetworkInput::Paper,
                };
                let n_inputs = input.n_inputs(m);
                let basis = make_basis(&n.basis, n_inputs, &format!("{npath}.basis"))?;
                let n_basis = rbf_net::Basis::n_basis(&basis);
                let law = make_law(&n.law, n_basis, &format!("{npath}.law"))?;
                let theta_init = finite(&format!("{npath}.theta_init"), n.theta_init)?;
                Some(NetworkSpec {
                    basis,
                    law,
                    input,
                    theta_init,
                })
            }
        };
        let part = NnAdaptive::new(dof, p.joints.clone(), lambda, k.clone(), sliding, network)
            .map_err(|e| rejected(&path, e))?;
        built.push(part);
        gains.push(PartGains {
            path: format!("{path}.k"),
            k_spec: p.k.clone(),
            k,
            joints: p.joints.clone(),
        });
    }
    if let Some(j) = owner.iter().position(Option::is_none) {
        return Err(inconsistent(
            "controller",
            format!(
                "joint {j} ({}) is driven by no sub-controller",
                joint_names[j]
            ),
        ));
    }
    let controller = Decentralized::new(dof, built).map_err(|e| rejected("controller", e))?;
    let mut names = Vec::with_capacity(controller.n_summaries());
    for (i, (name, _)) in parts.iter().enumerate() {
        for _ in controller.part_summary_range(i) {
            names.push(name.clone());
        }
    }
    Ok((controller, names, gains))
}

fn joint_names(robot: &RobotSpec) -> &'static [&'static str] {
    match robot {
        RobotSpec::Cylindrical(_) => &["gamma", "psi", "z"],
        RobotSpec::TwoLink(_) => &["q1", "q2"],
    }
}

// ---------------------------------------------------------------------------
// Plant, noise
// ---------------------------------------------------------------------------

fn positive_or_inf(field: &str, v: f64) -> Result<f64, ScenarioError> {
    if v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(field, v, "must be > 0 (inf = no limit)"))
    }
}

fn make_plant(s: &Scenario, robot: AnyRobot) -> Result<Plant<AnyRobot>, ScenarioError> {
    let dof = s.robot.dof();
    let p = &s.plant;
    let friction = p
        .friction
        .as_ref()
        .map(|f| -> Result<Friction, ScenarioError> {
            Ok(Friction {
                viscous: per_joint("plant.friction.viscous", &f.viscous, dof, non_negative)?,
                coulomb: per_joint("plant.friction.coulomb", &f.coulomb, dof, non_negative)?,
            })
        })
        .transpose()?;
    let mut disturbance = Vec::with_capacity(p.disturbance.len());
    for (i, d) in p.disturbance.iter().enumerate() {
        let path = format!("plant.disturbance[{i}]");
        disturbance.push(match d {
            DisturbanceSpec::Sinusoid {
                amplitude,
                frequency_hz,
                phase,
            } => Disturbance::Sinusoid {
                amplitude: per_joint(&format!("{path}.amplitude"), amplitude, dof, finite)?,
                frequency_hz: per_joint(
                    &format!("{path}.frequency_hz"),
                    frequency_hz,
                    dof,
                    non_negative,
                )?,
                phase: per_joint(&format!("{path}.phase"), phase, dof, finite)?,
            },
            DisturbanceSpec::Constant { value } => Disturbance::Constant {
                value: per_joint(&format!("{path}.value"), value, dof, finite)?,
            },
            DisturbanceSpec::Step { t_on, value } => Disturbance::Step {
                t_on: non_negative(&format!("{path}.t_on"), *t_on)?,
                value: per_joint(&format!("{path}.value"), value, dof, finite)?,
            },
        });
    }
    let payload = match &p.payload {
        None => None,
        Some(pl) => {
            let t = non_negative("plant.payload.t", pl.t)?;
            let spec = payload_robot(&s.robot, pl)?;
            Some(PayloadChange {
                t,
                robot: make_robot(&spec, "plant.payload")?,
            })
        }
    };
    let torque_limit = p
        .torque_limit
        .as_ref()
        .map(|l| per_joint("plant.torque_limit", l, dof, positive_or_inf))
        .transpose()?;
    Plant::new(
        robot,
        PlantEffects {
            friction,
            disturbance,
            payload,
            torque_limit,
        },
    )
    .map_err(|e| rejected("plant", e))
}

/// The robot after a payload change.
fn payload_robot(robot: &RobotSpec, pl: &PayloadSpec) -> Result<RobotSpec, ScenarioError> {
    match (&pl.m_r, &pl.robot) {
        (Some(_), Some(_)) => Err(inconsistent(
            "plant.payload",
            "give either m_r or a full robot, not both",
        )),
        (None, None) => Err(inconsistent("plant.payload", "needs m_r or a full robot")),
        (Some(m_r), None) => match robot {
            RobotSpec::Cylindrical(c) => Ok(RobotSpec::Cylindrical(CylindricalSpec {
                m_r: positive("plant.payload.m_r", *m_r)?,
                ..c.clone()
            })),
            RobotSpec::TwoLink(_) => Err(inconsistent(
                "plant.payload.m_r",
                "m_r is a cylindrical-robot parameter; give plant.payload.robot instead",
            )),
        },
        (None, Some(r)) => {
            if std::mem::discriminant(r) != std::mem::discriminant(robot) {
                return Err(inconsistent(
                    "plant.payload.robot.kind",
                    "must be the same kind of robot as [robot]",
                ));
            }
            Ok(r.clone())
        }
    }
}

fn make_noise(s: &Scenario) -> Result<Option<Noise>, ScenarioError> {
    let dof = s.robot.dof();
    s.noise
        .as_ref()
        .map(|n| {
            Ok(Noise {
                q_std: per_joint("noise.q_std", &n.q_std, dof, non_negative)?,
                qd_std: per_joint("noise.qd_std", &n.qd_std, dof, non_negative)?,
                seed: n.seed,
            })
        })
        .transpose()
}

// ---------------------------------------------------------------------------
// Resolution and the whole build
// ---------------------------------------------------------------------------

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
    let parts = parts_of(s)?;
    r.controller = ControllerSpec {
        variant: None,
        parts: parts
            .into_iter()
            .map(|(n, mut p)| {
                p.network = p.network.map(resolve_network);
                (n, p)
            })
            .collect(),
    };
    r.controller.sort_parts();
    if r.q0.is_none() {
        r.q0 = Some(default_q0(s)?);
    }
    if r.qd0.is_none() {
        r.qd0 = Some(vec![0.0; s.robot.dof()]);
    }
    Ok(r)
}

/// Per-joint lower bounds `M_min,i` of the mass matrix diagonal over every
/// robot the plant may use (the payload robot too).
fn m_min_diag(plant: &Plant<AnyRobot>) -> Vec<f64> {
    let dof = plant.robot().dof();
    let mut m = vec![0.0; dof];
    plant.robot().mass_diagonal_lower_bounds(&mut m);
    if let Some(p) = &plant.effects().payload {
        let mut mp = vec![0.0; dof];
        p.robot.mass_diagonal_lower_bounds(&mut mp);
        for (a, b) in m.iter_mut().zip(mp) {
            *a = a.min(b);
        }
    }
    m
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

    let dof = s.robot.dof();
    let robot = make_robot(&s.robot, "robot")?;
    let trajectory = make_trajectory(s)?;
    let plant = make_plant(s, robot)?;
    let parts = parts_of(s)?;
    let (controller, part_names, gains) = make_controller(s, &parts)?;
    let noise = make_noise(s)?;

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

    check_reference(s, &trajectory, n_samples)?;

    let loop_cfg = LoopConfig {
        ts,
        substeps,
        n_samples,
        integrator: sim.integrator,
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
