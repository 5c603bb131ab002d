//! Law checked: every basis evaluates the Gaussians it is defined by.
//! - The fast SeparableGaussian evaluation (cached sgn rows with the bits of
//!   the evaluation, the two-exponential
//!   fast path in vector lanes, the scalar recurrence with Taylor kernels)
//!   stays within 1e-13 relative (plus a
//!   1e-300 absolute floor for underflowing values) of the direct formula
//!   y = exp((x - c)^2 * (-(1 / (2 s^2)))) over x in [-50, 50] and random grids.
//! - Values lie in (0, 1] where nothing underflows, and |Y|_2 <= sqrt(n_basis).
//! - JointGaussian is y_j = exp(-|x - c_j|^2 / (2 s_j^2)); AnyBasis dispatches.
//! - The paper basis has the means -5..5 and s = 3 of PAPER_SCENARIO.md.

use proptest::prelude::*;
use rbf_net::{AnyBasis, Basis, JointGaussian, SeparableGaussian};

/// The direct formula of the spec (module docs of `rbf_net::basis`), with the
/// `exp` the library uses: `libm::exp`, the same bits on every platform.
fn direct(x: f64, c: f64, s: f64) -> f64 {
    let d = x - c;
    libm::exp(d * d * -(1.0 / (2.0 * s * s)))
}

/// `|fast - reference| <= 1e-13 * reference + 1e-300`.
fn close(fast: f64, reference: f64) -> bool {
    (fast - reference).abs() <= 1e-13 * reference.abs() + 1e-300
}

/// Reference Y of a separable basis from its means and widths.
fn reference_y(b: &SeparableGaussian, x: &[f64]) -> Vec<f64> {
    let mut y = Vec::new();
    for ((m, w), &xi) in b.means().iter().zip(b.widths()).zip(x) {
        for (&c, &s) in m.iter().zip(w) {
            y.push(direct(xi, c, s));
        }
    }
    y
}

