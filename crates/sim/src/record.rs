//! What the runner hands to recorders at every sample.

use adaptive_ctrl::AdaptiveSummary;

/// One controller sample `k` at `t_k = k Ts`, as recorders see it.
///
/// Everything refers to the instant `t_k`: the true plant state, the
/// reference, the torque `u_k` held over `[t_k, t_k + Ts]`, and the adaptive
/// summaries *before* the update at this sample (those that produced `u_k`,
/// `docs/paper-scenario.md` "Conventions of the reported quantities").
#[derive(Debug, Clone, Copy)]
pub struct SampleRecord<'a> {
    /// Sample index `k` (0-based).
    pub k: u64,
    /// Total number of samples `N` in the run (so a recorder knows the last one).
    pub n_samples: u64,
    /// Time `t_k` (s).
    pub t: f64,
    /// True joint positions `q(t_k)`.
    pub q: &'a [f64],
    /// True joint velocities `qd(t_k)`.
    pub qd: &'a [f64],
    /// Desired joint positions `q_d(t_k)`.
    pub q_d: &'a [f64],
    /// Desired joint velocities `qd_d(t_k)`.
    pub qd_d: &'a [f64],
    /// Task-space position of the true state, forward kinematics of `q`.
    pub p: &'a [f64],
    /// Desired task-space position `p_d(t_k)`.
    pub p_d: &'a [f64],
    /// Torque `u_k` applied over the sample (after actuator saturation).
    pub u: &'a [f64],
    /// One summary per adaptive sub-controller, before the update.
    pub summaries: &'a [AdaptiveSummary],
}

/// A sink for samples: metrics, a time-series file, nothing. The two-thread
/// loop calls a recorder on its worker thread, so it must be `Send` there.
pub trait Recorder {
    /// Take one sample. Called for every sample `k = 0..N-1`, in order.
    /// An I/O failure stops the run with the error.
    fn record(&mut self, s: &SampleRecord<'_>) -> Result<(), crate::SimError>;

    /// Whether the record of sample `k` (of `n_samples`) needs
    /// [`SampleRecord::summaries`]. Computing them costs a Frobenius norm of
    /// every network per sample, so a recorder that only logs some samples
    /// (or uses only the final summaries of the run's outcome) says so, and
    /// the runner hands it an empty slice for the other samples. Default:
    /// every sample.
    ///
    /// The answer must depend on `k` and `n_samples` only, not on what was
    /// recorded: the two-thread loop
    /// ([`SampledLoop::run_pipelined`](crate::runner::SampledLoop::run_pipelined))
    /// asks it for the samples ahead before it records the samples behind.
    fn wants_summaries(&self, k: u64, n_samples: u64) -> bool {
        let _ = (k, n_samples);
        true
    }
}

/// Discards everything (for benchmarks).
#[derive(Debug, Default, Clone, Copy)]
pub struct NullRecorder;

impl Recorder for NullRecorder {
    fn record(&mut self, _s: &SampleRecord<'_>) -> Result<(), crate::SimError> {
        Ok(())
    }
    fn wants_summaries(&self, _k: u64, _n_samples: u64) -> bool {
        false
    }
}

impl<A: Recorder, B: Recorder> Recorder for (A, B) {
    fn record(&mut self, s: &SampleRecord<'_>) -> Result<(), crate::SimError> {
        self.0.record(s)?;
        self.1.record(s)
    }
    fn wants_summaries(&self, k: u64, n_samples: u64) -> bool {
        self.0.wants_summaries(k, n_samples) || self.1.wants_summaries(k, n_samples)
    }
}

impl<R: Recorder + ?Sized> Recorder for &mut R {
    fn record(&mut self, s: &SampleRecord<'_>) -> Result<(), crate::SimError> {
        (**self).record(s)
    }
    fn wants_summaries(&self, k: u64, n_samples: u64) -> bool {
        (**self).wants_summaries(k, n_samples)
    }
}
