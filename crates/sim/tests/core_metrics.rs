//! Laws checked: the metrics are exactly the formulas of `docs/paper-scenario.md`
//! "Conventions" over every recorded sample: RMS = sqrt(mean e^2) and
//! max |e| per joint and per axis, whole run and window k >= N - round(W/Ts);
//! max |u|; effort Ts sum u^2; chattering mean_{k=1..N-1} |u_k - u_{k-1}|
//! (divisor N - 1) and its window variant over k in the window (the first
//! difference reaching back before the window); final eps_hat, |Theta|_F and
//! q come from the run outcome; a record of the wrong dimensions is a typed
//! error. Expected values are worked out by hand below.

use adaptive_ctrl::AdaptiveSummary;
use proptest::prelude::*;
use sim::metrics::{MetricsRecorder, window_start_k};
use sim::runner::{RunOutcome, RunStatus};
use sim::{Recorder, SampleRecord};

fn outcome() -> RunOutcome {
    RunOutcome {
        status: RunStatus::Completed,
        samples_run: 10,
        t_end: 5.0,
        q: vec![1.0, 2.0],
        qd: vec![3.0, 4.0],
        state: vec![],
        summaries: vec![
            AdaptiveSummary {
                eps_hat: 0.5,
                weight_norm: 1.5,
            },
            AdaptiveSummary {
                eps_hat: 0.25,
                weight_norm: 0.0,
            },
        ],
    }
}

/// Feed N = 10 samples: e = q - q_d = [k, -2k] (q_d = [1, 1]), task error
/// [1, k mod 2], u = [k^2, (-1)^k]; window k >= 7; Ts = 0.5.
fn synthetic() -> MetricsRecorder {
    let mut rec = MetricsRecorder::new(2, 2, 10, 7, 0.5);
    for k in 0..10u64 {
        let kf = k as f64;
        let q = [kf + 1.0, -2.0 * kf + 1.0];
        let q_d = [1.0, 1.0];
        let p = [3.0, 2.0 + (k % 2) as f64];
        let p_d = [2.0, 2.0];
        let u = [kf * kf, if k % 2 == 0 { 1.0 } else { -1.0 }];
        let s = SampleRecord {
            k,
            n_samples: 10,
            t: 0.5 * kf,
            q: &q,
            qd: &[0.0, 0.0],
            q_d: &q_d,
            qd_d: &[0.0, 0.0],
            p: &p,
            p_d: &p_d,
            u: &u,
            summaries: &[],
        };
        rec.record(&s).unwrap();
    }
    rec
}

#[test]
fn metrics_of_a_hand_computed_run() {
    let m = synthetic().finish(&outcome());
    // sum_{k=0..9} k^2 = 285; window k = 7, 8, 9: 49 + 64 + 81 = 194.
    let rms0 = (285.0f64 / 10.0).sqrt();
    assert_eq!(m.joint_rms, vec![rms0, (4.0 * 285.0f64 / 10.0).sqrt()]);
    assert_eq!(m.joint_max_abs, vec![9.0, 18.0]);
    assert_eq!(
        m.joint_rms_window,
        vec![(194.0f64 / 3.0).sqrt(), (4.0 * 194.0f64 / 3.0).sqrt()]
    );
    assert_eq!(m.joint_max_abs_window, vec![9.0, 18.0]);
    // Task: axis 0 error 1 always; axis 1 error k mod 2: 5 ones of 10, window 7, 8, 9 -> 2 of 3.
    assert_eq!(m.task_rms, vec![1.0, 0.5f64.sqrt()]);
    assert_eq!(m.task_max_abs, vec![1.0, 1.0]);
    assert_eq!(m.task_rms_window, vec![1.0, (2.0f64 / 3.0).sqrt()]);
    assert_eq!(m.task_max_abs_window, vec![1.0, 1.0]);
    assert_eq!(m.max_abs_u, vec![81.0, 1.0]);
    // sum k^4 = 15333; sum 1 = 10; times Ts = 0.5.
    assert_eq!(m.effort, vec![0.5 * 15333.0, 5.0]);
    // |k^2 - (k-1)^2| = 2k - 1, k = 1..9: sum 81 over 9 differences; window k = 7..9: 13 + 15 + 17 = 45 over 3.
    assert_eq!(m.chattering, vec![9.0, 2.0]);
    assert_eq!(m.chattering_window, vec![15.0, 2.0]);
    assert_eq!(
        (m.samples, m.window_samples, m.window_start_k, m.n_samples),
        (10, 3, 7, 10)
    );
    assert_eq!(m.eps_hat_final, vec![0.5, 0.25]);
    assert_eq!(m.weight_norm_final, vec![1.5, 0.0]);
    assert_eq!(m.q_final, vec![1.0, 2.0]);
    assert_eq!(m.qd_final, vec![3.0, 4.0]);
    assert!(m.completed && m.diverged_reason.is_none());
    assert_eq!(m.t_end, 5.0);
    // Serializable with named fields.
    let json = serde_json::to_value(&m).unwrap();
    assert_eq!(json["chattering_window"][0], 15.0);
}

