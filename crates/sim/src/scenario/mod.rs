//! Scenario files: one TOML document that fixes a whole run.
//!
//! A [`Scenario`] says which robot, reference, controller, plant effects,
//! measurement noise, time discretization and initial state a run uses. It
//! is plain data (serde, `deny_unknown_fields` everywhere) whose defaults are
//! the paper scenario of `docs/paper-scenario.md`, so an empty file *is* the paper
//! run and a file only states what it changes.
//!
//! Life cycle:
//!
//! 1. [`Scenario::from_toml_str`] / [`Scenario::from_file`] / the
//!    [registry](crate::registry) give a `Scenario` (syntax and types checked).
//! 2. [`Scenario::with_controller`], [`Scenario::with_duration`] and
//!    [`Scenario::with_sets`] (the CLI's `--controller`, `--duration`, `--set`)
//!    edit it.
//! 3. [`Scenario::resolved`] makes every default explicit (the paper
//!    controller shortcut becomes explicit sub-controllers, `q0` is filled in):
//!    this is what `scenario.toml` in an output folder holds.
//! 4. [`Scenario::build`] validates everything *before any step* (finite and
//!    positive numbers, vector lengths, joint sets, the path's clearance from
//!    the axis, whole number of samples, the sampled-data stability bound) and
//!    returns the core objects ([`Built`]) that the runner steps infallibly.
//!
//! Every error names the offending field by its dotted path in the TOML
//! document (e.g. `controller.nn1.k[0]`) and gives its value.
//!
//! ## File format (every key optional; defaults are the paper)
//!
//! ```toml
//! name = "paper"
//! description = "..."
//! q0 = [0.3, 0.7, 0.1]          # initial joint positions (m, rad, m)
//! qd0 = [0.0, 0.0, 0.0]         # initial joint velocities
//!
//! [robot]                       # kind = "cylindrical" | "two-link"
//! kind = "cylindrical"
//! m_r = 1.0                     # kg, also: m_b, l, r_b, g, min_radius, reach_max
//!
//! [trajectory]                  # kind = "paper" | "task" | "joint" | "min-jerk"
//! kind = "paper"
//!
//! [controller]                  # a shortcut ...
//! variant = "nn"                # "nn" | "nn-plain" | "pd" | "pd-smc"
//! # ... or explicit named sub-controllers (not both):
//! # [controller.nn1]
//! # joints = [0, 1]
//! # lambda = [10.0, 10.0]
//! # k = [100.0, 100.0]
//! # sliding = { eta_eps = 0.5, sigma = 0.01, eps_0 = 0.05, eps_init = 0.0, switch = "sign" }
//! # [controller.nn1.network]
//! # theta_init = 0.0
//! # basis = { kind = "separable", lo = -5.0, hi = 5.0, n_per_input = 11, s = 3.0 }
//! # law = { kind = "e-mod", eta = 0.109, delta = 0.01 }
//!
//! [plant]                       # all optional: friction, disturbance, payload, torque_limit
//! [noise]                       # optional: q_std, qd_std, seed
//! [sim]                         # ts, substeps, duration, log_every, window, runner,
//!                               # integrator, divergence_limit, allow_unstable_sampling
//! ```

mod build;
mod set;
mod validate;

use std::fmt;
use std::path::Path;

