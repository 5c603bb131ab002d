//! The paper's controller and its baselines, with the paper's gains.
//!
//! Two decentralized sub-controllers on the cylindrical robot
//! `q = [gamma, psi, z]` (paper Section IV):
//!
//! | part | joints | network input x (eq. 11) | basis | Theta_hat |
//! |---|---|---|---|---|
//! | NN1 | `[0, 1]` (gamma, psi) | `gamma_d, psi_d, gammad_d, psid_d, gammadd_d, psidd_d, sgn(gammad), sgn(psid)` | 8 x 11 = 88 | 88 x 2 |
//! | NN2 | `[2]` (z) | `z_d, zd_d, zdd_d, sgn(zd)` | 4 x 11 = 44 | 44 x 1 |
//!
//! Both with the gains of [`PaperGains::PAPER`]. The flat state of
//! [`controller`] is `[Theta_hat_1 (176, column-major), eps_hat_1,
//! Theta_hat_2 (44), eps_hat_2]` for the network variants (see
//! [`NnAdaptive`] and [`Decentralized`]).

use std::fmt;
use std::str::FromStr;

use rbf_net::{AnyBasis, AnyLaw, Basis, GradientLaw, LearningLaw, LearningRate, SeparableGaussian};

use crate::decentralized::Decentralized;
use crate::error::CtrlError;
use crate::input::NetworkInput;
use crate::nn::{NetworkSpec, NnAdaptive};
use crate::sliding::{SlidingGainLaw, SwitchFn};

/// Number of joints of the cylindrical robot (gamma, psi, z).
pub const DOF: usize = 3;
/// Joints of NN1: reach `gamma` and swing `psi`.
pub const NN1_JOINTS: [usize; 2] = [0, 1];
/// Joints of NN2: stroke `z`.
pub const NN2_JOINTS: [usize; 1] = [2];
/// Gaussians per network input ("eleven radial basis functions per input").
pub const CENTRES_PER_INPUT: usize = 11;
/// Means of the Gaussians of every input: `c_j = -5 + j`, `j = 0..10`.
/// The paper's table of means is missing from its text; this is the
/// project's reconstruction (`docs/theory/controller.md`).
pub const CENTRES: [f64; CENTRES_PER_INPUT] =
    [-5.0, -4.0, -3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
/// Standard deviation `s` of every Gaussian ("set for all inputs equal to 3").
pub const WIDTH: f64 = 3.0;

/// The design parameters of one sub-controller (the paper uses the same for
/// both). Scalar gains stand for `gain * I`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperGains {
    /// `Lambda = lambda I` (eq. 4), 1/s. Paper: 10, which puts the error
    /// pole of `e_f = 0` at -10 rad/s.
    pub lambda: f64,
    /// `K = k I` (eq. 14), N s/m (reach, stroke) or N m s/rad (swing).
    /// Paper: 100. Note `Ts k / I_min < 2` is needed in sampled data
    /// (docs/theory/sampled-data.md).
    pub k: f64,
    /// Learning rate `eta = eta I` (eqs. 21, 28). Paper: 0.109.
    pub eta: f64,
    /// Sliding-gain adaptation rate `eta_eps` (eq. 22). Paper: 0.5.
    pub eta_eps: f64,
    /// Sliding-gain leakage `sigma` (eq. 22). Paper: 0.01.
    pub sigma: f64,
    /// Sliding-gain leakage target `eps_0` (eq. 22), N or N m. Paper: 0.05.
    pub eps_0: f64,
    /// e-modification coefficient `delta` (eq. 28). Paper: 0.01; the
    /// `nn-plain` variant ignores it (eq. 21).
    pub delta: f64,
    /// Every initial weight `Theta_hat(0)`. Paper: 0.
    pub theta_init: f64,
    /// Initial sliding gain `eps_hat(0)`. Paper: 0.
    pub eps_init: f64,
}

impl PaperGains {
    /// The paper's values (Section IV).
    pub const PAPER: PaperGains = PaperGains {
        lambda: 10.0,
        k: 100.0,
        eta: 0.109,
        eta_eps: 0.5,
        sigma: 0.01,
        eps_0: 0.05,
        delta: 0.01,
        theta_init: 0.0,
        eps_init: 0.0,
    };
}

