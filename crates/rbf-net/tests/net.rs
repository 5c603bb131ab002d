//! Law checked: the network output is `R_hat = Theta^T Y` (eq. 19) and the
//! Frobenius norm is `sqrt(tr(A A^T))` (Defn. I), for contiguous, padded and
//! strided views; `RbfNet` starts with zero weights and composes basis and
//! output.

use faer::{Mat, MatRef};
use proptest::prelude::*;
use rbf_net::{Basis, RbfNet, SeparableGaussian, frobenius_norm, network_output};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn output_is_theta_transpose_y(
        (n, m, w, y) in (1usize..100, 1usize..4).prop_flat_map(|(n, m)| (
            Just(n), Just(m),
            proptest::collection::vec(-2.0f64..2.0, n * m),
            proptest::collection::vec(0.0f64..1.0, n),
        ))
    ) {
        let mut out = vec![0.0; m];
        network_output(MatRef::from_column_major_slice(&w, n, m), &y, &mut out);
        for (j, &o) in out.iter().enumerate() {
            let r: f64 = (0..n).map(|i| w[j * n + i] * y[i]).sum();
            let scale: f64 = (0..n).map(|i| (w[j * n + i] * y[i]).abs()).sum();
            prop_assert!((o - r).abs() <= 1e-14 * (1.0 + scale));
        }
        // Strided (row-major) view and an owned (possibly padded) Mat: same bits.
        let mut rm = vec![0.0; n * m];
        for j in 0..m { for i in 0..n { rm[i * m + j] = w[j * n + i]; } }
        let mut out2 = vec![0.0; m];
        network_output(MatRef::from_row_major_slice(&rm, n, m), &y, &mut out2);
        prop_assert_eq!(&out, &out2);
        let owned = Mat::from_fn(n, m, |i, j| w[j * n + i]);
        let mut out3 = vec![0.0; m];
        network_output(owned.as_ref(), &y, &mut out3);
        prop_assert_eq!(&out, &out3);
        // Frobenius norm.
        let f = frobenius_norm(MatRef::from_column_major_slice(&w, n, m));
        let r = w.iter().map(|v| v * v).sum::<f64>().sqrt();
        prop_assert!((f - r).abs() <= 1e-14 * r);
        prop_assert_eq!(f, frobenius_norm(MatRef::from_row_major_slice(&rm, n, m)));
        prop_assert_eq!(f, frobenius_norm(owned.as_ref()));
    }
}

#[test]
fn frobenius_norm_golden_and_extremes() {
    // 3-4-12-84 Pythagorean chain: sqrt(9 + 16 + 144) = 13.
    let a = [3.0, 4.0, 12.0, 0.0];
    assert_eq!(
        frobenius_norm(MatRef::from_column_major_slice(&a, 2, 2)),
        13.0
    );
    // Entries near 1e200 do not overflow the sum of squares.
    let big = [3e200, 4e200];
    let f = frobenius_norm(MatRef::from_column_major_slice(&big, 2, 1));
    assert!((f - 5e200).abs() <= 1e-15 * 5e200);
    let inf = [f64::INFINITY, 1.0];
    assert_eq!(
        frobenius_norm(MatRef::from_column_major_slice(&inf, 2, 1)),
        f64::INFINITY
    );
    let nan = [f64::NAN, f64::INFINITY];
    assert!(frobenius_norm(MatRef::from_column_major_slice(&nan, 2, 1)).is_nan());
    assert_eq!(
        frobenius_norm(MatRef::from_column_major_slice(&[], 0, 0)),
        0.0
    );
}

#[test]
fn rbf_net_composes_basis_and_weights() {
    let mut net = RbfNet::new(SeparableGaussian::paper(4), 1).unwrap();
    assert_eq!(net.n_outputs(), 1);
    assert_eq!(net.basis().n_basis(), 44);
    assert_eq!(net.weights().nrows(), 44);
    assert_eq!(net.frobenius_norm(), 0.0);
    let x = [0.1, -0.2, 0.03, 1.0];
    let mut y = vec![0.0; 44];
    let mut out = [f64::NAN];
    net.forward(&x, &mut y, &mut out);
    assert_eq!(out, [0.0]);
    // Weight 1 on basis function 5 of input 0 (mean 0): output = exp(-0.01/18).
    net.weights_mut()[(5, 0)] = 1.0;
    net.weights_mut()[(44 - 1, 0)] = 2.0; // input 3 (x = 1, cached), mean 5: exp(-16/18)
    net.forward(&x, &mut y, &mut out);
    let expected = (-0.01f64 / 18.0).exp() + 2.0 * (-16.0f64 / 18.0).exp();
    assert!((out[0] - expected).abs() < 1e-14);
    net.output(&y, &mut out);
    assert!((out[0] - expected).abs() < 1e-14);
    assert!((net.frobenius_norm() - 5f64.sqrt()).abs() < 1e-15);
}
