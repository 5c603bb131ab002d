//! Laws checked (`docs/paper-scenario.md`, "Time discretization" and "Conventions of the reported quantities"):
//! sample k happens at t_k = k Ts; the record shows the true state, the
//! saturated u_k and the adaptive summaries *before* the update; the adaptive
//! state is stepped by forward Euler; the plant is integrated over
//! [t_k, t_k + Ts] with u_k held (checked on the stroke axis, whose exact
//! solution under a constant force is a parabola RK4 reproduces); final
//! summaries are after the last update at t_N = N Ts; noise only enters the
//! measurement and is reproducible; a divergence stops the run with a
//! reason naming the quantity and only finite samples recorded; bad setups
//! and recorder failures are typed errors; the continuous loop integrates
//! the adaptive state with the plant.

mod core_support;

use core_support::{FailingRecorder, ProbePd, VecRecorder, paper_robot};
use robot_model::{CylindricalParams, CylindricalRobot, Kinematics};
use sim::integrate::IntegratorKind;
use sim::plant::{Noise, PayloadChange, Plant, PlantEffects};
use sim::runner::{
    ContinuousLoop, LoopConfig, RunStatus, SampledLoop, StepResult, run_continuous, run_sampled,
};
use sim::trajectory::{JointSinusoids, SumOfSinusoids, TaskSpacePath, Wave};
use sim::{Recorder, SampleRecord, SimError};

const Q0: [f64; 3] = [0.3, 0.7, 0.1];
const G: f64 = 9.8;

fn joint_path() -> JointSinusoids<CylindricalRobot> {
    JointSinusoids::new(
        paper_robot(),
        vec![
            SumOfSinusoids::single(0.3, 0.02, 4.0, Wave::Sin),
            SumOfSinusoids::single(0.7, 0.3, 5.0, Wave::Cos),
            SumOfSinusoids::single(0.1, 0.1, 6.0, Wave::Sin),
        ],
    )
    .unwrap()
}

fn cfg(ts: f64, n: u64) -> LoopConfig {
    LoopConfig {
        ts,
        n_samples: n,
        ..LoopConfig::paper()
    }
}

/// A controller with no feedback and a constant torque `bias`.
fn open_loop(bias: [f64; 3]) -> ProbePd {
    let mut c = ProbePd::new(3, 0.0, 0.0);
    c.bias = bias.to_vec();
    c
}

#[test]
fn order_time_and_summaries_before_the_update() {
    let plant = Plant::ideal(paper_robot()).unwrap();
    let mut ctrl = ProbePd::new(3, 10.0, 20.0);
    let mut rec = VecRecorder::default();
    let (ts, n) = (1e-3, 50);
    let out = run_sampled(
        &plant,
        &mut ctrl,
        &joint_path(),
        None,
        &Q0,
        &[0.0; 3],
        &cfg(ts, n),
        &mut rec,
    )
    .unwrap();
    assert_eq!(out.status, RunStatus::Completed);
    assert_eq!(out.samples_run, n);
    assert_eq!(rec.rows.len(), n as usize);
    assert_eq!(out.t_end, n as f64 * ts);
    let mut state = 0.0;
    for (k, row) in rec.rows.iter().enumerate() {
        assert_eq!(row.k, k as u64);
        assert_eq!(row.n_samples, n);
        assert_eq!(row.t, k as f64 * ts);
        // The probe state after k forward-Euler updates with rate 1, before the update at k.
        assert_eq!(row.summaries[0].eps_hat, state);
        assert_eq!(row.summaries[0].weight_norm, 2.0 * state);
        state += ts * 1.0;
        // p = FK(q), p_d and q_d from the trajectory at t_k.
        let mut p = [0.0; 3];
        paper_robot().forward_kinematics(&row.q, &mut p);
        assert_eq!(row.p, p);
        let (qd0, ..) = SumOfSinusoids::single(0.3, 0.02, 4.0, Wave::Sin).eval(row.t);
        assert_eq!(row.q_d[0], qd0);
    }
    assert_eq!(rec.rows[0].q, Q0);
    // Final summaries are after the last update.
    assert_eq!(out.summaries[0].eps_hat, state);
    assert_eq!(out.state, vec![state]);
    // The controller last saw t_{N-1}.
    assert_eq!(ctrl.last_t, (n - 1) as f64 * ts);
}

