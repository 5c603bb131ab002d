//! [`SeparableGaussian`](crate::SeparableGaussian)'s evaluation by the
//! evenly spaced row ([`super::row`]): the kernels of four inputs per
//! vector, then each row four Gaussians at a time; inputs outside the
//! recurrence take the direct formula (the caller's).

use super::lanes::Lanes;
use super::row::{Group, Recurrence, row};
use super::{Kernel, dispatch};

/// The recurrence data of a separable basis, built at construction.
#[derive(Debug, Clone)]
pub(crate) struct Rows {
    /// Per input: its recurrence, if it qualifies.
    inputs: Vec<Option<Recurrence>>,
    /// Per input: where its row starts in `Y`, and its length.
    spans: Vec<(usize, usize)>,
    /// The lane parameters of each four consecutive inputs.
    groups: Vec<Group>,
}

impl Rows {
    /// The data of a basis with the given means and the direct formula's
    /// factors `neg_inv = -(1/(2 s^2))` (same shapes), inputs stacked
    /// input-major in `Y`.
    pub(crate) fn new(means: &[Vec<f64>], widths: &[Vec<f64>], neg_inv: &[Vec<f64>]) -> Self {
        let inputs: Vec<Option<Recurrence>> = means
            .iter()
            .zip(widths)
            .zip(neg_inv)
            .map(|((m, w), k)| Recurrence::detect(m, w, k[0]))
            .collect();
        let mut at = 0;
        let spans = means
            .iter()
            .map(|m| {
                let here = at;
                at += m.len();
                (here, m.len())
            })
            .collect();
        let groups = inputs.chunks(4).map(Group::new).collect();
        Rows {
            inputs,
            spans,
            groups,
        }
    }

    /// Whether input `i` has recurrence data.
    pub(crate) fn is_fast(&self, i: usize) -> bool {
        self.inputs.get(i).is_some_and(Option::is_some)
    }

    /// Input `i`'s recurrence, if it has one.
    pub(crate) fn input(&self, i: usize) -> Option<&Recurrence> {
        self.inputs[i].as_ref()
    }

    /// The lane parameters of each four consecutive inputs.
    pub(crate) fn groups(&self) -> &[Group] {
        &self.groups
    }

    /// `Y(x)` into `out` (length `n_basis`): each input's row by the
    /// recurrence where it applies at `x_i`, else by `direct(i, x_i, row)`.
    /// The vector lanes where [`super::vector_lanes`] allows them, the
    /// portable ones otherwise: the same bits.
    #[inline]
    pub(crate) fn eval<F: Fn(usize, f64, &mut [f64])>(
        &self,
        x: &[f64],
        out: &mut [f64],
        direct: F,
    ) {
        /// [`Rows::eval`] as a [`Kernel`].
        struct Eval<'a, F> {
            rows: &'a Rows,
            x: &'a [f64],
            out: &'a mut [f64],
            direct: &'a F,
        }
        impl<F: Fn(usize, f64, &mut [f64])> Kernel for Eval<'_, F> {
            type Output = ();
            #[inline(always)]
            fn run<S: Lanes>(self, s: S) {
                self.rows.eval_with(s, self.x, self.out, self.direct);
            }
        }
        dispatch(Eval {
            rows: self,
            x,
            out,
            direct: &direct,
        });
    }

    /// [`Rows::eval`] in the lanes `s`.
    #[inline(always)]
    pub(crate) fn eval_with<S: Lanes>(
        &self,
        s: S,
        x: &[f64],
        out: &mut [f64],
        direct: &impl Fn(usize, f64, &mut [f64]),
    ) {
        let n_in = self.inputs.len();
        let x = &x[..n_in];
        for (gi, group) in self.groups.iter().enumerate() {
            let xg = &x[4 * gi..];
            let at = |l: usize| xg.get(l).copied().unwrap_or(0.0);
            let xv = s.set([at(0), at(1), at(2), at(3)]);
            let (a, b, gate) = group.kernels(s, xv);
            let (a, b) = (s.to_array(a), s.to_array(b));
            for l in 0..xg.len().min(4) {
                let i = 4 * gi + l;
                let (start, n) = self.spans[i];
                let row_out = &mut out[start..start + n];
                match &self.inputs[i] {
                    Some(r) if gate >> l & 1 == 1 => {
                        let (av, bv) = (s.splat(a[l]), s.splat(b[l]));
                        match r.n_vectors() {
                            1 => store_row(s, row::<S, 1>(s, &r.g, av, bv), row_out),
                            2 => store_row(s, row::<S, 2>(s, &r.g, av, bv), row_out),
                            3 => store_row(s, row::<S, 3>(s, &r.g, av, bv), row_out),
                            4 => store_row(s, row::<S, 4>(s, &r.g, av, bv), row_out),
                            5 => store_row(s, row::<S, 5>(s, &r.g, av, bv), row_out),
                            6 => store_row(s, row::<S, 6>(s, &r.g, av, bv), row_out),
                            7 => store_row(s, row::<S, 7>(s, &r.g, av, bv), row_out),
                            _ => store_row(s, row::<S, 8>(s, &r.g, av, bv), row_out),
                        }
                    }
                    _ => direct(i, xg[l], row_out),
                }
            }
        }
    }
}

