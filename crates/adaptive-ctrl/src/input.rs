//! The map from measurement and reference to the network input `x`
//! (paper eq. 11).

use crate::controller::{Measurement, Reference};
use crate::filtered::sgn;

/// How a controller builds its network input `x` from the reference and the
/// measurement of its own joints.
///
/// An enum (not a trait) so that a scenario can choose it at run time while
/// the hot loop stays free of virtual calls; further maps are added as
/// variants.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum NetworkInput {
    /// The paper's input (eq. 11, with the eq. 21 argument list read as
    /// eq. 28 writes it): for the controller's joints `j_1..j_m`, in this order,
    ///
    /// `x = [q_d(j_1..j_m), qd_d(j_1..j_m), qdd_d(j_1..j_m), sgn(qd(j_1..j_m))]`
    ///
    /// where `qd` is the *measured* velocity and `sgn(0) = 0`; `4 m` inputs
    /// (8 for the paper's NN1 on gamma, psi; 4 for NN2 on z).
    #[default]
    Paper,
}

impl NetworkInput {
    /// Number of inputs produced for a controller on `n_joints` joints.
    pub fn n_inputs(&self, n_joints: usize) -> usize {
        match self {
            NetworkInput::Paper => 4 * n_joints,
        }
    }

    /// Where joint `i` (of `n_joints`) puts its four values in `x`, in the
    /// order of [`values`](Self::values).
    #[inline(always)]
    pub(crate) fn slots(&self, n_joints: usize, i: usize) -> [usize; 4] {
        match self {
            NetworkInput::Paper => [i, n_joints + i, 2 * n_joints + i, 3 * n_joints + i],
        }
    }

    /// The four values of joint `j`: `q_d`, `qd_d`, `qdd_d`, `sgn(qd)`.
    #[inline(always)]
    pub(crate) fn values(
        &self,
        j: usize,
        meas: Measurement<'_>,
        reference: Reference<'_>,
    ) -> [f64; 4] {
        match self {
            NetworkInput::Paper => [
                reference.q[j],
                reference.qd[j],
                reference.qdd[j],
                sgn(meas.qd[j]),
            ],
        }
    }

    /// Write the values of joint `j`, the `i`-th of `n_joints`, into `x`
    /// (for [`build`](Self::build) and the controllers).
    #[inline(always)]
    pub(crate) fn write_joint(
        &self,
        n_joints: usize,
        i: usize,
        j: usize,
        meas: Measurement<'_>,
        reference: Reference<'_>,
        x: &mut [f64],
    ) {
        for (s, v) in self
            .slots(n_joints, i)
            .into_iter()
            .zip(self.values(j, meas, reference))
        {
            x[s] = v;
        }
    }

    /// Write `x` for the joints `joints` (indices into the full-dof vectors of
    /// `meas` and `reference`) into `out` (length
    /// [`n_inputs`](Self::n_inputs)`(joints.len())`). Does not allocate.
    #[inline]
    pub fn build(
        &self,
        joints: &[usize],
        meas: Measurement<'_>,
        reference: Reference<'_>,
        out: &mut [f64],
    ) {
        debug_assert_eq!(out.len(), self.n_inputs(joints.len()));
        for (i, &j) in joints.iter().enumerate() {
            self.write_joint(joints.len(), i, j, meas, reference, out);
        }
    }
}
