//! The per-sample divergence checks: one pass without branches, the report
//! out of line.

use adaptive_ctrl::AdaptiveSummary;

/// `Some(reason)` when a value of `v` is non-finite or above `limit` in
/// magnitude (the first such value). Allocates only when it reports. The
/// test is one pass without branches; only a failed check looks for the
/// value to report.
#[inline]
pub(super) fn check_vec(name: &str, v: &[f64], limit: f64) -> Option<String> {
    let bad = v
        .iter()
        .fold(false, |bad, &x| bad | out_of_bounds(x, limit));
    if bad { report(name, v, limit) } else { None }
}

/// Non-finite (NaN, or infinite as `inf > limit`) or above `limit` in
/// magnitude, without a branch.
#[inline(always)]
fn out_of_bounds(x: f64, limit: f64) -> bool {
    x.is_nan() | (x.abs() > limit)
}

#[cold]
#[inline(never)]
fn report(name: &str, v: &[f64], limit: f64) -> Option<String> {
    let (i, x) = v
        .iter()
        .enumerate()
        .find(|&(_, &x)| out_of_bounds(x, limit))?;
    Some(format!(
        "{name}[{i}] = {x} (non-finite or |.| > divergence_limit = {limit})"
    ))
}

#[inline]
pub(super) fn check_summaries(s: &[AdaptiveSummary], limit: f64) -> Option<String> {
    for (i, a) in s.iter().enumerate() {
        if a.eps_hat.is_nan() || a.eps_hat.abs() > limit {
            return Some(format!(
                "eps_hat of sub-controller {i} = {} (non-finite or |.| > divergence_limit = {limit})",
                a.eps_hat
            ));
        }
        if a.weight_norm.is_nan() || a.weight_norm.abs() > limit {
            return Some(format!(
                "|Theta_hat|_F of sub-controller {i} = {} (non-finite or |.| > divergence_limit = {limit})",
                a.weight_norm
            ));
        }
    }
    None
}