use serde::de::{self, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

pub use crate::integrate::IntegratorKind;
pub use build::{Built, RunnerKind, ScenarioController};

/// Largest number of basis functions one network may have. Far above any
/// useful network (the paper's NN1 has 88); it keeps a typo such as
/// `n_per_input = 1e9` from exhausting memory during validation.
pub const MAX_BASIS: usize = 100_000;

/// Largest number of samples a run may have (`2^53`, the largest count for
/// which `duration / ts` is still an exact integer in `f64`).
pub const MAX_SAMPLES: u64 = 1 << 53;

/// Largest number of plant sub-steps per sample.
pub const MAX_SUBSTEPS: usize = 100_000;

/// Largest admissible divergence limit: with `|u| <= 1e100` sums of squares
/// over any run stay finite.
pub const MAX_DIVERGENCE_LIMIT: f64 = 1e100;

// ---------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------

/// Why a scenario was refused. Every variant names the offending field by its
/// dotted TOML path (e.g. `controller.nn1.k[0]`) where one exists.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The text is not valid TOML or does not match the scenario format
    /// (unknown key, wrong type, missing `kind`). The message from the TOML
    /// parser names the line and the key.
    #[error("invalid scenario TOML: {message}")]
    Parse {
        /// The parser's message (line, column, key).
        message: String,
    },
    /// A scenario file could not be read.
    #[error("cannot read scenario file `{path}`: {message}")]
    Read {
        /// The path given.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// A name is neither a built-in scenario nor an existing file.
    #[error("unknown scenario `{name}`: not a built-in (known: {known}) and not a file")]
    UnknownScenario {
        /// The name given.
        name: String,
        /// The built-in names, comma separated.
        known: String,
    },
    /// A number is out of its admissible range (or not finite).
    #[error("invalid value `{field}` = {value}: {reason}")]
    InvalidValue {
        /// Dotted path of the field.
        field: String,
        /// The offending value.
        value: f64,
        /// What is required.
        reason: String,
    },
    /// A count (integer) is out of its admissible range.
    #[error("invalid count `{field}` = {value}: {reason}")]
    InvalidCount {
        /// Dotted path of the field.
        field: String,
        /// The offending value.
        value: u64,
        /// What is required.
        reason: String,
    },
    /// A vector has the wrong number of entries.
    #[error("`{field}` has {found} entries, expected {expected}")]
    WrongLength {
        /// Dotted path of the field.
        field: String,
        /// Required number of entries.
        expected: usize,
        /// Number given.
        found: usize,
    },
    /// Fields that are individually fine but do not fit together (joint sets
    /// that overlap, two exclusive options, an option the robot lacks).
    #[error("`{field}`: {reason}")]
    Inconsistent {
        /// Dotted path of the field.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// `sim.duration` is not a whole number of samples of `sim.ts`
    /// (within `1e-9` relative).
    #[error(
        "`sim.duration` = {duration} s is not a whole number of samples of `sim.ts` = {ts} s (duration / ts = {ratio})"
    )]
    DurationNotWhole {
        /// The duration (s).
        duration: f64,
        /// The sample period (s).
        ts: f64,
        /// `duration / ts`.
        ratio: f64,
    },
    /// The reference leaves the region the kinematics allow (e.g. comes
    /// closer to the cylindrical robot's axis than `min_radius`).
    #[error(
        "`{field}`: the reference reaches radius {radius} m at t = {t} s, outside the robot's workspace [{min_radius}, {max_radius}] m"
    )]
    PathOutsideWorkspace {
        /// Dotted path (`trajectory`).
        field: String,
        /// First sampled time at which the reference is outside (s).
        t: f64,
        /// The radius of the reference point there (m).
        radius: f64,
        /// Smallest radius the kinematics allow (m).
        min_radius: f64,
        /// Largest radius the kinematics allow (m).
        max_radius: f64,
    },
    /// The reference cannot be evaluated (the kinematics refuse a point, or a
    /// value is not finite).
    #[error("`{field}`: the reference fails at t = {t} s: {reason}")]
    BadReference {
        /// Dotted path (`trajectory`).
        field: String,
        /// Time of the failure (s).
        t: f64,
        /// Why.
        reason: String,
    },
    /// The sampled-data loop would be unstable: `Ts K_i / M_min,i >= 2`.
    #[error(
        "`{field}` = {k} (joint {joint}) with `sim.ts` = {ts} s and M_min,{joint} = {m_min}: Ts K / M_min = {ratio} >= 2, the sampled loop is unstable; use sim.ts < {max_ts} s or K < {max_k} (or set sim.allow_unstable_sampling = true)"
    )]
    UnstableSampling {
        /// Dotted path of the gain (e.g. `controller.nn1.k[1]`).
        field: String,
        /// The joint the gain acts on.
        joint: usize,
        /// The gain `K_i`.
        k: f64,
        /// The sample period (s).
        ts: f64,
        /// Lower bound `M_min,i` of the joint's mass matrix diagonal entry
        /// over all configurations (kg or kg m^2).
        m_min: f64,
        /// `Ts K_i / M_min,i`.
        ratio: f64,
        /// Largest stable sample period for this gain, `2 M_min / K_i` (s).
        max_ts: f64,
        /// Largest stable gain for this sample period, `2 M_min / Ts`.
        max_k: f64,
    },
    /// A `--set key=value` override is malformed or does not fit the document.
    #[error("--set `{expr}`: {reason}")]
    BadSet {
        /// The override as given.
        expr: String,
        /// What is wrong.
        reason: String,
    },
    /// Another crate's constructor refused the value (a check this crate does
    /// not duplicate); carries that crate's message.
    #[error("`{field}` refused: {message}")]
    Rejected {
        /// Dotted path of the section being built.
        field: String,
        /// The other crate's error message.
        message: String,
    },
}

// ---------------------------------------------------------------------------
// Small value types
// ---------------------------------------------------------------------------

/// A per-joint (or per-axis) quantity: one number for every entry, or one
/// per entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerJoint {
    /// The same value for every joint.
    Scalar(f64),
    /// One value per joint, in the joint order of the robot or sub-controller.
    Each(Vec<f64>),
}

