//! The progress bar of a long run on a terminal.
//!
//! The loop's side is one relaxed atomic store per sample
//! ([`ProgressCounter`], a recorder); a thread of its own reads the count
//! ten times a second and draws the bar (indicatif), so drawing never
//! runs, nor allocates, in the loop.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressState, ProgressStyle};
use sim::SimError;
use sim::record::{Recorder, SampleRecord};

/// Counts the recorded samples for a [`ProgressBarThread`].
#[derive(Debug, Clone, Default)]
pub struct ProgressCounter(Arc<AtomicU64>);

impl ProgressCounter {
    /// Samples recorded so far.
    pub fn get(&self) -> u64 {
        self.0.load(Ordering::Relaxed)
    }
}

impl Recorder for ProgressCounter {
    fn wants_summaries(&self, _k: u64, _n_samples: u64) -> bool {
        false
    }

    #[inline]
    fn record(&mut self, s: &SampleRecord<'_>) -> Result<(), SimError> {
        self.0.store(s.k + 1, Ordering::Relaxed);
        Ok(())
    }
}

/// A bar on stderr (hidden if stderr is not a terminal) showing samples,
/// simulated time, rate and ETA, until [`finish`](Self::finish).
#[derive(Debug)]
pub struct ProgressBarThread {
    done: Arc<AtomicBool>,
    handle: Option<JoinHandle<()>>,
}

impl ProgressBarThread {
    /// Draw the progress of `counter` towards `n_samples` samples of `ts` seconds.
    pub fn spawn(counter: ProgressCounter, n_samples: u64, ts: f64) -> Self {
        let done = Arc::new(AtomicBool::new(false));
        let stop = Arc::clone(&done);
        let handle = std::thread::spawn(move || {
            let bar = ProgressBar::with_draw_target(Some(n_samples), ProgressDrawTarget::stderr());
            bar.set_style(style(ts, n_samples));
            while !stop.load(Ordering::Relaxed) {
                bar.set_position(counter.get());
                std::thread::sleep(Duration::from_millis(100));
            }
            bar.finish_and_clear();
        });
        Self {
            done,
            handle: Some(handle),
        }
    }

    /// Remove the bar and end its thread.
    pub fn finish(mut self) {
        self.stop();
    }

    fn stop(&mut self) {
        self.done.store(true, Ordering::Relaxed);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

impl Drop for ProgressBarThread {
    fn drop(&mut self) {
        self.stop();
    }
}

/// `[####----] 1,234,567/6,000,000 samples  t = 123.4 / 600.0 s  2.1M samples/s  ETA 2s`.
fn style(ts: f64, n_samples: u64) -> ProgressStyle {
    let total = n_samples as f64 * ts;
    let template = "[{bar:30}] {human_pos}/{human_len} samples  t = {sim_t} / {sim_total}  {per_sec}  ETA {eta}";
    ProgressStyle::with_template(template)
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .with_key(
            "sim_t",
            move |s: &ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = write!(w, "{:.1}", s.pos() as f64 * ts);
            },
        )
        .with_key(
            "sim_total",
            move |_: &ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = write!(w, "{total:.1} s");
            },
        )
        .progress_chars("#>-")
}
