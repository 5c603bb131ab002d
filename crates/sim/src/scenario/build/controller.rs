//! The sub-controllers of a scenario: the paper variants and explicit parts.

use super::gains;
use super::network::{make_basis, make_law};
use super::*;

/// The paper's joint groups for a robot (NN1 on gamma, psi; NN2 on z), one
/// group with both joints for the two-link arm, one group per joint for a
/// URDF arm.
fn paper_groups(robot: &RobotSpec, dof: usize) -> Vec<Vec<usize>> {
    match robot {
        RobotSpec::Cylindrical(_) => vec![vec![0, 1], vec![2]],
        RobotSpec::TwoLink(_) => vec![vec![0, 1]],
        RobotSpec::Urdf(_) => (0..dof).map(|i| vec![i]).collect(),
    }
}

/// The explicit sub-controllers of a paper variant for the scenario's
/// robot: the gains of `docs/paper-scenario.md`, scaled per joint by
/// [`gains::paper_scale`] (1 for the paper's two robots).
fn variant_parts(
    variant: VariantName,
    s: &Scenario,
) -> Result<Vec<(String, PartSpec)>, ScenarioError> {
    let prefix = match variant {
        VariantName::Nn | VariantName::NnPlain => "nn",
        VariantName::Pd => "pd",
        // Only the adaptive family comes here (`plan_of`).
        _ => "smc",
    };
    let scale = gains::paper_scale(s)?;
    Ok(paper_groups(&s.robot, scale.len())
        .into_iter()
        .enumerate()
        .map(|(i, joints)| {
            let m = joints.len();
            // One sub-controller per joint when scaled (a group shares its
            // scalar rates).
            let c = joints.first().map_or(1.0, |&j| scale[j]);
            let law = |kind| LawSpec::new(kind, gains::PAPER_ETA * c);
            let network = match variant {
                VariantName::Nn => Some(NetworkSpecToml {
                    law: law(LawKind::EMod),
                    ..NetworkSpecToml::default()
                }),
                VariantName::NnPlain => Some(NetworkSpecToml {
                    law: law(LawKind::Gradient),
                    ..NetworkSpecToml::default()
                }),
                _ => None,
            };
            let sliding = match variant {
                VariantName::Pd => None,
                _ => Some(gains::paper_sliding(c)),
            };
            let part = PartSpec {
                lambda: PerJoint::Each(vec![gains::PAPER_LAMBDA; m]),
                k: PerJoint::Each(joints.iter().map(|&j| gains::PAPER_K * scale[j]).collect()),
                joints,
                sliding,
                network: network.map(resolve_network),
            };
            (format!("{prefix}{}", i + 1), part)
        })
        .collect())
}