impl PerJoint {
    /// The values for `n` entries (a scalar is repeated).
    pub fn expand(&self, n: usize, field: &str) -> Result<Vec<f64>, ScenarioError> {
        match self {
            Self::Scalar(v) => Ok(vec![*v; n]),
            Self::Each(v) if v.len() == n => Ok(v.clone()),
            Self::Each(v) => Err(ScenarioError::WrongLength {
                field: field.to_string(),
                expected: n,
                found: v.len(),
            }),
        }
    }
    /// The dotted path of entry `i` (`field` for a scalar, `field[i]` for a vector).
    pub fn entry_path(&self, field: &str, i: usize) -> String {
        match self {
            Self::Scalar(_) => field.to_string(),
            Self::Each(_) => format!("{field}[{i}]"),
        }
    }
}

/// Learning rate `eta` of a weight law (paper eq. 21): a scalar (`eta I`) or
/// a diagonal with one entry per basis function.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum EtaSpec {
    /// `eta = value * I`.
    Scalar(f64),
    /// `eta = diag(values)`, one entry per basis function.
    Diagonal(Vec<f64>),
}

// ---------------------------------------------------------------------------
// Robot
// ---------------------------------------------------------------------------

/// The robot (`[robot]`, `kind = "cylindrical" | "two-link"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum RobotSpec {
    /// The paper's 3-link cylindrical R2P robot (eqs. 29-31), joints
    /// `[gamma, psi, z]`.
    Cylindrical(CylindricalSpec),
    /// The classic two-link planar arm, joints `[q1, q2]` (rad).
    TwoLink(TwoLinkSpec),
}

impl Default for RobotSpec {
    fn default() -> Self {
        Self::Cylindrical(CylindricalSpec::default())
    }
}

impl RobotSpec {
    /// Number of joints.
    pub fn dof(&self) -> usize {
        match self {
            Self::Cylindrical(_) => 3,
            Self::TwoLink(_) => 2,
        }
    }
    /// Dimension of the task-space point.
    pub fn task_dim(&self) -> usize {
        match self {
            Self::Cylindrical(_) => 3,
            Self::TwoLink(_) => 2,
        }
    }
}

/// Cylindrical robot parameters (paper Table 1; defaults are the table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CylindricalSpec {
    /// Upper-arm mass `m_R` (kg). Paper: 1.
    pub m_r: f64,
    /// Base mass `m_B` (kg). Paper: 2.
    pub m_b: f64,
    /// Upper-arm length `L` (m). Paper: 0.5.
    pub l: f64,
    /// Base radius `r_B` (m). Paper: 0.1.
    pub r_b: f64,
    /// Gravity `g` (m/s^2). Paper: 9.8.
    pub g: f64,
    /// Smallest reach `gamma` the kinematics accept (m); `None` = the robot
    /// model's default.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_radius: Option<f64>,
    /// Largest reach `gamma` the kinematics accept (m); `None` = the robot
    /// model's default.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reach_max: Option<f64>,
}

impl Default for CylindricalSpec {
    fn default() -> Self {
        Self {
            m_r: 1.0,
            m_b: 2.0,
            l: 0.5,
            r_b: 0.1,
            g: 9.8,
            min_radius: None,
            reach_max: None,
        }
    }
}

/// How a two-link arm's link masses are distributed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MassModelSpec {
    /// Point masses at the distal end of each link (the textbook arm).
    PointMass,
    /// Thin uniform rods (robot-model's default).
    #[default]
    UniformRod,
}

/// Which inverse-kinematics branch a two-link arm uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ElbowSpec {
    /// Elbow up (`q2 < 0`).
    Up,
    /// Elbow down (`q2 > 0`).
    #[default]
    Down,
}

/// Two-link planar arm parameters (defaults are robot-model's
/// `TwoLinkParams::default()`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TwoLinkSpec {
    /// Mass of link 1 (kg). Default 1.
    pub m1: f64,
    /// Mass of link 2 (kg). Default 1.
    pub m2: f64,
    /// Length of link 1 (m). Default 0.5.
    pub l1: f64,
    /// Length of link 2 (m). Default 0.5.
    pub l2: f64,
    /// Gravity (m/s^2), acting along `-y`. Default 9.8 like the paper.
    pub g: f64,
    /// Mass distribution. Default: uniform rods.
    pub mass_model: MassModelSpec,
    /// Inverse-kinematics branch. Default: elbow down.
    pub elbow: ElbowSpec,
    /// Inverse kinematics refuses points with `|sin q2|` below this (in
    /// `(0, 1)`); `None` = the robot model's default (1e-3).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_abs_sin_q2: Option<f64>,
}

impl Default for TwoLinkSpec {
    fn default() -> Self {
        Self {
            m1: 1.0,
            m2: 1.0,
            l1: 0.5,
            l2: 0.5,
            g: 9.8,
            mass_model: MassModelSpec::default(),
            elbow: ElbowSpec::default(),
            min_abs_sin_q2: None,
        }
    }
}

