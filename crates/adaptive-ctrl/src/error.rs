//! The crate's error type.

use rbf_net::RbfError;

/// Everything that can be wrong with a controller's configuration.
///
/// Every variant names the offending field and carries its value, so a
/// scenario file's author can find the mistake. Controllers are validated
/// once at construction; evaluation is infallible.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CtrlError {
    /// A scalar gain or parameter is out of its admissible range
    /// (e.g. a non-positive `K` entry, a negative `sigma`, a NaN).
    #[error("invalid parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// Name of the field, e.g. `"k"`, `"lambda"`, `"eta_eps"`.
        field: &'static str,
        /// The offending value.
        value: f64,
        /// Why it was rejected, e.g. `"must be positive and finite"`.
        reason: &'static str,
    },
    /// A per-joint vector has the wrong length (`lambda` and `k` must have
    /// one entry per controlled joint).
    #[error("`{field}` has length {actual}, expected {expected}")]
    LengthMismatch {
        /// Name of the field.
        field: &'static str,
        /// Required length.
        expected: usize,
        /// Given length.
        actual: usize,
    },
    /// A controller was given no joints to drive.
    #[error("`{field}` is empty: a controller must drive at least one joint")]
    EmptyJoints {
        /// Name of the field (`"joints"`).
        field: &'static str,
    },
    /// A joint index is not below the robot's number of joints.
    #[error("`{field}` contains joint {joint}, but the robot has only {dof} joints")]
    JointOutOfRange {
        /// Name of the field (`"joints"`).
        field: &'static str,
        /// The offending joint index.
        joint: usize,
        /// Number of joints of the robot.
        dof: usize,
    },
    /// A joint index appears twice in one controller's joint set.
    #[error("`{field}` lists joint {joint} twice")]
    DuplicateJoint {
        /// Name of the field (`"joints"`).
        field: &'static str,
        /// The repeated joint index.
        joint: usize,
    },
    /// Two parts of a [`Decentralized`](crate::Decentralized) controller
    /// both drive the same joint.
    #[error("`{field}`: joint {joint} is driven by both part {first} and part {second}")]
    OverlappingJoints {
        /// Name of the field (`"parts"`).
        field: &'static str,
        /// The shared joint index.
        joint: usize,
        /// Index of the first part driving it.
        first: usize,
        /// Index of the second part driving it.
        second: usize,
    },
    /// A part of a [`Decentralized`](crate::Decentralized) controller is
    /// built for a robot with a different number of joints.
    #[error("`{field}`: part {part} has dof {actual}, expected {expected}")]
    DofMismatch {
        /// Name of the field (`"parts"`).
        field: &'static str,
        /// Index of the offending part.
        part: usize,
        /// The decentralized controller's dof.
        expected: usize,
        /// The part's dof.
        actual: usize,
    },
    /// The basis expects a different number of inputs than the
    /// [`NetworkInput`](crate::NetworkInput) map produces.
    #[error("`{field}` is {actual}, but the network input map produces {expected} inputs")]
    InputMismatch {
        /// Name of the field (`"basis.n_inputs"`).
        field: &'static str,
        /// Number of inputs the input map produces for the joint set.
        expected: usize,
        /// Number of inputs the basis takes.
        actual: usize,
    },
    /// A name does not denote a known variant (e.g. parsing a
    /// [`PaperVariant`](crate::paper::PaperVariant)).
    #[error("unknown `{field}` \"{value}\"; expected one of: {expected}")]
    UnknownName {
        /// Name of the field, e.g. `"variant"`.
        field: &'static str,
        /// The string that was given.
        value: String,
        /// The accepted names, comma separated.
        expected: &'static str,
    },
    /// The network or its learning law was rejected by `rbf-net`
    /// (e.g. a learning-rate diagonal of the wrong length).
    #[error("network: {0}")]
    Rbf(#[from] RbfError),
}