#[test]
fn diverged_run_reports_the_reason() {
    let mut o = outcome();
    o.status = RunStatus::Diverged {
        k: 10,
        t: 5.0,
        reason: "qd[1] = inf".into(),
    };
    let m = synthetic().finish(&o);
    assert!(!m.completed);
    assert_eq!(m.diverged_reason.as_deref(), Some("qd[1] = inf"));
}

#[test]
fn window_start_is_n_minus_window_over_ts() {
    assert_eq!(window_start_k(600_000, 1e-4, 10.0), 500_000);
    assert_eq!(window_start_k(600_000, 1e-4, 0.0), 600_000);
    assert_eq!(window_start_k(100, 1.0, 1000.0), 0);
    assert_eq!(window_start_k(100, 1.0, f64::NAN), 0);
    let rec = MetricsRecorder::with_window(3, 3, 600_000, 1e-4, sim::metrics::DEFAULT_WINDOW_S);
    assert_eq!(rec.window_start(), 500_000);
}

#[test]
fn empty_run_gives_zeros_not_nan() {
    let m = MetricsRecorder::new(2, 2, 10, 7, 0.5).finish(&outcome());
    assert!(
        m.joint_rms
            .iter()
            .chain(&m.chattering)
            .chain(&m.task_rms_window)
            .all(|&x| x == 0.0)
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Constant error c and constant torque v: RMS = max = |c|, chattering 0,
    /// effort = N Ts v^2 (up to rounding of the plain sum).
    #[test]
    fn constant_signals(c in -10.0..10.0f64, v in -10.0..10.0f64, n in 2u64..200, w in 0u64..200) {
        let ws = w.min(n - 1);
        let mut rec = MetricsRecorder::new(1, 1, n, ws, 0.01);
        for k in 0..n {
            rec.record(&SampleRecord {
                k, n_samples: n, t: k as f64 * 0.01, q: &[c], qd: &[0.0], q_d: &[0.0], qd_d: &[0.0],
                p: &[c], p_d: &[0.0], u: &[v], summaries: &[],
            }).unwrap();
        }
        let m = rec.finish(&outcome());
        let tol = 1e-13 * c.abs();
        prop_assert!((m.joint_rms[0] - c.abs()).abs() <= tol);
        prop_assert!((m.joint_rms_window[0] - c.abs()).abs() <= tol);
        prop_assert!((m.task_rms[0] - c.abs()).abs() <= tol);
        prop_assert_eq!(m.joint_max_abs[0], c.abs());
        prop_assert_eq!(m.chattering[0], 0.0);
        prop_assert_eq!(m.chattering_window[0], 0.0);
        prop_assert!((m.effort[0] - n as f64 * 0.01 * v * v).abs() <= 1e-12 * (1.0 + v * v * n as f64));
        prop_assert_eq!(m.window_samples, n - ws);
    }
}

/// A record whose slices do not match the recorder's dof or task dimension
/// is refused with a typed error naming the slice, and counts for nothing.
#[test]
fn mismatched_record_is_a_typed_error() {
    let mut rec = MetricsRecorder::new(2, 2, 10, 7, 0.5);
    let (two, three) = ([0.5, 0.25], [0.5, 0.25, 1.0]);
    let good = SampleRecord {
        k: 0,
        n_samples: 10,
        t: 0.0,
        q: &two,
        qd: &two,
        q_d: &two,
        qd_d: &two,
        p: &two,
        p_d: &two,
        u: &two,
        summaries: &[],
    };
    for (field, bad) in [
        ("q", SampleRecord { q: &three, ..good }),
        (
            "q_d",
            SampleRecord {
                q_d: &three,
                ..good
            },
        ),
        (
            "u",
            SampleRecord {
                u: &two[..1],
                ..good
            },
        ),
        ("p", SampleRecord { p: &three, ..good }),
        ("p_d", SampleRecord { p_d: &[], ..good }),
    ] {
        match rec.record(&bad) {
            Err(sim::SimError::DimensionMismatch {
                field: f,
                expected: 2,
                ..
            }) => {
                assert_eq!(f, field)
            }
            other => panic!("{field}: {other:?}"),
        }
    }
    rec.record(&good).unwrap();
    let m = rec.finish(&outcome());
    assert_eq!(m.samples, 1, "only the good record counted");
    assert_eq!(m.joint_max_abs, vec![0.0, 0.0]);
}
