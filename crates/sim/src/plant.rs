//! The simulated plant: a robot plus the effects a real one adds.
//!
//! `M(q) qdd + h(q, qd) + G(q) + F_robot(q, qd) = u + d(t) - F(q, qd)`, with
//! optional viscous and Coulomb friction `F`, external disturbance `d(t)`,
//! a payload change (the plant switches to another robot model at a given
//! time), actuator saturation of the commanded torque, and Gaussian
//! measurement noise. The paper scenario has none of these (F = d = 0).
//!
//! **Design decision:** everything is validated once in [`Plant::new`] /
//! [`Noise::validate`]; the ODE right-hand side [`PlantOde`] then runs without
//! a single check or allocation, and the qdd solve goes through the robot's
//! own `forward_dynamics` (closed form for the cylinder).

use robot_model::{DynamicsWorkspace, RobotDynamics};

use crate::SimError;
use crate::integrate::OdeSystem;
use crate::rng::Rng;

/// `sgn(x)` with `sgn(0) = 0` (`docs/paper-scenario.md` "The controller").
#[inline]
pub fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Joint friction `F_i(qd_i) = viscous_i qd_i + coulomb_i sgn(qd_i)`
/// (with `sgn(0) = 0`), one entry per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Friction {
    /// Viscous coefficients (N s/m for prismatic, N m s/rad for revolute joints), `>= 0`.
    pub viscous: Vec<f64>,
    /// Coulomb levels (N or N m), `>= 0`.
    pub coulomb: Vec<f64>,
}

impl Friction {
    /// Write `F(qd)` into `out`.
    #[inline]
    pub fn eval(&self, qd: &[f64], out: &mut [f64]) {
        for (((o, &v), &c), &w) in out.iter_mut().zip(&self.viscous).zip(&self.coulomb).zip(qd) {
            *o = v * w + c * sgn(w);
        }
    }

    fn validate(&self, dof: usize) -> Result<(), SimError> {
        check_len("friction.viscous", dof, self.viscous.len())?;
        check_len("friction.coulomb", dof, self.coulomb.len())?;
        all_non_negative("friction.viscous", &self.viscous)?;
        all_non_negative("friction.coulomb", &self.coulomb)
    }
}

/// An external disturbance torque `d(t)` (per joint, N or N m). Several are summed.
#[derive(Debug, Clone, PartialEq)]
pub enum Disturbance {
    /// `d_i(t) = amplitude_i sin(2 pi frequency_hz_i t + phase_i)`.
    Sinusoid {
        /// Amplitudes (N or N m).
        amplitude: Vec<f64>,
        /// Frequencies (Hz), `>= 0`.
        frequency_hz: Vec<f64>,
        /// Phases (rad).
        phase: Vec<f64>,
    },
    /// `d_i(t) = value_i`.
    Constant {
        /// The constant torque (N or N m).
        value: Vec<f64>,
    },
    /// `d_i(t) = value_i` for `t >= t_on`, else 0.
    Step {
        /// Switch-on time (s).
        t_on: f64,
        /// The torque after `t_on` (N or N m).
        value: Vec<f64>,
    },
}

impl Disturbance {
    /// Add `d(t)` to `out`.
    #[inline]
    pub fn add_to(&self, t: f64, out: &mut [f64]) {
        match self {
            Self::Sinusoid {
                amplitude,
                frequency_hz,
                phase,
            } => {
                for (((o, &a), &f), &p) in
                    out.iter_mut().zip(amplitude).zip(frequency_hz).zip(phase)
                {
                    *o += a * libm::sin(std::f64::consts::TAU * f * t + p);
                }
            }
            Self::Constant { value } => {
                for (o, &v) in out.iter_mut().zip(value) {
                    *o += v;
                }
            }
            Self::Step { t_on, value } => {
                if t >= *t_on {
                    for (o, &v) in out.iter_mut().zip(value) {
                        *o += v;
                    }
                }
            }
        }
    }

    fn validate(&self, dof: usize) -> Result<(), SimError> {
        match self {
            Self::Sinusoid {
                amplitude,
                frequency_hz,
                phase,
            } => {
                check_len("disturbance.amplitude", dof, amplitude.len())?;
                check_len("disturbance.frequency_hz", dof, frequency_hz.len())?;
                check_len("disturbance.phase", dof, phase.len())?;
                all_finite("disturbance.amplitude", amplitude)?;
                all_non_negative("disturbance.frequency_hz", frequency_hz)?;
                all_finite("disturbance.phase", phase)
            }
            Self::Constant { value } => {
                check_len("disturbance.value", dof, value.len())?;
                all_finite("disturbance.value", value)
            }
            Self::Step { t_on, value } => {
                finite("disturbance.t_on", *t_on)?;
                check_len("disturbance.value", dof, value.len())?;
                all_finite("disturbance.value", value)
            }
        }
    }
}

