//! The crate's single error type.
//!
//! Every variant names the offending field (or quantity) and carries the
//! value that was refused, so a message is actionable without a debugger.

/// Errors of this crate: refused parameters at construction, refused
/// task-space points in inverse kinematics, and mismatched buffer lengths.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A parameter or input is NaN or infinite.
    #[error("{field} must be finite, got {value}")]
    NonFinite {
        /// Name of the parameter or input (e.g. `"m_r"`, `"p"`).
        field: &'static str,
        /// The refused value.
        value: f64,
    },
    /// A parameter (or a quantity derived from the parameters, such as the
    /// smallest inertia) must be strictly positive.
    #[error("{field} must be > 0, got {value}")]
    NotPositive {
        /// Name of the parameter or derived quantity.
        field: &'static str,
        /// The refused value.
        value: f64,
    },
    /// A parameter must be non-negative.
    #[error("{field} must be >= 0, got {value}")]
    Negative {
        /// Name of the parameter.
        field: &'static str,
        /// The refused value.
        value: f64,
    },
    /// A parameter must lie in the open interval `(min, max)`.
    #[error("{field} must lie in ({min}, {max}), got {value}")]
    InvalidRange {
        /// Name of the parameter.
        field: &'static str,
        /// The refused value.
        value: f64,
        /// Exclusive lower limit.
        min: f64,
        /// Exclusive upper limit.
        max: f64,
    },
    /// Cylindrical inverse kinematics: the point is closer to the vertical
    /// axis than the base radius allows (and `psi = atan2(y, x)` would be
    /// ill-conditioned there).
    #[error("point at radius {radius} m is closer to the axis than min_radius = {min_radius} m")]
    TooCloseToAxis {
        /// Horizontal distance `sqrt(x^2 + y^2)` of the refused point (m).
        radius: f64,
        /// The robot's `min_radius` (m).
        min_radius: f64,
    },
    /// Inverse kinematics: the point is outside the reachable annulus
    /// `min_reach <= |p| <= max_reach`.
    #[error("point at distance {radius} m is outside the workspace [{min_reach}, {max_reach}] m")]
    Unreachable {
        /// Distance `|p|` of the refused point from the base (m).
        radius: f64,
        /// Smallest reachable distance (m).
        min_reach: f64,
        /// Largest reachable distance (m).
        max_reach: f64,
    },
    /// Inverse kinematics: the point is reachable but the Jacobian is
    /// (nearly) singular there, so the rates `qd = J^-1 pd` are not defined.
    #[error("singular configuration: |sin q2| = {sin_q2} is below the tolerance {min_abs_sin_q2}")]
    Singular {
        /// `|sin q2|` of the configuration that reaches the point.
        sin_q2: f64,
        /// The robot's tolerance `min_abs_sin_q2`.
        min_abs_sin_q2: f64,
    },
    /// A buffer or workspace has the wrong length.
    #[error("{what}: expected length {expected}, got {got}")]
    DimensionMismatch {
        /// Which buffer (e.g. `"p"`, `"q_out"`, `"workspace dof"`).
        what: &'static str,
        /// The required length.
        expected: usize,
        /// The length that was passed.
        got: usize,
    },
}

/// `Ok(value)` when `value` is finite, else [`ModelError::NonFinite`].
pub(crate) fn finite(field: &'static str, value: f64) -> Result<f64, ModelError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ModelError::NonFinite { field, value })
    }
}

/// `Ok(value)` when `value` is finite and `> 0`.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64, ModelError> {
    finite(field, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(ModelError::NotPositive { field, value })
    }
}

/// `Ok(value)` when `value` is finite and `>= 0`.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<f64, ModelError> {
    finite(field, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(ModelError::Negative { field, value })
    }
}

/// `Ok(())` when `got == expected`, else [`ModelError::DimensionMismatch`].
pub(crate) fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), ModelError> {
    if got == expected {
        Ok(())
    } else {
        Err(ModelError::DimensionMismatch {
            what,
            expected,
            got,
        })
    }
}

/// `Ok(())` when every entry of `v` is finite, else the first offending one.
pub(crate) fn all_finite(field: &'static str, v: &[f64]) -> Result<(), ModelError> {
    for &x in v {
        finite(field, x)?;
    }
    Ok(())
}
