//! Errors.

/// Errors of this crate. Every constructor validates its input and returns one
/// of these instead of panicking; each variant names the offending field and
/// carries its value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RbfError {
    /// A real-valued parameter is out of its domain (non-finite, non-positive
    /// width, learning rate `eta <= 0`, negative `delta`, ...).
    #[error("invalid parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// Name of the parameter (the constructor argument).
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// Why it was rejected.
        reason: &'static str,
    },
    /// A count is out of its domain (zero inputs, zero outputs, zero Gaussians
    /// per input, ...).
    #[error("invalid size `{field}` = {value}: {reason}")]
    InvalidSize {
        /// Name of the count.
        field: &'static str,
        /// The rejected count.
        value: usize,
        /// Why it was rejected.
        reason: &'static str,
    },
    /// Two lengths that must agree do not (widths vs means, a diagonal
    /// learning rate vs the number of basis functions, ...).
    #[error("dimension mismatch in `{field}`: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Name of the field whose length is wrong.
        field: &'static str,
        /// The length it must have.
        expected: usize,
        /// The length it has.
        found: usize,
    },
    /// A tensor grid of joint Gaussians would have more nodes than
    /// [`crate::JointGaussian::MAX_NODES`].
    #[error("`{field}` would create {value} nodes, more than the maximum {max}")]
    TooManyNodes {
        /// Name of the field that sets the grid size.
        field: &'static str,
        /// The requested number of nodes (saturated at `usize::MAX`).
        value: usize,
        /// The maximum allowed.
        max: usize,
    },
}
