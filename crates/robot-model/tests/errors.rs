//! Law checked: bad input never panics and never yields NaN silently; every
//! `ModelError` variant is produced by the input it documents and carries the
//! offending field name and value (constructors of both robots, inverse
//! kinematics of both robots, workspace size check).

use robot_model::{
    CylindricalParams, CylindricalRobot, DynamicsWorkspace, Elbow, Kinematics, LinkMassModel,
    ModelError, TwoLinkParams, TwoLinkPlanar,
};

fn cyl(f: impl FnOnce(&mut CylindricalParams)) -> Result<CylindricalRobot, ModelError> {
    let mut p = CylindricalParams::paper();
    f(&mut p);
    CylindricalRobot::new(p)
}

fn arm(f: impl FnOnce(&mut TwoLinkParams)) -> Result<TwoLinkPlanar, ModelError> {
    let mut p = TwoLinkParams::default();
    f(&mut p);
    TwoLinkPlanar::new(p, Elbow::Down)
}

#[test]
fn non_finite_parameters() {
    assert!(matches!(
        cyl(|p| p.m_r = f64::NAN),
        Err(ModelError::NonFinite { field: "m_r", value }) if value.is_nan()
    ));
    assert_eq!(
        cyl(|p| p.g = f64::INFINITY),
        Err(ModelError::NonFinite {
            field: "g",
            value: f64::INFINITY
        })
    );
    assert_eq!(
        cyl(|p| p.reach_max = f64::NEG_INFINITY),
        Err(ModelError::NonFinite {
            field: "reach_max",
            value: f64::NEG_INFINITY
        })
    );
    assert_eq!(
        arm(|p| p.l2 = f64::INFINITY),
        Err(ModelError::NonFinite {
            field: "l2",
            value: f64::INFINITY
        })
    );
    assert!(matches!(
        arm(|p| p.min_abs_sin_q2 = f64::NAN),
        Err(ModelError::NonFinite {
            field: "min_abs_sin_q2",
            ..
        })
    ));
    // Overflow of the derived upper eigenvalue bound.
    assert_eq!(
        cyl(|p| p.reach_max = 1e200),
        Err(ModelError::NonFinite {
            field: "mass_upper_bound",
            value: f64::INFINITY
        })
    );
    assert!(matches!(
        arm(|p| p.l1 = 1e200),
        Err(ModelError::NonFinite {
            field: "mass_upper_bound",
            ..
        })
    ));
    // Overflow of the gravity force or torques.
    assert_eq!(
        cyl(|p| {
            p.m_r = 1e10;
            p.g = 1e300;
        }),
        Err(ModelError::NonFinite {
            field: "weight",
            value: f64::INFINITY
        })
    );
    assert!(matches!(
        arm(|p| {
            p.m1 = 1e10;
            p.g = -1e300;
        }),
        Err(ModelError::NonFinite {
            field: "weight",
            ..
        })
    ));
}

#[test]
fn not_positive_parameters() {
    assert_eq!(
        cyl(|p| p.m_b = 0.0),
        Err(ModelError::NotPositive {
            field: "m_b",
            value: 0.0
        })
    );
    assert_eq!(
        cyl(|p| p.l = -0.5),
        Err(ModelError::NotPositive {
            field: "l",
            value: -0.5
        })
    );
    assert_eq!(
        cyl(|p| p.min_radius = 0.0),
        Err(ModelError::NotPositive {
            field: "min_radius",
            value: 0.0
        })
    );
    assert_eq!(
        arm(|p| p.m1 = -1.0),
        Err(ModelError::NotPositive {
            field: "m1",
            value: -1.0
        })
    );
    // The smallest inertia m_B r_B^2/2 + m_R L^2/12 underflows to zero.
    assert_eq!(
        cyl(|p| {
            p.m_r = 1e-200;
            p.l = 1e-100;
            p.r_b = 0.0;
        }),
        Err(ModelError::NotPositive {
            field: "inertia_min",
            value: 0.0
        })
    );
    // The smallest eigenvalue bound of the two-link M underflows.
    assert!(matches!(
        arm(|p| {
            p.m1 = 1e-300;
            p.m2 = 1e-300;
            p.mass_model = LinkMassModel::PointMass;
        }),
        Err(ModelError::NotPositive {
            field: "mass_lower_bound",
            ..
        })
    ));
}

