//! Law checked: the sampled update `rbf_net::output_and_step` gives the
//! output of `network_output` bit for bit and steps the weights: a
//! `GradientLaw` (also inside a dead zone and `AnyLaw`) by the factored
//! forward-Euler step `(1 - ts eta_i c) t + (ts eta_i e_j) y_i` written out
//! here with fused multiply-adds, bit for bit, which is within
//! `4 eps (|t| + ts eta_i (|y_i e_j| + c |t|))` of the plain Euler step
//! `t + ts * rate`; every other law (projection, a law of another crate) by
//! `t + ts * rate` and `project`, bit for bit. Each result is the same
//! through contiguous, padded (owned `Mat`) and strided (row-major) views,
//! and so are `network_output` (the accelerated pass against the plain
//! element loop) and `weight_rate`; the output is `Theta^T Y` (eq. 19) to
//! rounding.

use faer::{Mat, MatMut, MatRef};
use proptest::prelude::*;
use rbf_net::{
    AnyLaw, DeadZone, GradientLaw, LearningLaw, LearningRate, Projection, RbfError, network_output,
    output_and_step,
};

/// A law of another crate: only `weight_rate` (and `check_dims`).
struct Plain(GradientLaw);
impl LearningLaw for Plain {
    fn weight_rate(&self, y: &[f64], e_f: &[f64], w: MatRef<'_, f64>, out: MatMut<'_, f64>) {
        self.0.weight_rate(y, e_f, w, out);
    }
    fn check_dims(&self, n_basis: usize) -> Result<(), RbfError> {
        self.0.check_dims(n_basis)
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Separate calls on column-major slices: (output, rate column-major).
fn separate(law: &impl LearningLaw, y: &[f64], e: &[f64], th: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let (n, m) = (y.len(), e.len());
    let w = MatRef::from_column_major_slice(th, n, m);
    let mut o = vec![f64::NAN; m];
    let mut r = vec![f64::NAN; n * m];
    network_output(w, y, &mut o);
    law.weight_rate(y, e, w, MatMut::from_column_major_slice_mut(&mut r, n, m));
    (o, r)
}

/// `network_output` and `weight_rate` through three kinds of views, each
/// returned column-major.
fn views_all(
    law: &impl LearningLaw,
    y: &[f64],
    e: &[f64],
    th: &[f64],
) -> Vec<(Vec<f64>, Vec<f64>)> {
    let (n, m) = (y.len(), e.len());
    let mut res = Vec::new();
    // Contiguous.
    let mut o = vec![f64::NAN; m];
    let mut r = vec![f64::NAN; n * m];
    let w = MatRef::from_column_major_slice(th, n, m);
    network_output(w, y, &mut o);
    law.weight_rate(y, e, w, MatMut::from_column_major_slice_mut(&mut r, n, m));
    res.push((o, r));
    // Owned Mat (column stride possibly padded beyond n).
    let wm = Mat::from_fn(n, m, |i, j| th[j * n + i]);
    let mut rm = Mat::from_fn(n, m, |_, _| f64::NAN);
    let mut o = vec![f64::NAN; m];
    network_output(wm.as_ref(), y, &mut o);
    law.weight_rate(y, e, wm.as_ref(), rm.as_mut());
    let r: Vec<f64> = (0..n * m).map(|k| rm[(k % n, k / n)]).collect();
    res.push((o, r));
    // Strided (row-major) views.
    let mut th_rm = vec![0.0; n * m];
    for j in 0..m {
        for i in 0..n {
            th_rm[i * m + j] = th[j * n + i];
        }
    }
    let mut r_rm = vec![f64::NAN; n * m];
    let mut o = vec![f64::NAN; m];
    let w = MatRef::from_row_major_slice(&th_rm, n, m);
    network_output(w, y, &mut o);
    law.weight_rate(y, e, w, MatMut::from_row_major_slice_mut(&mut r_rm, n, m));
    let r: Vec<f64> = (0..n * m).map(|k| r_rm[(k % n) * m + k / n]).collect();
    res.push((o, r));
    res
}

/// How a law takes its forward-Euler step.
#[derive(Clone, Copy)]
enum Step<'a> {
    /// `t + ts * rate`, then `project` (the trait's default).
    Rate,
    /// The factored form with this `eta` and leakage `c` (`None`: gradient).
    Factored(&'a LearningRate, Option<f64>),
}

/// `|e|_2` as the laws compute it (sum of squares in order, then `sqrt`).
fn norm(e: &[f64]) -> f64 {
    e.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Forward-Euler step by separate calls: (output, stepped weights column-major).
fn stepped_separately(
    law: &impl LearningLaw,
    how: Step<'_>,
    y: &[f64],
    e: &[f64],
    th: &[f64],
    ts: f64,
) -> (Vec<f64>, Vec<f64>) {
    let (n, m) = (y.len(), e.len());
    let (o, r) = separate(law, y, e, th);
    let mut w: Vec<f64> = th.iter().zip(&r).map(|(&t, &r)| t + ts * r).collect();
    law.project(MatMut::from_column_major_slice_mut(&mut w, n, m));
    let Step::Factored(eta, c) = how else {
        return (o, w);
    };
    let mut wf = th.to_vec();
    for j in 0..m {
        for i in 0..n {
            let (t, g) = (th[j * n + i], ts * eta.get(i));
            let v = match c {
                // fma(a, t, b y) with a = fma(-g, c, 1), b = g e_j; or
                // fma(b, y, t).
                Some(c) => (-g).mul_add(c, 1.0).mul_add(t, (g * e[j]) * y[i]),
                None => (g * e[j]).mul_add(y[i], t),
            };
            // The same step as the rate's, to a few ulp of its terms.
            let scale = t.abs() + g * ((y[i] * e[j]).abs() + c.unwrap_or(0.0) * t.abs());
            assert!((v - w[j * n + i]).abs() <= 4.0 * f64::EPSILON * scale);
            wf[j * n + i] = v;
        }
    }
    (o, wf)
}

/// `output_and_step` through the three kinds of views, column-major results.
fn stepped_all(
    law: &impl LearningLaw,
    y: &[f64],
    e: &[f64],
    th: &[f64],
    ts: f64,
) -> Vec<(Vec<f64>, Vec<f64>)> {
    let (n, m) = (y.len(), e.len());
    let mut res = Vec::new();
    let mut w = th.to_vec();
    let mut o = vec![f64::NAN; m];
    let mut scratch = vec![f64::NAN; n * m];
    output_and_step(
        law,
        y,
        e,
        ts,
        MatMut::from_column_major_slice_mut(&mut w, n, m),
        &mut o,
        MatMut::from_column_major_slice_mut(&mut scratch, n, m),
    );
    res.push((o, w));
    let mut wm = Mat::from_fn(n, m, |i, j| th[j * n + i]);
    let mut sm = Mat::from_fn(n, m, |_, _| f64::NAN);
    let mut o = vec![f64::NAN; m];
    output_and_step(law, y, e, ts, wm.as_mut(), &mut o, sm.as_mut());
    res.push((o, (0..n * m).map(|k| wm[(k % n, k / n)]).collect()));
    let mut w_rm = vec![0.0; n * m];
    for j in 0..m {
        for i in 0..n {
            w_rm[i * m + j] = th[j * n + i];
        }
    }
    let mut s_rm = vec![f64::NAN; n * m];
    let mut o = vec![f64::NAN; m];
    output_and_step(
        law,
        y,
        e,
        ts,
        MatMut::from_row_major_slice_mut(&mut w_rm, n, m),
        &mut o,
        MatMut::from_row_major_slice_mut(&mut s_rm, n, m),
    );
    res.push((o, (0..n * m).map(|k| w_rm[(k % n) * m + k / n]).collect()));
    res
}

fn check(
    law: &impl LearningLaw,
    how: Step<'_>,
    y: &[f64],
    e: &[f64],
    th: &[f64],
) -> Result<(), TestCaseError> {
    for ts in [1e-4, 0.3] {
        let (o, w) = stepped_separately(law, how, y, e, th, ts);
        for (fo, fw) in stepped_all(law, y, e, th, ts) {
            prop_assert_eq!(bits(&fo), bits(&o));
            prop_assert_eq!(bits(&fw), bits(&w));
        }
    }
    let (o, r) = separate(law, y, e, th);
    for (fo, fr) in views_all(law, y, e, th) {
        prop_assert_eq!(bits(&fo), bits(&o));
        prop_assert_eq!(bits(&fr), bits(&r));
    }
    // Independent check of the output: Theta^T Y to rounding.
    let n = y.len();
    for (j, &oj) in o.iter().enumerate() {
        let want: f64 = (0..n).map(|i| th[j * n + i] * y[i]).sum();
        let scale: f64 = (0..n).map(|i| (th[j * n + i] * y[i]).abs()).sum();
        prop_assert!((oj - want).abs() <= 1e-14 * (1.0 + scale));
    }
    Ok(())
}

fn case() -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>)> {
    (1usize..40, 1usize..4).prop_flat_map(|(n, m)| {
        (
            proptest::collection::vec(0.0f64..1.0, n),
            proptest::collection::vec(-2.0f64..2.0, m),
            proptest::collection::vec(-3.0f64..3.0, n * m),
            proptest::collection::vec(0.01f64..2.0, n),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn sampled_update_for_every_law(
        (y, e, th, d) in case(),
        delta in 0.0f64..1.0,
        sigma in 0.0f64..1.0,
        bound in 0.1f64..10.0,
        d0 in 0.0f64..3.0,
    ) {
        for eta in [LearningRate::Scalar(d[0]), LearningRate::Diagonal(d.clone())] {
            let g = GradientLaw::plain(eta.clone()).unwrap();
            let em = GradientLaw::e_modification(eta.clone(), delta).unwrap();
            let sm = GradientLaw::sigma_modification(eta.clone(), sigma).unwrap();
            let (fg, fem, fsm) = (
                Step::Factored(&eta, None),
                Step::Factored(&eta, Some(delta * norm(&e))),
                Step::Factored(&eta, Some(sigma)),
            );
            // Inside the dead zone nothing adapts: `t + ts * (-0.0)` is `t`.
            let dead = |f| if norm(&e) <= d0 { Step::Rate } else { f };
            check(&g, fg, &y, &e, &th)?;
            check(&em, fem, &y, &e, &th)?;
            check(&sm, fsm, &y, &e, &th)?;
            check(&Plain(g.clone()), Step::Rate, &y, &e, &th)?;
            let proj = Projection::new(em.clone(), bound).unwrap();
            check(&proj, Step::Rate, &y, &e, &th)?;
            let dz = DeadZone::new(sm.clone(), d0).unwrap();
            check(&dz, dead(fsm), &y, &e, &th)?;
            let any: [(AnyLaw, Step<'_>); 5] = [
                (g.clone().into(), fg),
                (em.clone().into(), fem),
                (sm.clone().into(), fsm),
                (Projection::new(AnyLaw::from(g.clone()), bound).unwrap().into(), Step::Rate),
                (DeadZone::new(AnyLaw::from(em.clone()), d0).unwrap().into(), dead(fem)),
            ];
            for (l, how) in &any {
                check(l, *how, &y, &e, &th)?;
            }
        }
    }
}

/// Teeth: the comparison sees a wrong output (the check is able to fail).
#[test]
fn comparison_detects_a_changed_output() {
    let eta = LearningRate::Scalar(0.5);
    let law = GradientLaw::plain(eta.clone()).unwrap();
    let (y, e, th) = ([0.5, 0.25, 1.0], [1.0], [0.1, -0.2, 0.3]);
    let (o, _) = separate(&law, &y, &e, &th);
    let mut th2 = th;
    th2[2] += 1e-3;
    let f = views_all(&law, &y, &e, &th2);
    assert_ne!(bits(&f[0].0), bits(&o));
    // The stepped weights see a changed step.
    let (_, w) = stepped_separately(&law, Step::Factored(&eta, None), &y, &e, &th, 1e-3);
    let s = stepped_all(&law, &y, &e, &th, 1e-3 * (1.0 + 1e-9));
    assert_ne!(bits(&s[0].1), bits(&w));
    // Paper-sized golden: Theta^T Y by hand, 0.1*0.5 - 0.2*0.25 + 0.3*1 = 0.3.
    assert!((o[0] - 0.3).abs() < 1e-15);
}