// ---------------------------------------------------------------------------
// Trajectory
// ---------------------------------------------------------------------------

/// Sine or cosine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WaveSpec {
    /// `sin`.
    #[default]
    Sin,
    /// `cos`.
    Cos,
}

/// One term `amplitude * wave(2 pi t / period + phase)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SinusoidTermSpec {
    /// Amplitude (m or rad).
    pub amplitude: f64,
    /// Period (s), > 0.
    pub period: f64,
    /// Phase (rad). Default 0.
    #[serde(default)]
    pub phase: f64,
    /// `sin` or `cos`. Default `sin`.
    #[serde(default)]
    pub wave: WaveSpec,
}

/// `offset + sum of terms`, one coordinate of a reference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SumOfSinusoidsSpec {
    /// Constant part (m or rad). Default 0.
    #[serde(default)]
    pub offset: f64,
    /// The sinusoidal terms. Default none.
    #[serde(default)]
    pub terms: Vec<SinusoidTermSpec>,
}

/// The reference (`[trajectory]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum TrajectorySpec {
    /// The paper's path, eqs. 32-34 (cylindrical robot only).
    Paper {},
    /// A task-space path, one sum of sinusoids per task axis, mapped to joint
    /// space by the analytic inverse kinematics with rates.
    Task {
        /// One entry per task axis (x, y[, z]).
        axes: Vec<SumOfSinusoidsSpec>,
    },
    /// A joint-space reference, one sum of sinusoids per joint.
    Joint {
        /// One entry per joint.
        joints: Vec<SumOfSinusoidsSpec>,
    },
    /// A minimum-jerk point-to-point move from `q0` to `q1` in joint space,
    /// starting at `t0` and lasting `duration`; at rest before and after.
    MinJerk {
        /// Start configuration.
        q0: Vec<f64>,
        /// End configuration.
        q1: Vec<f64>,
        /// Start time (s). Default 0.
        #[serde(default)]
        t0: f64,
        /// Duration of the move (s), > 0.
        duration: f64,
    },
}

impl Default for TrajectorySpec {
    fn default() -> Self {
        Self::Paper {}
    }
}

// ---------------------------------------------------------------------------
// Controller
// ---------------------------------------------------------------------------

/// The paper's controller family, as a one-word shortcut.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum VariantName {
    /// The paper's controller (PD + adaptive sliding gain + RBF network with
    /// e-modification).
    #[default]
    #[serde(rename = "nn")]
    Nn,
    /// The plain law (eq. 21): `delta = 0`.
    #[serde(rename = "nn-plain")]
    NnPlain,
    /// `u = -K e_f`, no adaptation.
    #[serde(rename = "pd")]
    Pd,
    /// `u = -K e_f - eps_hat sgn(e_f)` with eps_hat adapted by eq. 22.
    #[serde(rename = "pd-smc")]
    PdSmc,
}

impl VariantName {
    /// Every variant, in the order `sim list` shows them.
    pub const ALL: [VariantName; 4] = [Self::Nn, Self::NnPlain, Self::Pd, Self::PdSmc];
    /// The name in files and on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Nn => "nn",
            Self::NnPlain => "nn-plain",
            Self::Pd => "pd",
            Self::PdSmc => "pd-smc",
        }
    }
}

impl fmt::Display for VariantName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for VariantName {
    type Err = ScenarioError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|v| v.as_str() == s)
            .ok_or_else(|| ScenarioError::Inconsistent {
                field: "controller.variant".into(),
                reason: format!(
                    "unknown controller `{s}` (expected one of: nn, nn-plain, pd, pd-smc)"
                ),
            })
    }
}

/// The controller (`[controller]`): either the `variant` shortcut or
/// explicit named sub-controllers (`[controller.<name>]`), not both. With
/// neither, the paper's `nn`.
///
/// Sub-controllers are kept sorted by their first joint, so the order of
/// their summaries (and of the time-series columns) does not depend on the
/// order of the tables in the file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ControllerSpec {
    /// The shortcut, if given.
    pub variant: Option<VariantName>,
    /// Explicit sub-controllers `(name, spec)`, sorted by first joint.
    pub parts: Vec<(String, PartSpec)>,
}

impl ControllerSpec {
    /// The shortcut for `variant`.
    pub fn variant(variant: VariantName) -> Self {
        Self {
            variant: Some(variant),
            parts: Vec::new(),
        }
    }
    fn sort_parts(&mut self) {
        self.parts.sort_by_key(|(name, p)| {
            (
                p.joints.first().copied().unwrap_or(usize::MAX),
                name.clone(),
            )
        });
    }
}

