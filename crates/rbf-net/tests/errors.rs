//! Law checked: bad input never panics and never yields NaN silently; every
//! constructor rejects it with a typed `RbfError` that names the offending
//! field and carries its value, and every variant is produced here.

use rbf_net::{
    DeadZone, GradientLaw, JointGaussian, LearningLaw, LearningRate, Projection, RbfError, RbfNet,
    SeparableGaussian,
};

fn param(e: RbfError) -> (&'static str, f64) {
    match e {
        RbfError::InvalidParameter { field, value, .. } => (field, value),
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

fn size(e: RbfError) -> (&'static str, usize) {
    match e {
        RbfError::InvalidSize { field, value, .. } => (field, value),
        other => panic!("expected InvalidSize, got {other:?}"),
    }
}

fn dims(e: RbfError) -> (&'static str, usize, usize) {
    match e {
        RbfError::DimensionMismatch {
            field,
            expected,
            found,
        } => (field, expected, found),
        other => panic!("expected DimensionMismatch, got {other:?}"),
    }
}

#[test]
fn invalid_parameters() {
    let g = || GradientLaw::plain(LearningRate::Scalar(1.0)).unwrap();
    // Widths: non-finite, non-positive, too small.
    for s in [0.0, -1.0, 1e-7, f64::NAN, f64::INFINITY] {
        let (f, v) = param(SeparableGaussian::new(vec![vec![0.0]], vec![vec![s]]).unwrap_err());
        assert_eq!(f, "widths");
        assert!(v.to_bits() == s.to_bits());
        assert_eq!(
            param(SeparableGaussian::uniform_grid(1, 0.0, 1.0, 3, s).unwrap_err()).0,
            "s"
        );
        assert_eq!(
            param(JointGaussian::new(vec![vec![0.0]], vec![s]).unwrap_err()).0,
            "widths"
        );
        assert_eq!(
            param(JointGaussian::grid(1, 0.0, 1.0, 2, s).unwrap_err()).0,
            "s"
        );
    }
    // s^2 >= 1e-12 is accepted.
    assert!(SeparableGaussian::new(vec![vec![0.0]], vec![vec![1e-6]]).is_ok());
    // Means / centres / grid ends.
    assert_eq!(
        param(SeparableGaussian::new(vec![vec![f64::NAN]], vec![vec![1.0]]).unwrap_err()).0,
        "means"
    );
    assert_eq!(
        param(JointGaussian::new(vec![vec![0.0, f64::INFINITY]], vec![1.0]).unwrap_err()),
        ("centres", f64::INFINITY)
    );
    assert_eq!(
        param(SeparableGaussian::uniform_grid(1, f64::NAN, 1.0, 3, 1.0).unwrap_err()).0,
        "lo"
    );
    assert_eq!(
        param(SeparableGaussian::uniform_grid(1, 0.0, f64::INFINITY, 3, 1.0).unwrap_err()).0,
        "hi"
    );
    assert_eq!(
        param(SeparableGaussian::uniform_grid(1, 1.0, 1.0, 3, 1.0).unwrap_err()),
        ("hi", 1.0)
    );
    assert_eq!(
        param(JointGaussian::grid(2, 2.0, 1.0, 3, 1.0).unwrap_err()),
        ("hi", 1.0)
    );
    // Learning rates.
    for v in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        assert_eq!(
            param(GradientLaw::plain(LearningRate::Scalar(v)).unwrap_err()).0,
            "eta"
        );
        assert_eq!(
            param(
                GradientLaw::e_modification(LearningRate::Diagonal(vec![1.0, v]), 0.0).unwrap_err()
            )
            .0,
            "eta"
        );
        assert_eq!(
            param(GradientLaw::sigma_modification(LearningRate::Scalar(v), 0.0).unwrap_err()).0,
            "eta"
        );
    }
    // Gains.
    for v in [-1e-9, f64::NAN, f64::INFINITY] {
        assert_eq!(
            param(GradientLaw::e_modification(LearningRate::Scalar(1.0), v).unwrap_err()).0,
            "delta"
        );
        assert_eq!(
            param(GradientLaw::sigma_modification(LearningRate::Scalar(1.0), v).unwrap_err()).0,
            "sigma"
        );
        assert_eq!(param(DeadZone::new(g(), v).unwrap_err()).0, "d0");
    }
    for v in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert_eq!(param(Projection::new(g(), v).unwrap_err()).0, "bound");
    }
    // Zero gains are valid (plain law / no dead zone).
    assert!(GradientLaw::e_modification(LearningRate::Scalar(1.0), 0.0).is_ok());
    assert!(DeadZone::new(g(), 0.0).is_ok());
}

