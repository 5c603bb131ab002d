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