impl Serialize for ControllerSpec {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer
            .serialize_map(Some(self.parts.len() + usize::from(self.variant.is_some())))?;
        if let Some(v) = &self.variant {
            map.serialize_entry("variant", v)?;
        }
        for (name, part) in &self.parts {
            map.serialize_entry(name, part)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for ControllerSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ControllerSpec;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a controller table: `variant = \"nn\"` or named sub-controller tables")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<ControllerSpec, A::Error> {
                let mut out = ControllerSpec::default();
                while let Some(key) = map.next_key::<String>()? {
                    if key == "variant" {
                        if out.variant.is_some() {
                            return Err(de::Error::duplicate_field("variant"));
                        }
                        out.variant = Some(map.next_value()?);
                    } else {
                        if !valid_part_name(&key) {
                            return Err(de::Error::custom(format!(
                                "invalid sub-controller name `{key}` (use letters, digits, `_` or `-`, starting with a letter)"
                            )));
                        }
                        if out.parts.iter().any(|(n, _)| *n == key) {
                            return Err(de::Error::custom(format!(
                                "duplicate sub-controller `{key}`"
                            )));
                        }
                        let part: PartSpec = map.next_value()?;
                        out.parts.push((key, part));
                    }
                }
                out.sort_parts();
                Ok(out)
            }
        }
        deserializer.deserialize_map(V)
    }
}

fn valid_part_name(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        && name.len() <= 64
}

/// One sub-controller (paper eqs. 13, 14) on a set of joints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartSpec {
    /// The joints it drives (0-based indices into the robot's joints).
    pub joints: Vec<usize>,
    /// `Lambda` of the filtered error `e_f = edot + Lambda e` (eq. 4), 1/s,
    /// one per joint of this part (or one for all). Paper: 10.
    #[serde(default = "default_lambda")]
    pub lambda: PerJoint,
    /// PD gain `K` (eq. 14), N s/m or N m s/rad, > 0. Paper: 100.
    #[serde(default = "default_k")]
    pub k: PerJoint,
    /// The adaptive sliding term `eps_hat sgn(e_f)` with eq. 22; absent = none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sliding: Option<SlidingSpec>,
    /// The RBF network `R_hat = Theta_hat^T Y(x)` (eq. 19); absent = none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub network: Option<NetworkSpecToml>,
}

fn default_lambda() -> PerJoint {
    PerJoint::Scalar(10.0)
}
fn default_k() -> PerJoint {
    PerJoint::Scalar(100.0)
}

/// How `sgn(e_f)` is evaluated in the sliding term.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SwitchSpec {
    /// `sgn(e_f)` (the paper; `sgn(0) = 0`).
    #[default]
    Sign,
    /// `sat(e_f / phi)`, a boundary layer of width `phi`.
    Sat,
    /// `tanh(e_f / phi)`.
    Tanh,
}

/// The adaptive sliding gain (eq. 22):
/// `eps_hat' = eta_eps (|e_f|_1 + sigma (eps_0 - eps_hat))`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SlidingSpec {
    /// Adaptation rate `eta_eps` (> 0). Paper: 0.5.
    pub eta_eps: f64,
    /// Leakage `sigma` (>= 0). Paper: 0.01.
    pub sigma: f64,
    /// Leakage target `eps_0` (>= 0), N or N m. Paper: 0.05.
    pub eps_0: f64,
    /// Initial `eps_hat(0)` (>= 0). Paper: 0.
    pub eps_init: f64,
    /// Switching function. Paper: `sign`.
    pub switch: SwitchSpec,
    /// Boundary-layer width `phi` (> 0) for `sat` / `tanh`; unused by `sign`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phi: Option<f64>,
}

impl Default for SlidingSpec {
    fn default() -> Self {
        Self {
            eta_eps: 0.5,
            sigma: 0.01,
            eps_0: 0.05,
            eps_init: 0.0,
            switch: SwitchSpec::Sign,
            phi: None,
        }
    }
}

/// Which signals feed the network.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NetworkInputSpec {
    /// The paper's eq. 11 on this part's joints: `[q_d, qd_d, qdd_d, sgn(qd)]`
    /// (4 inputs per joint, in this order).
    #[default]
    Paper,
}

/// The network of a sub-controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NetworkSpecToml {
    /// Network input. Paper: eq. 11.
    pub input: NetworkInputSpec,
    /// The basis `Y(x)`.
    pub basis: BasisSpec,
    /// The weight law `d(Theta_hat)/dt`.
    pub law: LawSpec,
    /// Every initial weight `Theta_hat(0)_ij`. Paper: 0.
    pub theta_init: f64,
}

impl Default for NetworkSpecToml {
    fn default() -> Self {
        Self {
            input: NetworkInputSpec::Paper,
            basis: BasisSpec::default(),
            law: LawSpec::default(),
            theta_init: 0.0,
        }
    }
}

