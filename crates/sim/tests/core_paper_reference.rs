//! Law checked: the project reproduces the paper scenario exactly as
//! `docs/paper-scenario.md` fixes it. Every value of its "Reference values" table
//! (from an independent implementation) is matched to
//! |a - b| <= 1e-9 |b| + 1e-15, and q(60 s), printed to 12 digits, to
//! |a - b| <= 5e-13 + 1e-9 |b|. The baselines pd, pd-smc and nn-plain run the
//! same 60 s loop to completion with finite metrics, and two runs of the
//! paper scenario are bit-identical.

mod core_support;

use core_support::at_rest;
use std::sync::OnceLock;
use std::time::Instant;

use adaptive_ctrl::paper::{PaperVariant, controller};
use robot_model::{CylindricalParams, CylindricalRobot};
use sim::metrics::{DEFAULT_WINDOW_S, Metrics, MetricsRecorder};
use sim::plant::Plant;
use sim::robot::AnyRobot;
use sim::runner::{LoopConfig, RunOutcome, RunStatus, run_sampled};
use sim::trajectory::{AnyTrajectory, paper_path};

/// Run the paper scenario (60 s, Ts = 1e-4, RK4 one substep,
/// q(0) = [0.3, 0.7, 0.1], qd(0) = 0) with `variant`.
fn run(variant: PaperVariant) -> (RunOutcome, Metrics) {
    let start = Instant::now();
    let robot = CylindricalRobot::new(CylindricalParams::paper()).unwrap();
    let plant = Plant::ideal(AnyRobot::Cylindrical(robot.clone())).unwrap();
    let path = AnyTrajectory::Task(paper_path(AnyRobot::Cylindrical(robot)));
    let mut ctrl = controller(variant).unwrap();
    let cfg = LoopConfig::paper();
    assert_eq!((cfg.ts, cfg.substeps, cfg.n_samples), (1e-4, 1, 600_000));
    let mut rec = MetricsRecorder::with_window(3, 3, cfg.n_samples, cfg.ts, DEFAULT_WINDOW_S);
    let out = run_sampled(
        &at_rest(&plant, &path, &[0.3, 0.7, 0.1]),
        &mut ctrl,
        &cfg,
        &mut rec,
    )
    .unwrap();
    let m = rec.finish(&out);
    eprintln!(
        "{variant}: 600,000 samples in {:.2} s",
        start.elapsed().as_secs_f64()
    );
    (out, m)
}

fn paper_run() -> &'static (RunOutcome, Metrics) {
    static RUN: OnceLock<(RunOutcome, Metrics)> = OnceLock::new();
    RUN.get_or_init(|| run(PaperVariant::Nn))
}

fn check(name: &str, got: f64, want: f64, rel: f64, abs: f64) -> Option<String> {
    let tol = rel * want.abs() + abs;
    let err = (got - want).abs();
    eprintln!(
        "{name:<28} {got:.12e} vs {want:.12e}: |diff| / |want| = {:.2e}",
        err / want.abs()
    );
    (err.is_nan() || err > tol).then(|| {
        format!("{name}: got {got:.15e}, want {want:.15e}, |diff| = {err:.3e} > {tol:.3e}")
    })
}

