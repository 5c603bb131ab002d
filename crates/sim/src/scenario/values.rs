//! Value types shared by several parts of a scenario.

use super::ScenarioError;
use serde::{Deserialize, Serialize};

/// A per-joint (or per-axis) quantity: one number for every entry, or one
/// per entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerJoint {
    /// The same value for every joint.
    Scalar(f64),
    /// One value per joint, in the joint order of the robot or sub-controller.
    Each(Vec<f64>),
}

impl PerJoint {
    /// The values for `n` entries (a scalar is repeated).
    pub fn expand(&self, n: usize, field: &str) -> Result<Vec<f64>, ScenarioError> {
        match self {
            Self::Scalar(v) => Ok(vec![*v; n]),
            Self::Each(v) if v.len() == n => Ok(v.clone()),
            Self::Each(v) => Err(ScenarioError::WrongLength {
                field: field.to_string(),
                expected: n,
                found: v.len(),
            }),
        }
    }
    /// The dotted path of entry `i` (`field` for a scalar, `field[i]` for a vector).
    pub fn entry_path(&self, field: &str, i: usize) -> String {
        match self {
            Self::Scalar(_) => field.to_string(),
            Self::Each(_) => format!("{field}[{i}]"),
        }
    }
}

/// Learning rate `eta` of a weight law (paper eq. 21): a scalar (`eta I`) or
/// a diagonal with one entry per basis function.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum EtaSpec {
    /// `eta = value * I`.
    Scalar(f64),
    /// `eta = diag(values)`, one entry per basis function.
    Diagonal(Vec<f64>),
}