/// From time `t` on, the plant uses `robot` instead of the initial one
/// (e.g. the same robot with a heavier upper arm: a payload picked up).
///
/// The switch is applied per integration step: a step that starts at a time
/// `>= t` uses the new robot for all its stages (so a step never straddles
/// two models; with `t` on the sample grid the switch is exact).
#[derive(Debug, Clone, PartialEq)]
pub struct PayloadChange<R> {
    /// Switch time (s).
    pub t: f64,
    /// The robot used from `t` on (same number of joints).
    pub robot: R,
}

/// Everything the plant adds to the bare robot. `Default` is the paper's
/// plant: nothing.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantEffects<R> {
    /// Joint friction `F(q, qd)`, subtracted from the torque (none by default).
    pub friction: Option<Friction>,
    /// External disturbances, summed into `d(t)` (none by default).
    pub disturbance: Vec<Disturbance>,
    /// A switch to another robot model at a given time (none by default).
    pub payload: Option<PayloadChange<R>>,
    /// Actuator limits `|u_i| <= limit_i` (N or N m, `> 0`; none by default,
    /// as the paper's actuators are ideal).
    pub torque_limit: Option<Vec<f64>>,
}

impl<R> Default for PlantEffects<R> {
    fn default() -> Self {
        Self {
            friction: None,
            disturbance: Vec::new(),
            payload: None,
            torque_limit: None,
        }
    }
}

/// A robot plus its [`PlantEffects`], validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Plant<R> {
    robot: R,
    effects: PlantEffects<R>,
}

impl<R: RobotDynamics> Plant<R> {
    /// Validate dimensions and finiteness of every effect against the robot.
    pub fn new(robot: R, effects: PlantEffects<R>) -> Result<Self, SimError> {
        let dof = robot.dof();
        if dof == 0 {
            return Err(SimError::InvalidCount {
                field: "robot.dof",
                value: 0,
                reason: "must be > 0",
            });
        }
        if let Some(f) = &effects.friction {
            f.validate(dof)?;
        }
        for d in &effects.disturbance {
            d.validate(dof)?;
        }
        if let Some(p) = &effects.payload {
            finite("payload.t", p.t)?;
            check_len("payload.robot.dof", dof, p.robot.dof())?;
        }
        if let Some(lim) = &effects.torque_limit {
            check_len("torque_limit", dof, lim.len())?;
            for &l in lim {
                if l.is_nan() || l <= 0.0 {
                    return Err(SimError::InvalidParameter {
                        field: "torque_limit",
                        value: l,
                        reason: "must be > 0 (use +inf for no limit on a joint)",
                    });
                }
            }
        }
        Ok(Self { robot, effects })
    }

    /// A plant without any effect (the paper's).
    pub fn ideal(robot: R) -> Result<Self, SimError> {
        Self::new(robot, PlantEffects::default())
    }

    /// Number of joints.
    #[inline]
    pub fn dof(&self) -> usize {
        self.robot.dof()
    }

    /// Clamp `u` to the actuator limits (no-op without limits).
    #[inline]
    pub fn saturate(&self, u: &mut [f64]) {
        if let Some(lim) = &self.effects.torque_limit {
            for (ui, &l) in u.iter_mut().zip(lim) {
                *ui = ui.clamp(-l, l);
            }
        }
    }

    /// The robot model in force at time `t` (the payload robot from its switch time on).
    #[inline]
    pub fn robot_at(&self, t: f64) -> &R {
        match &self.effects.payload {
            Some(p) if t >= p.t => &p.robot,
            _ => &self.robot,
        }
    }

    /// The initial robot model.
    #[inline]
    pub fn robot(&self) -> &R {
        &self.robot
    }

    /// The effects.
    #[inline]
    pub fn effects(&self) -> &PlantEffects<R> {
        &self.effects
    }

