//! How large a run will be, known before its first step: samples, wall
//! time and output size, and the limits above which the tool refuses.
//!
//! The wall time and the bytes per row are measured on a trial: the same
//! scenario, built afresh, run for its first [`TRIAL_SAMPLES`] samples with
//! the metrics and the CSV formatting (written nowhere), on one thread.

use std::fmt;
use std::time::Instant;

use sim::SimError;
use sim::metrics::MetricsRecorder;
use sim::scenario::Scenario;

use crate::output::timeseries::{Columns, CsvSizer};

/// Samples of the trial run (fewer if the run is shorter).
pub const TRIAL_SAMPLES: u64 = 20_000;

/// What a run will cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Samples `N`.
    pub samples: u64,
    /// Sample period `Ts` (s).
    pub ts: f64,
    /// Rows of `timeseries.csv`.
    pub rows: u64,
    /// Bytes of `timeseries.csv`, from the trial's bytes per row (the other
    /// files are a few hundred kB at most).
    pub output_bytes: u64,
    /// Wall time of the loop with its recording (s), from the trial's time
    /// per sample on one thread.
    pub wall_s: f64,
    /// Samples the trial ran.
    pub trial_samples: u64,
}

/// The largest run the tool starts without being told to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Most samples. Default `1e10` (11.6 days simulated at the paper's 10 kHz).
    pub max_samples: u64,
    /// Most bytes of output. Default 10 GB.
    pub max_output_bytes: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_samples: 10_000_000_000,
            max_output_bytes: 10_000_000_000,
        }
    }
}

impl Estimate {
    /// Estimate the run of the resolved scenario `resolved`, whose time
    /// series has `columns`.
    ///
    /// Errors: those of building the scenario (it was built once already, so
    /// none in practice) and of the trial run (a refused reference point).
    pub fn of(resolved: &Scenario, columns: &Columns) -> Result<Self, SimError> {
        let mut trial = resolved.build()?;
        let (samples, ts, log_every) = (trial.n_samples(), trial.loop_cfg.ts, trial.log_every);
        let trial_samples = samples.min(TRIAL_SAMPLES);
        trial.loop_cfg.n_samples = trial_samples;
        let mut metrics =
            MetricsRecorder::new(columns.dof(), columns.task_dim(), trial_samples, 0, ts);
        let mut sizer = CsvSizer::new(columns.clone(), log_every);
        let started = Instant::now();
        let outcome = trial.run(&mut (&mut metrics, &mut sizer))?;
        let elapsed = started.elapsed().as_secs_f64();
        let rows = logged_rows(samples, log_every);
        let bytes_per_row = if sizer.rows > 0 {
            sizer.bytes as f64 / sizer.rows as f64
        } else {
            // A trial that diverged at once: every value at its longest.
            25.0 * columns.len() as f64
        };
        Ok(Self {
            samples,
            ts,
            rows,
            output_bytes: sizer.header_bytes() + (rows as f64 * bytes_per_row) as u64,
            wall_s: elapsed / outcome.samples_run.max(1) as f64 * samples as f64,
            trial_samples,
        })
    }

    /// Whether the run is above `limits`.
    pub fn exceeds(&self, limits: &Limits) -> bool {
        self.samples > limits.max_samples || self.output_bytes > limits.max_output_bytes
    }
}

/// Rows of a run of `n` samples logged every `log_every` (plus the last).
pub fn logged_rows(n: u64, log_every: u64) -> u64 {
    let every = log_every.max(1);
    let multiples = n.div_ceil(every);
    // The last sample N - 1 is logged too; it is a multiple or one more row.
    if n > 0 && !(n - 1).is_multiple_of(every) {
        multiples + 1
    } else {
        multiples
    }
}

impl fmt::Display for Estimate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} samples ({} simulated), about {} of wall time and {} of output",
            Count(self.samples),
            Seconds(self.samples as f64 * self.ts),
            Seconds(self.wall_s),
            Bytes(self.output_bytes)
        )
    }
}

impl fmt::Display for Limits {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} samples, {} of output",
            Count(self.max_samples),
            Bytes(self.max_output_bytes)
        )
    }
}

/// A count with thousands separators: `600,000`.
pub struct Count(pub u64);

impl fmt::Display for Count {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let digits = self.0.to_string();
        for (i, c) in digits.chars().enumerate() {
            if i > 0 && (digits.len() - i).is_multiple_of(3) {
                f.write_str(",")?;
            }
            write!(f, "{c}")?;
        }
        Ok(())
    }
}

/// A size in decimal units: `18.2 MB`.
pub struct Bytes(pub u64);

impl fmt::Display for Bytes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let units = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
        let mut v = self.0 as f64;
        let mut u = 0;
        while v >= 1000.0 && u + 1 < units.len() {
            v /= 1000.0;
            u += 1;
        }
        if u == 0 {
            write!(f, "{} B", self.0)
        } else {
            write!(f, "{v:.1} {}", units[u])
        }
    }
}

/// A duration in the largest fitting unit: `0.15 s`, `12 min`, `3.2 days`.
pub struct Seconds(pub f64);

impl fmt::Display for Seconds {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = self.0;
        if !s.is_finite() {
            write!(f, "{s} s")
        } else if s < 100.0 {
            write!(f, "{s:.2} s")
        } else if s < 6000.0 {
            write!(f, "{:.1} min", s / 60.0)
        } else if s < 172_800.0 {
            write!(f, "{:.1} h", s / 3600.0)
        } else if s < 3.156e9 {
            write!(f, "{:.1} days", s / 86_400.0)
        } else {
            write!(f, "{:.1e} years", s / 3.156e7)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::timeseries::is_logged;

    #[test]
    fn logged_rows_counts_the_logged_samples() {
        for n in 0..300 {
            for every in 1..25 {
                let counted = (0..n).filter(|&k| is_logged(k, n, every)).count() as u64;
                assert_eq!(logged_rows(n, every), counted, "n = {n}, every = {every}");
            }
        }
    }

    #[test]
    fn human_units() {
        assert_eq!(Count(0).to_string(), "0");
        assert_eq!(Count(999).to_string(), "999");
        assert_eq!(Count(600_000).to_string(), "600,000");
        assert_eq!(Count(1_234_567_890).to_string(), "1,234,567,890");
        assert_eq!(Bytes(999).to_string(), "999 B");
        assert_eq!(Bytes(3_900_000).to_string(), "3.9 MB");
        assert_eq!(Bytes(65_000_000_000_000).to_string(), "65.0 TB");
        assert_eq!(Seconds(0.15).to_string(), "0.15 s");
        assert_eq!(Seconds(720.0).to_string(), "12.0 min");
        assert_eq!(Seconds(7200.0).to_string(), "2.0 h");
        assert_eq!(Seconds(864_000.0).to_string(), "10.0 days");
    }
}