impl Default for PaperGains {
    fn default() -> Self {
        Self::PAPER
    }
}

/// Which controller of the paper scenario: the paper's, or one of its
/// baselines.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum PaperVariant {
    /// `"nn"`: the paper's controller, e-modification law (eq. 28) + PD + adaptive sliding term.
    #[default]
    Nn,
    /// `"nn-plain"`: as `Nn` with the plain gradient law (eq. 21, `delta = 0`).
    NnPlain,
    /// `"pd"`: `u = -K e_f`, no adaptation.
    Pd,
    /// `"pd-smc"`: `u = -K e_f - eps_hat sgn(e_f)`, eps_hat by eq. 22; no network.
    PdSmc,
}

impl PaperVariant {
    /// All variants, in the order of their names.
    pub const ALL: [PaperVariant; 4] = [
        PaperVariant::Nn,
        PaperVariant::NnPlain,
        PaperVariant::Pd,
        PaperVariant::PdSmc,
    ];

    /// The variant's name: `"nn"`, `"nn-plain"`, `"pd"` or `"pd-smc"`.
    pub fn name(&self) -> &'static str {
        match self {
            PaperVariant::Nn => "nn",
            PaperVariant::NnPlain => "nn-plain",
            PaperVariant::Pd => "pd",
            PaperVariant::PdSmc => "pd-smc",
        }
    }
    /// Whether the variant has networks.
    pub fn has_network(&self) -> bool {
        matches!(self, PaperVariant::Nn | PaperVariant::NnPlain)
    }
    /// Whether the variant has the adaptive sliding term.
    pub fn has_sliding(&self) -> bool {
        !matches!(self, PaperVariant::Pd)
    }
}

impl fmt::Display for PaperVariant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for PaperVariant {
    type Err = CtrlError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        PaperVariant::ALL
            .into_iter()
            .find(|v| v.name() == s)
            .ok_or_else(|| CtrlError::UnknownName {
                field: "variant",
                value: s.to_owned(),
                expected: "nn, nn-plain, pd, pd-smc",
            })
    }
}

/// The paper's per-input Gaussian basis for `n_inputs` inputs
/// (`11 n_inputs` functions, means [`CENTRES`], width [`WIDTH`]); the same
/// as `SeparableGaussian::paper(n_inputs)`, but `n_inputs == 0` is an error
/// instead of a panic.
pub fn basis(n_inputs: usize) -> Result<SeparableGaussian, CtrlError> {
    Ok(SeparableGaussian::uniform_grid(
        n_inputs,
        CENTRES[0],
        CENTRES[CENTRES_PER_INPUT - 1],
        CENTRES_PER_INPUT,
        WIDTH,
    )?)
}

/// The sliding gain law of `gains` (eq. 22, `sgn` switch, `eps_hat(0) = eps_init`).
pub fn sliding_law(gains: &PaperGains) -> Result<SlidingGainLaw, CtrlError> {
    SlidingGainLaw::new(gains.eta_eps, gains.sigma, gains.eps_0, SwitchFn::Sign)?
        .with_eps_init(gains.eps_init)
}

/// One sub-controller on `joints` of the 3-joint robot with the gains of
/// `gains` (Lambda, K, the sliding law if `sliding`) and the given network
/// (any basis and law; its `theta_init` is taken as given). The building
/// block of [`controller_with`], exposed so that tests and experiments can
/// swap the law or the basis.
pub fn part<B: Basis, L: LearningLaw>(
    joints: &[usize],
    gains: &PaperGains,
    sliding: bool,
    network: Option<NetworkSpec<B, L>>,
) -> Result<NnAdaptive<B, L>, CtrlError> {
    part_on(DOF, joints, gains, sliding, network)
}

/// [`part`] on a robot of `dof` joints.
fn part_on<B: Basis, L: LearningLaw>(
    dof: usize,
    joints: &[usize],
    gains: &PaperGains,
    sliding: bool,
    network: Option<NetworkSpec<B, L>>,
) -> Result<NnAdaptive<B, L>, CtrlError> {
    let m = joints.len();
    let sliding = if sliding {
        Some(sliding_law(gains)?)
    } else {
        None
    };
    NnAdaptive::new(
        dof,
        joints.to_vec(),
        vec![gains.lambda; m],
        vec![gains.k; m],
        sliding,
        network,
    )
}