    /// Generalized force on the robot besides the commanded torque:
    /// write `u + d(t) - F(q, qd)` into `out`.
    #[inline]
    pub fn applied_force(
        &self,
        t: f64,
        qd: &[f64],
        u: &[f64],
        friction_buf: &mut [f64],
        out: &mut [f64],
    ) {
        out.copy_from_slice(u);
        for d in &self.effects.disturbance {
            d.add_to(t, out);
        }
        if let Some(f) = &self.effects.friction {
            f.eval(qd, friction_buf);
            for (o, &fi) in out.iter_mut().zip(friction_buf.iter()) {
                *o -= fi;
            }
        }
    }
}

/// Scratch for the plant right-hand side, sized once for a robot's `dof`.
pub struct PlantWorkspace {
    dyn_ws: DynamicsWorkspace,
    force: Vec<f64>,
    friction: Vec<f64>,
}

impl PlantWorkspace {
    /// Scratch for robots with `dof` joints.
    pub fn new(dof: usize) -> Self {
        Self {
            dyn_ws: DynamicsWorkspace::new(dof),
            force: vec![0.0; dof],
            friction: vec![0.0; dof],
        }
    }
}

/// The plant as an ODE with the torque held: state `x = [q, qd]` (length
/// `2 dof`), `dx/dt = [qd, qdd]` with
/// `qdd = forward_dynamics(q, qd, u + d(t) - F(q, qd))`.
///
/// The robot model is fixed per step by [`PlantOde::begin_step`] (payload
/// change semantics, see [`PayloadChange`]).
pub struct PlantOde<'p, R> {
    plant: &'p Plant<R>,
    robot: &'p R,
    /// No disturbance and no friction: the generalized force is `u` itself.
    bare: bool,
    /// The held torque `u_k` (after saturation).
    pub u: Vec<f64>,
    ws: PlantWorkspace,
    dof: usize,
}

impl<'p, R: RobotDynamics> PlantOde<'p, R> {
    /// The ODE of `plant` with a zero held torque.
    pub fn new(plant: &'p Plant<R>) -> Self {
        let dof = plant.dof();
        let bare = plant.effects.disturbance.is_empty() && plant.effects.friction.is_none();
        Self {
            plant,
            robot: plant.robot(),
            bare,
            u: vec![0.0; dof],
            ws: PlantWorkspace::new(dof),
            dof,
        }
    }

    /// Select the robot model for a step starting at `t`.
    #[inline]
    pub fn begin_step(&mut self, t: f64) {
        self.robot = self.plant.robot_at(t);
    }

    /// The plant.
    pub fn plant(&self) -> &'p Plant<R> {
        self.plant
    }

    /// Joint accelerations at `(t, q, qd)` with torque `u` (any `u`, not only
    /// the held one), using the robot chosen by the last `begin_step`.
    #[inline]
    pub fn acceleration(&mut self, t: f64, q: &[f64], qd: &[f64], u: &[f64], qdd_out: &mut [f64]) {
        let ws = &mut self.ws;
        if self.bare {
            self.robot
                .forward_dynamics(q, qd, u, &mut ws.dyn_ws, qdd_out);
        } else {
            self.plant
                .applied_force(t, qd, u, &mut ws.friction, &mut ws.force);
            self.robot
                .forward_dynamics(q, qd, &ws.force, &mut ws.dyn_ws, qdd_out);
        }
    }
}

impl<R: RobotDynamics> OdeSystem for PlantOde<'_, R> {
    #[inline]
    fn dim(&self) -> usize {
        2 * self.dof
    }

    // Always inlined into the integrator's stages.
    #[inline(always)]
    fn rhs(&mut self, t: f64, x: &[f64], dxdt: &mut [f64]) {
        // Lengths known at compile time for two and three joints: with the
        // stages of `Rk4` in local arrays, the whole step then stays in
        // registers (same operations either way).
        match self.dof {
            3 => self.rhs_n::<3>(t, x, dxdt),
            2 => self.rhs_n::<2>(t, x, dxdt),
            _ => self.rhs_n::<0>(t, x, dxdt),
        }
    }
}

impl<R: RobotDynamics> PlantOde<'_, R> {
    /// [`OdeSystem::rhs`] for `N = dof` joints (`N = 0`: any number).
    #[inline(always)]
    fn rhs_n<const N: usize>(&mut self, t: f64, x: &[f64], dxdt: &mut [f64]) {
        let n = if N == 0 { self.dof } else { N };
        let (q, qd) = x.split_at(n);
        let (dq, dqd) = dxdt.split_at_mut(n);
        let (qd, dqd) = (&qd[..n], &mut dqd[..n]);
        copy_small(dq, qd);
        let ws = &mut self.ws;
        let u = &self.u[..n];
        if self.bare {
            self.robot.forward_dynamics(q, qd, u, &mut ws.dyn_ws, dqd);
        } else {
            self.plant
                .applied_force(t, qd, u, &mut ws.friction, &mut ws.force);
            self.robot
                .forward_dynamics(q, qd, &ws.force, &mut ws.dyn_ws, dqd);
        }
    }
}

