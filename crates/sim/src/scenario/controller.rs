//! `[controller]`: the paper variant shortcut or explicit sub-controllers
//! (gains, sliding law, network: input, basis, learning law).

use std::fmt;

use super::{EtaSpec, PerJoint, ScenarioError};
use serde::de::{self, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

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
    /// `u = -K e_f + G(q)`: PD with the model's gravity
    /// ([`PdGravitySpec`], the paper's gains).
    #[serde(rename = "pd-g")]
    PdGravity,
    /// Computed torque with the exact model ([`ComputedTorqueSpec`]).
    #[serde(rename = "ct")]
    ComputedTorque,
    /// Computed torque whose model has every mass and inertia 20 % high.
    #[serde(rename = "ct-mass20")]
    ComputedTorqueMass20,
}

impl VariantName {
    /// Every variant: the paper's family, then the model-based baselines.
    pub const ALL: [VariantName; 7] = [
        Self::Nn,
        Self::NnPlain,
        Self::Pd,
        Self::PdSmc,
        Self::PdGravity,
        Self::ComputedTorque,
        Self::ComputedTorqueMass20,
    ];
    /// The names of [`ALL`](Self::ALL), in order.
    pub const NAMES: [&'static str; 7] =
        ["nn", "nn-plain", "pd", "pd-smc", "pd-g", "ct", "ct-mass20"];
    /// The name in files and on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Nn => "nn",
            Self::NnPlain => "nn-plain",
            Self::Pd => "pd",
            Self::PdSmc => "pd-smc",
            Self::PdGravity => "pd-g",
            Self::ComputedTorque => "ct",
            Self::ComputedTorqueMass20 => "ct-mass20",
        }
    }
    /// Whether the controller uses a model of the robot (it is then built
    /// from `[robot]`, not learned).
    pub fn is_model_based(self) -> bool {
        matches!(
            self,
            Self::PdGravity | Self::ComputedTorque | Self::ComputedTorqueMass20
        )
    }
    /// One line on what the controller is.
    pub fn description(self) -> &'static str {
        match self {
            Self::Nn => {
                "PD + adaptive sliding gain + RBF network with e-modification (the paper's)"
            }
            Self::NnPlain => "the same with the plain gradient law (no e-modification)",
            Self::Pd => "PD on the filtered error, u = -K e_f",
            Self::PdSmc => "PD + the adaptive sliding gain, no network",
            Self::PdGravity => "PD + the model's gravity, u = -K e_f + G(q)",
            Self::ComputedTorque => "computed torque with the exact model",
            Self::ComputedTorqueMass20 => {
                "computed torque with every mass and inertia of its model 20 % high"
            }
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
                    "unknown controller `{s}` (expected one of: {})",
                    Self::NAMES.join(", ")
                ),
            })
    }
}

/// The controller (`[controller]`): one of the `variant` shortcut,
/// explicit named sub-controllers (`[controller.<name>]`), or one
/// model-based baseline (`[controller.computed-torque]` or
/// `[controller.pd-gravity]`, reserved names). With none, the paper's `nn`.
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
    /// A model-based baseline, if given.
    pub model_based: Option<ModelBasedSpec>,
}

/// The reserved table name of computed torque.
pub const COMPUTED_TORQUE_KEY: &str = "computed-torque";
/// The reserved table name of PD with gravity compensation.
pub const PD_GRAVITY_KEY: &str = "pd-gravity";

impl ControllerSpec {
    /// The shortcut for `variant`.
    pub fn variant(variant: VariantName) -> Self {
        Self {
            variant: Some(variant),
            ..Self::default()
        }
    }
    pub(crate) fn sort_parts(&mut self) {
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
        let mut map = serializer.serialize_map(Some(
            self.parts.len()
                + usize::from(self.variant.is_some())
                + usize::from(self.model_based.is_some()),
        ))?;
        if let Some(v) = &self.variant {
            map.serialize_entry("variant", v)?;
        }
        match &self.model_based {
            Some(ModelBasedSpec::ComputedTorque(c)) => {
                map.serialize_entry(COMPUTED_TORQUE_KEY, c)?
            }
            Some(ModelBasedSpec::PdGravity(c)) => map.serialize_entry(PD_GRAVITY_KEY, c)?,
            None => {}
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
                    } else if key == COMPUTED_TORQUE_KEY || key == PD_GRAVITY_KEY {
                        if out.model_based.is_some() {
                            return Err(de::Error::custom(format!(
                                "`{key}`: give one model-based controller"
                            )));
                        }
                        out.model_based = Some(if key == COMPUTED_TORQUE_KEY {
                            ModelBasedSpec::ComputedTorque(map.next_value()?)
                        } else {
                            ModelBasedSpec::PdGravity(map.next_value()?)
                        });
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

/// A model-based baseline: it drives every joint from a model of the
/// robot of `[robot]` (the plant's effects and `plant.mass_scale` unknown
/// to it), with its own declared mass error `mass_scale`.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelBasedSpec {
    /// `[controller.computed-torque]`.
    ComputedTorque(ComputedTorqueSpec),
    /// `[controller.pd-gravity]`.
    PdGravity(PdGravitySpec),
}

/// Computed torque `u = M v + h + G` with `v = qdd_d - kv edot - kp e`,
/// from the model of `[robot]` with every mass and inertia times
/// `mass_scale`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComputedTorqueSpec {
    /// Position gains `kp` (1/s^2, > 0). Default 1000: with `kv = 110`,
    /// the error poles -10 and -100 of the paper's PD loop on its 1 kg
    /// joint (`Lambda = 10`, `K / m = 100`).
    #[serde(default = "default_kp")]
    pub kp: PerJoint,
    /// Velocity gains `kv` (1/s, > 0). Default 110.
    #[serde(default = "default_kv")]
    pub kv: PerJoint,
    /// The model's masses and inertias relative to `[robot]` (> 0).
    /// Default 1 (the exact model).
    #[serde(default = "one")]
    pub mass_scale: f64,
}

/// PD with gravity compensation `u = -k e_f + G(q)`, `e_f = edot + lambda
/// e`, with the gravity of the model of `[robot]` with every mass times
/// `mass_scale`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PdGravitySpec {
    /// `Lambda` (1/s, > 0). Paper: 10.
    #[serde(default = "default_lambda")]
    pub lambda: PerJoint,
    /// `K` (N s/m or N m s/rad, > 0). Paper: 100.
    #[serde(default = "default_k")]
    pub k: PerJoint,
    /// The model's masses relative to `[robot]` (> 0). Default 1.
    #[serde(default = "one")]
    pub mass_scale: f64,
}

impl ComputedTorqueSpec {
    /// `(kp, kv)` with the error poles `-Lambda` and `-K / m` of the
    /// paper's loop on its 1 kg joint: `(10 * 100, 10 + 100)`.
    pub fn paper_poles() -> (f64, f64) {
        let (lambda, rate) = (10.0, 100.0);
        (lambda * rate, lambda + rate)
    }
}

fn default_kp() -> PerJoint {
    PerJoint::Scalar(ComputedTorqueSpec::paper_poles().0)
}
fn default_kv() -> PerJoint {
    PerJoint::Scalar(ComputedTorqueSpec::paper_poles().1)
}
fn one() -> f64 {
    1.0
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
