//! The runs behind the report's claims, each with a recorder that measures
//! what one claim needs: when the path error settles, how much of gravity
//! the network carries, how the weights grow.

use std::sync::atomic::AtomicBool;

use adaptive_ctrl::sgn;
use rayon::prelude::*;
use robot_model::RobotDynamics;
use sim::SimError;
use sim::metrics::{Metrics, MetricsRecorder};
use sim::record::{Recorder, SampleRecord};
use sim::robot::AnyRobot;
use sim::scenario::{RunControl, Scenario};

/// The bands of the path error (m) whose entry times the report gives.
pub const SETTLE_BANDS_M: [f64; 2] = [1e-3, 5e-3];

/// What the gravity measurement needs of the stroke joint's sub-controller.
#[derive(Debug, Clone, Copy)]
struct StrokeLoop {
    joint: usize,
    k: f64,
    lambda: f64,
    /// Index of its summary (its `eps_hat`).
    summary: usize,
}

/// Everything a traced run measures.
#[derive(Debug, Clone)]
pub struct Trace {
    /// The run's metrics.
    pub metrics: Metrics,
    /// Per band of [`SETTLE_BANDS_M`], the time from which `|p - p_d|`
    /// stays within it to the end (s); `None` if it is outside at the end.
    pub settle_t: [Option<f64>; 2],
    /// Time from which the network carries at least half of the stroke
    /// joint's gravity to the end (s), if it does.
    pub gravity_half_t: Option<f64>,
    /// The same for 90 %.
    pub gravity_90_t: Option<f64>,
    /// The network's share of the stroke joint's gravity at the last sample.
    pub gravity_share_end: Option<f64>,
    /// `(t, |Theta_hat|_F per sub-controller)` at the times asked for.
    pub weights: Vec<(f64, Vec<f64>)>,
}

struct TraceRecorder {
    robot: AnyRobot,
    stroke: Option<StrokeLoop>,
    weight_every: u64,
    g: Vec<f64>,
    last_outside: [Option<f64>; 2],
    below_half: Option<f64>,
    below_90: Option<f64>,
    share: Option<f64>,
    weights: Vec<(f64, Vec<f64>)>,
    ts: f64,
    seen_any: bool,
}

impl Recorder for TraceRecorder {
    fn record(&mut self, s: &SampleRecord<'_>) -> Result<(), SimError> {
        self.seen_any = true;
        let e2: f64 = s.p.iter().zip(s.p_d).map(|(a, b)| (a - b) * (a - b)).sum();
        for (band, last) in SETTLE_BANDS_M.iter().zip(&mut self.last_outside) {
            if libm::sqrt(e2) > *band {
                *last = Some(s.t);
            }
        }
        if let Some(z) = self.stroke {
            self.robot.gravity(s.q, &mut self.g);
            let j = z.joint;
            let ef = (s.qd[j] - s.qd_d[j]) + z.lambda * (s.q[j] - s.q_d[j]);
            let eps = s.summaries.get(z.summary).map_or(0.0, |a| a.eps_hat);
            // u = -R_hat - K e_f - eps_hat sgn(e_f): the network's output.
            let r_hat = -(s.u[j] + z.k * ef + eps * sgn(ef));
            let share = -r_hat / self.g[j];
            if share < 0.5 {
                self.below_half = Some(s.t);
            }
            if share < 0.9 {
                self.below_90 = Some(s.t);
            }
            self.share = Some(share);
        }
        if self.weight_every > 0
            && (s.k.is_multiple_of(self.weight_every) || s.k + 1 == s.n_samples)
        {
            self.weights
                .push((s.t, s.summaries.iter().map(|a| a.weight_norm).collect()));
        }
        Ok(())
    }
    fn wants_summaries(&self, k: u64, n_samples: u64) -> bool {
        self.stroke.is_some()
            || (self.weight_every > 0
                && (k.is_multiple_of(self.weight_every) || k + 1 == n_samples))
    }
}

/// One traced run: `scenario`, measuring weights every `weight_every_s`
/// seconds (0: never).
#[derive(Debug, Clone)]
pub struct Job {
    /// A label for the report.
    pub label: String,
    /// The scenario.
    pub scenario: Scenario,
    /// Spacing of the weight-norm samples (s); 0 for none.
    pub weight_every_s: f64,
}

/// Run `job` on this thread.
fn run(job: &Job, stop: Option<&AtomicBool>) -> Result<Trace, String> {
    let resolved = job.scenario.resolved().map_err(|e| e.to_string())?;
    let mut built = resolved.build().map_err(|e| e.to_string())?;
    let ts = built.loop_cfg.ts;
    // The stroke joint's loop, for the cylindrical robot's NN controllers.
    let cylinder = matches!(built.plant.robot(), AnyRobot::Cylindrical(_));
    let stroke = resolved
        .controller
        .parts
        .iter()
        .enumerate()
        .filter(|_| cylinder)
        .find(|(_, (_, p))| p.joints == [2] && p.network.is_some())
        .and_then(|(i, (_, p))| {
            Some(StrokeLoop {
                joint: 2,
                k: p.k.expand(1, "k").ok()?[0],
                lambda: p.lambda.expand(1, "lambda").ok()?[0],
                summary: i,
            })
        });
    let n = built.plant.robot().dof();
    let mut trace = TraceRecorder {
        robot: built.plant.robot().clone(),
        stroke,
        weight_every: if job.weight_every_s > 0.0 {
            libm::round(job.weight_every_s / ts) as u64
        } else {
            0
        },
        g: vec![0.0; n],
        last_outside: [None; 2],
        below_half: None,
        below_90: None,
        share: None,
        weights: Vec::new(),
        ts,
        seen_any: false,
    };
    let mut metrics = MetricsRecorder::new(
        n,
        built.axis_names().len(),
        built.n_samples(),
        built.window_start_k,
        ts,
    );
    let control = RunControl {
        pipeline: None,
        stop,
    };
    let outcome = {
        let mut rec = (&mut metrics, &mut trace);
        built
            .run_with(&mut rec, &control)
            .map_err(|e| e.to_string())?
    };
    let metrics = metrics.finish(&outcome);
    let end = metrics.t_end;
    let from = |last: Option<f64>| match last {
        None => Some(0.0),
        Some(t) if t + trace.ts < end - 0.5 * trace.ts => Some(t + trace.ts),
        Some(_) => None,
    };
    let on = trace.stroke.is_some() && trace.seen_any;
    Ok(Trace {
        settle_t: trace.last_outside.map(from),
        gravity_half_t: if on { from(trace.below_half) } else { None },
        gravity_90_t: if on { from(trace.below_90) } else { None },
        gravity_share_end: trace.share,
        weights: trace.weights,
        metrics,
    })
}

/// Run every job on a pool of `jobs` threads; results in the jobs' order.
pub fn run_all(
    list: &[Job],
    jobs: usize,
    stop: Option<&AtomicBool>,
) -> Result<Vec<Result<Trace, String>>, String> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| e.to_string())?;
    Ok(pool.install(|| {
        list.par_iter()
            .with_max_len(1)
            .map(|j| run(j, stop))
            .collect()
    }))
}
