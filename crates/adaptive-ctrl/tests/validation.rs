//! Law checked: construction validates every parameter (`docs/paper-scenario.md`
//! domains: K, Lambda positive finite per joint with one entry per joint;
//! eta_eps > 0; sigma >= 0; eps_0, eps_init finite >= 0; phi > 0; joints in
//! range, unique, non-empty; basis inputs matching the input map; law fitting
//! the basis; disjoint parts of the right dof) and reports the offending
//! field and value. Every `CtrlError` variant is produced here.

use adaptive_ctrl::paper::{self, PaperGains, PaperVariant};
use adaptive_ctrl::{
    CtrlError, Decentralized, NetworkInput, NetworkSpec, NnAdaptive, SlidingGainLaw, SwitchFn,
};
use rbf_net::{GradientLaw, LearningRate, SeparableGaussian};

type Nn = NnAdaptive<SeparableGaussian, GradientLaw>;

fn pd(dof: usize, joints: Vec<usize>, lambda: Vec<f64>, k: Vec<f64>) -> Result<Nn, CtrlError> {
    NnAdaptive::new(dof, joints, lambda, k, None, None)
}

fn spec(n_inputs: usize, eta: LearningRate) -> NetworkSpec<SeparableGaussian, GradientLaw> {
    NetworkSpec {
        basis: paper::basis(n_inputs).unwrap(),
        law: GradientLaw::e_modification(eta, 0.01).unwrap(),
        input: NetworkInput::Paper,
        theta_init: 0.0,
    }
}

fn assert_invalid(r: Result<impl std::fmt::Debug, CtrlError>, want_field: &str, want_value: f64) {
    match r {
        Err(CtrlError::InvalidParameter {
            field,
            value,
            reason,
        }) => {
            assert_eq!(field, want_field);
            assert!(
                value == want_value || (value.is_nan() && want_value.is_nan()),
                "value {value} != {want_value}"
            );
            assert!(!reason.is_empty());
        }
        other => panic!("expected InvalidParameter({want_field}), got {other:?}"),
    }
}

#[test]
fn gains_must_be_positive_and_finite() {
    assert_invalid(
        pd(3, vec![0, 1], vec![10.0, 10.0], vec![100.0, -1.0]),
        "k",
        -1.0,
    );
    assert_invalid(
        pd(3, vec![0, 1], vec![10.0, 10.0], vec![0.0, 100.0]),
        "k",
        0.0,
    );
    assert_invalid(
        pd(3, vec![0], vec![f64::NAN], vec![100.0]),
        "lambda",
        f64::NAN,
    );
    assert_invalid(
        pd(3, vec![0], vec![f64::INFINITY], vec![100.0]),
        "lambda",
        f64::INFINITY,
    );
    assert!(pd(3, vec![0], vec![10.0], vec![100.0]).is_ok());
}

#[test]
fn sliding_law_parameters() {
    assert_invalid(
        SlidingGainLaw::new(0.0, 0.01, 0.05, SwitchFn::Sign),
        "eta_eps",
        0.0,
    );
    assert_invalid(
        SlidingGainLaw::new(f64::NAN, 0.01, 0.05, SwitchFn::Sign),
        "eta_eps",
        f64::NAN,
    );
    assert_invalid(
        SlidingGainLaw::new(0.5, -0.1, 0.05, SwitchFn::Sign),
        "sigma",
        -0.1,
    );
    assert_invalid(
        SlidingGainLaw::new(0.5, 0.01, -1.0, SwitchFn::Sign),
        "eps_0",
        -1.0,
    );
    assert_invalid(
        SlidingGainLaw::new(0.5, 0.01, f64::INFINITY, SwitchFn::Sign),
        "eps_0",
        f64::INFINITY,
    );
    assert_invalid(
        SlidingGainLaw::new(0.5, 0.01, 0.05, SwitchFn::Sat { phi: 0.0 }),
        "phi",
        0.0,
    );
    assert_invalid(
        SlidingGainLaw::new(0.5, 0.01, 0.05, SwitchFn::Tanh { phi: -2.0 }),
        "phi",
        -2.0,
    );
    let ok = SlidingGainLaw::new(0.5, 0.0, 0.0, SwitchFn::Sat { phi: 0.1 }).unwrap();
    assert_invalid(ok.with_eps_init(-0.5), "eps_init", -0.5);
    assert_invalid(ok.with_eps_init(f64::NAN), "eps_init", f64::NAN);
    assert_eq!(ok.with_eps_init(0.3).unwrap().eps_init(), 0.3);
}

#[test]
fn theta_init_must_be_finite() {
    let mut s = spec(4, LearningRate::Scalar(0.1));
    s.theta_init = f64::NEG_INFINITY;
    assert_invalid(
        NnAdaptive::new(3, vec![2], vec![10.0], vec![100.0], None, Some(s)),
        "theta_init",
        f64::NEG_INFINITY,
    );
}

