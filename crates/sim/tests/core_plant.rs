//! Laws checked: the plant ODE is [qd, qdd] with qdd solving
//! M(q) qdd + h(q, qd) + G(q) = u + d(t) - F(qd) for the cylinder (eqs. 29-31,
//! written out here); Coulomb friction uses sgn(qd) with sgn(0) = 0; the
//! disturbances are the documented functions and add up; saturation clamps to
//! the limits; the payload robot is used from its switch time on; every bad
//! effect is refused at construction with the offending field.

mod core_support;

use robot_model::{CylindricalParams, CylindricalRobot};
use sim::SimError;
use sim::integrate::OdeSystem;
use sim::plant::{Disturbance, Friction, PayloadChange, Plant, PlantEffects, PlantOde, sgn};

/// qdd of eqs. 29-31 with generalized force `f`, parameters of Table 1 (m_B = 2, r_B = 0.1).
fn spec_qdd(m_r: f64, l: f64, q: [f64; 3], qd: [f64; 3], f: [f64; 3]) -> [f64; 3] {
    let (m_b, r_b, g) = (2.0, 0.1, 9.8);
    let gamma = q[0];
    let inertia = m_b * r_b * r_b / 2.0 + m_r * l * l / 3.0 - m_r * l * gamma + m_r * gamma * gamma;
    [
        (f[0] - (0.5 * m_r * l - m_r * gamma) * qd[1] * qd[1]) / m_r,
        (f[1] - m_r * (2.0 * gamma - l) * qd[0] * qd[1]) / inertia,
        (f[2] - m_r * g) / m_r,
    ]
}

fn rhs(
    plant: &Plant<CylindricalRobot>,
    t: f64,
    q: [f64; 3],
    qd: [f64; 3],
    u: [f64; 3],
) -> [f64; 6] {
    let mut ode = PlantOde::new(plant);
    ode.u.copy_from_slice(&u);
    ode.begin_step(t);
    let x = [q[0], q[1], q[2], qd[0], qd[1], qd[2]];
    let mut dx = [0.0; 6];
    assert_eq!(ode.dim(), 6);
    ode.rhs(t, &x, &mut dx);
    dx
}

fn assert_close3(a: &[f64], b: &[f64]) {
    for i in 0..3 {
        assert!(
            core_support::close(a[i], b[i], 1e-14, 1e-14),
            "[{i}] {} vs {}",
            a[i],
            b[i]
        );
    }
}

#[test]
fn sgn_of_zero_is_zero() {
    assert_eq!(
        (sgn(0.0), sgn(-0.0), sgn(2.0), sgn(-1e-300)),
        (0.0, 0.0, 1.0, -1.0)
    );
}

#[test]
fn ideal_plant_is_eqs_29_to_31() {
    let plant = Plant::ideal(core_support::paper_robot()).unwrap();
    let (q, qd, u) = ([0.3, 0.7, 0.1], [0.2, -1.5, 0.4], [1.0, -0.5, 9.0]);
    let dx = rhs(&plant, 0.0, q, qd, u);
    assert_eq!(&dx[..3], &qd);
    assert_close3(&dx[3..], &spec_qdd(1.0, 0.5, q, qd, u));
}

#[test]
fn friction_is_viscous_plus_coulomb_with_sgn_zero() {
    let friction = Friction {
        viscous: vec![0.5, 0.2, 0.0],
        coulomb: vec![0.3, 0.1, 2.0],
    };
    let mut out = [0.0; 3];
    friction.eval(&[0.2, -1.0, 0.0], &mut out);
    assert_eq!(out, [0.5 * 0.2 + 0.3, -0.2 - 0.1, 0.0]);
    let plant = Plant::new(
        core_support::paper_robot(),
        PlantEffects {
            friction: Some(friction),
            ..PlantEffects::default()
        },
    )
    .unwrap();
    let (q, qd, u) = ([0.3, 0.7, 0.1], [0.2, -1.0, 0.0], [1.0, -0.5, 9.0]);
    let dx = rhs(&plant, 0.0, q, qd, u);
    let f = [u[0] - 0.4, u[1] + 0.3, u[2]];
    assert_close3(&dx[3..], &spec_qdd(1.0, 0.5, q, qd, f));
}

#[test]
fn disturbances_are_summed() {
    let d = vec![
        Disturbance::Sinusoid {
            amplitude: vec![1.0, 0.0, 2.0],
            frequency_hz: vec![0.5, 1.0, 2.0],
            phase: vec![0.0, 0.0, 0.3],
        },
        Disturbance::Constant {
            value: vec![0.1, 0.2, 0.3],
        },
        Disturbance::Step {
            t_on: 1.0,
            value: vec![5.0, 5.0, 5.0],
        },
    ];
    let plant = Plant::new(
        core_support::paper_robot(),
        PlantEffects {
            disturbance: d,
            ..PlantEffects::default()
        },
    )
    .unwrap();
    let (q, qd, u) = ([0.3, 0.7, 0.1], [0.0; 3], [0.0, 0.0, 9.8]);
    for (t, step) in [(0.7, 0.0), (1.0, 5.0), (1.3, 5.0)] {
        let tau = std::f64::consts::TAU;
        let f = [
            (tau * 0.5 * t).sin() + 0.1 + step,
            0.2 + step,
            9.8 + 2.0 * (tau * 2.0 * t + 0.3).sin() + 0.3 + step,
        ];
        assert_close3(
            &rhs(&plant, t, q, qd, u)[3..],
            &spec_qdd(1.0, 0.5, q, qd, f),
        );
    }
}

