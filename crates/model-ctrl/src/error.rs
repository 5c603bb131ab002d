//! Errors of the model-based controllers.

/// Errors of this crate: a gain vector that does not fit the model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelCtrlError {
    /// A gain is not finite and positive.
    #[error("gain `{field}[{joint}]` = {value} must be finite and > 0")]
    InvalidGain {
        /// The gain (`"kp"`, `"kv"`, `"lambda"`, `"k"`).
        field: &'static str,
        /// Its joint.
        joint: usize,
        /// The refused value.
        value: f64,
    },
    /// A gain vector has another length than the model's number of joints.
    #[error("`{field}` has length {actual}, the model has {expected} joints")]
    LengthMismatch {
        /// The gain.
        field: &'static str,
        /// The model's number of joints.
        expected: usize,
        /// The given length.
        actual: usize,
    },
}
