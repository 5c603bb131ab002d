//! Criterion benches of the control loop's hot spot: the paper's bases
//! (NN1: 8 inputs x 11, NN2: 4 x 11) on realistic inputs (the paper's
//! reference q_d, qd_d, qdd_d along its circle plus sgn(qd) inputs), the
//! network output `Theta^T Y` (88x2, 44x1) and one e-modification weight rate
//! plus forward-Euler update.

use std::f64::consts::PI;
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use faer::{MatMut, MatRef};
use rbf_net::{
    Basis, GradientLaw, JointGaussian, LearningLaw, LearningRate, SeparableGaussian, network_output,
};

/// NN1 and NN2 inputs at `n` times over one period of the paper's path
/// (its eqs. 32-34 and the inverse kinematics with rates).
fn paper_inputs(n: usize) -> (Vec<[f64; 8]>, Vec<[f64; 4]>) {
    let mut nn1 = Vec::with_capacity(n);
    let mut nn2 = Vec::with_capacity(n);
    for k in 0..n {
        let t = 10.0 * k as f64 / n as f64 + 0.37;
        let w = 2.0 * PI / 10.0;
        let (x, xd, xdd) = (
            0.2 + 0.1 * (w * t).sin(),
            0.1 * w * (w * t).cos(),
            -0.1 * w * w * (w * t).sin(),
        );
        let (y, yd, ydd) = (
            0.1 + 0.1 * (w * t).cos(),
            -0.1 * w * (w * t).sin(),
            -0.1 * w * w * (w * t).cos(),
        );
        let g = (x * x + y * y).sqrt();
        let psi = y.atan2(x);
        let gd = (x * xd + y * yd) / g;
        let pd = (x * yd - y * xd) / (g * g);
        let gdd = (xd * xd + yd * yd + x * xdd + y * ydd - gd * gd) / g;
        let pdd = (x * ydd - y * xdd) / (g * g) - 2.0 * pd * gd / g;
        let wz = 2.0 * PI / 241.0;
        let (z, zd, zdd) = (
            1.3 * (wz * t).sin(),
            1.3 * wz * (wz * t).cos(),
            -1.3 * wz * wz * (wz * t).sin(),
        );
        // Measured velocity signs: mostly +-1, sometimes 0.
        let s = |v: f64| if k % 7 == 0 { 0.0 } else { v.signum() };
        nn1.push([g, psi, gd, pd, gdd, pdd, s(gd), s(-pd)]);
        nn2.push([z, zd, zdd, s(zd)]);
    }
    (nn1, nn2)
}

fn bench_basis(c: &mut Criterion) {
    let (nn1, nn2) = paper_inputs(64);
    let b1 = SeparableGaussian::paper(8);
    let b2 = SeparableGaussian::paper(4);
    let mut y1 = vec![0.0; 88];
    let mut y2 = vec![0.0; 44];

    let mut k = 0;
    c.bench_function("basis/nn1_paper_8x11", |b| {
        b.iter(|| {
            k = (k + 1) & 63;
            b1.eval(black_box(&nn1[k]), &mut y1);
            black_box(&y1);
        })
    });
    let mut k = 0;
    c.bench_function("basis/nn2_paper_4x11", |b| {
        b.iter(|| {
            k = (k + 1) & 63;
            b2.eval(black_box(&nn2[k]), &mut y2);
            black_box(&y2);
        })
    });
    let mut k = 0;
    c.bench_function("basis/nn1_direct_formula_8x11", |b| {
        b.iter(|| {
            k = (k + 1) & 63;
            b1.eval_direct(black_box(&nn1[k]), &mut y1);
            black_box(&y1);
        })
    });
    let j = JointGaussian::grid(3, -5.0, 5.0, 11, 3.0).unwrap();
    let mut yj = vec![0.0; j.n_basis()];
    let mut k = 0;
    c.bench_function("basis/joint_grid_3d_11^3", |b| {
        b.iter(|| {
            k = (k + 1) & 63;
            j.eval(black_box(&nn2[k][..3]), &mut yj);
            black_box(&yj);
        })
    });
}

fn bench_output_and_law(c: &mut Criterion) {
    let (nn1, nn2) = paper_inputs(64);
    let b1 = SeparableGaussian::paper(8);
    let b2 = SeparableGaussian::paper(4);
    let mut y1 = vec![0.0; 88];
    let mut y2 = vec![0.0; 44];
    b1.eval(&nn1[5], &mut y1);
    b2.eval(&nn2[5], &mut y2);
    let w1: Vec<f64> = (0..176).map(|i| ((i as f64) * 0.37).sin() * 1e-3).collect();
    let w2: Vec<f64> = (0..44).map(|i| ((i as f64) * 0.41).cos() * 0.3).collect();
    let mut out1 = [0.0; 2];
    let mut out2 = [0.0; 1];

    c.bench_function("output/88x2", |b| {
        b.iter(|| {
            network_output(
                MatRef::from_column_major_slice(black_box(&w1), 88, 2),
                &y1,
                &mut out1,
            );
            black_box(&out1);
        })
    });
    c.bench_function("output/44x1", |b| {
        b.iter(|| {
            network_output(
                MatRef::from_column_major_slice(black_box(&w2), 44, 1),
                &y2,
                &mut out2,
            );
            black_box(&out2);
        })
    });

    let law = GradientLaw::e_modification(LearningRate::Scalar(0.109), 0.01).unwrap();
    let ts = 1e-4;
    let e_f = [0.013, -0.021];
    let mut theta = w1.clone();
    let mut rate = vec![0.0; 176];
    c.bench_function("emod/rate_plus_euler_88x2", |b| {
        b.iter(|| {
            law.weight_rate(
                &y1,
                black_box(&e_f),
                MatRef::from_column_major_slice(&theta, 88, 2),
                MatMut::from_column_major_slice_mut(&mut rate, 88, 2),
            );
            for (t, r) in theta.iter_mut().zip(&rate) {
                *t += ts * r;
            }
            law.project(MatMut::from_column_major_slice_mut(&mut theta, 88, 2));
            black_box(&theta);
        })
    });
    let e_f2 = [0.004];
    let mut theta2 = w2.clone();
    let mut rate2 = vec![0.0; 44];
    c.bench_function("emod/rate_plus_euler_44x1", |b| {
        b.iter(|| {
            law.weight_rate(
                &y2,
                black_box(&e_f2),
                MatRef::from_column_major_slice(&theta2, 44, 1),
                MatMut::from_column_major_slice_mut(&mut rate2, 44, 1),
            );
            for (t, r) in theta2.iter_mut().zip(&rate2) {
                *t += ts * r;
            }
            black_box(&theta2);
        })
    });
}

criterion_group!(benches, bench_basis, bench_output_and_law);
criterion_main!(benches);