pub(super) fn resolve_network(mut n: NetworkSpecToml) -> NetworkSpecToml {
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

/// What a scenario's controller section asks for, defaults expanded.
pub(super) enum Plan {
    /// Decentralized adaptive sub-controllers (the paper's family).
    Parts(Vec<(String, PartSpec)>),
    /// A model-based baseline.
    Model(ModelBasedSpec),
}

/// The controller of a scenario: explicit sub-controllers, a model-based
/// baseline, or the expansion of the variant (default `nn`).
pub(super) fn plan_of(s: &Scenario) -> Result<Plan, ScenarioError> {
    let c = &s.controller;
    let given = [
        c.variant.is_some(),
        !c.parts.is_empty(),
        c.model_based.is_some(),
    ];
    if given.iter().filter(|&&g| g).count() > 1 {
        return Err(inconsistent(
            "controller",
            "give one of: the variant shortcut, explicit sub-controllers, one model-based controller",
        ));
    }
    if let Some(m) = &c.model_based {
        return Ok(Plan::Model(m.clone()));
    }
    if !c.parts.is_empty() {
        return Ok(Plan::Parts(c.parts.clone()));
    }
    let v = c.variant.unwrap_or_default();
    if v.is_model_based() {
        variant_model(v, s).map(Plan::Model)
    } else {
        variant_parts(v, s).map(Plan::Parts)
    }
}

/// The model-based baseline of a variant: computed torque with the error
/// dynamics of the paper's loop on its 1 kg joint (`e_f` decaying at
/// `K / m = 100 1/s`, `e` at `Lambda = 10 1/s`: poles -10 and -100, so
/// `kp = 1000`, `kv = 110`), PD + gravity with the paper's gains scaled as
/// the other variants'.
fn variant_model(v: VariantName, s: &Scenario) -> Result<ModelBasedSpec, ScenarioError> {
    let scale = gains::paper_scale(s)?;
    let n = scale.len();
    let lambda = gains::PAPER_LAMBDA;
    let (kp, kv) = ComputedTorqueSpec::paper_poles();
    let ct = |mass_scale| {
        ModelBasedSpec::ComputedTorque(ComputedTorqueSpec {
            kp: PerJoint::Each(vec![kp; n]),
            kv: PerJoint::Each(vec![kv; n]),
            mass_scale,
        })
    };
    Ok(match v {
        VariantName::ComputedTorque => ct(1.0),
        VariantName::ComputedTorqueMass20 => ct(1.2),
        _ => ModelBasedSpec::PdGravity(PdGravitySpec {
            lambda: PerJoint::Each(vec![lambda; n]),
            k: PerJoint::Each(scale.iter().map(|c| gains::PAPER_K * c).collect()),
            mass_scale: 1.0,
        }),
    })
}

/// A model-based baseline on the model of `[robot]` times its mass scale.
pub(super) fn make_model_controller(
    s: &Scenario,
    spec: &ModelBasedSpec,
) -> Result<(ScenarioController, Vec<PartGains>), ScenarioError> {
    let (path, mass_scale) = match spec {
        ModelBasedSpec::ComputedTorque(c) => ("controller.computed-torque", c.mass_scale),
        ModelBasedSpec::PdGravity(c) => ("controller.pd-gravity", c.mass_scale),
    };
    let robot = make_robot(&s.robot, "robot")?;
    let n = robot.dof();
    let mass_path = format!("{path}.mass_scale");
    let model = MassScaled::new(robot, positive(&mass_path, mass_scale)?)
        .map_err(|e| rejected(&mass_path, e))?;
    match spec {
        ModelBasedSpec::ComputedTorque(c) => {
            let kp = per_joint(&format!("{path}.kp"), &c.kp, n, positive)?;
            let kv = per_joint(&format!("{path}.kv"), &c.kv, n, positive)?;
            let ctrl = ComputedTorque::new(model, &kp, &kv).map_err(|e| rejected(path, e))?;
            Ok((ScenarioController::ComputedTorque(ctrl), Vec::new()))
        }
        ModelBasedSpec::PdGravity(c) => {
            let lambda = per_joint(&format!("{path}.lambda"), &c.lambda, n, positive)?;
            let k = per_joint(&format!("{path}.k"), &c.k, n, positive)?;
            let ctrl = PdGravity::new(model, &lambda, &k).map_err(|e| rejected(path, e))?;
            let gains = PartGains {
                path: format!("{path}.k"),
                k_spec: c.k.clone(),
                k,
                joints: (0..n).collect(),
            };
            Ok((ScenarioController::PdGravity(ctrl), vec![gains]))
        }
    }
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
pub(super) struct PartGains {
    pub(super) path: String,
    pub(super) k_spec: PerJoint,
    pub(super) k: Vec<f64>,
    /// The joint of each gain.
    pub(super) joints: Vec<usize>,
}

pub(super) fn make_controller(
    robot: &AnyRobot,
    parts: &[(String, PartSpec)],
) -> Result<(AdaptiveController, Vec<String>, Vec<PartGains>), ScenarioError> {
    let dof = robot.dof();
    if parts.is_empty() {
        return Err(inconsistent(
            "controller",
            "needs at least one sub-controller",
        ));
    }
    let mut owner: Vec<Option<&str>> = vec![None; dof];
    let mut built = Vec::with_capacity(parts.len());
    let mut gains = Vec::with_capacity(parts.len());
    let joint_names: Vec<&str> = robot.joints().iter().map(Joint::name).collect();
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