#[test]
fn invalid_sizes() {
    assert_eq!(
        size(SeparableGaussian::new(vec![], vec![]).unwrap_err()),
        ("means", 0)
    );
    assert_eq!(
        size(SeparableGaussian::new(vec![vec![]], vec![vec![]]).unwrap_err()),
        ("means", 0)
    );
    assert_eq!(
        size(SeparableGaussian::uniform_grid(0, 0.0, 1.0, 3, 1.0).unwrap_err()),
        ("n_inputs", 0)
    );
    assert_eq!(
        size(SeparableGaussian::uniform_grid(2, 0.0, 1.0, 0, 1.0).unwrap_err()),
        ("n_per_input", 0)
    );
    assert_eq!(
        size(JointGaussian::new(vec![], vec![]).unwrap_err()),
        ("centres", 0)
    );
    assert_eq!(
        size(JointGaussian::new(vec![vec![]], vec![1.0]).unwrap_err()),
        ("centres", 0)
    );
    assert_eq!(
        size(JointGaussian::grid(0, 0.0, 1.0, 3, 1.0).unwrap_err()),
        ("n_inputs", 0)
    );
    assert_eq!(
        size(JointGaussian::grid(2, 0.0, 1.0, 0, 1.0).unwrap_err()),
        ("n_per_axis", 0)
    );
    assert_eq!(
        size(GradientLaw::plain(LearningRate::Diagonal(vec![])).unwrap_err()),
        ("eta", 0)
    );
    assert_eq!(
        size(RbfNet::new(SeparableGaussian::paper(1), 0).unwrap_err()),
        ("n_outputs", 0)
    );
}

#[test]
fn dimension_mismatches() {
    assert_eq!(
        dims(SeparableGaussian::new(vec![vec![0.0]], vec![]).unwrap_err()),
        ("widths", 1, 0)
    );
    assert_eq!(
        dims(SeparableGaussian::new(vec![vec![0.0, 1.0]], vec![vec![1.0]]).unwrap_err()),
        ("widths", 2, 1)
    );
    assert_eq!(
        dims(JointGaussian::new(vec![vec![0.0], vec![1.0]], vec![1.0]).unwrap_err()),
        ("widths", 2, 1)
    );
    assert_eq!(
        dims(JointGaussian::new(vec![vec![0.0, 1.0], vec![1.0]], vec![1.0, 1.0]).unwrap_err()),
        ("centres", 2, 1)
    );
    let eta = LearningRate::Diagonal(vec![0.1; 3]);
    assert_eq!(dims(eta.check_dims(4).unwrap_err()), ("eta", 4, 3));
    let law = DeadZone::new(
        Projection::new(GradientLaw::plain(eta).unwrap(), 1.0).unwrap(),
        0.1,
    )
    .unwrap();
    assert_eq!(dims(law.check_dims(88).unwrap_err()), ("eta", 88, 3));
}

#[test]
fn too_many_nodes() {
    match JointGaussian::grid(8, -5.0, 5.0, 11, 3.0).unwrap_err() {
        RbfError::TooManyNodes { field, value, max } => {
            assert_eq!(field, "n_per_axis");
            assert_eq!(value, 214_358_881); // 11^8
            assert_eq!(max, JointGaussian::MAX_NODES);
        }
        other => panic!("{other:?}"),
    }
    // Overflowing count saturates.
    match JointGaussian::grid(100, 0.0, 1.0, 10, 1.0).unwrap_err() {
        RbfError::TooManyNodes { value, .. } => assert_eq!(value, usize::MAX),
        other => panic!("{other:?}"),
    }
    // Explicit centres beyond the maximum.
    let n = JointGaussian::MAX_NODES + 1;
    match JointGaussian::new(vec![vec![0.0]; n], vec![1.0; n]).unwrap_err() {
        RbfError::TooManyNodes { field, value, .. } => assert_eq!((field, value), ("centres", n)),
        other => panic!("{other:?}"),
    }
    // The maximum itself is fine: 10^5 = 100_000.
    assert!(JointGaussian::grid(5, 0.0, 1.0, 10, 1.0).is_ok());
}

#[test]
fn messages_name_the_field_and_value() {
    let e = GradientLaw::e_modification(LearningRate::Scalar(0.1), -2.5).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("delta") && msg.contains("-2.5"), "{msg}");
    let e = RbfNet::new(SeparableGaussian::paper(2), 0).unwrap_err();
    assert!(e.to_string().contains("n_outputs"));
    let e = LearningRate::Diagonal(vec![1.0]).check_dims(2).unwrap_err();
    assert!(e.to_string().contains("eta") && e.to_string().contains('2'));
    let e = JointGaussian::grid(8, -5.0, 5.0, 11, 3.0).unwrap_err();
    assert!(e.to_string().contains("100000"));
}

#[test]
fn no_nan_from_valid_extremes() {
    // Huge but finite grid ends: means stay finite (no overflow).
    let b = SeparableGaussian::uniform_grid(1, -1e308, 1e308, 5, 1e100).unwrap();
    assert!(b.means()[0].iter().all(|c| c.is_finite()));
    let mut y = [0.0; 5];
    rbf_net::Basis::eval(&b, &[3.0], &mut y);
    assert!(y.iter().all(|v| v.is_finite()));
}