/// Additive Gaussian measurement noise on `q` and `qd`, seeded.
///
/// At every sample the runner draws `dof` normals for `q` (joint order) and
/// then `dof` for `qd`, always all of them (also for a zero standard
/// deviation), so the stream and hence the run are fixed by the seed.
#[derive(Debug, Clone, PartialEq)]
pub struct Noise {
    /// Standard deviation of the position noise per joint (m or rad), `>= 0`.
    pub q_std: Vec<f64>,
    /// Standard deviation of the velocity noise per joint (m/s or rad/s), `>= 0`.
    pub qd_std: Vec<f64>,
    /// Seed of the generator ([`Rng::new`]).
    pub seed: u64,
}

impl Noise {
    /// Check lengths against `dof` and that every deviation is finite and `>= 0`.
    pub fn validate(&self, dof: usize) -> Result<(), SimError> {
        check_len("noise.q_std", dof, self.q_std.len())?;
        check_len("noise.qd_std", dof, self.qd_std.len())?;
        all_non_negative("noise.q_std", &self.q_std)?;
        all_non_negative("noise.qd_std", &self.qd_std)
    }
}

/// A validated [`Noise`] with its generator: the runtime form.
#[derive(Debug, Clone)]
pub struct NoiseSource {
    q_std: Vec<f64>,
    qd_std: Vec<f64>,
    rng: Rng,
}

impl NoiseSource {
    /// Validate `noise` for `dof` joints and seed the generator.
    pub fn new(noise: &Noise, dof: usize) -> Result<Self, SimError> {
        noise.validate(dof)?;
        Ok(Self {
            q_std: noise.q_std.clone(),
            qd_std: noise.qd_std.clone(),
            rng: Rng::new(noise.seed),
        })
    }

    /// Write the measurement `q + n_q`, `qd + n_qd` (draws `2 dof` normals).
    #[inline]
    pub fn measure(&mut self, q: &[f64], qd: &[f64], q_out: &mut [f64], qd_out: &mut [f64]) {
        for ((o, &x), &s) in q_out.iter_mut().zip(q).zip(&self.q_std) {
            *o = x + s * self.rng.normal();
        }
        for ((o, &x), &s) in qd_out.iter_mut().zip(qd).zip(&self.qd_std) {
            *o = x + s * self.rng.normal();
        }
    }
}

/// `dst.copy_from_slice(src)` without a `memcpy` call for the usual robot
/// sizes (a call costs more than copying 2 or 3 numbers; LLVM turns plain
/// element loops into one too).
#[inline(always)]
fn copy_small(dst: &mut [f64], src: &[f64]) {
    match (dst.len(), src.len()) {
        (3, 3) => {
            let (d, s) = (&mut dst[..3], &src[..3]);
            d[0] = s[0];
            d[1] = s[1];
            d[2] = s[2];
        }
        (2, 2) => {
            let (d, s) = (&mut dst[..2], &src[..2]);
            d[0] = s[0];
            d[1] = s[1];
        }
        _ => dst.copy_from_slice(src),
    }
}

pub(crate) fn check_len(field: &'static str, expected: usize, got: usize) -> Result<(), SimError> {
    if expected == got {
        Ok(())
    } else {
        Err(SimError::DimensionMismatch {
            field,
            expected,
            got,
        })
    }
}

pub(crate) fn finite(field: &'static str, value: f64) -> Result<(), SimError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(SimError::InvalidParameter {
            field,
            value,
            reason: "must be finite",
        })
    }
}

pub(crate) fn all_finite(field: &'static str, v: &[f64]) -> Result<(), SimError> {
    v.iter().try_for_each(|&x| finite(field, x))
}

pub(crate) fn all_non_negative(field: &'static str, v: &[f64]) -> Result<(), SimError> {
    for &x in v {
        finite(field, x)?;
        if x < 0.0 {
            return Err(SimError::InvalidParameter {
                field,
                value: x,
                reason: "must be >= 0",
            });
        }
    }
    Ok(())
}