/// Write the `NV` vectors of a row to `out` (its `n <= 4 NV` entries).
#[inline(always)]
fn store_row<S: Lanes, const NV: usize>(s: S, y: [S::V; NV], out: &mut [f64]) {
    for (v, &yv) in y.iter().enumerate() {
        let dst = &mut out[4 * v..];
        if dst.len() >= 4 {
            s.store(yv, dst);
        } else {
            let k = dst.len();
            dst.copy_from_slice(&s.to_array(yv)[..k]);
        }
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    //! Law checked: the vector and the portable compilations of the
    //! evaluation give the same bits (the same IEEE operations), on random
    //! grids, inside and outside the row's range, at the sign values, NaN
    //! and infinities, and on rows of mixed lengths.
    use proptest::prelude::*;

    use crate::accel::lanes::{Avx2, Portable};
    use crate::{Basis, SeparableGaussian};

    fn input() -> impl Strategy<Value = f64> {
        prop_oneof![
            8 => -30.0f64..30.0,
            1 => Just(0.0),
            1 => Just(-1.0),
            1 => Just(1.0),
            1 => Just(-0.0),
            1 => Just(f64::NAN),
            1 => Just(f64::NEG_INFINITY),
            1 => -1e4f64..1e4,
        ]
    }

    /// `Y(x)` of `b` in the portable and the vector lanes, as bits.
    fn both(b: &SeparableGaussian, x: &[f64]) -> (Vec<u64>, Vec<u64>) {
        let direct = |i: usize, xi: f64, row: &mut [f64]| {
            let mut y = vec![0.0; b.n_basis()];
            let mut xs = vec![0.0; b.n_inputs()];
            xs[i] = xi;
            b.eval_direct(&xs, &mut y);
            let at: usize = (0..i).map(|k| b.means()[k].len()).sum();
            row.copy_from_slice(&y[at..at + row.len()]);
        };
        let simd = pulp::x86::V3::try_new().expect("AVX2 + FMA (cfg vector_cpu)");
        let (mut yp, mut yv) = (vec![0.0; b.n_basis()], vec![0.0; b.n_basis()]);
        b.rows().eval_with(Portable, x, &mut yp, &direct);
        let lanes = Avx2(simd);
        simd.vectorize(|| b.rows().eval_with(lanes, x, &mut yv, &direct));
        let bits = |v: &[f64]| v.iter().map(|y| y.to_bits()).collect();
        (bits(&yp), bits(&yv))
    }

    proptest! {
        #[test]
        #[cfg_attr(not(vector_cpu), ignore = "this CPU has no AVX2 + FMA: nothing to compare the portable code with")]
        fn vector_lanes_equal_portable_lanes(
            n_in in 1usize..10,
            lo in -10.0f64..5.0,
            span in 0.5f64..20.0,
            n in 1usize..40,
            s in 0.2f64..10.0,
            xs in proptest::collection::vec(input(), 10),
        ) {
            let b = SeparableGaussian::uniform_grid(n_in, lo, lo + span, n, s).unwrap();
            let (p, v) = both(&b, &xs[..n_in]);
            prop_assert_eq!(p, v, "x = {:?}", &xs[..n_in]);
        }
    }

    /// Rows of different lengths in one group, the same comparison.
    #[test]
    #[cfg_attr(
        not(vector_cpu),
        ignore = "this CPU has no AVX2 + FMA: nothing to compare the portable code with"
    )]
    fn mixed_row_lengths() {
        let grid = |lo: f64, hi: f64, n: usize| -> Vec<f64> {
            (0..n)
                .map(|j| lo + (hi - lo) * j as f64 / (n - 1) as f64)
                .collect()
        };
        let means = vec![
            grid(-5.0, 5.0, 11),
            grid(-1.0, 1.0, 5),
            grid(-2.0, 2.0, 3),
            grid(0.0, 4.0, 17),
            grid(-3.0, 3.0, 7),
        ];
        let widths: Vec<Vec<f64>> = means.iter().map(|m| vec![1.5; m.len()]).collect();
        let b = SeparableGaussian::new(means, widths).unwrap();
        assert!((0..5).all(|i| b.rows().is_fast(i)));
        for k in 0..200 {
            let x: Vec<f64> = (0..5)
                .map(|i| 6.0 * libm::sin((k * 5 + i) as f64 * 0.618))
                .collect();
            let (p, v) = both(&b, &x);
            assert_eq!(p, v, "x = {x:?}");
        }
    }
}
