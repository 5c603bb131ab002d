//! Law checked: each robot describes its joints in state order (names,
//! kinds and so units) and its task-space axes, and the counts agree with
//! `dof` and `task_dim`.

use robot_model::{
    CylindricalParams, CylindricalRobot, Elbow, JointKind, Kinematics, RobotDynamics,
    TwoLinkParams, TwoLinkPlanar,
};

fn described<R: RobotDynamics + Kinematics>(
    r: &R,
) -> (Vec<(String, &'static str, &'static str)>, Vec<&'static str>) {
    assert_eq!(r.joints().len(), RobotDynamics::dof(r));
    assert_eq!(Kinematics::dof(r), RobotDynamics::dof(r));
    assert_eq!(r.axis_names().len(), r.task_dim());
    let joints = r
        .joints()
        .iter()
        .map(|j| (j.name().to_string(), j.position_unit(), j.effort_unit()))
        .collect();
    (joints, r.axis_names().to_vec())
}

#[test]
fn the_cylindrical_robot_is_prismatic_revolute_prismatic() {
    let r = CylindricalRobot::new(CylindricalParams::paper()).unwrap();
    let (joints, axes) = described(&r);
    assert_eq!(
        joints,
        [
            ("gamma".to_string(), "m", "N"),
            ("psi".to_string(), "rad", "N m"),
            ("z".to_string(), "m", "N"),
        ]
    );
    assert_eq!(axes, ["x", "y", "z"]);
    assert_eq!(r.joints()[1].kind, JointKind::Revolute);
}

#[test]
fn the_two_link_arm_is_two_revolute_joints() {
    let r = TwoLinkPlanar::new(TwoLinkParams::default(), Elbow::Up).unwrap();
    let (joints, axes) = described(&r);
    assert_eq!(
        joints,
        [
            ("q1".to_string(), "rad", "N m"),
            ("q2".to_string(), "rad", "N m")
        ]
    );
    assert_eq!(axes, ["x", "y"]);
    assert_eq!(JointKind::Revolute.velocity_unit(), "rad/s");
    assert_eq!(JointKind::Prismatic.velocity_unit(), "m/s");
}
