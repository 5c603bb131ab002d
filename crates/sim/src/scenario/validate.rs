//! Field checks with dotted-path error messages.
//!
//! Each helper returns the first violation as a [`ScenarioError`] naming the
//! field; none panics for any input (NaN, infinities, huge values).

use super::{PerJoint, ScenarioError};

/// `field` must be finite.
pub(super) fn finite(field: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(field, v, "must be finite"))
    }
}

/// `field` must be finite and `> 0`.
pub(super) fn positive(field: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(field, v, "must be finite and > 0"))
    }
}

/// `field` must be finite and `>= 0`.
pub(super) fn non_negative(field: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(invalid(field, v, "must be finite and >= 0"))
    }
}

pub(super) fn invalid(field: &str, value: f64, reason: &str) -> ScenarioError {
    ScenarioError::InvalidValue {
        field: field.to_string(),
        value,
        reason: reason.to_string(),
    }
}

pub(super) fn inconsistent(field: &str, reason: impl Into<String>) -> ScenarioError {
    ScenarioError::Inconsistent {
        field: field.to_string(),
        reason: reason.into(),
    }
}

pub(super) fn check_len(field: &str, expected: usize, found: usize) -> Result<(), ScenarioError> {
    if expected == found {
        Ok(())
    } else {
        Err(ScenarioError::WrongLength {
            field: field.to_string(),
            expected,
            found,
        })
    }
}

/// Every entry of a slice through `check`, naming `field[i]`.
pub(super) fn each(
    field: &str,
    values: &[f64],
    check: fn(&str, f64) -> Result<f64, ScenarioError>,
) -> Result<(), ScenarioError> {
    for (i, &v) in values.iter().enumerate() {
        check(&format!("{field}[{i}]"), v)?;
    }
    Ok(())
}

/// Expand a per-joint value to `n` entries and check every entry, naming
/// `field` (scalar) or `field[i]` (vector).
pub(super) fn per_joint(
    field: &str,
    value: &PerJoint,
    n: usize,
    check: fn(&str, f64) -> Result<f64, ScenarioError>,
) -> Result<Vec<f64>, ScenarioError> {
    let v = value.expand(n, field)?;
    for (i, &x) in v.iter().enumerate() {
        check(&value.entry_path(field, i), x)?;
    }
    Ok(v)
}

/// A count that must lie in `lo..=hi`.
pub(super) fn count(field: &str, v: u64, lo: u64, hi: u64) -> Result<u64, ScenarioError> {
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(ScenarioError::InvalidCount {
            field: field.to_string(),
            value: v,
            reason: format!("must be in {lo}..={hi}"),
        })
    }
}

/// The number of samples `N = duration / ts`, refusing a duration that is
/// not a whole number of samples (within `1e-9` relative) or too many samples.
pub(super) fn sample_count(duration: f64, ts: f64) -> Result<u64, ScenarioError> {
    let ratio = duration / ts;
    if !ratio.is_finite() || ratio > super::MAX_SAMPLES as f64 {
        return Err(ScenarioError::InvalidValue {
            field: "sim.duration".into(),
            value: duration,
            reason: format!(
                "gives duration / ts = {ratio} samples, more than the limit {}",
                super::MAX_SAMPLES
            ),
        });
    }
    let n = ratio.round();
    if n < 1.0 {
        return Err(ScenarioError::InvalidValue {
            field: "sim.duration".into(),
            value: duration,
            reason: format!("must be at least one sample of sim.ts = {ts} s"),
        });
    }
    if (ratio - n).abs() > 1e-9 * n {
        return Err(ScenarioError::DurationNotWhole {
            duration,
            ts,
            ratio,
        });
    }
    // `n` is an integer-valued f64 in [1, 2^53]: exact as u64.
    Ok(n as u64)
}

#[cfg(test)]
mod tests {
    // Law: the sample count is exact for whole multiples (also with the
    // rounding of decimal fractions) and refuses everything else.
    use super::*;

    #[test]
    fn whole_numbers_of_samples() {
        assert_eq!(sample_count(60.0, 1e-4).unwrap(), 600_000);
        assert_eq!(sample_count(0.05, 1e-4).unwrap(), 500);
        assert_eq!(sample_count(0.3, 0.1).unwrap(), 3);
        assert!(matches!(
            sample_count(0.05, 3e-4),
            Err(ScenarioError::DurationNotWhole { .. })
        ));
        assert!(matches!(
            sample_count(1e-5, 1e-4),
            Err(ScenarioError::InvalidValue { .. })
        ));
        assert!(matches!(
            sample_count(1e300, 1e-300),
            Err(ScenarioError::InvalidValue { .. })
        ));
        assert!(matches!(
            sample_count(f64::NAN, 1e-4),
            Err(ScenarioError::InvalidValue { .. })
        ));
    }
}
