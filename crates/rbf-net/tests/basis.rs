//! Law checked: every basis evaluates the Gaussians it is defined by.
//! - Values of a separable basis lie in (0, 1] where nothing underflows, and
//!   |Y|_2 <= sqrt(n_basis); unevenly spaced means and mixed widths give
//!   the direct formula (`tests/accel.rs` checks the evenly spaced row
//!   against it).
//! - JointGaussian is y_j = exp(-|x - c_j|^2 / (2 s_j^2)), summed in input
//!   order, bit for bit; its tensor grid has the documented node order.
//! - AnyBasis dispatches; evaluation is deterministic.
//! - The paper's basis has the means -5..5 and s = 3, and its values match
//!   the closed form exp(-(x - c)^2 / 18).

use proptest::prelude::*;
use rbf_net::accel::takes_row;
use rbf_net::{AnyBasis, Basis, JointGaussian, SeparableGaussian};

/// The direct formula of the spec (module docs of `rbf_net::basis`), with the
/// `exp` the library uses: `libm::exp`, the same bits on every platform.
fn direct(x: f64, c: f64, s: f64) -> f64 {
    let d = x - c;
    libm::exp(d * d * -(1.0 / (2.0 * s * s)))
}

/// `|fast - reference| <= 1e-13 * reference + 1e-300` (the accelerated
/// row's bound).
fn close(fast: f64, reference: f64) -> bool {
    (fast - reference).abs() <= 1e-13 * reference.abs() + 1e-300
}

/// A random evenly spaced grid: (n_inputs, lo, hi, n_per_input, s).
fn grid_params() -> impl Strategy<Value = (usize, f64, f64, usize, f64)> {
    (
        1usize..4,
        -10.0f64..5.0,
        0.1f64..20.0,
        1usize..24,
        0.05f64..10.0,
    )
        .prop_map(|(ni, lo, span, n, s)| (ni, lo, lo + span, n, s))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]





    /// Grids that take the vectorized fast path (exact dyadic means, the
    /// widest grid it accepts and beyond), with inputs across its whole
    /// range of `x` and past it on both sides.






    /// An input's row does not depend on the other inputs: the paper's
    /// bases give the same bits as a basis with one extra, different input
    /// (which changes what shares a vector with what, and puts a non-fast
    /// input into a group of fast ones).


    #[test]
    fn values_in_unit_interval_and_norm_bounded(
        (ni, lo, hi, n, s) in grid_params(),
        ts in proptest::collection::vec(-0.5f64..1.5, 3),
    ) {
        // Keep every exponent below 700 so that nothing underflows.
        let s = s.max((hi - lo) / 10.0);
        let b = SeparableGaussian::uniform_grid(ni, lo, hi, n, s).unwrap();
        let x: Vec<f64> = ts[..ni].iter().map(|t| lo + t * (hi - lo)).collect();
        let mut y = vec![0.0; b.n_basis()];
        b.eval(&x, &mut y);
        for &v in &y {
            prop_assert!(v > 0.0 && v <= 1.0, "value {v}");
        }
        let norm = y.iter().map(|v| v * v).sum::<f64>().sqrt();
        prop_assert!(norm <= (b.n_basis() as f64).sqrt());
    }

    #[test]
    fn uneven_means_use_the_direct_formula(
        means in proptest::collection::vec(-5.0f64..5.0, 2..12),
        s in 0.1f64..5.0,
        x in -20.0f64..20.0,
    ) {
        let n = means.len();
        let b = SeparableGaussian::new(vec![means.clone()], vec![vec![s; n]]).unwrap();
        let mut y = vec![0.0; n];
        b.eval(&[x], &mut y);
        for (j, &c) in means.iter().enumerate() {
            prop_assert!(close(y[j], direct(x, c, s)));
        }
    }

    #[test]
    fn joint_gaussian_is_the_joint_formula(
        centres in proptest::collection::vec(proptest::collection::vec(-3.0f64..3.0, 3), 1..20),
        x in proptest::collection::vec(-4.0f64..4.0, 3),
        s in 0.3f64..4.0,
    ) {
        let widths: Vec<f64> = (0..centres.len()).map(|j| s + 0.1 * j as f64).collect();
        let b = JointGaussian::new(centres.clone(), widths.clone()).unwrap();
        let mut y = vec![0.0; centres.len()];
        b.eval(&x, &mut y);
        for ((c, &w), &v) in centres.iter().zip(&widths).zip(&y) {
            // The direct formula in the documented order: bitwise.
            let d2: f64 = c.iter().zip(&x).map(|(ci, xi)| (xi - ci) * (xi - ci)).sum();
            let r = libm::exp(d2 * -(1.0 / (2.0 * w * w)));
            prop_assert_eq!(v.to_bits(), r.to_bits(), "{} vs {}", v, r);
            // And the textbook form to rounding of the exponent (cond. number T),
            // with std's `exp` (the C library's) as an independent check.
            let t = d2 / (2.0 * w * w);
            let textbook = (-t).exp();
            prop_assert!((v - textbook).abs() <= 4.0 * f64::EPSILON * (1.0 + t) * textbook + 1e-300);
            prop_assert!((0.0..=1.0).contains(&v));
            if t < 700.0 {
                prop_assert!(v > 0.0);
            }
        }
    }
}

