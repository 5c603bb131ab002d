//! One fused pass for several networks: basis rows, network outputs and
//! either the forward-Euler step of their weights (the sampled-data
//! controller) or the weights' rates (the continuous-time one), with the
//! basis rows kept in registers.
//!
//! [`Basis::eval`](crate::Basis::eval) followed by
//! [`LearningLaw::output_and_step`](crate::LearningLaw::output_and_step)
//! (or [`output_and_rate`](crate::LearningLaw::output_and_rate))
//! writes `Y` to memory and reads it back. Each input's row of eleven
//! Gaussians is written as three vectors (four, four and three lanes) at
//! offsets `11 i`, while the weight pass reads `Y` four aligned elements at a
//! time, so almost every read straddles two writes, which a CPU cannot
//! forward from its store buffer: the pass waits until the basis's stores
//! have left it. [`FusedNets`] keeps the rows in registers and rearranges
//! them into the pass's vectors with lane shuffles (pure data movement), so
//! it performs exactly the IEEE operations of the two calls, in the same
//! order, and gives the same bits (tested); it also evaluates the
//! exponentials of every network before the first weight pass, and does the
//! work of several networks in one call. It computes the rows of the inputs
//! `-1`, `0` and `1` (the values of `sgn(qd)`) like any other, which the
//! basis copies from its cache: the cache holds the same bits, and a copy
//! chosen per row was a branch per row, which cost more than the
//! arithmetic (80.0 -> 74.2 ns on the paper's networks without it).
//!
//! It covers what the paper needs and declines everything else, which then
//! takes the general path: [`SeparableGaussian`] bases whose every input
//! takes the fast path with exactly [`FUSED_PER_INPUT`] Gaussians, a number
//! of inputs that is a multiple of four (up to 16 per network, 32 in all),
//! one or two outputs per network, and a law of the leakage family with a
//! scalar rate ([`LearningLaw::scalar_leakage`](crate::LearningLaw::scalar_leakage)).
//! At run time it needs AVX2 and FMA ([`vector_kernels`](crate::vector_kernels)).
//! On CPUs that also have AVX-512F and AVX-512VL the same code runs in a
//! second compilation that enables them, for their 32 vector registers
//! (fewer spills; about 10% faster on the paper's controller step). Its
//! operations stay 256-bit wide, so the bits are the same (tested). Keep
//! the kernel free of large zero-initialized arrays: with AVX-512 enabled
//! the compiler clears them with 512-bit stores, which made the time vary
//! from 94 to 153 ns in an earlier version. `cargo xtask asm` (run by CI)
//! checks that the release build's `step_wide` and `rate_wide` use no `zmm`
//! register.

use crate::basis::SeparableGaussian;
use crate::fast::Group;
use crate::law::{Leakage, ScalarLeakage};

/// The number of Gaussians per input the fused kernel handles: eleven (the
/// paper's). Four rows of eleven fill eleven vectors of four exactly, which
/// the kernel rearranges in registers.
pub const FUSED_PER_INPUT: usize = 11;
/// Most groups of four inputs in one network (16 inputs).
const MAX_NET_GROUPS: usize = 4;
/// Most groups of four inputs over all networks (32 inputs).
const MAX_GROUPS: usize = 8;
/// Most outputs of one network.
const MAX_OUTPUTS: usize = 2;
/// Per input: `g_j` padded to 12.
const TABLE: usize = 12;

/// One network of a [`FusedNets`].
#[derive(Debug, Clone, Copy)]
pub struct FusedNet<'a> {
    /// Its basis.
    pub basis: &'a SeparableGaussian,
    /// Its law ([`LearningLaw::scalar_leakage`](crate::LearningLaw::scalar_leakage)).
    pub law: ScalarLeakage,
    /// Its number of outputs (columns of its weight matrix).
    pub n_outputs: usize,
    /// Where its weights (column-major, `n_basis x n_outputs`) start in the
    /// caller's state vector.
    pub weights_at: usize,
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
    law: ScalarLeakage,
}