#[test]
fn paper_scenario_reproduces_every_reference_value() {
    let (out, m) = paper_run();
    assert_eq!(out.status, RunStatus::Completed);
    assert_eq!(
        (m.samples, m.window_start_k, m.window_samples),
        (600_000, 500_000, 100_000)
    );
    assert_eq!(out.t_end, 60.0);
    let (rel, abs) = (1e-9, 1e-15);
    let mut failures: Vec<String> = [
        check(
            "gamma RMS error, last 10 s",
            m.joint_rms_window[0],
            2.4739581436e-05,
            rel,
            abs,
        ),
        check(
            "psi RMS error, last 10 s",
            m.joint_rms_window[1],
            1.9885175324e-06,
            rel,
            abs,
        ),
        check(
            "z RMS error, last 10 s",
            m.joint_rms_window[2],
            2.2763719772e-03,
            rel,
            abs,
        ),
        check(
            "z RMS error, whole run",
            m.joint_rms[2],
            5.9720970750e-03,
            rel,
            abs,
        ),
        check(
            "psi chattering, whole run",
            m.chattering[1],
            1.8444174180e-02,
            rel,
            abs,
        ),
        check(
            "NN1 eps_hat final",
            m.eps_hat_final[0],
            2.0019533593e-02,
            rel,
            abs,
        ),
        check(
            "NN1 |Theta_hat|_F final",
            m.weight_norm_final[0],
            1.6548970184e-03,
            rel,
            abs,
        ),
        check(
            "NN2 eps_hat final",
            m.eps_hat_final[1],
            1.2207234129e+00,
            rel,
            abs,
        ),
        check(
            "NN2 |Theta_hat|_F final",
            m.weight_norm_final[1],
            1.4422197425e+00,
            rel,
            abs,
        ),
        check("gamma(60 s)", out.q[0], 0.282852796128, 1e-9, 5e-13),
        check("psi(60 s)", out.q[1], 0.785400188429, 1e-9, 5e-13),
        check("z(60 s)", out.q[2], 1.297974116817, 1e-9, 5e-13),
    ]
    .into_iter()
    .flatten()
    .collect();
    // The metrics' q is the outcome's.
    if m.q_final != out.q {
        failures.push("metrics q_final differs from the outcome".into());
    }
    assert!(
        failures.is_empty(),
        "{} mismatches:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn paper_scenario_is_bit_identical_across_runs() {
    let (out1, m1) = paper_run();
    let (out2, m2) = run(PaperVariant::Nn);
    assert_eq!(bits(&out1.q), bits(&out2.q));
    assert_eq!(bits(&out1.qd), bits(&out2.qd));
    assert_eq!(bits(&out1.state), bits(&out2.state));
    // Every metric, bit for bit (serialized with full precision).
    assert_eq!(
        serde_json::to_string(m1).unwrap(),
        serde_json::to_string(&m2).unwrap()
    );
    for (a, b) in m1
        .joint_rms
        .iter()
        .zip(&m2.joint_rms)
        .chain(m1.chattering.iter().zip(&m2.chattering))
    {
        assert_eq!(a.to_bits(), b.to_bits());
    }
}

fn baseline(variant: PaperVariant) {
    let (out, m) = run(variant);
    assert_eq!(out.status, RunStatus::Completed, "{variant}");
    assert_eq!(m.samples, 600_000);
    let all = m
        .joint_rms
        .iter()
        .chain(&m.joint_rms_window)
        .chain(&m.task_rms)
        .chain(&m.max_abs_u)
        .chain(&m.effort)
        .chain(&m.chattering)
        .chain(&m.eps_hat_final)
        .chain(&m.weight_norm_final)
        .chain(&out.q)
        .chain(&out.state);
    for x in all {
        assert!(x.is_finite(), "{variant}: non-finite metric");
    }
    // Tracking: the reference is followed (errors well below the path's size).
    assert!(
        m.joint_rms_window.iter().all(|&e| e < 0.05),
        "{variant}: {:?}",
        m.joint_rms_window
    );
    match variant {
        PaperVariant::Pd => assert!(
            m.eps_hat_final
                .iter()
                .chain(&m.weight_norm_final)
                .all(|&x| x == 0.0)
        ),
        PaperVariant::PdSmc => {
            assert!(m.weight_norm_final.iter().all(|&x| x == 0.0));
            assert!(m.eps_hat_final.iter().all(|&x| x > 0.0));
        }
        _ => assert!(m.weight_norm_final.iter().all(|&x| x > 0.0)),
    }
}

#[test]
fn baseline_pd_completes() {
    baseline(PaperVariant::Pd);
}

#[test]
fn baseline_pd_smc_completes() {
    baseline(PaperVariant::PdSmc);
}

#[test]
fn baseline_nn_plain_completes() {
    baseline(PaperVariant::NnPlain);
}
