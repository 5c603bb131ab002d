//! Laws checked: the generator is exactly SplitMix64 (published outputs for
//! seed 1234567) seeding xoshiro256++ (first outputs from the state
//! [1, 2, 3, 4], derived by hand from the reference algorithm); uniforms lie
//! in [0, 1) on the 2^-53 grid; normals have mean 0 and variance 1 within
//! 5 standard errors; the same seed gives the same stream and another seed
//! another; noise draws all 2 dof normals per sample, q first.

use proptest::prelude::*;
use sim::plant::{Noise, NoiseSource};
use sim::rng::{Rng, splitmix64};

#[test]
fn splitmix64_matches_the_published_sequence() {
    // Rosetta Code "Pseudo-random numbers/Splitmix64", seed 1234567.
    let mut s = 1_234_567u64;
    let expected = [
        6_457_827_717_110_365_317u64,
        3_203_168_211_198_807_973,
        9_817_491_932_198_370_423,
        4_593_380_528_125_082_431,
        16_408_922_859_458_223_821,
    ];
    for e in expected {
        assert_eq!(splitmix64(&mut s), e);
    }
}

#[test]
fn xoshiro256pp_first_outputs_from_a_known_state() {
    // result = rotl(s0 + s3, 23) + s0 = rotl(5, 23) + 1 = 41943041.
    // Then t = s1 << 17 = 262144; s2 = 3^1 = 2; s3 = 4^2 = 6; s1 = 2^2 = 0;
    // s0 = 1^6 = 7; s2 = 2^t = 262146; s3 = rotl(6, 45) = 6 << 45.
    // result = rotl(7 + 6 << 45, 23) + 7 = (7 << 23) + rotl(6 << 45, 23) + 7
    //        = 58720256 + (6 << 4) + 7 = 58720359.
    let mut r = Rng::from_state([1, 2, 3, 4]);
    assert_eq!(r.next_u64(), 41_943_041);
    assert_eq!(r.next_u64(), 58_720_359);
}

#[test]
fn new_seeds_the_state_with_four_splitmix_outputs() {
    let mut sm = 42u64;
    let state = [
        splitmix64(&mut sm),
        splitmix64(&mut sm),
        splitmix64(&mut sm),
        splitmix64(&mut sm),
    ];
    let mut a = Rng::new(42);
    let mut b = Rng::from_state(state);
    for _ in 0..100 {
        assert_eq!(a.next_u64(), b.next_u64());
    }
}

#[test]
fn all_zero_state_is_refused() {
    let mut z = Rng::from_state([0; 4]);
    let mut n = Rng::new(0);
    assert_eq!(z.next_u64(), n.next_u64());
    assert_ne!(Rng::from_state([0; 4]).next_u64(), 0);
}

#[test]
fn normal_moments() {
    let mut r = Rng::new(7);
    let n = 200_000;
    let (mut s1, mut s2) = (0.0, 0.0);
    for _ in 0..n {
        let z = r.normal();
        assert!(z.is_finite());
        s1 += z;
        s2 += z * z;
    }
    let mean = s1 / n as f64;
    let var = s2 / n as f64 - mean * mean;
    // Standard errors: 1/sqrt(n) for the mean, sqrt(2/n) for the variance.
    let se = 1.0 / (n as f64).sqrt();
    assert!(mean.abs() < 5.0 * se, "mean {mean}");
    assert!((var - 1.0).abs() < 5.0 * 2f64.sqrt() * se, "variance {var}");
}

#[test]
fn noise_draws_q_then_qd_every_sample() {
    let noise = Noise {
        q_std: vec![1.0, 2.0],
        qd_std: vec![3.0, 0.0],
        seed: 9,
    };
    let mut src = NoiseSource::new(&noise, 2).unwrap();
    let mut r = Rng::new(9);
    let (mut q, mut qd) = ([0.0; 2], [0.0; 2]);
    for _ in 0..5 {
        src.measure(&[1.0, 1.0], &[0.5, 0.5], &mut q, &mut qd);
        let z: Vec<f64> = (0..4).map(|_| r.normal()).collect();
        assert_eq!(q, [1.0 + z[0], 1.0 + 2.0 * z[1]]);
        // A zero deviation still consumes its draw.
        assert_eq!(qd, [0.5 + 3.0 * z[2], 0.5]);
    }
}

#[test]
fn noise_is_validated() {
    let bad_len = Noise {
        q_std: vec![1.0],
        qd_std: vec![1.0, 1.0],
        seed: 0,
    };
    assert!(matches!(
        NoiseSource::new(&bad_len, 2),
        Err(sim::SimError::DimensionMismatch {
            field: "noise.q_std",
            expected: 2,
            got: 1
        })
    ));
    let negative = Noise {
        q_std: vec![1.0, 1.0],
        qd_std: vec![1.0, -1.0],
        seed: 0,
    };
    assert!(matches!(
        negative.validate(2),
        Err(sim::SimError::InvalidParameter { field: "noise.qd_std", value, .. }) if value == -1.0
    ));
    let nan = Noise {
        q_std: vec![f64::NAN, 1.0],
        qd_std: vec![1.0, 1.0],
        seed: 0,
    };
    assert!(matches!(
        nan.validate(2),
        Err(sim::SimError::InvalidParameter {
            field: "noise.q_std",
            ..
        })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn same_seed_same_stream_and_uniform_range(seed in any::<u64>()) {
        let mut a = Rng::new(seed);
        let mut b = Rng::new(seed);
        let mut c = Rng::new(seed.wrapping_add(1));
        let mut differs = false;
        for _ in 0..64 {
            let (x, y) = (a.uniform(), b.uniform());
            prop_assert_eq!(x.to_bits(), y.to_bits());
            prop_assert!((0.0..1.0).contains(&x));
            // On the 2^-53 grid.
            prop_assert_eq!((x * (1u64 << 53) as f64).fract(), 0.0);
            differs |= c.uniform() != x;
            prop_assert_eq!(a.normal().to_bits(), b.normal().to_bits());
        }
        prop_assert!(differs);
    }
}