fn any_part(
    joints: &[usize],
    variant: PaperVariant,
    gains: &PaperGains,
) -> Result<NnAdaptive<AnyBasis, AnyLaw>, CtrlError> {
    let network = if variant.has_network() {
        let rate = LearningRate::Scalar(gains.eta);
        let law = AnyLaw::Gradient(match variant {
            PaperVariant::NnPlain => GradientLaw::plain(rate)?,
            _ => GradientLaw::e_modification(rate, gains.delta)?,
        });
        Some(NetworkSpec {
            basis: AnyBasis::Separable(basis(NetworkInput::Paper.n_inputs(joints.len()))?),
            law,
            input: NetworkInput::Paper,
            theta_init: gains.theta_init,
        })
    } else {
        None
    };
    part(joints, gains, variant.has_sliding(), network)
}

/// The paper's decentralized controller (NN1 on gamma, psi; NN2 on z) in
/// the given variant, with the paper's gains. Run-time dispatch over the
/// basis and law by `match` ([`AnyBasis`], [`AnyLaw`]), so one type serves
/// every variant.
pub fn controller(
    variant: PaperVariant,
) -> Result<Decentralized<NnAdaptive<AnyBasis, AnyLaw>>, CtrlError> {
    controller_with(variant, &PaperGains::PAPER)
}

/// As [`controller`], with other gains (both parts get the same).
pub fn controller_with(
    variant: PaperVariant,
    gains: &PaperGains,
) -> Result<Decentralized<NnAdaptive<AnyBasis, AnyLaw>>, CtrlError> {
    let nn1 = any_part(&NN1_JOINTS, variant, gains)?;
    let nn2 = any_part(&NN2_JOINTS, variant, gains)?;
    Decentralized::new(DOF, vec![nn1, nn2])
}

/// The paper's controller design on another robot: `dof` joints driven by
/// one sub-controller per group of `groups` (every joint in exactly one
/// group), each with `gains`, the adaptive sliding term, the paper's basis
/// ([`basis`]: 11 Gaussians per input on `[-5, 5]`, `s = 3`) and the
/// e-modification law. Statically typed.
///
/// ```
/// use adaptive_ctrl::Controller;
/// use adaptive_ctrl::paper::{PaperGains, nn_for};
///
/// // A 2-joint robot under one sub-controller: 8 network inputs
/// // (q_d, qd_d, qdd_d, sgn qd of each joint), 88 Gaussians, 2 outputs,
/// // plus the sliding gain eps_hat.
/// let c = nn_for(2, &[&[0, 1]], &PaperGains::PAPER)?;
/// assert_eq!((c.dof(), c.state_len()), (2, 88 * 2 + 1));
/// # Ok::<(), adaptive_ctrl::CtrlError>(())
/// ```
pub fn nn_for(
    dof: usize,
    groups: &[&[usize]],
    gains: &PaperGains,
) -> Result<Decentralized<NnAdaptive<SeparableGaussian, GradientLaw>>, CtrlError> {
    let parts = groups
        .iter()
        .map(|joints| {
            let network = NetworkSpec {
                basis: basis(NetworkInput::Paper.n_inputs(joints.len()))?,
                law: GradientLaw::e_modification(LearningRate::Scalar(gains.eta), gains.delta)?,
                input: NetworkInput::Paper,
                theta_init: gains.theta_init,
            };
            part_on(dof, joints, gains, true, Some(network))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Decentralized::new(dof, parts)
}

/// The paper's `nn` controller, statically typed (no run-time dispatch
/// anywhere in the step), for benchmarking the monomorphic path. Same
/// numbers as `controller(PaperVariant::Nn)`.
pub fn controller_static()
-> Result<Decentralized<NnAdaptive<SeparableGaussian, GradientLaw>>, CtrlError> {
    nn_for(DOF, &[&NN1_JOINTS, &NN2_JOINTS], &PaperGains::PAPER)
}
