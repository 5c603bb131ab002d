//! Several networks in one pass: their basis rows, outputs and either the
//! factored Euler step of their weights (a sampled controller) or the
//! weights' rates (a continuous-time one), with the rows kept in registers.
//!
//! [`Basis::eval`](crate::Basis::eval) followed by a weight pass writes `Y`
//! to memory and reads it back: each input's row of eleven Gaussians is
//! written as three vectors at offsets `11 i`, the pass reads `Y` four
//! aligned elements at a time, and a read that straddles two writes cannot
//! be forwarded from the store buffer. [`FusedNets`] keeps the rows in
//! registers and rearranges them into the pass's vectors with lane shuffles
//! (pure data movement), evaluates the exponentials of every network before
//! the first weight pass, and does the work of several networks in one
//! call. It performs the IEEE operations of the general path in the same
//! order, so it gives its bits.
//!
//! It covers what the paper needs and declines the rest, which then takes
//! the general path: [`SeparableGaussian`] bases whose every input takes the
//! evenly spaced row with exactly [`FUSED_PER_INPUT`] Gaussians, a number of
//! inputs that is a multiple of four (up to 16 per network, 32 in all), one
//! or two outputs per network, a [`GradientLaw`] with a scalar `eta`, and
//! AVX2 + FMA at run time. Where the CPU also has AVX-512F and AVX-512VL the
//! same code runs in a second compilation that enables them, for their 32
//! vector registers; its operations stay 256-bit wide, so the bits are the
//! same (`cargo xtask asm` checks that the release build emits no 512-bit
//! instruction there).

use crate::basis::SeparableGaussian;
use crate::law::{GradientLaw, Leakage, LearningRate};
use crate::{Basis, LearningLaw};

use super::row::Group;
use super::seal::Sealed;

/// The number of Gaussians per input the fused pass handles: eleven (the
/// paper's). Four rows of eleven fill eleven vectors of four exactly, which
/// the pass rearranges in registers.
pub const FUSED_PER_INPUT: usize = 11;
/// Most groups of four inputs in one network (16 inputs).
const MAX_NET_GROUPS: usize = 4;
/// Most groups of four inputs over all networks (32 inputs).
const MAX_GROUPS: usize = 8;
/// Most outputs of one network.
const MAX_OUTPUTS: usize = 2;
/// Per input: `g_j` padded to twelve.
const TABLE: usize = 12;

/// One network of a [`FusedNets`]: a basis, a law and where its weights
/// are, if the fused pass covers them.
#[derive(Debug, Clone, Copy)]
pub struct FusedNet<'a> {
    basis: &'a SeparableGaussian,
    eta: f64,
    leakage: Leakage,
    n_outputs: usize,
    weights_at: usize,
}

