//! Errors of the sim crate.
//!
//! One `#[non_exhaustive]` enum for the whole crate. Every variant carries the
//! name of the offending field and its value, so a scenario author can find
//! the mistake without reading the source. Construction-time validation
//! produces these; the inner loop never fails except through a recorder's I/O
//! or a trajectory the kinematics refuse.

/// Errors of this crate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// I/O failure.
    #[error("I/O error: {0}")]
    Io(#[from] std::io::Error),
    /// A file operation failed (e.g. a recorder's output file).
    #[error("cannot {op} `{}`: {source}", path.display())]
    File {
        /// What was being done: `"create"`, `"write"`, `"rename"`, ...
        op: &'static str,
        /// The file or folder.
        path: std::path::PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// A scalar parameter is out of its admissible range (or not finite).
    #[error("invalid parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// Name of the parameter (e.g. `"ts"`, `"friction.viscous"`).
        field: &'static str,
        /// The offending value.
        value: f64,
        /// Why it is refused (e.g. `"must be > 0"`).
        reason: &'static str,
    },
    /// A vector has the wrong length (e.g. per-joint data for another robot).
    #[error("`{field}` has length {got}, expected {expected}")]
    DimensionMismatch {
        /// Name of the vector.
        field: &'static str,
        /// Required length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// An integer parameter is out of range (e.g. zero sub-steps).
    #[error("invalid count `{field}` = {value}: {reason}")]
    InvalidCount {
        /// Name of the parameter.
        field: &'static str,
        /// The offending value.
        value: u64,
        /// Why it is refused.
        reason: &'static str,
    },
    /// A name (e.g. of an integrator) is not one this crate knows.
    #[error("unknown {field} `{value}` (expected one of: {expected})")]
    UnknownName {
        /// What kind of name (e.g. `"integrator"`).
        field: &'static str,
        /// The name given.
        value: String,
        /// The accepted names, comma separated.
        expected: &'static str,
    },
    /// The kinematics refused a reference point (unreachable or singular).
    #[error("trajectory at t = {t} s: the inverse kinematics refused the point: {source}")]
    Kinematics {
        /// Time of the refused reference point (s).
        t: f64,
        /// The robot model's reason.
        #[source]
        source: robot_model::ModelError,
    },
    /// The scenario was refused before any step (the field, its value and why).
    #[error(transparent)]
    Scenario(#[from] crate::scenario::ScenarioError),
}
