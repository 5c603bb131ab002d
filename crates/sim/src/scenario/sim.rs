//! `[sim]`: time discretization and run control.

use serde::{Deserialize, Serialize};

use crate::integrate::IntegratorKind;

/// The plant integrator, as scenario files spell it: `"rk4"` or `"euler"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IntegratorSpec {
    /// Classical RK4 (the paper scenario).
    #[default]
    Rk4,
    /// Forward Euler (first order, for comparison).
    Euler,
}

impl From<IntegratorSpec> for IntegratorKind {
    fn from(s: IntegratorSpec) -> Self {
        match s {
            IntegratorSpec::Rk4 => IntegratorKind::Rk4,
            IntegratorSpec::Euler => IntegratorKind::Euler,
        }
    }
}

/// Which loop steps the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunnerSpec {
    /// Sampled-data controller, zero-order hold (the paper scenario).
    #[default]
    Sampled,
    /// Adaptive state integrated with the plant (the paper's analysis).
    Continuous,
}

/// Time discretization and run control (`[sim]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimSpec {
    /// Controller sample period `Ts` (s). Paper: 1e-4 (10 kHz; at 1 kHz the
    /// swing loop is unstable).
    pub ts: f64,
    /// Plant integrator steps per sample. Paper: 1.
    pub substeps: usize,
    /// Run length (s), a whole number of samples. Paper: 60.
    pub duration: f64,
    /// Time-series row every this many samples (plus the last). Paper: 100
    /// (10 ms).
    pub log_every: u64,
    /// Length of the final window for "last window" metrics (s). Paper: 10.
    /// A window longer than the run covers the whole run.
    pub window: f64,
    /// Sampled-data or continuous-time loop. Paper: sampled.
    pub runner: RunnerSpec,
    /// Plant integrator. Paper: rk4.
    pub integrator: IntegratorSpec,
    /// `|q|`, `|qd|` or `|u|` above this stops the run as diverged. Default
    /// 1e6 (far above any sane state of a lab robot).
    pub divergence_limit: f64,
    /// Run even if `Ts K_i / M_min >= 2` (the sampled loop is then expected
    /// to diverge). Default false.
    pub allow_unstable_sampling: bool,
}

impl Default for SimSpec {
    fn default() -> Self {
        Self {
            ts: 1e-4,
            substeps: 1,
            duration: 60.0,
            log_every: 100,
            window: 10.0,
            runner: RunnerSpec::Sampled,
            integrator: IntegratorSpec::Rk4,
            divergence_limit: 1e6,
            allow_unstable_sampling: false,
        }
    }
}