impl<'a> FusedNet<'a> {
    /// The network with `basis`, `law` and `n_outputs` outputs whose weights
    /// (column-major, `n_basis x n_outputs`) start at `weights_at` in the
    /// caller's state vector; `None` unless the basis is a
    /// [`SeparableGaussian`] and the law a [`GradientLaw`] with a scalar
    /// learning rate (the other conditions are checked by
    /// [`FusedNets::new`]).
    pub fn new<B, L>(basis: &'a B, law: &L, n_outputs: usize, weights_at: usize) -> Option<Self>
    where
        B: Basis + ?Sized,
        L: LearningLaw + ?Sized,
    {
        let basis = basis.as_separable(Sealed)?;
        let law: &GradientLaw = law.as_gradient(Sealed)?;
        let LearningRate::Scalar(eta) = *law.eta() else {
            return None;
        };
        Some(FusedNet {
            basis,
            eta,
            leakage: law.leakage(),
            n_outputs,
            weights_at,
        })
    }
}

/// The plan of one network.
#[derive(Debug, Clone, Copy)]
struct NetPlan {
    /// Number of groups of four inputs, and the index of the first one in
    /// [`FusedNets::groups`] (its inputs come at `4 g0 ..` in `x`).
    n_groups: usize,
    g0: usize,
    /// Outputs, and where its errors and outputs start in `e` and `out`.
    m: usize,
    e_at: usize,
    /// Where its weights start in the state (`44 n_groups` basis
    /// functions, `m` columns).
    w_at: usize,
    eta: f64,
    leakage: Leakage,
}

/// Several networks evaluated, output and stepped (or their rates written)
/// in one call (module docs), with the bits of the general path network by
/// network.
///
/// The networks' inputs are concatenated in one slice `x`, their errors
/// `e_f` in one slice `e`, their outputs in one slice `out`, and their
/// weights live in one state vector at the offsets given at construction.
#[derive(Debug, Clone)]
pub struct FusedNets {
    nets: Vec<NetPlan>,
    /// Lane parameters of every group of four inputs, all networks in order.
    groups: Vec<Group>,
    /// [`TABLE`] values per input, all networks in order.
    tables: Vec<f64>,
    n_x: usize,
    n_e: usize,
    /// One past the last weight in the state.
    w_end: usize,
    /// Run the compilation with AVX-512F/VL enabled (module docs).
    wide: bool,
    /// Scratch: the kernels `A` and `B` of each group, four lanes each,
    /// written by the first phase of a call and read by the second.
    ab: [[f64; 8]; MAX_GROUPS],
}

impl FusedNets {
    /// The plan for `nets`, or `None` if one of them is outside what the
    /// pass covers (module docs), the networks' weight ranges are not in
    /// increasing order without overlap, or there are none.
    pub fn new(nets: &[FusedNet<'_>]) -> Option<Self> {
        if nets.is_empty() {
            return None;
        }
        let mut plan = FusedNets {
            nets: Vec::with_capacity(nets.len()),
            groups: Vec::new(),
            tables: Vec::new(),
            n_x: 0,
            n_e: 0,
            w_end: 0,
            wide: cpu_has_wide_registers(),
            ab: [[0.0; 8]; MAX_GROUPS],
        };
        for net in nets {
            let rows = net.basis.rows();
            let n_in = net.basis.n_inputs();
            let n_groups = n_in / 4;
            let m = net.n_outputs;
            if n_in % 4 != 0
                || !(1..=MAX_NET_GROUPS).contains(&n_groups)
                || plan.groups.len() + n_groups > MAX_GROUPS
                || !(1..=MAX_OUTPUTS).contains(&m)
                || net.weights_at < plan.w_end
                || !net.eta.is_finite()
            {
                return None;
            }
            for i in 0..n_in {
                let r = rows.input(i)?;
                if r.n != FUSED_PER_INPUT || r.g.len() != TABLE {
                    return None;
                }
                plan.tables.extend_from_slice(&r.g);
            }
            debug_assert_eq!(rows.groups().len(), n_groups);
            plan.nets.push(NetPlan {
                n_groups,
                g0: plan.groups.len(),
                m,
                e_at: plan.n_e,
                w_at: net.weights_at,
                eta: net.eta,
                leakage: net.leakage,
            });
            plan.groups.extend_from_slice(rows.groups());
            plan.n_x += n_in;
            plan.n_e += m;
            plan.w_end = net.weights_at.checked_add(n_in * FUSED_PER_INPUT * m)?;
        }
        Some(plan)
    }

    /// Whether the compilation with AVX-512F and AVX-512VL enabled may run
    /// (the default: where the CPU has them) or only the AVX2 + FMA one. Both
    /// give the same bits; this is for comparing them.
    pub fn set_wide_registers(&mut self, allowed: bool) {
        self.wide = allowed && cpu_has_wide_registers();
    }

    /// Total number of inputs (the length of `x`).
    pub fn n_inputs(&self) -> usize {
        self.n_x
    }

    /// Total number of outputs (the length of `e` and `out`).
    pub fn n_outputs(&self) -> usize {
        self.n_e
    }

    /// For every network: `Y(x)`, its output `Theta^T Y` into `out`, and its
    /// weights (in `state`) stepped with step `ts`, exactly as the general
    /// path ([`Basis::eval`](crate::Basis::eval), then
    /// [`output_and_step`](crate::output_and_step)) would. Returns `true` if
    /// it did; `false` if it did nothing at all (`out` and `state`
    /// untouched) because the vector kernels are off or unsupported, an input
    /// is outside the row's range (or not finite), or a slice has the wrong
    /// length (`x`: [`n_inputs`](Self::n_inputs), `e` and `out`:
    /// [`n_outputs`](Self::n_outputs), `state`: at least the end of the last
    /// network's weights). Does not allocate.
    #[inline]
    pub fn output_and_step(
        &mut self,
        x: &[f64],
        e: &[f64],
        ts: f64,
        state: &mut [f64],
        out: &mut [f64],
    ) -> bool {
        if !self.lengths_fit(x, e, state.len(), out) {
            return false;
        }
        #[cfg(target_arch = "x86_64")]
        if let Some(simd) = super::vector_lanes() {
            return avx::step(self, simd, x, e, ts, state, out);
        }
        let _ = ts;
        false
    }

    /// For every network: `Y(x)`, its output `Theta^T Y` into `out`, and the
    /// rate of its weights (read from `state`) written into `rate` at the
    /// same offsets, exactly as [`Basis::eval`](crate::Basis::eval),
    /// [`network_output`](crate::network_output) and
    /// [`LearningLaw::weight_rate`] would (the continuous-time controller's
    /// evaluation). Entries of `rate` outside the networks' weight ranges
    /// are untouched. Returns `true` if it did, `false` if it did nothing at
    /// all for the reasons of [`output_and_step`](Self::output_and_step);
    /// `rate` must be at least as long as `state` needs to be. Does not
    /// allocate.
    #[inline]
    pub fn output_and_rate(
        &mut self,
        x: &[f64],
        e: &[f64],
        state: &[f64],
        out: &mut [f64],
        rate: &mut [f64],
    ) -> bool {
        if !self.lengths_fit(x, e, state.len().min(rate.len()), out) {
            return false;
        }
        #[cfg(target_arch = "x86_64")]
        if let Some(simd) = super::vector_lanes() {
            let io = avx::Apart { w: state, rate };
            return avx::rate(self, simd, x, e, io, out);
        }
        false
    }

    /// The length checks of both entry points (`w_len`: the length of the
    /// weights' slice or slices).
    #[inline]
    fn lengths_fit(&self, x: &[f64], e: &[f64], w_len: usize, out: &[f64]) -> bool {
        x.len() == self.n_x && e.len() == self.n_e && out.len() == self.n_e && w_len >= self.w_end
    }
}

/// Whether this CPU has AVX-512F and AVX-512VL (and AVX2 and FMA).
fn cpu_has_wide_registers() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        pulp::x86::V3::is_available()
            && std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512vl")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(target_arch = "x86_64")]
mod avx {
    //! The pass, written once on `pulp`'s AVX2 + FMA token and compiled
    //! twice: as `pulp` vectorizes it, and with AVX-512F/VL enabled as well
    //! (for their registers).
    use core::arch::x86_64::__m256d;

