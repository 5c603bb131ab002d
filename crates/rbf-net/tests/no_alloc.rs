//! Law checked: the hot paths never allocate: basis evaluation (every path
//! of `SeparableGaussian::eval`: the evenly spaced row, the direct formula
//! for other grids and for inputs outside the row's range; `JointGaussian`,
//! `AnyBasis`), `network_output`, `frobenius_norm`, every learning law's
//! `weight_rate`, `project` and sampled update `output_and_step` (including
//! `AnyLaw` nesting), `RbfNet::{output, forward}` and
//! `FusedNets::{output_and_step, output_and_rate}`, which also run (on a CPU
//! with AVX2 + FMA) or decline as expected. A counting global allocator
//! counts, per thread (so tests running in parallel do not see each
//! other), the allocations made while enabled; a deliberate allocation
//! shows that the counter can fail the test.

use faer::{MatMut, MatRef};
use rbf_net::accel::{FusedNet, FusedNets};
use rbf_net::{
    AnyBasis, AnyLaw, Basis, DeadZone, GradientLaw, JointGaussian, LearningLaw, LearningRate,
    Projection, RbfNet, SeparableGaussian, frobenius_norm, network_output, output_and_step,
};

use alloc_count::count_allocs;

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

#[test]
fn the_counter_can_fail() {
    let n = count_allocs(|| {
        let v: Vec<f64> = std::hint::black_box(vec![1.0; 16]);
        drop(v);
    });
    assert!(n > 0);
}

#[test]
fn basis_evaluation_does_not_allocate() {
    let nn1 = SeparableGaussian::paper(8);
    let nn2 = AnyBasis::from(SeparableGaussian::paper(4));
    let narrow = SeparableGaussian::uniform_grid(3, -5.0, 5.0, 11, 0.5).unwrap(); // direct
    let long = SeparableGaussian::uniform_grid(2, -10.0, 10.0, 40, 1.0).unwrap(); // direct
    assert!(rbf_net::accel::takes_row(&nn1, 0));
    assert!(!rbf_net::accel::takes_row(&narrow, 0) && !rbf_net::accel::takes_row(&long, 0));
    let uneven = SeparableGaussian::new(vec![vec![0.0, 0.3, 2.0]], vec![vec![1.0; 3]]).unwrap();
    let joint = AnyBasis::from(JointGaussian::grid(3, -1.0, 1.0, 5, 0.7).unwrap());
    let mut y88 = vec![0.0; 88];
    let mut y44 = vec![0.0; 44];
    let mut y33 = vec![0.0; 33];
    let mut y80 = vec![0.0; 80];
    let mut y3 = vec![0.0; 3];
    let mut yj = vec![0.0; 125];
    let inputs = [
        [0.28, 0.78, -0.03, 0.06, 0.1, -0.35, 1.0, -1.0],
        [0.0, 1.0, -1.0, 0.0, 1.0, -1.0, 0.0, 1.0],
        [7.0, -9.0, 1e300, f64::NAN, f64::INFINITY, -5.5, 5.5, 0.5],
    ];
    let n = count_allocs(|| {
        for x in &inputs {
            nn1.eval(x, &mut y88);
            nn1.eval_direct(x, &mut y88);
            nn2.eval(&x[..4], &mut y44);
            narrow.eval(&x[..3], &mut y33);
            long.eval(&x[..2], &mut y80);
            uneven.eval(&x[..1], &mut y3);
            joint.eval(&x[..3], &mut yj);
        }
    });
    assert_eq!(n, 0);
}

