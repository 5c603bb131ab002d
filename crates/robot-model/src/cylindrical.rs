//! TODO
/// Paper Table 1 parameters.
pub struct CylindricalParams;
/// The robot.
pub struct CylindricalRobot;
