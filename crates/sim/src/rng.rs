//! An in-house deterministic random-number generator.
//!
//! xoshiro256++ (Blackman & Vigna, 2019) seeded through SplitMix64, with
//! uniform doubles from the top 53 bits and standard normals by the
//! Box-Muller transform. Written here rather than taken from a crate so the
//! stream is fixed forever by this file: the same seed gives the same noise on
//! every platform and every version of the project (the determinism rule).

/// xoshiro256++ generator (period `2^256 - 1`).
#[derive(Debug, Clone)]
pub struct Rng {
    s: [u64; 4],
    /// The second Box-Muller variate, waiting to be returned.
    spare_normal: Option<f64>,
}

/// One SplitMix64 step (Steele, Lea & Flood, 2014): advances `state` by the
/// golden-ratio increment and returns the mixed output.
pub fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Rng {
    /// A generator whose 256-bit state is four SplitMix64 outputs of `seed`
    /// (never all zero, as SplitMix64 is a bijection of its counter).
    pub fn new(seed: u64) -> Self {
        let mut sm = seed;
        let s = [
            splitmix64(&mut sm),
            splitmix64(&mut sm),
            splitmix64(&mut sm),
            splitmix64(&mut sm),
        ];
        Self {
            s,
            spare_normal: None,
        }
    }

    /// A generator with the given raw xoshiro256++ state (must not be all
    /// zero; an all-zero state is replaced by the state of `Rng::new(0)`).
    pub fn from_state(s: [u64; 4]) -> Self {
        if s == [0; 4] {
            return Self::new(0);
        }
        Self {
            s,
            spare_normal: None,
        }
    }

    /// Next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform on `[0, 1)` with 53 random bits (multiples of `2^-53`).
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Standard normal `N(0, 1)` by Box-Muller: each pair of uniforms gives
    /// two independent normals; the second is returned by the next call.
    #[inline]
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare_normal.take() {
            return z;
        }
        // u1 in (0, 1] so that ln(u1) is finite.
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        let r = (-2.0 * libm::log(u1)).sqrt();
        let (s, c) = libm::sincos(std::f64::consts::TAU * u2);
        self.spare_normal = Some(r * s);
        r * c
    }
}
