//! Laws checked: with the paper controller, a sampled loop made unstable
//! (Ts K / m_R > 2 on the linear stroke joint: Ts = 1e-3 s, K = 2500) stops
//! with `Diverged` at the first sample whose state or torque is non-finite or
//! above the divergence limit, names that quantity, and every sample recorded
//! before it is finite. And the finding that motivates the 10 kHz sample rate:
//! at Ts = 1e-3 s with the paper gains (Ts K / I(gamma) ~ 3 > 2 on the swing
//! joint) the run does not blow up (the centrifugal coupling pushes gamma out
//! until I(gamma) restores Ts K / I < 2) but it stops tracking: the reach
//! error is four orders of magnitude above the 10 kHz run's and the torques
//! reach 1e4 N m.

mod core_support;

use adaptive_ctrl::paper::{PaperGains, PaperVariant, controller, controller_with};
use core_support::at_rest;
use robot_model::{CylindricalParams, CylindricalRobot};
use sim::metrics::MetricsRecorder;
use sim::plant::Plant;
use sim::robot::AnyRobot;
use sim::runner::{LoopConfig, RunStatus, run_sampled};
use sim::trajectory::{AnyTrajectory, paper_path};
use sim::{Recorder, SampleRecord, SimError};

fn setup() -> (Plant<AnyRobot>, AnyTrajectory) {
    let robot = CylindricalRobot::new(CylindricalParams::paper()).unwrap();
    (
        Plant::ideal(AnyRobot::Cylindrical(robot.clone())).unwrap(),
        AnyTrajectory::Task(paper_path(AnyRobot::Cylindrical(robot))),
    )
}

/// Checks every recorded sample is finite and within the limit; counts them.
struct FiniteCheck {
    n: u64,
    limit: f64,
}
impl Recorder for FiniteCheck {
    fn record(&mut self, s: &SampleRecord<'_>) -> Result<(), SimError> {
        let vals = s.q.iter().chain(s.qd).chain(s.u).chain(s.p);
        assert!(
            vals.into_iter()
                .all(|x| x.is_finite() && x.abs() <= self.limit),
            "sample {}",
            s.k
        );
        assert!(
            s.summaries
                .iter()
                .all(|a| a.eps_hat.is_finite() && a.weight_norm.is_finite())
        );
        self.n += 1;
        Ok(())
    }
}

#[test]
fn huge_gain_at_1_khz_diverges_with_a_named_quantity() {
    let (plant, path) = setup();
    let gains = PaperGains {
        k: 2500.0,
        ..PaperGains::PAPER
    };
    let mut ctrl = controller_with(PaperVariant::Nn, &gains).unwrap();
    let cfg = LoopConfig {
        ts: 1e-3,
        n_samples: 60_000,
        ..LoopConfig::paper()
    };
    let mut rec = FiniteCheck {
        n: 0,
        limit: cfg.divergence_limit,
    };
    let out = run_sampled(
        &at_rest(&plant, &path, &[0.3, 0.7, 0.1]),
        &mut ctrl,
        &cfg,
        &mut rec,
    )
    .unwrap();
    let RunStatus::Diverged { k, t, reason } = &out.status else {
        panic!("{:?}", out.status)
    };
    assert!(*k > 0 && *k < 1_000, "k = {k}");
    assert_eq!(*t, *k as f64 * cfg.ts);
    assert_eq!((out.samples_run, rec.n), (*k, *k));
    let named = ["q[", "qd[", "u[", "eps_hat", "|Theta_hat|_F"]
        .iter()
        .any(|n| reason.starts_with(n));
    assert!(named && reason.contains("divergence_limit"), "{reason}");
}

#[test]
fn paper_gains_at_1_khz_lose_tracking_without_blowing_up() {
    let (plant, path) = setup();
    let mut ctrl = controller(PaperVariant::Nn).unwrap();
    let cfg = LoopConfig {
        ts: 1e-3,
        n_samples: 60_000,
        ..LoopConfig::paper()
    };
    let mut rec = MetricsRecorder::with_window(3, 3, cfg.n_samples, cfg.ts, 10.0);
    let out = run_sampled(
        &at_rest(&plant, &path, &[0.3, 0.7, 0.1]),
        &mut ctrl,
        &cfg,
        &mut rec,
    )
    .unwrap();
    let m = rec.finish(&out);
    assert_eq!(out.status, RunStatus::Completed);
    // 10 kHz: gamma RMS (last 10 s) 2.47e-5 m (`docs/paper-scenario.md`); here > 1e-2 m.
    assert!(m.joint_rms_window[0] > 1e-2, "{:?}", m.joint_rms_window);
    assert!(m.max_abs_u[1] > 1e4, "{:?}", m.max_abs_u);
}