    use pulp::x86::V3;

    use super::{FusedNets, MAX_GROUPS, NetPlan, TABLE};
    use crate::accel::lanes::{Avx2, Lanes};
    use crate::accel::row::row;
    use crate::law::Leakage;

    /// Where the pass reads the weights and writes their steps or rates.
    pub(super) trait Io {
        /// Whether the pass writes steps (else rates).
        const STEP: bool;
        /// The same for one network's `len` weights from `at`.
        type Net<'a>: NetIo
        where
            Self: 'a;
        /// One network's share: its `len` weights from `at` (checked once,
        /// here, for the whole pass).
        fn net(&mut self, at: usize, len: usize) -> Self::Net<'_>;
    }

    /// One network's weights and where their steps or rates go.
    pub(super) trait NetIo {
        /// The weights.
        fn w(&self) -> &[f64];
        /// Where the steps or rates go (the weights themselves for a step).
        fn out(&mut self) -> &mut [f64];
    }

    /// The weights stepped in place.
    pub(super) struct InPlace<'a>(pub(super) &'a mut [f64]);

    impl Io for InPlace<'_> {
        const STEP: bool = true;
        type Net<'a>
            = &'a mut [f64]
        where
            Self: 'a;
        #[inline(always)]
        fn net(&mut self, at: usize, len: usize) -> &mut [f64] {
            &mut self.0[at..][..len]
        }
    }

    impl NetIo for &mut [f64] {
        #[inline(always)]
        fn w(&self) -> &[f64] {
            self
        }
        #[inline(always)]
        fn out(&mut self) -> &mut [f64] {
            self
        }
    }