#[test]
fn negative_parameters() {
    assert_eq!(
        cyl(|p| p.r_b = -0.1),
        Err(ModelError::Negative {
            field: "r_b",
            value: -0.1
        })
    );
    // r_b = 0 is allowed (documented limit).
    assert!(cyl(|p| p.r_b = 0.0).is_ok());
    // g of any sign is allowed (documented).
    assert!(cyl(|p| p.g = -9.8).is_ok());
    assert!(arm(|p| p.g = 0.0).is_ok());
}

#[test]
fn invalid_ranges() {
    assert_eq!(
        cyl(|p| p.reach_max = 0.1),
        Err(ModelError::InvalidRange {
            field: "reach_max",
            value: 0.1,
            min: 0.1,
            max: f64::INFINITY
        })
    );
    for bad in [0.0, 1.0, -0.5, 2.0] {
        assert_eq!(
            arm(|p| p.min_abs_sin_q2 = bad),
            Err(ModelError::InvalidRange {
                field: "min_abs_sin_q2",
                value: bad,
                min: 0.0,
                max: 1.0
            })
        );
    }
}

#[test]
fn inverse_kinematics_errors_leave_outputs_untouched() {
    let robot = CylindricalRobot::new(CylindricalParams::paper()).unwrap();
    let (mut q, mut qd, mut qdd) = ([7.0; 3], [7.0; 3], [7.0; 3]);
    // On the axis and just inside min_radius = 0.1 m.
    for (p, radius) in [
        ([0.0, 0.0, 0.3], 0.0),
        ([0.06, 0.07, 0.0], (0.06f64 * 0.06 + 0.07 * 0.07).sqrt()),
    ] {
        let err = robot.inverse_kinematics(&p, &[0.0; 3], &[0.0; 3], &mut q, &mut qd, &mut qdd);
        match err {
            Err(ModelError::TooCloseToAxis {
                radius: r,
                min_radius,
            }) => {
                assert_eq!(min_radius, 0.1);
                assert!(r == radius && r < 0.1, "{r}");
            }
            other => panic!("expected TooCloseToAxis, got {other:?}"),
        }
    }
    assert!(matches!(
        robot.inverse_kinematics(&[0.2, f64::NAN, 0.0], &[0.0; 3], &[0.0; 3], &mut q, &mut qd, &mut qdd),
        Err(ModelError::NonFinite { field: "p", value }) if value.is_nan()
    ));
    assert!(matches!(
        robot.inverse_kinematics(
            &[0.2, 0.1, 0.0],
            &[0.0, f64::INFINITY, 0.0],
            &[0.0; 3],
            &mut q,
            &mut qd,
            &mut qdd
        ),
        Err(ModelError::NonFinite {
            field: "pd",
            value: f64::INFINITY
        })
    ));
    assert!(matches!(
        robot.inverse_kinematics(
            &[0.2, 0.1, 0.0],
            &[0.0; 3],
            &[f64::NAN, 0.0, 0.0],
            &mut q,
            &mut qd,
            &mut qdd
        ),
        Err(ModelError::NonFinite { field: "pdd", .. })
    ));
    assert_eq!(
        robot.inverse_kinematics(&[0.2, 0.1], &[0.0; 3], &[0.0; 3], &mut q, &mut qd, &mut qdd),
        Err(ModelError::DimensionMismatch {
            what: "p",
            expected: 3,
            got: 2
        })
    );
    assert_eq!(
        robot.inverse_kinematics(
            &[0.2, 0.1, 0.0],
            &[0.0; 3],
            &[0.0; 3],
            &mut q,
            &mut qd,
            &mut [0.0; 4]
        ),
        Err(ModelError::DimensionMismatch {
            what: "qdd_out",
            expected: 3,
            got: 4
        })
    );
    assert_eq!(
        (q, qd, qdd),
        ([7.0; 3], [7.0; 3], [7.0; 3]),
        "outputs changed on error"
    );
}

