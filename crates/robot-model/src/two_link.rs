//! TODO
/// x
pub struct TwoLinkParams;
/// x
pub struct TwoLinkPlanar;
/// x
pub enum Elbow {}
/// x
pub enum LinkMassModel {}