/// The Gaussian basis (`kind = "separable" | "joint"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum BasisSpec {
    /// Per-input Gaussians stacked input-major (the paper's reading).
    Separable(SeparableSpec),
    /// Nodes with centre vectors `y_j = exp(-|x - c_j|^2 / (2 s_j^2))`.
    Joint(JointSpec),
}

impl Default for BasisSpec {
    fn default() -> Self {
        Self::Separable(SeparableSpec::default())
    }
}

/// Separable basis: either a uniform grid (`lo`, `hi`, `n_per_input`, `s`,
/// the same for every input; absent values are the paper's -5, 5, 11, 3) or
/// explicit `means` (one row per input, or one row for all) with `widths` of
/// the same shape or a common `s` (default 3).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeparableSpec {
    /// Grid: first mean. Paper: -5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lo: Option<f64>,
    /// Grid: last mean. Paper: 5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hi: Option<f64>,
    /// Grid: Gaussians per input. Paper: 11.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub n_per_input: Option<usize>,
    /// Common standard deviation `s` (> 0). Paper: 3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub s: Option<f64>,
    /// Explicit means, one row per input (or one row shared by all inputs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub means: Option<Vec<Vec<f64>>>,
    /// Explicit standard deviations, same shape as `means`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub widths: Option<Vec<Vec<f64>>>,
}

/// Joint basis: either a tensor grid of nodes (`lo`, `hi`, `n_per_input`,
/// `s`; `n_per_input^n_inputs` nodes; absent values are -5, 5, 3, 3) or
/// explicit `centers` (one vector of length `n_inputs` per node) with
/// `widths` (one per node) or a common `s` (default 3).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Grid: first coordinate of the nodes. Default -5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lo: Option<f64>,
    /// Grid: last coordinate of the nodes. Default 5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hi: Option<f64>,
    /// Grid: nodes per input. Default 3 (a grid grows as `n^n_inputs`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub n_per_input: Option<usize>,
    /// Common standard deviation `s` (> 0). Default 3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub s: Option<f64>,
    /// Explicit node centres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centers: Option<Vec<Vec<f64>>>,
    /// Explicit standard deviations, one per node.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub widths: Option<Vec<f64>>,
}

/// The weight-adaptation law: the gradient law with the leakage that
/// `kind` names (`"gradient"`: none, eq. 21; `"e-mod"`: `delta |e_f|`,
/// eq. 28; `"sigma-mod"`: `sigma`), optionally wrapped in a dead zone and a
/// projection (the projection is outermost).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LawSpec {
    /// The leakage.
    pub kind: LawKind,
    /// Learning rate `eta`. Paper: 0.109.
    #[serde(default = "default_eta")]
    pub eta: EtaSpec,
    /// e-modification's `delta` (>= 0; default 0.01, the paper's); only with
    /// `kind = "e-mod"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delta: Option<f64>,
    /// sigma-modification's `sigma` (>= 0; default 0.01); only with
    /// `kind = "sigma-mod"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma: Option<f64>,
    /// Frobenius-ball bound of a projection wrapper (> 0); absent = none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub projection: Option<f64>,
    /// Dead-zone width `d0` on `|e_f|` (>= 0); absent = none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dead_zone: Option<f64>,
}

/// The leakage of a [`LawSpec`] (`kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LawKind {
    /// eq. 21: `Theta' = eta Y e_f^T`.
    Gradient,
    /// eq. 28: `Theta' = eta Y e_f^T - delta |e_f| eta Theta`.
    EMod,
    /// sigma-modification: `Theta' = eta Y e_f^T - sigma eta Theta`.
    SigmaMod,
}

impl LawSpec {
    /// The default of `delta` (e-modification) and of `sigma`
    /// (sigma-modification).
    pub const DEFAULT_LEAKAGE: f64 = 0.01;

    /// A law of `kind` with learning rate `eta` and the default leakage, no
    /// wrappers.
    pub fn new(kind: LawKind, eta: f64) -> Self {
        let leak = Some(Self::DEFAULT_LEAKAGE);
        LawSpec {
            kind,
            eta: EtaSpec::Scalar(eta),
            delta: leak.filter(|_| kind == LawKind::EMod),
            sigma: leak.filter(|_| kind == LawKind::SigmaMod),
            projection: None,
            dead_zone: None,
        }
    }
}

fn default_eta() -> EtaSpec {
    EtaSpec::Scalar(0.109)
}

impl Default for LawSpec {
    fn default() -> Self {
        Self::new(LawKind::EMod, 0.109)
    }
}

// ---------------------------------------------------------------------------
// Plant effects, noise, discretization
// ---------------------------------------------------------------------------