    /// The weights read, their rates written elsewhere.
    pub(super) struct Apart<'a> {
        pub(super) w: &'a [f64],
        pub(super) rate: &'a mut [f64],
    }

    impl Io for Apart<'_> {
        const STEP: bool = false;
        type Net<'a>
            = (&'a [f64], &'a mut [f64])
        where
            Self: 'a;
        #[inline(always)]
        fn net(&mut self, at: usize, len: usize) -> (&[f64], &mut [f64]) {
            (&self.w[at..][..len], &mut self.rate[at..][..len])
        }
    }

    impl NetIo for (&[f64], &mut [f64]) {
        #[inline(always)]
        fn w(&self) -> &[f64] {
            self.0
        }
        #[inline(always)]
        fn out(&mut self) -> &mut [f64] {
            self.1
        }
    }

    /// The step: both phases in the compilation the plan allows.
    #[inline(always)]
    pub(super) fn step(
        p: &mut FusedNets,
        simd: V3,
        x: &[f64],
        e: &[f64],
        ts: f64,
        state: &mut [f64],
        out: &mut [f64],
    ) -> bool {
        if p.wide {
            // SAFETY: `wide` is set only where the CPU has AVX-512F and
            // AVX-512VL (`cpu_has_wide_registers`), the features the wide
            // compilation enables beyond the token's AVX2 + FMA.
            return unsafe { step_wide(p, simd, x, e, ts, state, out) };
        }
        vectorized(p, simd, x, e, ts, InPlace(state), out)
    }

    /// The rates: both phases in the compilation the plan allows.
    #[inline(always)]
    pub(super) fn rate(
        p: &mut FusedNets,
        simd: V3,
        x: &[f64],
        e: &[f64],
        io: Apart<'_>,
        out: &mut [f64],
    ) -> bool {
        if p.wide {
            // SAFETY: as in `step`.
            return unsafe { rate_wide(p, simd, x, e, io, out) };
        }
        vectorized(p, simd, x, e, 0.0, io, out)
    }

    /// Both phases as `pulp` vectorizes them, with AVX2 + FMA.
    #[inline(always)]
    fn vectorized<W: Io>(
        p: &mut FusedNets,
        simd: V3,
        x: &[f64],
        e: &[f64],
        ts: f64,
        io: W,
        out: &mut [f64],
    ) -> bool {
        let mut args = Phases {
            p,
            simd,
            x,
            e,
            ts,
            io: Some(io),
            out,
        };
        // The arguments by reference: one register into the vectorized
        // function instead of ten words through memory.
        simd.vectorize(&mut args)
    }

    /// [`phases`]' arguments, as `pulp` vectorizes it (a struct, not a
    /// closure: see `crate::accel::Kernel`).
    struct Phases<'a, W> {
        p: &'a mut FusedNets,
        simd: V3,
        x: &'a [f64],
        e: &'a [f64],
        ts: f64,
        io: Option<W>,
        out: &'a mut [f64],
    }

    impl<W: Io> pulp::NullaryFnOnce for &mut Phases<'_, W> {
        type Output = bool;
        #[inline(always)]
        fn call(self) -> bool {
            let io = self.io.take().expect("taken once");
            phases(
                self.p,
                Avx2(self.simd),
                self.x,
                self.e,
                self.ts,
                io,
                self.out,
            )
        }
    }

    /// The step with AVX-512F/VL enabled as well: the compiler may use 32
    /// vector registers (fewer spills); the operations are the token's
    /// 256-bit ones, so the bits are the same.
    #[target_feature(enable = "avx2,fma,avx512f,avx512vl")]
    #[inline(never)]
    fn step_wide(
        p: &mut FusedNets,
        simd: V3,
        x: &[f64],
        e: &[f64],
        ts: f64,
        state: &mut [f64],
        out: &mut [f64],
    ) -> bool {
        phases(p, Avx2(simd), x, e, ts, InPlace(state), out)
    }

    /// The rates with AVX-512F/VL enabled as well (as [`step_wide`]).
    #[target_feature(enable = "avx2,fma,avx512f,avx512vl")]
    #[inline(never)]
    fn rate_wide(
        p: &mut FusedNets,
        simd: V3,
        x: &[f64],
        e: &[f64],
        io: Apart<'_>,
        out: &mut [f64],
    ) -> bool {
        phases(p, Avx2(simd), x, e, 0.0, io, out)
    }

    /// The kernels (`A`, `B`) of every group first, then network by
    /// network the rows, rearranged in registers, and the weight pass.
    #[inline(always)]
    fn phases<W: Io>(
        p: &mut FusedNets,
        s: Avx2,
        x: &[f64],
        e: &[f64],
        ts: f64,
        mut io: W,
        out: &mut [f64],
    ) -> bool {
        let mut ok = true;
        for gi in 0..p.groups.len() {
            let xg = &x[4 * gi..4 * gi + 4];
            // Four scalar loads through opaque references: the caller has
            // usually just stored the inputs one by one, and a 256-bit load
            // of four separate stores cannot be forwarded from the store
            // buffer. The compiler would merge plain loads into one.
            let ld = |l: usize| *core::hint::black_box(&xg[l]);
            let xv = s.set([ld(0), ld(1), ld(2), ld(3)]);
            let (a, b, gate) = p.groups[gi].kernels(s, xv);
            ok &= gate == 0b1111;
            let ab = &mut p.ab[gi];
            s.store(a, &mut ab[..4]);
            s.store(b, &mut ab[4..]);
        }
        if !ok {
            return false;
        }
        let k = Kernels {
            ab: &p.ab,
            tables: &p.tables,
        };
        for net in &p.nets {
            let leak = !matches!(net.leakage, Leakage::None);
            let (io, out) = (&mut io, &mut *out);
            match (net.n_groups, net.m, leak) {
                (1, 1, true) => net_pass::<1, 1, true, W>(s, &k, net, e, ts, io, out),
                (1, 1, false) => net_pass::<1, 1, false, W>(s, &k, net, e, ts, io, out),
                (1, _, true) => net_pass::<1, 2, true, W>(s, &k, net, e, ts, io, out),
                (1, _, false) => net_pass::<1, 2, false, W>(s, &k, net, e, ts, io, out),
                (2, 1, true) => net_pass::<2, 1, true, W>(s, &k, net, e, ts, io, out),
                (2, 1, false) => net_pass::<2, 1, false, W>(s, &k, net, e, ts, io, out),
                (2, _, true) => net_pass::<2, 2, true, W>(s, &k, net, e, ts, io, out),
                (2, _, false) => net_pass::<2, 2, false, W>(s, &k, net, e, ts, io, out),
                (3, 1, true) => net_pass::<3, 1, true, W>(s, &k, net, e, ts, io, out),
                (3, 1, false) => net_pass::<3, 1, false, W>(s, &k, net, e, ts, io, out),
                (3, _, true) => net_pass::<3, 2, true, W>(s, &k, net, e, ts, io, out),
                (3, _, false) => net_pass::<3, 2, false, W>(s, &k, net, e, ts, io, out),
                (_, 1, true) => net_pass::<4, 1, true, W>(s, &k, net, e, ts, io, out),
                (_, 1, false) => net_pass::<4, 1, false, W>(s, &k, net, e, ts, io, out),
                (_, _, true) => net_pass::<4, 2, true, W>(s, &k, net, e, ts, io, out),
                (_, _, false) => net_pass::<4, 2, false, W>(s, &k, net, e, ts, io, out),
            }
        }
        true
    }

    /// What the first phase computed, per group of four inputs (`A` in
    /// lanes 0..4, `B` in 4..8), and the tables `g_j`.
    struct Kernels<'a> {
        ab: &'a [[f64; 8]; MAX_GROUPS],
        tables: &'a [f64],
    }

    /// Lane `L` of `v` in every lane.
    #[inline(always)]
    fn lane<const L: usize>(s: Avx2, v: __m256d) -> __m256d {
        let avx2 = s.0.avx2;
        match L {
            0 => avx2._mm256_permute4x64_pd::<0x00>(v),
            1 => avx2._mm256_permute4x64_pd::<0x55>(v),
            2 => avx2._mm256_permute4x64_pd::<0xAA>(v),
            _ => avx2._mm256_permute4x64_pd::<0xFF>(v),
        }
    }

    /// The three vectors of row `L` of a group (input `4 gi + L`, `t` the
    /// group's four tables, `(a, b)` its kernels): `A B^j g_j` exactly as
    /// the basis forms it.
    #[inline(always)]
    fn group_row<const L: usize>(
        s: Avx2,
        t: &[f64; 4 * TABLE],
        a: __m256d,
        b: __m256d,
    ) -> [__m256d; 3] {
        row::<Avx2, 3>(s, &t[L * TABLE..], lane::<L>(s, a), lane::<L>(s, b))
    }

    /// `[a1, a2, a3, b0]`.
    #[inline(always)]
    fn shift1(s: Avx2, a: __m256d, b: __m256d) -> __m256d {
        let avx = s.0.avx;
        avx._mm256_shuffle_pd::<0b0101>(a, avx._mm256_permute2f128_pd::<0x21>(a, b))
    }

    /// `[a3, b0, b1, b2]`.
    #[inline(always)]
    fn shift3(s: Avx2, a: __m256d, b: __m256d) -> __m256d {
        let avx = s.0.avx;
        avx._mm256_shuffle_pd::<0b0101>(avx._mm256_permute2f128_pd::<0x21>(a, b), b)
    }

    /// The per-column factors of a network's pass, in every lane: `a` and
    /// `b_j = g e_j` of the step, `eta`, `c` and `e_j` of the rate
    /// (`crate::accel::pass`).
    struct Factors<const M: usize> {
        a: __m256d,
        b: [__m256d; M],
        eta: __m256d,
        c: __m256d,
        e: [__m256d; M],
    }

    /// One vector `yv = Y[4c..4c + 4]` of the pass: for every column `j`,
    /// accumulator `acc[j][L]` takes `t yv` by a fused multiply-add (`t` the
    /// four weights at `j n + off` of the network's weights), and the four
    /// weights' steps or rates are written at the same place.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn chunk<const M: usize, const LEAK: bool, const L: usize, IO: NetIo>(
        s: Avx2,
        yv: __m256d,
        n: usize,
        off: usize,
        f: &Factors<M>,
        io: &mut IO,
        acc: &mut [[__m256d; 4]; M],
        step: bool,
    ) {
        for (j, a) in acc.iter_mut().enumerate() {
            let k = j * n + off;
            let tv = s.load(&io.w()[k..]);
            a[L] = s.mul_add(tv, yv, a[L]);
            let new = if step {
                if LEAK {
                    s.mul_add(f.a, tv, s.mul(f.b[j], yv))
                } else {
                    s.mul_add(f.b[j], yv, tv)
                }
            } else {
                let ye = s.mul(yv, f.e[j]);
                let inner = if LEAK { s.sub(ye, s.mul(f.c, tv)) } else { ye };
                s.mul(f.eta, inner)
            };
            s.store(new, &mut io.out()[k..]);
        }
    }

    /// One network: its rows, output and weight steps or rates (`NG` groups,
    /// `M` outputs, with or without leakage), the association and the
    /// operations of `crate::accel::pass`.
    #[inline(always)]
    fn net_pass<const NG: usize, const M: usize, const LEAK: bool, W: Io>(
        s: Avx2,
        k: &Kernels<'_>,
        net: &NetPlan,
        e: &[f64],
        ts: f64,
        io: &mut W,
        out: &mut [f64],
    ) {
        // The number of basis functions, a constant for the compiler.
        let n = 44 * NG;
        debug_assert_eq!(NG, net.n_groups);
        let e = &e[net.e_at..net.e_at + M];
        // The network's weights, checked once here (the entry points checked
        // the slices' lengths): the accesses below are at offsets below the
        // constant `M n`, which the compiler then checks at compile time.
        let mut io = io.net(net.w_at, M * n);
        let io = &mut io;
        let out = &mut out[net.e_at..net.e_at + M];
        let c = net.leakage.coefficient(e).unwrap_or(0.0);
        let g = ts * net.eta;
        let a = crate::accel::pass::leak_factor(g, c);
        let av = s.splat(a);
        let mut f = Factors {
            a: av,
            b: [av; M],
            eta: s.splat(net.eta),
            c: s.splat(c),
            e: [av; M],
        };
        for (j, &ej) in e.iter().enumerate() {
            if W::STEP {
                f.b[j] = s.splat(g * ej);
            } else {
                f.e[j] = s.splat(ej);
            }
        }
        // Chunk `ci` (`Y[4 ci..4 ci + 4]`) goes to accumulator `ci mod 4`.
        // A group holds chunks `11 q .. 11 q + 11` and `11 = 3 mod 4`, so
        // `acc` is kept rotated: `acc[j][l]` is accumulator `(3 q + l) mod 4`
        // of column `j` while group `q` runs, and its chunk `i` goes to
        // `acc[j][i mod 4]` (constant indices).
        let zero = s.splat(0.0);
        let mut acc = [[zero; 4]; M];
        let (avx, avx2) = (s.0.avx, s.0.avx2);
        for q in 0..NG {
            let gi = net.g0 + q;
            let t: &[f64; 4 * TABLE] = k.tables[4 * gi * TABLE..][..4 * TABLE]
                .try_into()
                .expect("FusedNets::new: four tables per group");
            let ab = &k.ab[gi];
            let (a, b) = (s.load(&ab[..4]), s.load(&ab[4..]));
            let o = 44 * q;
            // The rows start at lanes 0, 3, 2 and 1 of chunks 0, 2, 5 and 8;
            // each is consumed as soon as its chunks are formed (fewer live
            // registers). Rows are three vectors, the last one's fourth lane
            // unused.
            let r0 = group_row::<0>(s, t, a, b);
            chunk::<M, LEAK, 0, _>(s, r0[0], n, o, &f, io, &mut acc, W::STEP);
            chunk::<M, LEAK, 1, _>(s, r0[1], n, o + 4, &f, io, &mut acc, W::STEP);
            let r1 = group_row::<1>(s, t, a, b);
            // [r0_8, r0_9, r0_10, r1_0]
            let y = avx._mm256_blend_pd::<0b1000>(r0[2], avx2._mm256_permute4x64_pd::<0x00>(r1[0]));
            chunk::<M, LEAK, 2, _>(s, y, n, o + 8, &f, io, &mut acc, W::STEP);
            let y = shift1(s, r1[0], r1[1]);
            chunk::<M, LEAK, 3, _>(s, y, n, o + 12, &f, io, &mut acc, W::STEP);
            let y = shift1(s, r1[1], r1[2]);
            chunk::<M, LEAK, 0, _>(s, y, n, o + 16, &f, io, &mut acc, W::STEP);
            let r2 = group_row::<2>(s, t, a, b);
            // [r1_9, r1_10, r2_0, r2_1]
            let y = avx._mm256_permute2f128_pd::<0x20>(
                avx2._mm256_permute4x64_pd::<0b00_00_10_01>(r1[2]),
                r2[0],
            );
            chunk::<M, LEAK, 1, _>(s, y, n, o + 20, &f, io, &mut acc, W::STEP);
            let y = avx._mm256_permute2f128_pd::<0x21>(r2[0], r2[1]);
            chunk::<M, LEAK, 2, _>(s, y, n, o + 24, &f, io, &mut acc, W::STEP);
            let y = avx._mm256_permute2f128_pd::<0x21>(r2[1], r2[2]);
            chunk::<M, LEAK, 3, _>(s, y, n, o + 28, &f, io, &mut acc, W::STEP);
            let r3 = group_row::<3>(s, t, a, b);
            // [r2_10, r3_0, r3_1, r3_2]
            let y = shift3(s, avx2._mm256_permute4x64_pd::<0b10_00_00_00>(r2[2]), r3[0]);
            chunk::<M, LEAK, 0, _>(s, y, n, o + 32, &f, io, &mut acc, W::STEP);
            let y = shift3(s, r3[0], r3[1]);
            chunk::<M, LEAK, 1, _>(s, y, n, o + 36, &f, io, &mut acc, W::STEP);
            let y = shift3(s, r3[1], r3[2]);
            chunk::<M, LEAK, 2, _>(s, y, n, o + 40, &f, io, &mut acc, W::STEP);
            // Next group: its chunk 0 is chunk `11 (q + 1)`.
            for a in acc.iter_mut() {
                *a = [a[3], a[0], a[1], a[2]];
            }
        }
        // Back to `acc[j][m]` = accumulator `m`: after `NG` groups,
        // `acc[j][l]` is accumulator `(3 NG + l) mod 4`.
        let base = (3 * NG) % 4;
        for a in acc.iter_mut() {
            let r = *a;
            for (m, am) in a.iter_mut().enumerate() {
                *am = r[(m + 4 - base) % 4];
            }
        }
        for (o, a) in out.iter_mut().zip(&acc) {
            let l = s.to_array(s.add(s.add(a[0], a[1]), s.add(a[2], a[3])));
            // `+ 0.0`: the general pass adds its (empty) scalar tail.
            *o = ((l[0] + l[1]) + (l[2] + l[3])) + 0.0;
        }
    }
}