#[test]
fn torque_is_held_over_the_sample() {
    // u_z = m_R g + 1 (m_R = 1): zdd = 1, so z(t) = z0 + t^2 / 2 exactly; no
    // swing motion, so gamma and psi stay at rest (h = 0).
    let plant = Plant::ideal(paper_robot()).unwrap();
    for substeps in [1, 3] {
        let mut ctrl = open_loop([0.0, 0.0, G + 1.0]);
        let mut rec = VecRecorder::default();
        let c = LoopConfig {
            substeps,
            ..cfg(1e-2, 100)
        };
        let out = run_sampled(
            &plant,
            &mut ctrl,
            &joint_path(),
            None,
            &Q0,
            &[0.0; 3],
            &c,
            &mut rec,
        )
        .unwrap();
        for row in &rec.rows {
            let z = Q0[2] + row.t * row.t / 2.0;
            assert!(
                (row.q[2] - z).abs() < 1e-14,
                "t = {}: z = {} vs {z}",
                row.t,
                row.q[2]
            );
            assert!((row.qd[2] - row.t).abs() < 1e-14);
            assert_eq!(&row.q[..2], &Q0[..2]);
            assert_eq!(row.u, vec![0.0, 0.0, G + 1.0]);
        }
        assert!((out.q[2] - (Q0[2] + 0.5)).abs() < 1e-13 && (out.qd[2] - 1.0).abs() < 1e-13);
    }
}

#[test]
fn saturation_is_applied_before_hold_and_record() {
    let plant = Plant::new(
        paper_robot(),
        PlantEffects {
            torque_limit: Some(vec![1.0, 1.0, G + 2.0]),
            ..PlantEffects::default()
        },
    )
    .unwrap();
    let mut ctrl = open_loop([0.0, 0.0, 1e3]);
    let mut rec = VecRecorder::default();
    let out = run_sampled(
        &plant,
        &mut ctrl,
        &joint_path(),
        None,
        &Q0,
        &[0.0; 3],
        &cfg(1e-2, 100),
        &mut rec,
    )
    .unwrap();
    assert!(rec.rows.iter().all(|r| r.u[2] == G + 2.0));
    // zdd = 2 with the clamped torque.
    assert!((out.q[2] - (Q0[2] + 1.0)).abs() < 1e-13);
}

#[test]
fn payload_change_switches_the_model_at_the_first_step_from_its_time() {
    let heavy = CylindricalRobot::new(CylindricalParams {
        m_r: 2.0,
        ..CylindricalParams::paper()
    })
    .unwrap();
    let plant = Plant::new(
        paper_robot(),
        PlantEffects {
            payload: Some(PayloadChange {
                t: 0.5,
                robot: heavy,
            }),
            ..PlantEffects::default()
        },
    )
    .unwrap();
    let mut ctrl = open_loop([0.0, 0.0, G + 1.0]);
    let mut rec = VecRecorder::default();
    run_sampled(
        &plant,
        &mut ctrl,
        &joint_path(),
        None,
        &Q0,
        &[0.0; 3],
        &cfg(1e-2, 100),
        &mut rec,
    )
    .unwrap();
    // Before 0.5 s: zdd = 1; after: zdd = (g + 1 - 2 g) / 2 = (1 - g) / 2.
    let a2 = (1.0 - G) / 2.0;
    for row in &rec.rows {
        let z = if row.t <= 0.5 {
            Q0[2] + row.t * row.t / 2.0
        } else {
            let s = row.t - 0.5;
            Q0[2] + 0.125 + 0.5 * s + a2 * s * s / 2.0
        };
        assert!(
            (row.q[2] - z).abs() < 1e-12,
            "t = {}: {} vs {z}",
            row.t,
            row.q[2]
        );
    }
}