/// Plant effects beyond the rigid-body model (`[plant]`); all absent in the
/// paper.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantSpec {
    /// Actuator limits `|u_i| <= torque_limit_i` (N or N m, > 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub torque_limit: Option<PerJoint>,
    /// Joint friction `F(q, qd)`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<FrictionSpec>,
    /// A change of the robot's parameters during the run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub payload: Option<PayloadSpec>,
    /// External disturbances `d(t)` (summed), `[[plant.disturbance]]`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub disturbance: Vec<DisturbanceSpec>,
}

/// Viscous plus Coulomb friction `F = viscous qd + coulomb sgn(qd)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    /// Viscous coefficients (N s/m or N m s/rad, >= 0). Default 0.
    #[serde(default = "zero_per_joint")]
    pub viscous: PerJoint,
    /// Coulomb levels (N or N m, >= 0). Default 0.
    #[serde(default = "zero_per_joint")]
    pub coulomb: PerJoint,
}

fn zero_per_joint() -> PerJoint {
    PerJoint::Scalar(0.0)
}

/// From time `t` the plant uses other parameters: either the cylindrical
/// robot's `m_r` changed (the payload) or a full parameter set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadSpec {
    /// Time of the change (s, >= 0).
    pub t: f64,
    /// New upper-arm mass `m_R` (kg) of the cylindrical robot, other
    /// parameters unchanged.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub m_r: Option<f64>,
    /// A full new robot (same kind as `[robot]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<RobotSpec>,
}

/// One external disturbance `d(t)`, per joint (`kind = "sinusoid" |
/// "constant" | "step"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum DisturbanceSpec {
    /// `amplitude_i sin(2 pi frequency_hz_i t + phase_i)`.
    Sinusoid {
        /// Amplitudes (N or N m).
        amplitude: PerJoint,
        /// Frequencies (Hz, >= 0).
        frequency_hz: PerJoint,
        /// Phases (rad). Default 0.
        #[serde(default = "zero_per_joint")]
        phase: PerJoint,
    },
    /// A constant `value_i`.
    Constant {
        /// The values (N or N m).
        value: PerJoint,
    },
    /// `value_i` for `t >= t_on`, zero before.
    Step {
        /// Switch-on time (s, >= 0).
        t_on: f64,
        /// The values (N or N m).
        value: PerJoint,
    },
}

/// Additive Gaussian measurement noise on `q` and `qd` (`[noise]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    /// Standard deviations on `q` (m or rad, >= 0). Default 0.
    #[serde(default = "zero_per_joint")]
    pub q_std: PerJoint,
    /// Standard deviations on `qd` (m/s or rad/s, >= 0). Default 0.
    #[serde(default = "zero_per_joint")]
    pub qd_std: PerJoint,
    /// Seed of the deterministic generator. Default 1.
    #[serde(default = "default_seed")]
    pub seed: u64,
}

fn default_seed() -> u64 {
    1
}

/// Which loop steps the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunnerSpec {
    /// Sampled-data controller, zero-order hold (the paper scenario).
    #[default]
    Sampled,
    /// Adaptive state integrated with the plant (the paper's analysis).
    Continuous,
}

/// Time discretization and run control (`[sim]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimSpec {
    /// Controller sample period `Ts` (s). Paper: 1e-4 (10 kHz; at 1 kHz the
    /// swing loop is unstable).
    pub ts: f64,
    /// Plant integrator steps per sample. Paper: 1.
    pub substeps: usize,
    /// Run length (s), a whole number of samples. Paper: 60.
    pub duration: f64,
    /// Time-series row every this many samples (plus the last). Paper: 100
    /// (10 ms).
    pub log_every: u64,
    /// Length of the final window for "last window" metrics (s). Paper: 10.
    /// A window longer than the run covers the whole run.
    pub window: f64,
    /// Sampled-data or continuous-time loop. Paper: sampled.
    pub runner: RunnerSpec,
    /// Plant integrator. Paper: rk4.
    pub integrator: IntegratorKind,
    /// `|q|`, `|qd|` or `|u|` above this stops the run as diverged. Default
    /// 1e6 (far above any sane state of a lab robot).
    pub divergence_limit: f64,
    /// Run even if `Ts K_i / M_min >= 2` (the sampled loop is then expected
    /// to diverge). Default false.
    pub allow_unstable_sampling: bool,
}

impl Default for SimSpec {
    fn default() -> Self {
        Self {
            ts: 1e-4,
            substeps: 1,
            duration: 60.0,
            log_every: 100,
            window: 10.0,
            runner: RunnerSpec::Sampled,
            integrator: IntegratorKind::Rk4,
            divergence_limit: 1e6,
            allow_unstable_sampling: false,
        }
    }
}

// ---------------------------------------------------------------------------
// The scenario
// ---------------------------------------------------------------------------