#[test]
fn two_link_unreachable_and_singular() {
    // l1 = 0.5, l2 = 0.25 (exact in binary): reachable annulus [0.25, 0.75] m.
    let robot = arm(|p| {
        p.l1 = 0.5;
        p.l2 = 0.25;
    })
    .unwrap();
    let (mut q, mut qd, mut qdd) = ([7.0; 2], [7.0; 2], [7.0; 2]);
    let mut ik =
        |p: [f64; 2]| robot.inverse_kinematics(&p, &[0.0; 2], &[0.0; 2], &mut q, &mut qd, &mut qdd);
    assert_eq!(
        ik([1.0, 0.0]),
        Err(ModelError::Unreachable {
            radius: 1.0,
            min_reach: 0.25,
            max_reach: 0.75
        })
    );
    assert_eq!(
        ik([0.0, -0.125]),
        Err(ModelError::Unreachable {
            radius: 0.125,
            min_reach: 0.25,
            max_reach: 0.75
        })
    );
    // Fully stretched: reachable but singular (sin q2 = 0).
    match ik([0.75, 0.0]) {
        Err(ModelError::Singular {
            sin_q2,
            min_abs_sin_q2,
        }) => {
            assert!(sin_q2 == 0.0 && min_abs_sin_q2 == 1e-3, "{sin_q2}");
        }
        other => panic!("expected Singular, got {other:?}"),
    }
    // Just inside the tolerance band: |sin q2| = 5e-4 < 1e-3. With
    // cos q2 = -sqrt(1 - s^2) (folded arm), |p|^2 = l1^2 + l2^2 + 2 l1 l2 cos q2.
    let s: f64 = 5e-4;
    let r = (0.3125 - 0.25 * (1.0 - s * s).sqrt()).sqrt();
    match ik([0.0, r]) {
        Err(ModelError::Singular { sin_q2, .. }) => assert!((sin_q2 - s).abs() < 1e-6, "{sin_q2}"),
        other => panic!("expected Singular, got {other:?}"),
    }
    assert_eq!(
        ik([f64::NAN, 0.0]).map_err(|e| matches!(e, ModelError::NonFinite { field: "p", .. })),
        Err(true)
    );
    assert_eq!(
        (q, qd, qdd),
        ([7.0; 2], [7.0; 2], [7.0; 2]),
        "outputs changed on error"
    );
    assert_eq!(
        robot.inverse_kinematics(&[0.5, 0.1], &[0.0; 3], &[0.0; 2], &mut q, &mut qd, &mut qdd),
        Err(ModelError::DimensionMismatch {
            what: "pd",
            expected: 2,
            got: 3
        })
    );
}

#[test]
fn workspace_dimension_mismatch() {
    assert_eq!(
        DynamicsWorkspace::new(2).check_dof(3),
        Err(ModelError::DimensionMismatch {
            what: "workspace dof",
            expected: 3,
            got: 2
        })
    );
}

#[test]
fn messages_name_the_field_and_value() {
    let msg = cyl(|p| p.m_b = -2.0).unwrap_err().to_string();
    assert!(msg.contains("m_b") && msg.contains("-2"), "{msg}");
    let msg = cyl(|p| p.r_b = -0.5).unwrap_err().to_string();
    assert!(msg.contains("r_b") && msg.contains("-0.5"), "{msg}");
    let msg = arm(|p| p.min_abs_sin_q2 = 3.0).unwrap_err().to_string();
    assert!(msg.contains("min_abs_sin_q2") && msg.contains('3'), "{msg}");
}