#[test]
fn paper_basis_shape_means_widths() {
    for (ni, nb) in [(8, 88), (4, 44)] {
        let b = SeparableGaussian::paper(ni);
        assert_eq!(b.n_inputs(), ni);
        assert_eq!(b.n_basis(), nb);
        let expected: Vec<f64> = (-5..=5).map(f64::from).collect();
        for i in 0..ni {
            assert_eq!(b.means()[i], expected, "means are -5, -4, ..., 5");
            assert_eq!(b.widths()[i], vec![3.0; 11]);
            assert!(
                takes_row(&b, i),
                "the paper's grid takes the evenly spaced row"
            );
        }
    }
}

#[test]
fn paper_basis_golden_values() {
    // Independent values: at x = 0 the Gaussian with mean c is exp(-c^2 / 18);
    // c = 0 gives 1, c = +-3 gives exp(-1/2), c = +-5 gives exp(-25/18).
    // Every input takes the fast path (x = 0 through its cached row),
    // checked to 1e-14 relative (the documented bound is 1e-13).
    let rel = |a: f64, b: f64| (a - b).abs() <= 1e-14 * b;
    let b = SeparableGaussian::paper(4);
    let x = [0.0, 0.5, 2.25, -3.0];
    let mut y = vec![0.0; 44];
    b.eval(&x, &mut y);
    assert!(rel(y[5], 1.0));
    assert!(rel(y[2], 0.606_530_659_712_633_4));
    assert!(rel(y[8], 0.606_530_659_712_633_4));
    assert!(rel(y[0], 0.249_352_208_777_296_2));
    // Input 1 at x = 0.5: mean 0 gives exp(-1/72) = 0.98620...
    assert!(rel(y[11 + 5], 0.986_207_116_743_916_3));
    // Input 3 at x = -3 (mean -3, index 2): 1; mean 0: exp(-1/2).
    assert!(rel(y[33 + 2], 1.0));
    assert!(rel(y[33 + 5], 0.606_530_659_712_633_4));
    // Input 2 at x = 2.25, mean 2: exp(-0.0625 / 18).
    assert!(rel(y[22 + 7], (-0.0625f64 / 18.0).exp()));
}

#[test]
fn single_gaussian_and_mixed_widths() {
    let b = SeparableGaussian::uniform_grid(2, -1.0, 1.0, 1, 0.7).unwrap();
    assert_eq!(b.means()[0], vec![0.0]);
    let mut y = vec![0.0; 2];
    b.eval(&[0.3, -2.0], &mut y);
    assert!(close(y[0], direct(0.3, 0.0, 0.7)));
    assert!(close(y[1], direct(-2.0, 0.0, 0.7)));
    // Evenly spaced means but two widths: the direct formula, still correct.
    let b = SeparableGaussian::new(
        vec![vec![0.0, 1.0, 2.0], vec![0.0, 1.0, 2.0]],
        vec![vec![1.0, 1.0, 2.0], vec![1.0; 3]],
    )
    .unwrap();
    assert!(!takes_row(&b, 0));
    assert!(takes_row(&b, 1));
    let mut y = vec![0.0; 6];
    b.eval(&[0.4, 0.4], &mut y);
    for (j, &v) in y.iter().enumerate() {
        let s = if j == 2 { 2.0 } else { 1.0 };
        assert!(close(v, direct(0.4, (j % 3) as f64, s)));
    }
    assert_eq!(b.n_per_input(1), Some(3));
    assert_eq!(b.n_per_input(2), None);
}

#[test]
fn joint_grid_order_and_count() {
    let b = JointGaussian::grid(2, -1.0, 1.0, 3, 0.5).unwrap();
    assert_eq!(b.n_basis(), 9);
    assert_eq!(b.n_inputs(), 2);
    // Last input fastest.
    assert_eq!(b.centres()[0], vec![-1.0, -1.0]);
    assert_eq!(b.centres()[1], vec![-1.0, 0.0]);
    assert_eq!(b.centres()[3], vec![0.0, -1.0]);
    assert_eq!(b.centres()[8], vec![1.0, 1.0]);
    assert_eq!(b.widths(), &[0.5; 9]);
    let mut y = vec![0.0; 9];
    b.eval(&[0.0, 0.0], &mut y);
    assert_eq!(y[4], 1.0);
    // Neighbour at distance 1 with s = 0.5: exp(-2).
    assert!((y[1] - (-2.0f64).exp()).abs() < 1e-16);
    // Corner at distance sqrt(2): exp(-4).
    assert!((y[0] - (-4.0f64).exp()).abs() < 1e-17);
}

#[test]
fn any_basis_dispatches() {
    let s = SeparableGaussian::paper(2);
    let j = JointGaussian::grid(2, -1.0, 1.0, 4, 1.0).unwrap();
    let x = [0.3, -0.7];
    for (inner_y, any) in [
        {
            let mut y = vec![0.0; 22];
            s.eval(&x, &mut y);
            (y, AnyBasis::from(s.clone()))
        },
        {
            let mut y = vec![0.0; 16];
            j.eval(&x, &mut y);
            (y, AnyBasis::from(j.clone()))
        },
    ] {
        assert_eq!(any.n_inputs(), 2);
        assert_eq!(any.n_basis(), inner_y.len());
        let mut y = vec![0.0; inner_y.len()];
        any.eval(&x, &mut y);
        assert_eq!(y, inner_y);
    }
}

#[test]
fn deterministic() {
    let b = SeparableGaussian::paper(8);
    let x = [0.28, 0.78, -0.03, 0.06, 0.1, -0.35, 1.0, -1.0];
    let mut a = vec![0.0; 88];
    let mut c = vec![0.0; 88];
    b.eval(&x, &mut a);
    b.clone().eval(&x, &mut c);
    assert!(a.iter().zip(&c).all(|(p, q)| p.to_bits() == q.to_bits()));
}