#[test]
fn noise_enters_only_the_measurement_and_is_reproducible() {
    let plant = Plant::ideal(paper_robot()).unwrap();
    let run = |noise: Option<&Noise>| {
        let mut ctrl = ProbePd::new(3, 10.0, 5.0);
        let mut rec = VecRecorder::default();
        let out = run_sampled(
            &plant,
            &mut ctrl,
            &joint_path(),
            noise,
            &Q0,
            &[0.0; 3],
            &cfg(1e-3, 200),
            &mut rec,
        )
        .unwrap();
        (out, rec.rows)
    };
    let noise = Noise {
        q_std: vec![1e-3; 3],
        qd_std: vec![1e-2; 3],
        seed: 11,
    };
    let (a, ra) = run(Some(&noise));
    let (b, rb) = run(Some(&noise));
    let (c, _) = run(Some(&Noise {
        seed: 12,
        ..noise.clone()
    }));
    let (d, rd) = run(None);
    assert_eq!(ra, rb);
    assert_eq!(
        a.q.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        b.q.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
    assert_ne!(a.q, c.q);
    assert_ne!(a.q, d.q);
    // The record shows the true state: at k = 0 it is q0 exactly, the torque differs.
    assert_eq!(ra[0].q, Q0);
    assert_eq!(rd[0].q, Q0);
    assert_ne!(ra[0].u, rd[0].u);
}

#[test]
fn unstable_sampling_diverges_with_a_named_quantity() {
    // The stroke joint is linear (m_R zdd = u - m_R g): with u = -K e_f the
    // sampled velocity error is multiplied by (1 - Ts K / m_R) per sample, so
    // Ts K / m_R = 1e-3 * 2500 / 1 = 2.5 > 2 diverges geometrically (|.| = 1.5).
    // (The swing joint alone does not suffice as a divergence example: Ts K / I
    // > 2 makes it oscillate, the centrifugal force then drives gamma outwards
    // and the growing inertia I(gamma) restores Ts K / I < 2.)
    let plant = Plant::ideal(paper_robot()).unwrap();
    let mut ctrl = ProbePd::new(3, 10.0, 2500.0);
    let mut rec = VecRecorder::default();
    let out = run_sampled(
        &plant,
        &mut ctrl,
        &joint_path(),
        None,
        &Q0,
        &[0.0; 3],
        &cfg(1e-3, 60_000),
        &mut rec,
    )
    .unwrap();
    let RunStatus::Diverged { k, t, reason } = &out.status else {
        panic!("expected divergence, got {:?}", out.status)
    };
    assert!(*k < 1000, "k = {k}");
    assert_eq!(*t, *k as f64 * 1e-3);
    assert!(
        reason.starts_with("q[") || reason.starts_with("qd[") || reason.starts_with("u["),
        "{reason}"
    );
    assert!(reason.contains("divergence_limit"), "{reason}");
    assert_eq!(out.samples_run, *k);
    assert_eq!(rec.rows.len() as u64, *k);
    assert!(rec.rows.iter().all(|r| {
        r.q.iter()
            .chain(&r.qd)
            .chain(&r.u)
            .all(|x| x.is_finite() && x.abs() <= 1e6)
    }));
    // A stable gain on the same plant completes.
    let mut ctrl = ProbePd::new(3, 10.0, 100.0);
    let out = run_sampled(
        &plant,
        &mut ctrl,
        &joint_path(),
        None,
        &Q0,
        &[0.0; 3],
        &cfg(1e-3, 2_000),
        &mut VecRecorder::default(),
    )
    .unwrap();
    assert_eq!(out.status, RunStatus::Completed);
}

#[test]
fn divergence_limit_names_the_joint() {
    // zdd = 1 from z0 = 0.1 at rest: z = 0.1 + t^2 / 2 passes 10.995 between
    // t = 4.66 s (10.958) and 4.67 s (11.004), so at k = 467; the torque
    // (10.8), the other joints and qd (4.67) stay below the limit.
    let plant = Plant::ideal(paper_robot()).unwrap();
    let run = |n: u64| {
        let mut ctrl = open_loop([0.0, 0.0, G + 1.0]);
        let c = LoopConfig {
            divergence_limit: 10.995,
            ..cfg(1e-2, n)
        };
        let mut rec = VecRecorder::default();
        let out = run_sampled(
            &plant,
            &mut ctrl,
            &joint_path(),
            None,
            &Q0,
            &[0.0; 3],
            &c,
            &mut rec,
        )
        .unwrap();
        (out, rec.rows.len())
    };
    let (out, rows) = run(1000);
    match &out.status {
        RunStatus::Diverged { k, t, reason } => {
            assert!(reason.starts_with("q[2] = "), "{reason}");
            assert_eq!((*k, *t, rows), (467, 467.0 * 1e-2, 467));
        }
        s => panic!("{s:?}"),
    }
    assert_eq!(out.t_end, 467.0 * 1e-2);
    // The final state at t_N is checked too.
    let (out, rows) = run(467);
    assert!(
        matches!(&out.status, RunStatus::Diverged { k: 467, reason, .. } if reason.starts_with("q[2]")),
        "{:?}",
        out.status
    );
    assert_eq!(rows, 467);
    let (out, _) = run(466);
    assert_eq!(out.status, RunStatus::Completed);
}

#[test]
fn bad_setups_are_refused() {
    let plant = Plant::ideal(paper_robot()).unwrap();
    let path = joint_path();
    let try_run = |c: &LoopConfig, q0: &[f64], ctrl_dof: usize| {
        let mut ctrl = ProbePd::new(ctrl_dof, 1.0, 1.0);
        run_sampled(
            &plant,
            &mut ctrl,
            &path,
            None,
            q0,
            &[0.0; 3],
            c,
            &mut VecRecorder::default(),
        )
        .expect_err("refused")
    };
    let e = try_run(
        &LoopConfig {
            ts: 0.0,
            ..LoopConfig::paper()
        },
        &Q0,
        3,
    );
    assert!(
        matches!(e, SimError::InvalidParameter { field: "ts", value, .. } if value == 0.0),
        "{e}"
    );
    let e = try_run(
        &LoopConfig {
            substeps: 0,
            ..LoopConfig::paper()
        },
        &Q0,
        3,
    );
    assert!(
        matches!(
            e,
            SimError::InvalidCount {
                field: "substeps",
                value: 0,
                ..
            }
        ),
        "{e}"
    );
    let e = try_run(
        &LoopConfig {
            n_samples: 0,
            ..LoopConfig::paper()
        },
        &Q0,
        3,
    );
    assert!(
        matches!(
            e,
            SimError::InvalidCount {
                field: "n_samples",
                ..
            }
        ),
        "{e}"
    );
    let e = try_run(
        &LoopConfig {
            divergence_limit: f64::NAN,
            ..LoopConfig::paper()
        },
        &Q0,
        3,
    );
    assert!(
        matches!(
            e,
            SimError::InvalidParameter {
                field: "divergence_limit",
                ..
            }
        ),
        "{e}"
    );
    let e = try_run(&LoopConfig::paper(), &Q0[..2], 3);
    assert!(
        matches!(
            e,
            SimError::DimensionMismatch {
                field: "q0",
                expected: 3,
                got: 2
            }
        ),
        "{e}"
    );
    let e = try_run(&LoopConfig::paper(), &[0.3, f64::NAN, 0.1], 3);
    assert!(
        matches!(e, SimError::InvalidParameter { field: "q0", .. }),
        "{e}"
    );
    let e = try_run(&LoopConfig::paper(), &Q0, 2);
    assert!(
        matches!(
            e,
            SimError::DimensionMismatch {
                field: "controller.dof",
                expected: 3,
                got: 2
            }
        ),
        "{e}"
    );
    let mut ctrl = ProbePd::new(3, 1.0, 1.0);
    let bad_noise = Noise {
        q_std: vec![0.0; 2],
        qd_std: vec![0.0; 3],
        seed: 0,
    };
    let e = run_sampled(
        &plant,
        &mut ctrl,
        &path,
        Some(&bad_noise),
        &Q0,
        &[0.0; 3],
        &LoopConfig::paper(),
        &mut VecRecorder::default(),
    )
    .err()
    .unwrap();
    assert!(
        matches!(
            e,
            SimError::DimensionMismatch {
                field: "noise.q_std",
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn recorder_failure_and_refused_reference_are_errors() {
    let plant = Plant::ideal(paper_robot()).unwrap();
    let mut ctrl = ProbePd::new(3, 1.0, 1.0);
    let mut rec = FailingRecorder::at(5);
    let e = run_sampled(
        &plant,
        &mut ctrl,
        &joint_path(),
        None,
        &Q0,
        &[0.0; 3],
        &cfg(1e-3, 100),
        &mut rec,
    )
    .err()
    .unwrap();
    assert!(matches!(e, SimError::Io(_)), "{e}");
    assert!(e.to_string().contains("disk full"));
    assert_eq!(rec.calls, 6);
    // A path that reaches the axis at t = 0.02 s (x = 0.1 + 0.1 cos(2 pi t / 0.04)).
    let path = TaskSpacePath {
        kinematics: paper_robot(),
        axes: vec![
            SumOfSinusoids::single(0.1, 0.1, 0.04, Wave::Cos),
            SumOfSinusoids::constant(0.0),
            SumOfSinusoids::constant(0.0),
        ],
    };
    let mut ctrl = ProbePd::new(3, 1.0, 1.0);
    let e = run_sampled(
        &plant,
        &mut ctrl,
        &path,
        None,
        &[0.2, 0.0, 0.0],
        &[0.0; 3],
        &cfg(1e-3, 100),
        &mut VecRecorder::default(),
    )
    .err()
    .unwrap();
    assert!(matches!(e, SimError::Kinematics { .. }), "{e}");
}

#[test]
fn struct_form_steps_one_sample_at_a_time() {
    let plant = Plant::ideal(paper_robot()).unwrap();
    let path = joint_path();
    let mut c1 = ProbePd::new(3, 10.0, 20.0);
    let mut rec1 = VecRecorder::default();
    let mut lp =
        SampledLoop::new(&plant, &mut c1, &path, None, &Q0, &[0.0; 3], &cfg(1e-3, 3)).unwrap();
    assert_eq!(lp.step(&mut rec1).unwrap(), StepResult::Sampled);
    assert_eq!(lp.k(), 1);
    assert!(lp.status().is_none());
    assert_eq!(lp.step(&mut rec1).unwrap(), StepResult::Sampled);
    assert_eq!(lp.step(&mut rec1).unwrap(), StepResult::Sampled);
    assert_eq!(lp.step(&mut rec1).unwrap(), StepResult::Finished);
    assert_eq!(lp.status(), Some(&RunStatus::Completed));
    assert_eq!(lp.step(&mut rec1).unwrap(), StepResult::Finished);
    let q1 = lp.q().to_vec();
    let out1 = lp.into_outcome();
    let mut c2 = ProbePd::new(3, 10.0, 20.0);
    let mut rec2 = VecRecorder::default();
    let out2 = run_sampled(
        &plant,
        &mut c2,
        &path,
        None,
        &Q0,
        &[0.0; 3],
        &cfg(1e-3, 3),
        &mut rec2,
    )
    .unwrap();
    assert_eq!(rec1.rows, rec2.rows);
    assert_eq!(out1.q, out2.q);
    assert_eq!(q1, out2.q);
}

#[test]
fn euler_plant_integrator_is_selectable() {
    // zdd = 1 with forward Euler: z_k = z0 + Ts^2 k (k - 1) / 2, not the parabola.
    let plant = Plant::ideal(paper_robot()).unwrap();
    let mut ctrl = open_loop([0.0, 0.0, G + 1.0]);
    let c = LoopConfig {
        integrator: IntegratorKind::Euler,
        ..cfg(1e-2, 100)
    };
    let out = run_sampled(
        &plant,
        &mut ctrl,
        &joint_path(),
        None,
        &Q0,
        &[0.0; 3],
        &c,
        &mut VecRecorder::default(),
    )
    .unwrap();
    let want = Q0[2] + 1e-4 * 100.0 * 99.0 / 2.0;
    assert!((out.q[2] - want).abs() < 1e-13, "{} vs {want}", out.q[2]);
}

#[test]
fn continuous_loop_integrates_the_adaptive_state_with_the_plant() {
    let plant = Plant::ideal(paper_robot()).unwrap();
    let mut ctrl = open_loop([0.0, 0.0, G + 1.0]);
    let mut rec = VecRecorder::default();
    let (ts, n) = (1e-2, 100);
    let out = run_continuous(
        &plant,
        &mut ctrl,
        &joint_path(),
        None,
        &Q0,
        &[0.0; 3],
        &cfg(ts, n),
        &mut rec,
    )
    .unwrap();
    assert_eq!(out.status, RunStatus::Completed);
    assert_eq!(rec.rows.len(), n as usize);
    for row in &rec.rows {
        // Probe state with rate 1 integrated by RK4: t_k (to rounding), shown before the step.
        assert!((row.summaries[0].eps_hat - row.t).abs() < 1e-14);
        assert!((row.q[2] - (Q0[2] + row.t * row.t / 2.0)).abs() < 1e-14);
        assert_eq!(row.u[2], G + 1.0);
    }
    assert!((out.summaries[0].eps_hat - 1.0).abs() < 1e-13);
    assert!((out.q[2] - (Q0[2] + 0.5)).abs() < 1e-13);

    // Closed loop: the continuous and the sampled PD agree to O(Ts) and differ.
    let path = joint_path();
    let run = |continuous: bool| {
        let mut c = ProbePd::new(3, 10.0, 20.0);
        let cf = cfg(1e-4, 5_000);
        let mut r = VecRecorder::default();
        if continuous {
            let lp = ContinuousLoop::new(&plant, &mut c, &path, None, &Q0, &[0.0; 3], &cf).unwrap();
            lp.run(&mut r).unwrap()
        } else {
            run_sampled(&plant, &mut c, &path, None, &Q0, &[0.0; 3], &cf, &mut r).unwrap()
        }
    };
    let (a, b) = (run(true), run(false));
    for i in 0..3 {
        assert!(
            (a.q[i] - b.q[i]).abs() < 1e-3,
            "q[{i}]: {} vs {}",
            a.q[i],
            b.q[i]
        );
    }
    assert_ne!(a.q, b.q);
}

#[test]
fn summaries_can_be_switched_off_without_changing_the_run() {
    let plant = Plant::ideal(paper_robot()).unwrap();
    let path = joint_path();
    let run = |on: bool| {
        let mut ctrl = ProbePd::new(3, 10.0, 20.0);
        let mut rec = VecRecorder::default();
        let mut lp = SampledLoop::new(
            &plant,
            &mut ctrl,
            &path,
            None,
            &Q0,
            &[0.0; 3],
            &cfg(1e-3, 20),
        )
        .unwrap();
        lp.set_record_summaries(on);
        let out = lp.run(&mut rec).unwrap();
        (out, rec.rows)
    };
    let (a, ra) = run(true);
    let (b, rb) = run(false);
    assert!(ra.iter().all(|r| r.summaries.len() == 1));
    assert!(rb.iter().all(|r| r.summaries.is_empty()));
    for (x, y) in ra.iter().zip(&rb) {
        assert_eq!((&x.q, &x.qd, &x.u, &x.p), (&y.q, &y.qd, &y.u, &y.p));
    }
    assert_eq!(a.q, b.q);
    // The final summaries are always there.
    assert_eq!(a.summaries, b.summaries);
    assert_eq!(b.summaries[0].eps_hat, a.state[0]);
}

/// Keeps every sample but asks for the summaries only on every third one.
#[derive(Default)]
struct EveryThird(VecRecorder);

impl Recorder for EveryThird {
    fn record(&mut self, s: &SampleRecord<'_>) -> Result<(), SimError> {
        self.0.record(s)
    }
    fn wants_summaries(&self, k: u64, _n_samples: u64) -> bool {
        k.is_multiple_of(3)
    }
}

#[test]
fn summaries_are_computed_only_for_samples_whose_recorder_wants_them() {
    let plant = Plant::ideal(paper_robot()).unwrap();
    let path = joint_path();
    let run_with = |continuous: bool| {
        let go = |rec: &mut dyn Recorder| {
            let mut rec = rec;
            let mut ctrl = ProbePd::new(3, 10.0, 20.0);
            let c = cfg(1e-3, 20);
            let out = if continuous {
                run_continuous(&plant, &mut ctrl, &path, None, &Q0, &[0.0; 3], &c, &mut rec)
            } else {
                run_sampled(&plant, &mut ctrl, &path, None, &Q0, &[0.0; 3], &c, &mut rec)
            };
            out.unwrap()
        };
        let mut all = VecRecorder::default();
        let mut some = EveryThird::default();
        let (a, b) = (go(&mut all), go(&mut some));
        assert_eq!(all.rows.len(), 20);
        assert_eq!(some.0.rows.len(), 20);
        for (x, y) in all.rows.iter().zip(&some.0.rows) {
            if x.k.is_multiple_of(3) {
                assert_eq!(x.summaries, y.summaries, "k = {}", x.k);
                assert_eq!(y.summaries.len(), 1);
            } else {
                assert!(y.summaries.is_empty(), "k = {}", x.k);
            }
            // The run itself does not depend on what the recorder asks for.
            assert_eq!((&x.q, &x.qd, &x.u), (&y.q, &y.qd, &y.u));
        }
        assert_eq!(a.summaries, b.summaries);
        assert_eq!(a.q, b.q);
    };
    run_with(false);
    run_with(true);
}
