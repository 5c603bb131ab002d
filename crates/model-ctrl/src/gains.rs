//! Validation of per-joint gain vectors.

use crate::ModelCtrlError;

/// `gains` as a vector, if it has `dof` finite positive entries.
pub(crate) fn checked(
    field: &'static str,
    gains: &[f64],
    dof: usize,
) -> Result<Vec<f64>, ModelCtrlError> {
    if gains.len() != dof {
        return Err(ModelCtrlError::LengthMismatch {
            field,
            expected: dof,
            actual: gains.len(),
        });
    }
    match gains.iter().position(|g| !(g.is_finite() && *g > 0.0)) {
        Some(joint) => Err(ModelCtrlError::InvalidGain {
            field,
            joint,
            value: gains[joint],
        }),
        None => Ok(gains.to_vec()),
    }
}