#[test]
fn saturation_clamps_to_the_limits() {
    let plant = Plant::new(
        core_support::paper_robot(),
        PlantEffects {
            torque_limit: Some(vec![1.0, 2.0, f64::INFINITY]),
            ..PlantEffects::default()
        },
    )
    .unwrap();
    let mut u = [3.0, -5.0, 1e9];
    plant.saturate(&mut u);
    assert_eq!(u, [1.0, -2.0, 1e9]);
    let mut v = [0.5, 1.5, -3.0];
    plant.saturate(&mut v);
    assert_eq!(v, [0.5, 1.5, -3.0]);
    // No limits: no-op.
    let ideal = Plant::ideal(core_support::paper_robot()).unwrap();
    let mut w = [1e6, -1e6, 0.0];
    ideal.saturate(&mut w);
    assert_eq!(w, [1e6, -1e6, 0.0]);
}

#[test]
fn payload_robot_from_its_switch_time_on() {
    let heavy = CylindricalRobot::new(CylindricalParams {
        m_r: 3.0,
        ..CylindricalParams::paper()
    })
    .unwrap();
    let plant = Plant::new(
        core_support::paper_robot(),
        PlantEffects {
            payload: Some(PayloadChange {
                t: 2.0,
                robot: heavy,
            }),
            ..PlantEffects::default()
        },
    )
    .unwrap();
    assert_eq!(plant.robot_at(1.999).params().m_r, 1.0);
    assert_eq!(plant.robot_at(2.0).params().m_r, 3.0);
    let (q, qd, u) = ([0.3, 0.7, 0.1], [0.2, -1.5, 0.4], [1.0, -0.5, 9.0]);
    assert_close3(
        &rhs(&plant, 1.0, q, qd, u)[3..],
        &spec_qdd(1.0, 0.5, q, qd, u),
    );
    assert_close3(
        &rhs(&plant, 2.5, q, qd, u)[3..],
        &spec_qdd(3.0, 0.5, q, qd, u),
    );
}

#[test]
fn bad_effects_are_refused_with_the_field() {
    let mk = |e: PlantEffects<CylindricalRobot>| {
        Plant::new(core_support::paper_robot(), e).expect_err("refused")
    };
    let e = mk(PlantEffects {
        friction: Some(Friction {
            viscous: vec![0.0; 2],
            coulomb: vec![0.0; 3],
        }),
        ..PlantEffects::default()
    });
    assert!(
        matches!(
            e,
            SimError::DimensionMismatch {
                field: "friction.viscous",
                expected: 3,
                got: 2
            }
        ),
        "{e}"
    );
    let e = mk(PlantEffects {
        friction: Some(Friction {
            viscous: vec![0.0; 3],
            coulomb: vec![0.0, -1.0, 0.0],
        }),
        ..PlantEffects::default()
    });
    assert!(
        matches!(e, SimError::InvalidParameter { field: "friction.coulomb", value, .. } if value == -1.0),
        "{e}"
    );
    let e = mk(PlantEffects {
        torque_limit: Some(vec![1.0, 0.0, 1.0]),
        ..PlantEffects::default()
    });
    assert!(
        matches!(e, SimError::InvalidParameter { field: "torque_limit", value, .. } if value == 0.0),
        "{e}"
    );
    let e = mk(PlantEffects {
        torque_limit: Some(vec![1.0, f64::NAN, 1.0]),
        ..PlantEffects::default()
    });
    assert!(
        matches!(
            e,
            SimError::InvalidParameter {
                field: "torque_limit",
                ..
            }
        ),
        "{e}"
    );
    let e = mk(PlantEffects {
        disturbance: vec![Disturbance::Constant {
            value: vec![f64::INFINITY; 3],
        }],
        ..PlantEffects::default()
    });
    assert!(
        matches!(
            e,
            SimError::InvalidParameter {
                field: "disturbance.value",
                ..
            }
        ),
        "{e}"
    );
    let e = mk(PlantEffects {
        disturbance: vec![Disturbance::Sinusoid {
            amplitude: vec![1.0; 3],
            frequency_hz: vec![-1.0; 3],
            phase: vec![0.0; 3],
        }],
        ..PlantEffects::default()
    });
    assert!(
        matches!(
            e,
            SimError::InvalidParameter {
                field: "disturbance.frequency_hz",
                ..
            }
        ),
        "{e}"
    );
    let e = mk(PlantEffects {
        disturbance: vec![Disturbance::Step {
            t_on: f64::NAN,
            value: vec![0.0; 3],
        }],
        ..PlantEffects::default()
    });
    assert!(
        matches!(
            e,
            SimError::InvalidParameter {
                field: "disturbance.t_on",
                ..
            }
        ),
        "{e}"
    );
    let e = mk(PlantEffects {
        payload: Some(PayloadChange {
            t: f64::NAN,
            robot: core_support::paper_robot(),
        }),
        ..PlantEffects::default()
    });
    assert!(
        matches!(
            e,
            SimError::InvalidParameter {
                field: "payload.t",
                ..
            }
        ),
        "{e}"
    );
    // Messages name the field and value.
    assert!(e.to_string().contains("payload.t"));
}
