//! One step of the paper's decentralized controller (NN1: 88 x 2 weights,
//! NN2: 44 x 1, e-modification law, adaptive sliding gain, PD): the
//! reference is given, `evaluate` builds both network inputs, evaluates both
//! bases, both network outputs, the torque, and the rates of all 222
//! adaptive states. Run-time dispatched (`AnyBasis`/`AnyLaw`) and statically
//! typed variants. The `*_sampled_step_*` benches time `evaluate_and_step`
//! instead (what the sampled-data loop calls): the same work plus the
//! forward-Euler update of the 222 states. Both go through `Decentralized`'s
//! fused step (all networks in one `rbf_net::accel::FusedNets` call); the
//! `paper_*_unfused` benches have it off.
//!
//! `cargo bench -p adaptive-ctrl --bench controller -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use adaptive_ctrl::paper::{self, PaperVariant};
use adaptive_ctrl::{Controller, Measurement, Reference, Sample};
use criterion::{Criterion, criterion_group, criterion_main};

/// A reference of the paper's magnitudes (`q_d`, `qd_d`, `qdd_d`).
const REFERENCE: ([f64; 3], [f64; 3], [f64; 3]) = (
    [0.2828, 0.7, 0.0123],
    [0.0444, -0.1571, 0.0339],
    [-0.05, 0.02, -0.0017],
);

fn bench_step<C: Controller>(c: &mut Criterion, name: &str, mut ctrl: C) {
    // A state away from zero so that no multiplication is trivially by 0.
    let state: Vec<f64> = (0..ctrl.state_len())
        .map(|i| 1e-3 * ((i as f64) * 0.7).sin())
        .collect();
    let mut rate = vec![0.0; ctrl.state_len()];
    let mut u = [0.0; 3];
    let q = [0.3, 0.7, 0.1];
    let qd = [0.01, -0.02, 0.003];
    let (rq, rqd, rqdd) = REFERENCE;
    let mut stepped = state.clone();
    c.bench_function(&name.replace("_step_", "_sampled_step_"), |b| {
        b.iter(|| {
            ctrl.evaluate_and_step(
                &Sample {
                    t: black_box(0.0),
                    ts: black_box(1e-4),
                    meas: Measurement {
                        q: black_box(&q),
                        qd: black_box(&qd),
                    },
                    reference: Reference {
                        q: black_box(&rq),
                        qd: black_box(&rqd),
                        qdd: black_box(&rqdd),
                    },
                },
                &mut stepped,
                &mut u,
                &mut rate,
            );
            black_box((&u, &stepped));
        })
    });
    c.bench_function(name, |b| {
        b.iter(|| {
            ctrl.evaluate(
                black_box(0.0),
                Measurement {
                    q: black_box(&q),
                    qd: black_box(&qd),
                },
                Reference {
                    q: black_box(&rq),
                    qd: black_box(&rqd),
                    qdd: black_box(&rqdd),
                },
                black_box(&state),
                &mut u,
                &mut rate,
            );
            black_box((&u, &rate));
        })
    });
}

/// The pieces of one step that live in `rbf-net` (both networks): basis
/// evaluation, network output, e-modification rate, and the fused output +
/// rate the step uses. For attributing the step time.
fn bench_components(c: &mut Criterion) {
    use faer::{MatMut, MatRef};
    use rbf_net::{Basis, GradientLaw, LearningLaw, LearningRate, network_output, output_and_step};
    let b1 = paper::basis(8).unwrap();
    let b2 = paper::basis(4).unwrap();
    // The paper's input layout (q_d, qd_d, qdd_d, sgn(qd) of each network's
    // joints) built from REFERENCE and sgn(qd) = (1, -1; 1).
    let (rq, rqd, rqdd) = REFERENCE;
    let x1 = [rq[0], rq[1], rqd[0], rqd[1], rqdd[0], rqdd[1], 1.0, -1.0];
    let x2 = [rq[2], rqd[2], rqdd[2], 1.0];
    let mut y1 = vec![0.0; 88];
    let mut y2 = vec![0.0; 44];
    c.bench_function("component_basis_eval_88_44", |b| {
        b.iter(|| {
            b1.eval(black_box(&x1), &mut y1);
            b2.eval(black_box(&x2), &mut y2);
            black_box((&y1, &y2));
        })
    });
    b1.eval(&x1, &mut y1);
    b2.eval(&x2, &mut y2);
    let w1: Vec<f64> = (0..176).map(|i| 1e-3 * (i as f64).sin()).collect();
    let w2: Vec<f64> = (0..44).map(|i| 1e-3 * (i as f64).cos()).collect();
    let mut o1 = [0.0; 2];
    let mut o2 = [0.0; 1];
    c.bench_function("component_network_output_88x2_44x1", |b| {
        b.iter(|| {
            network_output(
                MatRef::from_column_major_slice(black_box(&w1), 88, 2),
                &y1,
                &mut o1,
            );
            network_output(
                MatRef::from_column_major_slice(black_box(&w2), 44, 1),
                &y2,
                &mut o2,
            );
            black_box((&o1, &o2));
        })
    });
    let law = GradientLaw::e_modification(LearningRate::Scalar(0.109), 0.01).unwrap();
    let mut r1 = vec![0.0; 176];
    let mut r2 = vec![0.0; 44];
    c.bench_function("component_emod_rate_88x2_44x1", |b| {
        b.iter(|| {
            let w = MatRef::from_column_major_slice(black_box(&w1), 88, 2);
            law.weight_rate(
                &y1,
                black_box(&[0.1, -0.2]),
                w,
                MatMut::from_column_major_slice_mut(&mut r1, 88, 2),
            );
            let w = MatRef::from_column_major_slice(black_box(&w2), 44, 1);
            law.weight_rate(
                &y2,
                black_box(&[0.3]),
                w,
                MatMut::from_column_major_slice_mut(&mut r2, 44, 1),
            );
            black_box((&r1, &r2));
        })
    });
    // What the general sampled step uses: output and factored Euler step.
    let (mut s1, mut s2) = (w1.clone(), w2.clone());
    c.bench_function("component_output_and_step_88x2_44x1", |b| {
        b.iter(|| {
            output_and_step(
                &law,
                &y1,
                black_box(&[0.1, -0.2]),
                1e-4,
                MatMut::from_column_major_slice_mut(&mut s1, 88, 2),
                &mut o1,
                MatMut::from_column_major_slice_mut(&mut r1, 88, 2),
            );
            output_and_step(
                &law,
                &y2,
                black_box(&[0.3]),
                1e-4,
                MatMut::from_column_major_slice_mut(&mut s2, 44, 1),
                &mut o2,
                MatMut::from_column_major_slice_mut(&mut r2, 44, 1),
            );
            black_box((&o1, &o2, &s1, &s2));
        })
    });
}

fn benches(c: &mut Criterion) {
    bench_step(
        c,
        "paper_step_any",
        paper::controller(PaperVariant::Nn).unwrap(),
    );
    bench_step(c, "paper_step_static", paper::controller_static().unwrap());
    // The same controller with the fused step off (the parts one by one),
    // to compare in one run.
    let mut parts = paper::controller(PaperVariant::Nn).unwrap();
    parts.set_fused(false);
    bench_step(c, "paper_step_unfused", parts);
    bench_step(
        c,
        "pd_smc_step_any",
        paper::controller(PaperVariant::PdSmc).unwrap(),
    );
    bench_components(c);
}

criterion_group!(controller, benches);
criterion_main!(controller);