/// Several networks evaluated, output and stepped (or their rates written)
/// in one call (module docs), with the same bits as
/// [`Basis::eval`](crate::Basis::eval) and
/// [`LearningLaw::output_and_step`](crate::LearningLaw::output_and_step)
/// (or [`output_and_rate`](crate::LearningLaw::output_and_rate)) network by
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
}

impl FusedNets {
    /// The fused plan for `nets`, or `None` if one of them is outside what
    /// the kernel covers (module docs), the networks' weight ranges are not
    /// in increasing order without overlap, or there are none.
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
        };
        for net in nets {
            let b = net.basis;
            let n_in = crate::Basis::n_inputs(b);
            let n_groups = n_in / 4;
            let m = net.n_outputs;
            if n_in % 4 != 0
                || !(1..=MAX_NET_GROUPS).contains(&n_groups)
                || plan.groups.len() + n_groups > MAX_GROUPS
                || !(1..=MAX_OUTPUTS).contains(&m)
                || net.weights_at < plan.w_end
                || !net.law.eta.is_finite()
            {
                return None;
            }
            for i in 0..n_in {
                let fast = b.input_fast(i)?;
                if fast.n != FUSED_PER_INPUT || fast.g.len() != TABLE {
                    return None;
                }
                plan.tables.extend_from_slice(&fast.g);
            }
            let n_basis = n_in * FUSED_PER_INPUT;
            debug_assert_eq!(crate::Basis::n_basis(b), n_basis);
            debug_assert_eq!(b.lane_groups().len(), n_groups);
            plan.nets.push(NetPlan {
                n_groups,
                g0: plan.groups.len(),
                m,
                e_at: plan.n_e,
                w_at: net.weights_at,
                law: net.law,
            });
            plan.groups.extend_from_slice(b.lane_groups());
            plan.n_x += n_in;
            plan.n_e += m;
            plan.w_end = net.weights_at.checked_add(n_basis * m)?;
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
    /// weights (in `state`) stepped by its law with step `ts`, exactly as
    /// [`Basis::eval`](crate::Basis::eval) and
    /// [`LearningLaw::output_and_step`](crate::LearningLaw::output_and_step)
    /// would. Returns `true` if it did; `false` if it did nothing at all
    /// (`out` and `state` untouched) because the vector kernels are off or
    /// unsupported, an input is outside the fast path's range (or not
    /// finite), or a slice has the wrong length (`x`: [`n_inputs`](Self::n_inputs),
    /// `e` and `out`: [`n_outputs`](Self::n_outputs), `state`: at least the
    /// end of the last network's weights). The caller then takes the general
    /// path. Does not allocate.
    #[inline]
    pub fn output_and_step(
        &self,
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
        if crate::kernels::vector_kernels() {
            // SAFETY: `vector_kernels` is true only on CPUs with AVX2 and
            // FMA, and `wide` only on CPUs that also have AVX-512F and
            // AVX-512VL; the slice lengths were checked above.
            return unsafe {
                if self.wide {
                    avx::step_wide(self, x, e, ts, state, out)
                } else {
                    avx::step_avx2(self, x, e, ts, state, out)
                }
            };
        }
        let _ = ts;
        false
    }

    /// For every network: `Y(x)`, its output `Theta^T Y` into `out`, and the
    /// rate of its weights (read from `state`) written into `rate` at the
    /// same offsets, exactly as [`Basis::eval`](crate::Basis::eval) and
    /// [`LearningLaw::output_and_rate`](crate::LearningLaw::output_and_rate)
    /// would (the continuous-time controller's evaluation). Entries of
    /// `rate` outside the networks' weight ranges are untouched. Returns
    /// `true` if it did, `false` if it did nothing at all (`out` and `rate`
    /// untouched) for the reasons of [`output_and_step`](Self::output_and_step);
    /// `rate` must be at least as long as `state` needs to be. Does not
    /// allocate.
    #[inline]
    pub fn output_and_rate(
        &self,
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
        if crate::kernels::vector_kernels() {
            // SAFETY: as in `output_and_step`.
            return unsafe {
                if self.wide {
                    avx::rate_wide(self, x, e, state, rate, out)
                } else {
                    avx::rate_avx2(self, x, e, state, rate, out)
                }
            };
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

/// Kernel mode: the weights replaced by their forward-Euler step.
const MODE_STEP: u8 = 0;
/// Kernel mode: the rates of the weights written elsewhere.
const MODE_RATE: u8 = 1;

/// Whether this CPU has AVX-512F and AVX-512VL (and AVX2 and FMA).
fn cpu_has_wide_registers() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        crate::kernels::cpu_has_avx2_fma()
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
    //! The kernel, written once and compiled twice: with AVX2 + FMA, and
    //! with AVX-512F/VL enabled as well (for their registers).
    use core::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_blend_pd, _mm256_fmadd_pd, _mm256_loadu_pd, _mm256_mul_pd,
        _mm256_permute2f128_pd, _mm256_permute4x64_pd, _mm256_set1_pd, _mm256_setr_pd,
        _mm256_setzero_pd, _mm256_shuffle_pd, _mm256_storeu_pd, _mm256_sub_pd,
    };

    use core::mem::MaybeUninit;

    use super::{FusedNets, Leakage, MAX_GROUPS, MODE_RATE, MODE_STEP, NetPlan, TABLE};
    use crate::fast::avx2::{kernels_v, row_vecs};

    /// The outlined compilations of [`run`]: one per instruction set and
    /// mode. They take the weights as the slices whose lengths the entry
    /// points checked, and hand `run` raw pointers, so that one source
    /// serves both modes (the step writes in place, the rates elsewhere).
    macro_rules! compilation {
        ($(#[$doc:meta])* $features:literal, $step:ident, $rate:ident) => {
            $(#[$doc])*
            /// The step (`MODE_STEP`), weights in place in `state`.
            ///
            /// # Safety
            /// The CPU has the features enabled here; the slice lengths are
            /// as [`FusedNets::output_and_step`] checks them.
            #[target_feature(enable = $features)]
            pub(super) unsafe fn $step(
                p: &FusedNets,
                x: &[f64],
                e: &[f64],
                ts: f64,
                state: &mut [f64],
                out: &mut [f64],
            ) -> bool {
                let len = state.len();
                let w = state.as_mut_ptr();
                let io = Weights { w, op: w, len };
                // SAFETY: forwarded; `state` holds the weights (checked).
                unsafe { run::<MODE_STEP>(p, x, e, ts, io, out) }
            }

            $(#[$doc])*
            /// The rates (`MODE_RATE`): weights read from `state`, rates
            /// written into `rate`.
            ///
            /// # Safety
            /// As the step; the lengths as [`FusedNets::output_and_rate`]
            /// checks them.
            #[target_feature(enable = $features)]
            pub(super) unsafe fn $rate(
                p: &FusedNets,
                x: &[f64],
                e: &[f64],
                state: &[f64],
                rate: &mut [f64],
                out: &mut [f64],
            ) -> bool {
                let io = Weights {
                    w: state.as_ptr(),
                    op: rate.as_mut_ptr(),
                    len: state.len().min(rate.len()),
                };
                // SAFETY: forwarded; distinct slices holding the weights'
                // range (checked).
                unsafe { run::<MODE_RATE>(p, x, e, 0.0, io, out) }
            }
        };
    }

    compilation!(
        /// The AVX2 + FMA compilation.
        "avx2,fma",
        step_avx2,
        rate_avx2
    );
    compilation!(
        /// The same code with AVX-512F and AVX-512VL enabled: the compiler
        /// may use 32 vector registers (fewer spills); the operations are the
        /// same 256-bit ones, so the bits are the same.
        "avx2,fma,avx512f,avx512vl",
        step_wide,
        rate_wide
    );

    /// The kernels (`A`, `B`) of every group first, then network by
    /// network the rows, rearranged in registers, and the weight pass.
    ///
    /// # Safety
    /// As the compilations that inline it (the only callers): `io.w` valid
    /// for reads and `io.op` for writes of `io.len` elements, which hold the
    /// plan's weights; `io.op` equal to `io.w` or not overlapping it.
    #[inline(always)]
    unsafe fn run<const MODE: u8>(
        p: &FusedNets,
        x: &[f64],
        e: &[f64],
        ts: f64,
        io: Weights,
        out: &mut [f64],
    ) -> bool {
        // SAFETY (whole function): value intrinsics under the caller's
        // target features; the lengths of `x`, `e`, `out` and of the
        // weights at `w` and `op` were checked by the entry points, and
        // `FusedNets::new` guarantees the plan's shapes (below).
        unsafe {
            // Not zero-initialized (that would be 16 vector stores a call):
            // entries `0..groups.len()` are written below, and only those are
            // read (`Kernels`).
            let mut ab = [const { MaybeUninit::<(__m256d, __m256d)>::uninit() }; MAX_GROUPS];
            let mut ok = true;
            for (gi, g) in p.groups.iter().enumerate() {
                // Four scalar loads: the caller has usually just stored the
                // inputs one by one, and a 256-bit load of four separate
                // stores cannot be forwarded from the store buffer (it waits
                // until they reach the cache). The compiler merges plain
                // loads into one vector load; volatile ones it keeps apart.
                let xg = &x[4 * gi..4 * gi + 4];
                let ld = |l: usize| core::ptr::read_volatile(&xg[l]);
                let xv = _mm256_setr_pd(ld(0), ld(1), ld(2), ld(3));
                // Every row is computed, those of -1, 0 and 1 included (the
                // basis's cached rows hold the same bits): no branch per row.
                let (a, b, gate, _) = kernels_v(g, xv);
                ok &= gate == 0b1111;
                ab[gi].write((a, b));
            }
            if !ok {
                return false;
            }
            let k = Kernels {
                ab: &ab,
                tables: &p.tables,
            };
            for net in &p.nets {
                let leak = !matches!(net.law.leakage, Leakage::None);
                match (net.n_groups, net.m, leak) {
                    (1, 1, true) => net_pass::<1, 1, true, MODE>(&k, net, e, ts, io, out),
                    (1, 1, false) => net_pass::<1, 1, false, MODE>(&k, net, e, ts, io, out),
                    (1, _, true) => net_pass::<1, 2, true, MODE>(&k, net, e, ts, io, out),
                    (1, _, false) => net_pass::<1, 2, false, MODE>(&k, net, e, ts, io, out),
                    (2, 1, true) => net_pass::<2, 1, true, MODE>(&k, net, e, ts, io, out),
                    (2, 1, false) => net_pass::<2, 1, false, MODE>(&k, net, e, ts, io, out),
                    (2, _, true) => net_pass::<2, 2, true, MODE>(&k, net, e, ts, io, out),
                    (2, _, false) => net_pass::<2, 2, false, MODE>(&k, net, e, ts, io, out),
                    (3, 1, true) => net_pass::<3, 1, true, MODE>(&k, net, e, ts, io, out),
                    (3, 1, false) => net_pass::<3, 1, false, MODE>(&k, net, e, ts, io, out),
                    (3, _, true) => net_pass::<3, 2, true, MODE>(&k, net, e, ts, io, out),
                    (3, _, false) => net_pass::<3, 2, false, MODE>(&k, net, e, ts, io, out),
                    (_, 1, true) => net_pass::<4, 1, true, MODE>(&k, net, e, ts, io, out),
                    (_, 1, false) => net_pass::<4, 1, false, MODE>(&k, net, e, ts, io, out),
                    (_, _, true) => net_pass::<4, 2, true, MODE>(&k, net, e, ts, io, out),
                    (_, _, false) => net_pass::<4, 2, false, MODE>(&k, net, e, ts, io, out),
                }
            }
            true
        }
    }

    /// Where the weights are read (`w`) and their steps or rates written
    /// (`op`: `w` itself for the step), and how many elements both hold.
    #[derive(Clone, Copy)]
    struct Weights {
        w: *const f64,
        op: *mut f64,
        len: usize,
    }

    /// What the first phase computed, per group of four inputs: `ab` is
    /// initialized for the groups `0..groups.len()` of the plan, which are
    /// the only ones read.
    struct Kernels<'a> {
        ab: &'a [MaybeUninit<(__m256d, __m256d)>; MAX_GROUPS],
        tables: &'a [f64],
    }

    /// Lane `L` of `v` in every lane.
    #[inline(always)]
    unsafe fn lane<const L: usize>(v: __m256d) -> __m256d {
        // SAFETY: value intrinsics (caller's target features).
        unsafe {
            match L {
                0 => _mm256_permute4x64_pd::<0x00>(v),
                1 => _mm256_permute4x64_pd::<0x55>(v),
                2 => _mm256_permute4x64_pd::<0xAA>(v),
                _ => _mm256_permute4x64_pd::<0xFF>(v),
            }
        }
    }

    /// The three vectors of row `L` of a group (input `4 gi + L`, `t` the
    /// group's four tables, `(a, b)` its kernels): `A B^j g_j` exactly as
    /// the basis forms it.
    #[inline(always)]
    unsafe fn row<const L: usize>(
        t: &[f64; 4 * TABLE],
        (a, b): (__m256d, __m256d),
    ) -> [__m256d; 3] {
        // SAFETY: input L's `g_j` are `t[L TABLE..(L + 1) TABLE]`; value
        // intrinsics otherwise.
        unsafe { row_vecs::<3>(t.as_ptr().add(L * TABLE), lane::<L>(a), lane::<L>(b)) }
    }

    /// `[a1, a2, a3, b0]`.
    #[inline(always)]
    unsafe fn shift1(a: __m256d, b: __m256d) -> __m256d {
        // SAFETY: value intrinsics (caller's target features).
        unsafe { _mm256_shuffle_pd::<0b0101>(a, _mm256_permute2f128_pd::<0x21>(a, b)) }
    }

    /// `[a3, b0, b1, b2]`.
    #[inline(always)]
    unsafe fn shift3(a: __m256d, b: __m256d) -> __m256d {
        // SAFETY: value intrinsics (caller's target features).
        unsafe { _mm256_shuffle_pd::<0b0101>(_mm256_permute2f128_pd::<0x21>(a, b), b) }
    }

    /// The per-column factors of a network's weight pass: `a` and
    /// `b_j = g e_j` of the step (`MODE_STEP`), `eta`, `c` and `e_j` of the
    /// rate (`MODE_RATE`), each in every lane (`crate::step`'s `weight_op`).
    struct Factors<const M: usize> {
        a: __m256d,
        b: [__m256d; M],
        eta: __m256d,
        c: __m256d,
        e: [__m256d; M],
    }

    /// One vector `yv = Y[4c..4c + 4]` of the weight pass (`crate::step`'s
    /// `pass`): for every column `j`, accumulator `acc[j][L]` takes `t yv`
    /// by a fused multiply-add (`t` the four weights at `wp + j n + off`),
    /// and `op + j n + off` gets the four weights' step (`MODE_STEP`) or
    /// rates (`MODE_RATE`).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    unsafe fn chunk<const M: usize, const LEAK: bool, const L: usize, const MODE: u8>(
        yv: __m256d,
        wp: *const f64,
        op: *mut f64,
        n: usize,
        off: usize,
        f: &Factors<M>,
        acc: &mut [[__m256d; 4]; M],
    ) {
        // SAFETY: value intrinsics; the caller vouches for the four weights
        // at `wp + j n + off` and `op + j n + off` of every column `j < M`
        // (all four read before they are written, so `op == wp` is fine).
        unsafe {
            for (j, s) in acc.iter_mut().enumerate() {
                let tv = _mm256_loadu_pd(wp.add(j * n + off));
                s[L] = _mm256_fmadd_pd(tv, yv, s[L]);
                let new = if MODE == MODE_STEP {
                    if LEAK {
                        _mm256_fmadd_pd(f.a, tv, _mm256_mul_pd(f.b[j], yv))
                    } else {
                        _mm256_fmadd_pd(f.b[j], yv, tv)
                    }
                } else {
                    let ye = _mm256_mul_pd(yv, f.e[j]);
                    let inner = if LEAK {
                        _mm256_sub_pd(ye, _mm256_mul_pd(f.c, tv))
                    } else {
                        ye
                    };
                    _mm256_mul_pd(f.eta, inner)
                };
                _mm256_storeu_pd(op.add(j * n + off), new);
            }
        }
    }

    /// One network: its rows, output and weight step or rates (`NG` groups,
    /// `M` outputs, with or without leakage, `MODE`), the association and
    /// the operations of `crate::step` (`pass`).
    #[inline(always)]
    unsafe fn net_pass<const NG: usize, const M: usize, const LEAK: bool, const MODE: u8>(
        k: &Kernels<'_>,
        net: &NetPlan,
        e: &[f64],
        ts: f64,
        io: Weights,
        out: &mut [f64],
    ) {
        // The number of basis functions, a constant for the compiler.
        let n = 44 * NG;
        debug_assert_eq!(NG, net.n_groups);
        let e = &e[net.e_at..net.e_at + M];
        // The entry points checked this. Restating it (as slicing the
        // weights used to) gave back about 1 ns of the kernel's time,
        // measured; presumably the compiler then folds the addresses.
        assert!(net.w_at + M * n <= io.len, "FusedNets: weights in range");
        let out = &mut out[net.e_at..net.e_at + M];
        let c = match net.law.leakage {
            Leakage::None => 0.0,
            Leakage::Constant(c) => c,
            Leakage::ErrorNorm(delta) => delta * crate::law::norm2(e),
        };
        let g = ts * net.law.eta;
        let a = crate::step::leak_factor(g, c);
        // SAFETY (whole block): value intrinsics; `w` and `op` hold the
        // network's `M n` weights from `w_at` (the caller), and every access
        // below is at `j n + 4 ci + l < M n` (`ci < 11 NG = n / 4`).
        unsafe {
            let av = _mm256_set1_pd(a);
            // Loops, not `array::from_fn`: a closure would not inherit the
            // caller's target features.
            let mut f = Factors {
                a: av,
                b: [av; M],
                eta: _mm256_set1_pd(net.law.eta),
                c: _mm256_set1_pd(c),
                e: [av; M],
            };
            for (j, &ej) in e.iter().enumerate() {
                if MODE == MODE_STEP {
                    f.b[j] = _mm256_set1_pd(g * ej);
                } else {
                    f.e[j] = _mm256_set1_pd(ej);
                }
            }
            let (wp, op) = (io.w.add(net.w_at), io.op.add(net.w_at));
            // Chunk `ci` (`Y[4 ci..4 ci + 4]`) goes to accumulator `ci mod 4`.
            // A group holds chunks `11 q .. 11 q + 11` and `11 = 3 mod 4`, so
            // `acc` is kept rotated: `acc[j][l]` is accumulator
            // `(3 q + l) mod 4` of column `j` while group `q` runs, and its
            // chunk `i` goes to `acc[j][i mod 4]` (constant indices).
            let mut acc = [[_mm256_setzero_pd(); 4]; M];
            for q in 0..NG {
                let gi = net.g0 + q;
                let t: &[f64; 4 * TABLE] = k.tables[4 * gi * TABLE..][..4 * TABLE]
                    .try_into()
                    .expect("FusedNets::new: four tables per group");
                // SAFETY: `gi` is a group of the plan, written in the first
                // phase (`Kernels`).
                let ab = k.ab[gi].assume_init();
                let o = 44 * q;
                // The rows start at lanes 0, 3, 2 and 1 of chunks 0, 2, 5
                // and 8; each is consumed as soon as its chunks are formed
                // (fewer live registers). Rows are three vectors, the last
                // one's fourth lane unused.
                let r0 = row::<0>(t, ab);
                chunk::<M, LEAK, 0, MODE>(r0[0], wp, op, n, o, &f, &mut acc);
                chunk::<M, LEAK, 1, MODE>(r0[1], wp, op, n, o + 4, &f, &mut acc);
                let r1 = row::<1>(t, ab);
                // [r0_8, r0_9, r0_10, r1_0]
                let y = _mm256_blend_pd::<0b1000>(r0[2], _mm256_permute4x64_pd::<0x00>(r1[0]));
                chunk::<M, LEAK, 2, MODE>(y, wp, op, n, o + 8, &f, &mut acc);
                chunk::<M, LEAK, 3, MODE>(shift1(r1[0], r1[1]), wp, op, n, o + 12, &f, &mut acc);
                chunk::<M, LEAK, 0, MODE>(shift1(r1[1], r1[2]), wp, op, n, o + 16, &f, &mut acc);
                let r2 = row::<2>(t, ab);
                // [r1_9, r1_10, r2_0, r2_1]
                let y = _mm256_permute2f128_pd::<0x20>(
                    _mm256_permute4x64_pd::<0b00_00_10_01>(r1[2]),
                    r2[0],
                );
                chunk::<M, LEAK, 1, MODE>(y, wp, op, n, o + 20, &f, &mut acc);
                let y = _mm256_permute2f128_pd::<0x21>(r2[0], r2[1]);
                chunk::<M, LEAK, 2, MODE>(y, wp, op, n, o + 24, &f, &mut acc);
                let y = _mm256_permute2f128_pd::<0x21>(r2[1], r2[2]);
                chunk::<M, LEAK, 3, MODE>(y, wp, op, n, o + 28, &f, &mut acc);
                let r3 = row::<3>(t, ab);
                // [r2_10, r3_0, r3_1, r3_2]
                let y = shift3(_mm256_permute4x64_pd::<0b10_00_00_00>(r2[2]), r3[0]);
                chunk::<M, LEAK, 0, MODE>(y, wp, op, n, o + 32, &f, &mut acc);
                chunk::<M, LEAK, 1, MODE>(shift3(r3[0], r3[1]), wp, op, n, o + 36, &f, &mut acc);
                chunk::<M, LEAK, 2, MODE>(shift3(r3[1], r3[2]), wp, op, n, o + 40, &f, &mut acc);
                // Next group: its chunk 0 is chunk `11 (q + 1)`.
                for s in acc.iter_mut() {
                    *s = [s[3], s[0], s[1], s[2]];
                }
            }
            // Back to `acc[j][m]` = accumulator `m`: after `NG` groups,
            // `acc[j][l]` is accumulator `(3 NG + l) mod 4`.
            let base = (3 * NG) % 4;
            for s in acc.iter_mut() {
                let r = *s;
                for (m, sm) in s.iter_mut().enumerate() {
                    *sm = r[(m + 4 - base) % 4];
                }
            }
            for (o, s) in out.iter_mut().zip(&acc) {
                let v = _mm256_add_pd(_mm256_add_pd(s[0], s[1]), _mm256_add_pd(s[2], s[3]));
                let mut l = [0.0; 4];
                _mm256_storeu_pd(l.as_mut_ptr(), v);
                // `+ 0.0`: the general pass adds its (empty) scalar tail.
                *o = ((l[0] + l[1]) + (l[2] + l[3])) + 0.0;
            }
        }
    }
}