#[test]
fn per_joint_lengths() {
    match pd(3, vec![0, 1], vec![10.0], vec![100.0, 100.0]) {
        Err(CtrlError::LengthMismatch {
            field: "lambda",
            expected: 2,
            actual: 1,
        }) => {}
        other => panic!("{other:?}"),
    }
    match pd(3, vec![0, 1], vec![10.0, 10.0], vec![100.0, 100.0, 1.0]) {
        Err(CtrlError::LengthMismatch {
            field: "k",
            expected: 2,
            actual: 3,
        }) => {}
        other => panic!("{other:?}"),
    }
}

#[test]
fn joint_sets() {
    match pd(3, vec![], vec![], vec![]) {
        Err(CtrlError::EmptyJoints { field: "joints" }) => {}
        other => panic!("{other:?}"),
    }
    match pd(3, vec![0, 3], vec![1.0; 2], vec![1.0; 2]) {
        Err(CtrlError::JointOutOfRange {
            field: "joints",
            joint: 3,
            dof: 3,
        }) => {}
        other => panic!("{other:?}"),
    }
    match pd(3, vec![1, 2, 1], vec![1.0; 3], vec![1.0; 3]) {
        Err(CtrlError::DuplicateJoint {
            field: "joints",
            joint: 1,
        }) => {}
        other => panic!("{other:?}"),
    }
}

#[test]
fn basis_inputs_must_match_input_map() {
    // A 2-joint controller produces 8 inputs; a 4-input basis does not fit.
    let r = NnAdaptive::new(
        3,
        vec![0, 1],
        vec![10.0; 2],
        vec![100.0; 2],
        None,
        Some(spec(4, LearningRate::Scalar(0.1))),
    );
    match r {
        Err(CtrlError::InputMismatch {
            field: "basis.n_inputs",
            expected: 8,
            actual: 4,
        }) => {}
        other => panic!("{other:?}"),
    }
}

#[test]
fn law_must_fit_basis() {
    // A diagonal learning rate with 3 entries does not fit 44 basis functions.
    let r = NnAdaptive::new(
        3,
        vec![2],
        vec![10.0],
        vec![100.0],
        None,
        Some(spec(4, LearningRate::Diagonal(vec![0.1; 3]))),
    );
    assert!(matches!(r, Err(CtrlError::Rbf(_))), "{r:?}");
    // rbf-net's own constructor errors pass through the paper builder.
    let bad = PaperGains {
        delta: -1.0,
        ..PaperGains::PAPER
    };
    assert!(matches!(
        paper::controller_with(PaperVariant::Nn, &bad),
        Err(CtrlError::Rbf(_))
    ));
    // ... and an invalid paper gain of this crate is reported as such.
    let bad = PaperGains {
        k: 0.0,
        ..PaperGains::PAPER
    };
    assert!(matches!(
        paper::controller_with(PaperVariant::Pd, &bad),
        Err(CtrlError::InvalidParameter { field: "k", .. })
    ));
    assert!(matches!(paper::basis(0), Err(CtrlError::Rbf(_))));
}

#[test]
fn decentralized_parts() {
    let a = pd(3, vec![0, 1], vec![1.0; 2], vec![1.0; 2]).unwrap();
    let b = pd(3, vec![1], vec![1.0], vec![1.0]).unwrap();
    match Decentralized::new(3, vec![a, b]) {
        Err(CtrlError::OverlappingJoints {
            field: "parts",
            joint: 1,
            first: 0,
            second: 1,
        }) => {}
        other => panic!("{other:?}"),
    }
    let a = pd(3, vec![0], vec![1.0], vec![1.0]).unwrap();
    let b = pd(2, vec![1], vec![1.0], vec![1.0]).unwrap();
    match Decentralized::new(3, vec![a, b]) {
        Err(CtrlError::DofMismatch {
            field: "parts",
            part: 1,
            expected: 3,
            actual: 2,
        }) => {}
        other => panic!("{other:?}"),
    }
    // A part on a larger robot cannot reach past the composite's dof either:
    // it is a DofMismatch, reported before its joints are looked at.
    let c = pd(4, vec![3], vec![1.0], vec![1.0]).unwrap();
    assert!(matches!(
        Decentralized::new(3, vec![c]),
        Err(CtrlError::DofMismatch { .. })
    ));
}

#[test]
fn variant_names() {
    match "NN".parse::<PaperVariant>() {
        Err(CtrlError::UnknownName {
            field: "variant",
            value,
            ..
        }) => assert_eq!(value, "NN"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn errors_display_field_and_value() {
    let e = pd(3, vec![0], vec![10.0], vec![-3.5]).unwrap_err();
    let s = e.to_string();
    assert!(s.contains("k") && s.contains("-3.5"), "{s}");
}