/// A whole run, as written in a scenario file. `Default` is the paper
/// scenario (`docs/paper-scenario.md`) except for the name.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name (output folder `out/<name>`); absent = taken from the file name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// One line saying what the scenario shows.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Initial joint positions; absent = the paper's `[0.3, 0.7, 0.1]` for the
    /// cylindrical robot, the reference's start `q_d(0)` otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q0: Option<Vec<f64>>,
    /// Initial joint velocities; absent = at rest.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub qd0: Option<Vec<f64>>,
    /// The robot.
    #[serde(default)]
    pub robot: RobotSpec,
    /// The reference.
    #[serde(default)]
    pub trajectory: TrajectorySpec,
    /// The controller.
    #[serde(default)]
    pub controller: ControllerSpec,
    /// Plant effects.
    #[serde(default)]
    pub plant: PlantSpec,
    /// Measurement noise; absent = none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<NoiseSpec>,
    /// Time discretization and run control.
    #[serde(default)]
    pub sim: SimSpec,
}

impl Scenario {
    /// The paper scenario (`docs/paper-scenario.md`), named `paper`.
    pub fn paper() -> Self {
        Self {
            name: Some("paper".into()),
            description: "The paper's run: cylindrical robot, circle path (eqs. 32-34), NN controller with e-modification, Ts = 0.1 ms, 60 s".into(),
            ..Self::default()
        }
    }

    /// Parse a scenario document (syntax, types and unknown keys checked;
    /// values are checked by [`build`](Self::build)).
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        toml::from_str(text).map_err(|e| ScenarioError::Parse {
            message: e.to_string().trim_end().to_string(),
        })
    }

    /// Read and parse a scenario file; a missing `name` is taken from the
    /// file stem.
    pub fn from_file(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Read {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        let mut s = Self::from_toml_str(&text)?;
        if s.name.is_none() {
            s.name = path.file_stem().map(|n| n.to_string_lossy().into_owned());
        }
        Ok(s)
    }

    /// The TOML text of this scenario; [`from_toml_str`](Self::from_toml_str)
    /// parses it back to an equal scenario.
    pub fn to_toml_string(&self) -> Result<String, ScenarioError> {
        toml::to_string(self).map_err(|e| ScenarioError::Inconsistent {
            field: "scenario".into(),
            reason: format!("cannot be written as TOML: {e}"),
        })
    }

    /// The name used for the output folder (`scenario` when unnamed).
    pub fn display_name(&self) -> &str {
        self.name.as_deref().unwrap_or("scenario")
    }

    /// Replace the controller by a paper variant (the CLI's `--controller`).
    pub fn with_controller(mut self, variant: VariantName) -> Self {
        self.controller = ControllerSpec::variant(variant);
        self
    }

    /// Replace the run length (the CLI's `--duration`).
    pub fn with_duration(mut self, duration: f64) -> Self {
        self.sim.duration = duration;
        self
    }

    /// Apply `key=value` overrides (the CLI's `--set`): `key` is a dotted
    /// path into the resolved scenario document (`sim.ts`,
    /// `controller.nn1.k[0]`, `plant.friction.viscous`), `value` a TOML
    /// literal (`1e-4`, `[1, 2]`, `true`, `"rk4"`), or else taken as a string.
    /// The scenario is [resolved](Self::resolved) first, so every default is
    /// an existing key.
    pub fn with_sets<S: AsRef<str>>(&self, sets: &[S]) -> Result<Self, ScenarioError> {
        if sets.is_empty() {
            return Ok(self.clone());
        }
        let resolved = self.resolved()?;
        let mut doc: toml::Table =
            toml::Table::try_from(&resolved).map_err(|e| ScenarioError::Inconsistent {
                field: "scenario".into(),
                reason: format!("cannot be written as TOML: {e}"),
            })?;
        for expr in sets {
            set::apply(&mut doc, expr.as_ref())?;
        }
        let text = toml::to_string(&doc).map_err(|e| ScenarioError::BadSet {
            expr: sets
                .iter()
                .map(|s| s.as_ref())
                .collect::<Vec<_>>()
                .join(" "),
            reason: format!("the result cannot be written as TOML: {e}"),
        })?;
        Self::from_toml_str(&text)
    }

    /// This scenario with every default explicit: the controller shortcut
    /// expanded into named sub-controllers (per-joint gains as vectors), `q0`
    /// and `qd0` filled in, the robot's optional limits filled from the
    /// robot model. Running the resolved scenario is bit-identical to running
    /// this one.
    pub fn resolved(&self) -> Result<Self, ScenarioError> {
        build::resolve(self)
    }

    /// Validate everything and build the objects the runner steps (see the
    /// module docs for the checks). Never panics.
    pub fn build(&self) -> Result<Built, ScenarioError> {
        build::build(self)
    }

    /// [`build`](Self::build), discarding the result.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.build().map(|_| ())
    }
}
