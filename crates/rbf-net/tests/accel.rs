//! Law checked: the accelerated evaluation of `SeparableGaussian` agrees
//! with the plain direct formula `exp((x - c)^2 * (-(1 / (2 s^2))))`
//! (`eval_direct`, which is that formula bit for bit):
//! - where an input takes the evenly spaced row (`accel::takes_row`) and
//!   `x` lies within `4 sqrt(2) s` of its first mean, within the row's
//!   stated bound, `1e-13` relative (plus a `1e-300` floor for underflowing
//!   values), over that whole range on random grids up to the widest the
//!   row accepts, and past it on both sides;
//! - everywhere else (other grids, inputs farther out, NaN, infinities) bit
//!   for bit;
//! - an input's row does not depend on the other inputs (what shares a
//!   vector with it);
//! - the sign values -1, 0, 1 take the same row as any other value.
//!
//! The vector and portable compilations of the row are compared bit for bit
//! by the unit tests of `rbf_net::accel`.

use proptest::prelude::*;
use rbf_net::accel::takes_row;
use rbf_net::{Basis, SeparableGaussian};

/// The row's stated bound against the direct formula (relative).
const ROW_BOUND: f64 = 1e-13;

/// The direct formula, written out independently of the crate.
fn direct(x: f64, c: f64, s: f64) -> f64 {
    let d = x - c;
    libm::exp(d * d * -(1.0 / (2.0 * s * s)))
}

/// Check `Basis::eval` against the direct formula input by input: within
/// [`ROW_BOUND`] where the row may apply, bit for bit where it cannot.
fn check(b: &SeparableGaussian, x: &[f64]) -> Result<(), TestCaseError> {
    let mut y = vec![f64::NAN; b.n_basis()];
    b.eval(x, &mut y);
    let mut yd = vec![f64::NAN; b.n_basis()];
    b.eval_direct(x, &mut yd);
    let mut at = 0;
    for (i, &xi) in x.iter().enumerate() {
        let (m, w) = (&b.means()[i], &b.widths()[i]);
        // The row's range, |x - c_0| <= 4 sqrt(2) s, with a margin for the
        // rounding of its computed bound.
        let reach = 4.0 * 2f64.sqrt() * w[0] * (1.0 + 1e-9);
        let row = takes_row(b, i) && (xi - m[0]).abs() <= reach;
        for (j, (&c, &s)) in m.iter().zip(w).enumerate() {
            let (v, d) = (y[at + j], yd[at + j]);
            let r = direct(xi, c, s);
            prop_assert_eq!(d.to_bits(), r.to_bits(), "eval_direct is the formula");
            if row {
                prop_assert!(
                    (v - r).abs() <= ROW_BOUND * r + 1e-300,
                    "input {} x = {}, Y[{}] = {:e}, direct {:e}, rel {:e}",
                    i,
                    xi,
                    j,
                    v,
                    r,
                    (v - r).abs() / r
                );
            } else {
                prop_assert_eq!(
                    v.to_bits(),
                    r.to_bits(),
                    "input {} x = {}: the direct formula",
                    i,
                    xi
                );
            }
        }
        at += m.len();
    }
    Ok(())
}

/// A random evenly spaced grid: (n_inputs, lo, hi, n_per_input, s).
fn grid_params() -> impl Strategy<Value = (usize, f64, f64, usize, f64)> {
    (
        1usize..6,
        -10.0f64..5.0,
        0.1f64..20.0,
        1usize..40,
        0.05f64..10.0,
    )
        .prop_map(|(ni, lo, span, n, s)| (ni, lo, lo + span, n, s))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn random_grids_and_inputs(
        (ni, lo, hi, n, s) in grid_params(),
        xs in proptest::collection::vec(-50.0f64..50.0, 5),
    ) {
        let b = SeparableGaussian::uniform_grid(ni, lo, hi, n, s).unwrap();
        check(&b, &xs[..ni])?;
    }

    /// Grids that take the row (exact dyadic means, up to the widest grid it
    /// accepts), with inputs across its whole range and past it on both
    /// sides (`u = +-1` is its edge).
    #[test]
    fn the_row_over_its_range_and_past_its_edges(
        lo8 in -80i32..40,
        h16 in 1i32..32,
        n in 2usize..33,
        wide in 1.0f64..10.0,
        us in proptest::collection::vec(-1.3f64..1.3, 5),
    ) {
        let lo = f64::from(lo8) / 8.0;
        let h = f64::from(h16) / 16.0;
        let span = h * (n - 1) as f64;
        // a span^2 <= 25 with a = 1/(2 s^2): s >= span / sqrt(50).
        let s = span / 50f64.sqrt() * (1.0 + 1e-9) * wide;
        let b = SeparableGaussian::uniform_grid(5, lo, lo + span, n, s).unwrap();
        prop_assert!(takes_row(&b, 0), "lo {} h {} n {} s {}", lo, h, n, s);
        let x: Vec<f64> = us.iter().map(|u| lo + u * 4.0 * 2f64.sqrt() * s).collect();
        check(&b, &x)?;
    }

    /// Narrow Gaussians: `a |x - c|` reaches about 100, so sub-ulp
    /// deviations of the means from an exact progression matter.
    #[test]
    fn narrow_gaussians(
        lo in -10.0f64..5.0,
        span in 1.0f64..10.0,
        n in 2usize..17,
        s in 0.03f64..0.3,
        ts in proptest::collection::vec(-0.05f64..1.05, 2),
    ) {
        let b = SeparableGaussian::uniform_grid(2, lo, lo + span, n, s).unwrap();
        let x: Vec<f64> = ts.iter().map(|t| lo + t * span).collect();
        check(&b, &x)?;
    }

    #[test]
    fn the_paper_basis(xs in proptest::collection::vec(-25.0f64..15.0, 8)) {
        check(&SeparableGaussian::paper(8), &xs)?;
    }

    /// The paper's bases give the same bits as a basis with one extra,
    /// different input (which changes what shares a vector with what, and
    /// puts an input off the row into a group of row inputs).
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
}

