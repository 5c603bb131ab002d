//! Plant effects and measurement noise of a scenario.

use super::robot::make_robot;
use super::*;

fn positive_or_inf(field: &str, v: f64) -> Result<f64, ScenarioError> {
    if v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(field, v, "must be > 0 (inf = no limit)"))
    }
}

/// `robot` times `plant.mass_scale`, when given.
fn scaled(s: &Scenario, robot: AnyRobot) -> Result<AnyRobot, ScenarioError> {
    match s.plant.mass_scale {
        None => Ok(robot),
        Some(scale) => {
            let scale = positive("plant.mass_scale", scale)?;
            MassScaled::new(robot, scale)
                .map(|r| AnyRobot::Scaled(Box::new(r)))
                .map_err(|e| rejected("plant.mass_scale", e))
        }
    }
}

pub(super) fn make_plant(s: &Scenario, robot: AnyRobot) -> Result<Plant<AnyRobot>, ScenarioError> {
    let robot = scaled(s, robot)?;
    let dof = robot.dof();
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
                robot: scaled(s, make_robot(&spec, "plant.payload")?)?,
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
            RobotSpec::TwoLink(_) | RobotSpec::Urdf(_) => Err(inconsistent(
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

pub(super) fn make_noise(s: &Scenario, dof: usize) -> Result<Option<Noise>, ScenarioError> {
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

/// Per-joint lower bounds `M_min,i` of the mass matrix diagonal over every
/// robot the plant may use (the payload robot too).
pub(super) fn m_min_diag(plant: &Plant<AnyRobot>) -> Vec<f64> {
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
