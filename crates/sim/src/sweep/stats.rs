//! Summary statistics of a study's rows, per controller and metric.
//!
//! Over the *completed* rows of a controller (a diverged run's metrics
//! cover only the samples before the divergence, an invalid or failed one
//! has none; the status counts say how many there were), and over the
//! finite values only: `n`, the `mean` (summed in case order), `p50` and
//! `p95` (nearest rank: the `ceil(p n / 100)`-th smallest value, no
//! interpolation) and the `worst` (the largest: every metric is an error,
//! a torque or a cost). The same rows give the same bits whatever order
//! they were computed in, as the rows are sorted first.

use serde::Serialize;

use super::CaseRow;
use crate::headline::CaseStatus;

/// The statistics of one metric.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MetricStats {
    /// Number of values.
    pub n: u64,
    /// Their mean (`None` when `n = 0`).
    pub mean: Option<f64>,
    /// The median, by nearest rank.
    pub p50: Option<f64>,
    /// The 95th percentile, by nearest rank.
    pub p95: Option<f64>,
    /// The largest value.
    pub worst: Option<f64>,
}

impl MetricStats {
    /// The statistics of `values` (non-finite values are left out).
    pub fn of(values: &[f64]) -> Self {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        let n = v.len();
        if n == 0 {
            return Self {
                n: 0,
                mean: None,
                p50: None,
                p95: None,
                worst: None,
            };
        }
        let mean = v.iter().sum::<f64>() / n as f64;
        v.sort_by(f64::total_cmp);
        let rank = |p: usize| v[(p * n).div_ceil(100).clamp(1, n) - 1];
        Self {
            n: n as u64,
            mean: Some(mean),
            p50: Some(rank(50)),
            p95: Some(rank(95)),
            worst: Some(v[n - 1]),
        }
    }
}

/// How many rows of a controller ended in each way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct StatusCounts {
    /// Every sample ran.
    pub completed: u64,
    /// Stopped by the divergence checks.
    pub diverged: u64,
    /// Refused before the first step.
    pub invalid: u64,
    /// Stopped by an error.
    pub failed: u64,
}

impl StatusCounts {
    /// Count one row.
    pub fn add(&mut self, status: CaseStatus) {
        match status {
            CaseStatus::Completed => self.completed += 1,
            CaseStatus::Diverged => self.diverged += 1,
            CaseStatus::Invalid => self.invalid += 1,
            // An interrupted row is never a result; counted as failed if
            // one is given.
            CaseStatus::Failed | CaseStatus::Interrupted => self.failed += 1,
        }
    }

    /// The rows that did not complete.
    pub fn failures(&self) -> u64 {
        self.diverged + self.invalid + self.failed
    }

    /// Every row counted.
    pub fn total(&self) -> u64 {
        self.completed + self.failures()
    }
}

/// One controller's summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControllerSummary {
    /// The controller's label.
    pub controller: String,
    /// How its rows ended.
    pub counts: StatusCounts,
    /// `(metric, statistics)` in the order of [`metric_names`].
    pub metrics: Vec<(String, MetricStats)>,
}

/// Every metric name of `rows` (sorted), in order of first appearance.
pub fn metric_names(rows: &[CaseRow]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for r in rows {
        for (n, _) in &r.metrics {
            if !names.contains(n) {
                names.push(n.clone());
            }
        }
    }
    names
}

/// The summary of each of `controllers` (labels, indexed by
/// [`CaseRow::controller`]) over `rows`, which must be sorted by (case,
/// controller).
pub fn summarize(controllers: &[String], rows: &[CaseRow]) -> Vec<ControllerSummary> {
    let names = metric_names(rows);
    controllers
        .iter()
        .enumerate()
        .map(|(c, label)| {
            let mine: Vec<&CaseRow> = rows.iter().filter(|r| r.controller == c).collect();
            let mut counts = StatusCounts::default();
            for r in &mine {
                counts.add(r.status);
            }
            let metrics = names
                .iter()
                .map(|name| {
                    let values: Vec<f64> = mine
                        .iter()
                        .filter(|r| r.status == CaseStatus::Completed)
                        .filter_map(|r| r.metric(name))
                        .collect();
                    (name.clone(), MetricStats::of(&values))
                })
                .collect();
            ControllerSummary {
                controller: label.clone(),
                counts,
                metrics,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    // Law: nearest-rank percentiles pick data values; non-finite values
    // are left out; no value gives no statistics.
    use super::*;

    #[test]
    fn nearest_rank() {
        let v: Vec<f64> = (1..=20).map(f64::from).collect();
        let s = MetricStats::of(&v);
        assert_eq!(
            (s.n, s.p50, s.p95, s.worst),
            (20, Some(10.0), Some(19.0), Some(20.0))
        );
        assert_eq!(s.mean, Some(10.5));
        let s = MetricStats::of(&[3.0, f64::NAN, 1.0]);
        assert_eq!((s.n, s.p50, s.p95), (2, Some(1.0), Some(3.0)));
        assert_eq!(MetricStats::of(&[]).mean, None);
    }
}