#[test]
fn which_inputs_take_the_row() {
    let b = SeparableGaussian::paper(8);
    assert!((0..8).all(|i| takes_row(&b, i)) && !takes_row(&b, 8));
    // Too narrow for the grid, too many Gaussians, uneven means, two
    // widths, a single Gaussian: the direct formula.
    let narrow = SeparableGaussian::uniform_grid(1, -5.0, 5.0, 11, 1.0).unwrap();
    let many = SeparableGaussian::uniform_grid(1, -5.0, 5.0, 33, 30.0).unwrap();
    let uneven = SeparableGaussian::new(vec![vec![0.0, 0.3, 2.0]], vec![vec![1.0; 3]]).unwrap();
    let two = SeparableGaussian::new(vec![vec![0.0, 1.0, 2.0]], vec![vec![1.0, 1.0, 2.0]]).unwrap();
    let one = SeparableGaussian::uniform_grid(1, -1.0, 1.0, 1, 0.7).unwrap();
    for b in [narrow, many, uneven, two, one] {
        assert!(!takes_row(&b, 0));
    }
}

/// The sign values take the row like any other input, and `-0` is `0`.
#[test]
fn sign_values_take_the_row() {
    let b = SeparableGaussian::paper(2);
    for x in [-1.0, 0.0, -0.0, 1.0] {
        let mut y = vec![0.0; 22];
        b.eval(&[x, x], &mut y);
        for (j, &v) in y.iter().enumerate() {
            let r = direct(x, (j % 11) as f64 - 5.0, 3.0);
            assert!((v - r).abs() <= ROW_BOUND * r, "x = {x}, j = {j}");
        }
    }
    let bits = |x: f64| {
        let mut y = vec![0.0; 22];
        b.eval(&[x, x], &mut y);
        y.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    };
    assert_eq!(bits(-0.0), bits(0.0));
    // The row is not the formula to the bit (what the bound allows): one of
    // the paper's values at x = 0 differs in its last bits.
    let mut y = vec![0.0; 22];
    b.eval(&[0.0, 0.0], &mut y);
    let mut yd = vec![0.0; 22];
    b.eval_direct(&[0.0, 0.0], &mut yd);
    assert!(y.iter().zip(&yd).any(|(a, d)| a.to_bits() != d.to_bits()));
}

/// Cell boundaries, the grid's ends, the row's edges and far outside, on
/// the paper's grid; infinities give zeros and NaN propagates.
#[test]
fn special_inputs() {
    let b = SeparableGaussian::paper(1);
    let edge = 4.0 * 2f64.sqrt() * 3.0;
    for x in [
        -5.5,
        -5.0,
        -4.5,
        0.5,
        4.5,
        5.0,
        5.5,
        -5.0 - edge,
        -5.0 + edge,
        -5.0 - edge * 1.0001,
        -5.0 + edge * 1.0001,
        1e300,
        -1e300,
    ] {
        check(&b, &[x]).unwrap();
    }
    let mut y = vec![0.0; 11];
    b.eval(&[f64::INFINITY], &mut y);
    assert!(y.iter().all(|&v| v == 0.0));
    b.eval(&[f64::NEG_INFINITY], &mut y);
    assert!(y.iter().all(|&v| v == 0.0));
    b.eval(&[f64::NAN], &mut y);
    assert!(y.iter().all(|v| v.is_nan()));
}

/// Grids off the row (narrow Gaussians, long grids, wide spacings) and on
/// it (wide Gaussians), swept densely.
#[test]
fn narrow_and_wide_grids() {
    for (lo, hi, n, s) in [
        (-1.0, 1.0, 3, 0.01),
        (-10.0, 10.0, 101, 0.3),
        (-10.0, 10.0, 200, 2.0),
        (-1.0, 1.0, 5, 0.1),
        (-100.0, 100.0, 9, 0.5),
        (0.0, 1.0, 2, 100.0),
        (-5.0, 5.0, 32, 1.5),
    ] {
        let b = SeparableGaussian::uniform_grid(1, lo, hi, n, s).unwrap();
        for k in 0..=1000 {
            let x = lo - 1.0 + (hi - lo + 2.0) * k as f64 / 1000.0;
            check(&b, &[x]).unwrap();
        }
    }
}