fn check_against_reference(b: &SeparableGaussian, x: &[f64]) -> Result<(), TestCaseError> {
    let mut y = vec![f64::NAN; b.n_basis()];
    b.eval(x, &mut y);
    let r = reference_y(b, x);
    for (j, (&f, &e)) in y.iter().zip(&r).enumerate() {
        prop_assert!(
            close(f, e),
            "Y[{j}] = {f:e}, direct {e:e}, rel err {:e}, x = {x:?}",
            (f - e).abs() / e
        );
    }
    // The crate's own direct evaluation is bitwise the spec formula.
    let mut yd = vec![f64::NAN; b.n_basis()];
    b.eval_direct(x, &mut yd);
    for (&d, &e) in yd.iter().zip(&r) {
        prop_assert_eq!(d.to_bits(), e.to_bits());
    }
    Ok(())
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

    #[test]
    fn fast_equals_direct_on_random_grids(
        (ni, lo, hi, n, s) in grid_params(),
        xs in proptest::collection::vec(-50.0f64..50.0, 3),
    ) {
        let b = SeparableGaussian::uniform_grid(ni, lo, hi, n, s).unwrap();
        check_against_reference(&b, &xs[..ni])?;
    }

    #[test]
    fn fast_equals_direct_inside_the_grid(
        (ni, lo, hi, n, s) in grid_params(),
        ts in proptest::collection::vec(-0.1f64..1.1, 3),
    ) {
        // Inputs where the recurrence is used (and a little beyond the ends).
        let b = SeparableGaussian::uniform_grid(ni, lo, hi, n, s).unwrap();
        let x: Vec<f64> = ts[..ni].iter().map(|t| lo + t * (hi - lo)).collect();
        check_against_reference(&b, &x)?;
    }

    /// Grids that take the vectorized fast path (exact dyadic means, the
    /// widest grid it accepts and beyond), with inputs across its whole
    /// range of `x` and past it on both sides.
    #[test]
    fn fast_path_equals_direct_over_its_range(
        lo8 in -80i32..40,
        h16 in 1i32..32,
        n in 2usize..33,
        wide in 1.0f64..10.0,
        us in proptest::collection::vec(-1.3f64..1.3, 4),
    ) {
        let lo = f64::from(lo8) / 8.0;
        let h = f64::from(h16) / 16.0;
        let span = h * (n - 1) as f64;
        // a span^2 <= 25 with a = 1/(2 s^2): s >= span / sqrt(50).
        let s = span / 50f64.sqrt() * (1.0 + 1e-9) * wide;
        let b = SeparableGaussian::uniform_grid(4, lo, lo + span, n, s).unwrap();
        prop_assert!(b.is_fast(0), "lo {} h {} n {} s {}", lo, h, n, s);
        // The fast path accepts |x - c_0| <= 4 sqrt(2) s; u = +-1 is its edge.
        let x: Vec<f64> = us.iter().map(|u| lo + u * 4.0 * 2f64.sqrt() * s).collect();
        check_against_reference(&b, &x)?;
    }

    #[test]
    fn fast_equals_direct_for_narrow_gaussians(
        lo in -10.0f64..5.0,
        span in 1.0f64..10.0,
        n in 2usize..17,
        s in 0.03f64..0.3,
        ts in proptest::collection::vec(-0.05f64..1.05, 2),
    ) {
        // Narrow Gaussians: a |x - c| reaches ~100, so even sub-ulp
        // deviations of the means from an exact progression matter.
        let b = SeparableGaussian::uniform_grid(2, lo, lo + span, n, s).unwrap();
        let x: Vec<f64> = ts.iter().map(|t| lo + t * span).collect();
        check_against_reference(&b, &x)?;
    }

    #[test]
    fn paper_basis_fast_equals_direct(xs in proptest::collection::vec(-7.0f64..7.0, 8)) {
        let b = SeparableGaussian::paper(8);
        check_against_reference(&b, &xs)?;
    }

    /// An input's row does not depend on the other inputs: the paper's
    /// bases give the same bits as a basis with one extra, different input
    /// (which changes what shares a vector with what, and puts a non-fast
    /// input into a group of fast ones).
    #[test]
    fn rows_do_not_depend_on_the_other_inputs(
        xs in proptest::collection::vec(
            prop_oneof![
                -7.0f64..7.0,
                Just(0.0),
                Just(1.0),
                Just(-1.0),
                Just(-0.0),
                Just(f64::NAN),
                Just(f64::INFINITY),
                Just(12.0),
            ],
            8,
        ),
        extra in -3.0f64..3.0,
    ) {
        let grid: Vec<f64> = (-5..=5).map(f64::from).collect();
        for n_in in [8usize, 4, 3] {
            let special = SeparableGaussian::paper(n_in);
            let mut means = vec![grid.clone(); n_in];
            let mut widths = vec![vec![3.0; 11]; n_in];
            means.push(vec![-1.0, 0.0, 1.5]);
            widths.push(vec![0.5; 3]);
            let general = SeparableGaussian::new(means, widths).unwrap();
            let mut x = xs[..n_in].to_vec();
            let mut y_s = vec![0.0; 11 * n_in];
            special.eval(&x, &mut y_s);
            x.push(extra);
            let mut y_g = vec![0.0; 11 * n_in + 3];
            general.eval(&x, &mut y_g);
            for (i, (a, b)) in y_s.iter().zip(&y_g).enumerate() {
                prop_assert!(
                    a.to_bits() == b.to_bits(),
                    "n_in {}, Y[{}]: {} vs {} (x = {:?})", n_in, i, a, b, x
                );
            }
        }
    }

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
            assert!(b.is_uniform(i));
            assert!(b.is_fast(i), "the paper grid must take the fast path");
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
fn sgn_values_hit_the_cache_with_the_bits_of_the_evaluation() {
    // The rows of -1, 0 and 1 are cached at construction with the bits the
    // evaluation would compute: the fast path's where it applies (the
    // paper's grid), so within its accuracy of the direct formula (and
    // `fused_nets.rs` checks bit for bit that a kernel computing these rows
    // agrees with the copies); the direct formula's bits where it does not.
    let b = SeparableGaussian::paper(2);
    for x in [-1.0, 0.0, -0.0, 1.0] {
        let mut y = vec![0.0; 22];
        b.eval(&[x, x], &mut y);
        for (j, &v) in y.iter().enumerate() {
            let c = (j % 11) as f64 - 5.0;
            assert!(close(v, direct(x, c, 3.0)), "x = {x}, j = {j}");
        }
    }
    let bits = |x: f64| {
        let mut y = vec![0.0; 22];
        b.eval(&[x, x], &mut y);
        y.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    };
    assert_eq!(bits(-0.0), bits(0.0), "-0 is 0");
    // Unevenly spaced means: no fast path, the direct formula bit for bit.
    let means = vec![-4.0, -1.5, 0.25, 2.0, 5.0];
    let b = SeparableGaussian::new(vec![means.clone()], vec![vec![2.0; 5]]).unwrap();
    assert!(!b.is_fast(0));
    for x in [-1.0, 0.0, 1.0] {
        let mut y = vec![0.0; 5];
        b.eval(&[x], &mut y);
        for (&v, &c) in y.iter().zip(&means) {
            assert_eq!(v.to_bits(), direct(x, c, 2.0).to_bits(), "x = {x}, c = {c}");
        }
    }
}

#[test]
fn special_inputs() {
    let b = SeparableGaussian::paper(1);
    let mut y = vec![0.0; 11];
    // Cell boundaries, ends and just outside.
    for x in [
        -5.5, -5.0, -4.5, 0.5, 4.5, 5.0, 5.5, 5.500001, -5.500001, 1e300, -1e300,
    ] {
        b.eval(&[x], &mut y);
        for (j, &v) in y.iter().enumerate() {
            let r = direct(x, j as f64 - 5.0, 3.0);
            assert!(close(v, r), "x = {x}, j = {j}: {v} vs {r}");
        }
    }
    // Infinities give zeros, NaN propagates (never a silent number).
    b.eval(&[f64::INFINITY], &mut y);
    assert!(y.iter().all(|&v| v == 0.0));
    b.eval(&[f64::NAN], &mut y);
    assert!(y.iter().all(|v| v.is_nan()));
}

#[test]
fn narrow_and_wide_grids() {
    // Narrow Gaussians (neighbours below e^-64: no recurrence), a very wide
    // spacing-to-width ratio, long grids (k beyond the recurrence cap) and
    // wide Gaussians (exp kernels instead of Taylor).
    for (lo, hi, n, s) in [
        (-1.0, 1.0, 3, 0.01),
        (-10.0, 10.0, 101, 0.3),
        (-10.0, 10.0, 200, 2.0),
        (-1.0, 1.0, 5, 0.1),
        (-100.0, 100.0, 9, 0.5),
        (0.0, 1.0, 2, 100.0),
    ] {
        let b = SeparableGaussian::uniform_grid(1, lo, hi, n, s).unwrap();
        let mut y = vec![0.0; n];
        let mut k = 0;
        while k <= 1000 {
            let x = lo - 1.0 + (hi - lo + 2.0) * k as f64 / 1000.0;
            b.eval(&[x], &mut y);
            for (j, &v) in y.iter().enumerate() {
                let r = direct(x, b.means()[0][j], s);
                assert!(
                    close(v, r),
                    "grid {lo} {hi} {n} {s}, x = {x}: {v:e} vs {r:e}"
                );
            }
            k += 1;
        }
    }
}

#[test]
fn single_gaussian_and_mixed_widths() {
    let b = SeparableGaussian::uniform_grid(2, -1.0, 1.0, 1, 0.7).unwrap();
    assert_eq!(b.means()[0], vec![0.0]);
    let mut y = vec![0.0; 2];
    b.eval(&[0.3, -2.0], &mut y);
    assert!(close(y[0], direct(0.3, 0.0, 0.7)));
    assert!(close(y[1], direct(-2.0, 0.0, 0.7)));
    // Evenly spaced means but two widths: not uniform, still correct.
    let b = SeparableGaussian::new(
        vec![vec![0.0, 1.0, 2.0], vec![0.0, 1.0, 2.0]],
        vec![vec![1.0, 1.0, 2.0], vec![1.0; 3]],
    )
    .unwrap();
    assert!(!b.is_uniform(0));
    assert!(!b.is_fast(0));
    assert!(b.is_uniform(1));
    assert!(b.is_fast(1));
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