#[test]
fn output_rates_and_projection_do_not_allocate() {
    let basis = SeparableGaussian::paper(8);
    let mut y = vec![0.0; 88];
    basis.eval(&[0.28, 0.78, -0.03, 0.06, 0.1, -0.35, 1.0, -1.0], &mut y);
    let eta = LearningRate::Scalar(0.109);
    let diag = LearningRate::Diagonal(vec![0.1; 88]);
    let laws: Vec<AnyLaw> = vec![
        GradientLaw::plain(eta.clone()).unwrap().into(),
        GradientLaw::e_modification(diag.clone(), 0.01)
            .unwrap()
            .into(),
        GradientLaw::sigma_modification(eta.clone(), 0.1)
            .unwrap()
            .into(),
        Projection::new(AnyLaw::from(GradientLaw::plain(eta.clone()).unwrap()), 1e-3)
            .unwrap()
            .into(),
        DeadZone::new(
            AnyLaw::from(
                Projection::new(
                    AnyLaw::from(GradientLaw::e_modification(eta, 0.01).unwrap()),
                    1e-3,
                )
                .unwrap(),
            ),
            1e-3,
        )
        .unwrap()
        .into(),
    ];
    let static_law =
        Projection::new(GradientLaw::e_modification(diag, 0.01).unwrap(), 0.5).unwrap();
    let mut theta: Vec<f64> = (0..176).map(|i| (i as f64 * 0.37).sin()).collect();
    let mut rate = vec![0.0; 176];
    let mut theta_rm = theta.clone();
    let mut rate_rm = vec![0.0; 176];
    let mut out = [0.0; 2];
    let mut net = RbfNet::new(SeparableGaussian::paper(8), 2).unwrap();
    let x = [0.28, 0.78, -0.03, 0.06, 0.1, -0.35, 1.0, -1.0];
    let mut y2 = vec![0.0; 88];
    let n = count_allocs(|| {
        for e_f in [[0.013, -0.021], [1e-4, 0.0], [3.0, 4.0]] {
            network_output(MatRef::from_column_major_slice(&theta, 88, 2), &y, &mut out);
            let _ = frobenius_norm(MatRef::from_column_major_slice(&theta, 88, 2));
            for law in &laws {
                law.weight_rate(
                    &y,
                    &e_f,
                    MatRef::from_column_major_slice(&theta, 88, 2),
                    MatMut::from_column_major_slice_mut(&mut rate, 88, 2),
                );
                // Strided views take the element-access fallback.
                law.weight_rate(
                    &y,
                    &e_f,
                    MatRef::from_row_major_slice(&theta_rm, 88, 2),
                    MatMut::from_row_major_slice_mut(&mut rate_rm, 88, 2),
                );
                for (t, r) in theta.iter_mut().zip(&rate) {
                    *t += 1e-4 * r;
                }
                law.project(MatMut::from_column_major_slice_mut(&mut theta, 88, 2));
                law.project(MatMut::from_row_major_slice_mut(&mut theta_rm, 88, 2));
                output_and_step(
                    law,
                    &y,
                    &e_f,
                    1e-4,
                    MatMut::from_column_major_slice_mut(&mut theta, 88, 2),
                    &mut out,
                    MatMut::from_column_major_slice_mut(&mut rate, 88, 2),
                );
            }
            static_law.weight_rate(
                &y,
                &e_f,
                MatRef::from_column_major_slice(&theta, 88, 2),
                MatMut::from_column_major_slice_mut(&mut rate, 88, 2),
            );
            static_law.project(MatMut::from_column_major_slice_mut(&mut theta, 88, 2));
            net.forward(&x, &mut y2, &mut out);
            net.output(&y2, &mut out);
            net.weights_mut()[(0, 0)] += 1.0;
            let _ = net.frobenius_norm();
        }
    });
    assert_eq!(n, 0);
    // The projection was active (the weights were scaled onto the ball).
    assert!(frobenius_norm(MatRef::from_column_major_slice(&theta, 88, 2)) <= 0.5);
}

#[test]
fn the_fused_pass_does_not_allocate() {
    let (b1, b2) = (SeparableGaussian::paper(8), SeparableGaussian::paper(4));
    let law = GradientLaw::e_modification(LearningRate::Scalar(0.109), 0.01).unwrap();
    let mut plan = FusedNets::new(&[
        FusedNet::new(&b1, &law, 2, 0).unwrap(),
        FusedNet::new(&b2, &law, 1, 177).unwrap(),
    ])
    .unwrap();
    let mut state = vec![0.01; 222];
    let mut out = [0.0; 3];
    let x = [
        0.28, 0.78, -0.03, 0.06, 0.1, -0.35, 1.0, -1.0, 0.2, 0.0, 0.5, 1.0,
    ];
    let e = [0.1, -0.2, 0.3];
    let mut ran = [false; 5];
    let n = count_allocs(|| {
        for r in &mut ran[..3] {
            *r = plan.output_and_step(&x, &e, 1e-4, &mut state, &mut out);
        }
        // Declining (an input out of range) does not allocate either.
        let mut far = x;
        far[3] = 1e3;
        ran[3] = plan.output_and_step(&far, &e, 1e-4, &mut state, &mut out);
        let mut rate = [0.0; 222];
        ran[4] = plan.output_and_rate(&x, &e, &state, &mut out, &mut rate);
    });
    assert_eq!(n, 0);
    // The fused pass ran where the CPU has AVX2 + FMA, and declined the
    // input out of range.
    let v = cfg!(vector_cpu);
    assert_eq!(ran, [v, v, v, false, v]);
}
