//! Joint (multivariate) Gaussians over nodes with centre vectors.

use super::{Basis, check_mean, check_width, linspace, neg_inv_two_s2};
use crate::RbfError;

/// Joint Gaussians over nodes with centre vectors:
/// `y_j = exp(-|x - c_j|^2 / (2 s_j^2))`.
///
/// Evaluated by the direct formula (module docs); `n_nodes * n_inputs`
/// subtractions and one `exp` per node.
#[derive(Debug, Clone)]
pub struct JointGaussian {
    centres: Vec<Vec<f64>>,
    widths: Vec<f64>,
    /// Centres node-major, `n_inputs` per node.
    flat: Vec<f64>,
    /// `-(1/(2 s_j^2))`.
    neg_inv: Vec<f64>,
    n_inputs: usize,
}

impl JointGaussian {
    /// Largest number of nodes accepted (`100_000`): a tensor grid grows as
    /// `n_per_axis^n_inputs` (the paper's 11 per input over 8 inputs would be
    /// `2.1e8` nodes, 1.7 GB of weights per output); beyond this bound the
    /// evaluation would dominate any control loop, so it is refused.
    pub const MAX_NODES: usize = 100_000;

    /// Nodes with centre vectors `centres[j]` (all of the same length
    /// `n_inputs >= 1`) and widths `widths[j]` (standard deviations).
    ///
    /// Errors: no nodes or zero-length centres ([`RbfError::InvalidSize`]),
    /// centres of different lengths or `widths.len() != centres.len()`
    /// ([`RbfError::DimensionMismatch`]), non-finite coordinates or invalid
    /// widths ([`RbfError::InvalidParameter`]), more than [`Self::MAX_NODES`]
    /// nodes ([`RbfError::TooManyNodes`]).
    pub fn new(centres: Vec<Vec<f64>>, widths: Vec<f64>) -> Result<Self, RbfError> {
        if centres.is_empty() {
            return Err(RbfError::InvalidSize {
                field: "centres",
                value: 0,
                reason: "at least one node is needed",
            });
        }
        if centres.len() > Self::MAX_NODES {
            return Err(RbfError::TooManyNodes {
                field: "centres",
                value: centres.len(),
                max: Self::MAX_NODES,
            });
        }
        if widths.len() != centres.len() {
            return Err(RbfError::DimensionMismatch {
                field: "widths",
                expected: centres.len(),
                found: widths.len(),
            });
        }
        let n_inputs = centres[0].len();
        if n_inputs == 0 {
            return Err(RbfError::InvalidSize {
                field: "centres",
                value: 0,
                reason: "a centre needs at least one coordinate",
            });
        }
        let mut flat = Vec::with_capacity(centres.len() * n_inputs);
        for c in &centres {
            if c.len() != n_inputs {
                return Err(RbfError::DimensionMismatch {
                    field: "centres",
                    expected: n_inputs,
                    found: c.len(),
                });
            }
            for &v in c {
                check_mean("centres", v)?;
            }
            flat.extend_from_slice(c);
        }
        for &s in &widths {
            check_width("widths", s)?;
        }
        let neg_inv = widths.iter().map(|&s| neg_inv_two_s2(s)).collect();
        Ok(JointGaussian {
            centres,
            widths,
            flat,
            neg_inv,
            n_inputs,
        })
    }

    /// A tensor grid: `n_per_axis` evenly spaced values over `lo..=hi` on each
    /// of `n_inputs` axes, `n_per_axis^n_inputs` nodes, one width `s` for all.
    /// Node order is lexicographic with the **last** input varying fastest
    /// (node `j = sum_i k_i n_per_axis^(n_inputs-1-i)`).
    ///
    /// Errors: zero sizes ([`RbfError::InvalidSize`]), invalid `lo`, `hi`, `s`
    /// ([`RbfError::InvalidParameter`]), more than [`Self::MAX_NODES`] nodes
    /// ([`RbfError::TooManyNodes`]).
    pub fn grid(
        n_inputs: usize,
        lo: f64,
        hi: f64,
        n_per_axis: usize,
        s: f64,
    ) -> Result<Self, RbfError> {
        if n_inputs == 0 {
            return Err(RbfError::InvalidSize {
                field: "n_inputs",
                value: 0,
                reason: "at least one input is needed",
            });
        }
        if n_per_axis == 0 {
            return Err(RbfError::InvalidSize {
                field: "n_per_axis",
                value: 0,
                reason: "at least one node per axis is needed",
            });
        }
        let n_nodes = u32::try_from(n_inputs)
            .ok()
            .and_then(|p| n_per_axis.checked_pow(p))
            .unwrap_or(usize::MAX);
        if n_nodes > Self::MAX_NODES {
            return Err(RbfError::TooManyNodes {
                field: "n_per_axis",
                value: n_nodes,
                max: Self::MAX_NODES,
            });
        }
        let axis = linspace("lo", lo, hi, n_per_axis).map_err(|e| match e {
            RbfError::InvalidSize { value, reason, .. } => RbfError::InvalidSize {
                field: "n_per_axis",
                value,
                reason,
            },
            e => e,
        })?;
        check_width("s", s)?;
        let mut centres = Vec::with_capacity(n_nodes);
        let mut idx = vec![0usize; n_inputs];
        for _ in 0..n_nodes {
            centres.push(idx.iter().map(|&k| axis[k]).collect());
            // Increment the mixed-radix counter, last input fastest.
            for d in (0..n_inputs).rev() {
                idx[d] += 1;
                if idx[d] < n_per_axis {
                    break;
                }
                idx[d] = 0;
            }
        }
        Self::new(centres, vec![s; n_nodes])
    }

    /// Centre vectors `c_j`.
    pub fn centres(&self) -> &[Vec<f64>] {
        &self.centres
    }

    /// Widths (standard deviations `s_j`).
    pub fn widths(&self) -> &[f64] {
        &self.widths
    }
}

impl Basis for JointGaussian {
    fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    fn n_basis(&self) -> usize {
        self.widths.len()
    }

    fn eval(&self, x: &[f64], out: &mut [f64]) {
        debug_assert_eq!(x.len(), self.n_inputs);
        debug_assert_eq!(out.len(), self.widths.len());
        for ((o, c), &k) in out
            .iter_mut()
            .zip(self.flat.chunks_exact(self.n_inputs))
            .zip(&self.neg_inv)
        {
            let mut d2 = 0.0;
            for (&xi, &ci) in x.iter().zip(c) {
                let d = xi - ci;
                d2 += d * d;
            }
            *o = libm::exp(d2 * k);
        }
    }
}
