//! Law: a scenario file parses to the paper's defaults, prints back to an
//! equal scenario, resolves idempotently to the same controller the paper
//! module builds, and every invalid value is refused before any step with an
//! error that names the field (dotted path) and the value.

use adaptive_ctrl::paper::{PaperVariant, controller as paper_controller};
use adaptive_ctrl::{AdaptiveSummary, Controller, Measurement, Reference};
use sim::registry;
use sim::scenario::{RunnerSpec, Scenario, ScenarioError, VariantName};

fn paper() -> Scenario {
    registry::scenario("paper").unwrap()
}

fn set(s: &Scenario, sets: &[&str]) -> Result<Scenario, ScenarioError> {
    s.with_sets(sets)
}

fn build_err(s: &Scenario, sets: &[&str]) -> ScenarioError {
    match set(s, sets).and_then(|s| s.validate()) {
        Ok(()) => panic!("{sets:?} should be refused"),
        Err(e) => e,
    }
}

#[test]
fn empty_file_is_the_paper() {
    let empty = Scenario::from_toml_str("").unwrap();
    let mut p = paper();
    p.name = None;
    p.description.clear();
    assert_eq!(empty, p);
    assert_eq!(paper(), Scenario::paper());
    let built = paper().build().unwrap();
    // `docs/paper-scenario.md`: Ts = 0.1 ms, 60 s = 600,000 samples, window from 50 s.
    assert_eq!(built.loop_cfg.ts, 1e-4);
    assert_eq!(built.loop_cfg.n_samples, 600_000);
    assert_eq!(built.loop_cfg.substeps, 1);
    assert_eq!(built.window_start_k, 500_000);
    assert_eq!(built.log_every, 100);
    assert_eq!(built.q0, vec![0.3, 0.7, 0.1]);
    assert_eq!(built.qd0, vec![0.0; 3]);
    assert_eq!(built.part_names, vec!["nn1".to_string(), "nn2".to_string()]);
    assert_eq!(built.runner, RunnerSpec::Sampled);
    assert!(built.noise.is_none());
}

#[test]
fn every_builtin_round_trips_and_validates() {
    for name in registry::names() {
        let s = registry::scenario(name).unwrap();
        assert_eq!(s.name.as_deref(), Some(name));
        assert!(!s.description.is_empty(), "{name} needs a description");
        let text = s.to_toml_string().unwrap();
        assert_eq!(
            Scenario::from_toml_str(&text).unwrap(),
            s,
            "{name}:\n{text}"
        );
        let r = s.resolved().unwrap();
        assert!(r.controller.variant.is_none() && !r.controller.parts.is_empty());
        assert!(r.q0.is_some() && r.qd0.is_some());
        let text = r.to_toml_string().unwrap();
        assert_eq!(
            Scenario::from_toml_str(&text).unwrap(),
            r,
            "{name} resolved:\n{text}"
        );
        assert_eq!(r.resolved().unwrap(), r, "{name}: resolution is idempotent");
        s.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
        r.validate()
            .unwrap_or_else(|e| panic!("{name} resolved: {e}"));
    }
}

/// Evaluate two controllers on the same pseudo-random inputs and states;
/// torques and state rates must agree to the bit.
fn assert_same_controller<A: Controller, B: Controller>(a: &mut A, b: &mut B) {
    assert_eq!(a.dof(), b.dof());
    assert_eq!(a.state_len(), b.state_len());
    assert_eq!(a.n_summaries(), b.n_summaries());
    let (n, m) = (a.dof(), a.state_len());
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let (mut sa, mut sb) = (vec![0.0; m], vec![0.0; m]);
    a.init_state(&mut sa);
    b.init_state(&mut sb);
    assert_eq!(sa, sb);
    for trial in 0..20 {
        let v: Vec<Vec<f64>> = (0..5).map(|_| (0..n).map(|_| next()).collect()).collect();
        let state: Vec<f64> = if trial == 0 {
            sa.clone()
        } else {
            (0..m).map(|_| next().abs()).collect()
        };
        let meas = Measurement {
            q: &v[0],
            qd: &v[1],
        };
        let reference = Reference {
            q: &v[2],
            qd: &v[3],
            qdd: &v[4],
        };
        let (mut ua, mut ub) = (vec![0.0; n], vec![0.0; n]);
        let (mut ra, mut rb) = (vec![0.0; m], vec![0.0; m]);
        a.evaluate(0.1, meas, reference, &state, &mut ua, &mut ra);
        b.evaluate(0.1, meas, reference, &state, &mut ub, &mut rb);
        assert_eq!(ua, ub, "torques differ");
        assert_eq!(ra, rb, "state rates differ");
        let (mut qa, mut qb) = (
            vec![AdaptiveSummary::default(); a.n_summaries()],
            vec![AdaptiveSummary::default(); b.n_summaries()],
        );
        a.summarize(&state, &mut qa);
        b.summarize(&state, &mut qb);
        assert_eq!(qa, qb);
    }
}

#[test]
fn variants_build_the_paper_controllers() {
    for (v, pv) in [
        (VariantName::Nn, PaperVariant::Nn),
        (VariantName::NnPlain, PaperVariant::NnPlain),
        (VariantName::Pd, PaperVariant::Pd),
        (VariantName::PdSmc, PaperVariant::PdSmc),
    ] {
        let s = paper().with_controller(v);
        let mut ours = s.build().unwrap().controller;
        let mut theirs = paper_controller(pv).unwrap();
        assert_same_controller(&mut ours, &mut theirs);
        // The resolved (explicit) form builds the same controller too.
        let mut resolved = s.resolved().unwrap().build().unwrap().controller;
        assert_same_controller(&mut resolved, &mut theirs);
    }
}

#[test]
fn explicit_file_equals_the_shortcut() {
    let text = r#"
        [controller.nn1]
        joints = [0, 1]
        lambda = 10.0
        k = [100.0, 100.0]
        sliding = {}
        network = {}
        [controller.nn2]
        joints = [2]
        sliding = { eta_eps = 0.5, sigma = 0.01, eps_0 = 0.05 }
        [controller.nn2.network]
        basis = { kind = "separable", means = [[-5.0, -4.0, -3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0, 4.0, 5.0]], s = 3.0 }
        law = { kind = "e-mod", eta = 0.109, delta = 0.01 }
    "#;
    let s = Scenario::from_toml_str(text).unwrap();
    let mut ours = s.build().unwrap().controller;
    let mut theirs = paper_controller(PaperVariant::Nn).unwrap();
    assert_same_controller(&mut ours, &mut theirs);
}

#[test]
fn integers_are_accepted_where_numbers_go() {
    let text = "[controller.all]\njoints = [0, 1, 2]\nk = 100\nlambda = [10, 10, 10]\n[sim]\nduration = 1\n";
    let s = Scenario::from_toml_str(text).unwrap();
    let built = s.build().unwrap();
    assert_eq!(built.loop_cfg.n_samples, 10_000);
    assert_eq!(built.part_names, vec!["all".to_string()]);
}

#[test]
fn sub_controller_order_does_not_depend_on_the_file() {
    let a = "[controller.b]\njoints = [2]\n[controller.a]\njoints = [0, 1]\n";
    let b = "[controller.a]\njoints = [0, 1]\n[controller.b]\njoints = [2]\n";
    let (sa, sb) = (
        Scenario::from_toml_str(a).unwrap(),
        Scenario::from_toml_str(b).unwrap(),
    );
    assert_eq!(sa, sb);
    assert_eq!(
        sa.build().unwrap().part_names,
        vec!["a".to_string(), "b".to_string()]
    );
}

#[test]
fn sets_edit_the_resolved_document() {
    let s = set(
        &paper(),
        &[
            "controller.nn1.k[1]=50",
            "sim.duration=2",
            "sim.runner=continuous",
            "plant.friction.viscous=[0.1, 0.2, 0.3]",
            "noise.seed=7",
            "name=edited",
        ],
    )
    .unwrap();
    let (name, nn1) = &s.controller.parts[0];
    assert_eq!(name, "nn1");
    assert_eq!(nn1.k, sim::scenario::PerJoint::Each(vec![100.0, 50.0]));
    assert_eq!(s.sim.duration, 2.0);
    assert_eq!(s.sim.runner, RunnerSpec::Continuous);
    assert_eq!(s.noise.as_ref().unwrap().seed, 7);
    assert_eq!(s.name.as_deref(), Some("edited"));
    let built = s.build().unwrap();
    assert_eq!(built.loop_cfg.n_samples, 20_000);
    assert_eq!(
        built.window_start_k, 0,
        "a window longer than the run covers it all"
    );
}

fn field_of(e: &ScenarioError) -> Option<&str> {
    match e {
        ScenarioError::InvalidValue { field, .. }
        | ScenarioError::InvalidCount { field, .. }
        | ScenarioError::WrongLength { field, .. }
        | ScenarioError::Inconsistent { field, .. }
        | ScenarioError::PathOutsideWorkspace { field, .. }
        | ScenarioError::BadReference { field, .. }
        | ScenarioError::UnstableSampling { field, .. }
        | ScenarioError::Rejected { field, .. } => Some(field),
        _ => None,
    }
}

#[test]
fn invalid_values_name_the_field() {
    let p = paper();
    let cases: &[(&str, &str)] = &[
        ("robot.m_r=0", "robot.m_r"),
        ("robot.l=-0.5", "robot.l"),
        ("robot.g=nan", "robot.g"),
        ("robot.m_b=inf", "robot.m_b"),
        ("controller.nn1.k[0]=-1", "controller.nn1.k[0]"),
        // A leakage parameter of another kind of law.
        (
            "controller.nn1.network.law.kind=\"gradient\"",
            "controller.nn1.network.law.delta",
        ),
        (
            "controller.nn2.network.law.kind=\"sigma-mod\"",
            "controller.nn2.network.law.delta",
        ),
        ("controller.nn2.lambda[0]=0", "controller.nn2.lambda[0]"),
        (
            "controller.nn1.sliding.eta_eps=0",
            "controller.nn1.sliding.eta_eps",
        ),
        (
            "controller.nn1.sliding.eps_init=-1",
            "controller.nn1.sliding.eps_init",
        ),
        (
            "controller.nn2.network.basis.s=0",
            "controller.nn2.network.basis.s",
        ),
        (
            "controller.nn2.network.law.eta=-0.1",
            "controller.nn2.network.law.eta",
        ),
        (
            "controller.nn2.network.law.delta=nan",
            "controller.nn2.network.law.delta",
        ),
        (
            "controller.nn1.network.theta_init=inf",
            "controller.nn1.network.theta_init",
        ),
        ("sim.ts=0", "sim.ts"),
        ("sim.ts=-1e-4", "sim.ts"),
        ("sim.duration=inf", "sim.duration"),
        ("sim.duration=1e300", "sim.duration"),
        ("sim.window=0", "sim.window"),
        ("sim.divergence_limit=1e200", "sim.divergence_limit"),
        ("q0=[0.3, nan, 0.1]", "q0[1]"),
        ("noise.q_std=-1", "noise.q_std"),
        ("plant.torque_limit=[1, 0, 1]", "plant.torque_limit[1]"),
        ("plant.payload.t=5", "plant.payload"),
        (
            "plant.friction.coulomb=[0, -1, 0]",
            "plant.friction.coulomb[1]",
        ),
    ];
    for (expr, field) in cases {
        let e = build_err(&p, &[expr]);
        assert_eq!(field_of(&e), Some(*field), "{expr}: {e}");
        assert!(
            e.to_string().contains(field),
            "{expr}: message `{e}` lacks the field"
        );
    }
    // The value is carried too.
    match build_err(&p, &["controller.nn1.k[0]=-3.5"]) {
        ScenarioError::InvalidValue { field, value, .. } => {
            assert_eq!(field, "controller.nn1.k[0]");
            assert_eq!(value, -3.5);
        }
        other => panic!("{other}"),
    }
}

#[test]
fn every_error_variant() {
    let p = paper();
    // Parse: unknown keys (also inside tagged tables), wrong types, bad
    // syntax, a negative count, a tagged table without its kind.
    for text in [
        "[sim]\nfoo = 1\n",
        "[sim]\nts = \"fast\"\n",
        "sim = [",
        "[sim]\nsubsteps = -1\n",
        "[robot]\nm_r = 1\n",
        "[robot]\nkind = \"cylindrical\"\nmass = 1\n",
        "[robot]\nkind = \"scara\"\n",
        "[trajectory]\nkind = \"paper\"\nperiod = 3\n",
        "[controller.nn1]\njoints = [0, 1]\nnetwork = { law = { kind = \"gradient\", rate = 0.1 } }\n",
        "[controller.nn1]\njoints = [0, 1]\ngain = 3\n",
        "[controller]\nvariant = \"mpc\"\n",
        "[[plant.disturbance]]\nkind = \"constant\"\nvalue = 1\nt_on = 3\n",
        "[noise]\nseed = -1\n",
        "name = 3\n",
    ] {
        assert!(
            matches!(
                Scenario::from_toml_str(text),
                Err(ScenarioError::Parse { .. })
            ),
            "{text}"
        );
    }
    // Read.
    assert!(matches!(
        Scenario::from_file(std::path::Path::new("/nonexistent/dir/x.toml")),
        Err(ScenarioError::Read { .. })
    ));
    // UnknownScenario.
    match registry::load("no-such-scenario") {
        Err(ScenarioError::UnknownScenario { name, known }) => {
            assert_eq!(name, "no-such-scenario");
            assert!(known.contains("paper"));
        }
        other => panic!("{other:?}"),
    }
    // InvalidCount.
    assert!(matches!(
        build_err(&p, &["sim.substeps=0"]),
        ScenarioError::InvalidCount { .. }
    ));
    assert!(matches!(
        build_err(&p, &["sim.log_every=0"]),
        ScenarioError::InvalidCount { .. }
    ));
    assert!(matches!(
        build_err(&p, &["controller.nn2.joints=[5]"]),
        ScenarioError::InvalidCount { .. }
    ));
    assert!(matches!(
        build_err(&p, &["controller.nn1.network.basis.n_per_input=100000"]),
        ScenarioError::InvalidCount { .. }
    ));
    // WrongLength.
    match build_err(&p, &["q0=[0.3, 0.7]"]) {
        ScenarioError::WrongLength {
            field,
            expected,
            found,
        } => {
            assert_eq!((field.as_str(), expected, found), ("q0", 3, 2));
        }
        other => panic!("{other}"),
    }
    // Inconsistent: overlap, no driver, shortcut and parts together, bad name.
    assert!(matches!(
        build_err(&p, &["controller.nn2.joints=[1, 2]"]),
        ScenarioError::Inconsistent { .. }
    ));
    assert!(matches!(
        build_err(&p, &["controller.nn2.joints=[0]"]),
        ScenarioError::Inconsistent { .. }
    ));
    assert!(matches!(
        build_err(&p, &["controller.variant=pd"]),
        ScenarioError::Inconsistent { .. }
    ));
    assert!(matches!(
        build_err(&p, &["name=../escape"]),
        ScenarioError::Inconsistent { .. }
    ));
    assert!(matches!(
        build_err(&p, &["controller.nn1.sliding.switch=sat"]),
        ScenarioError::Inconsistent { .. }
    ));
    // DurationNotWhole.
    match build_err(&p, &["sim.duration=0.00015"]) {
        ScenarioError::DurationNotWhole {
            duration,
            ts,
            ratio,
        } => {
            assert_eq!((duration, ts), (0.00015, 1e-4));
            assert!((ratio - 1.5).abs() < 1e-12);
        }
        other => panic!("{other}"),
    }
    // PathOutsideWorkspace: the paper path comes within 0.1236 m of the axis
    // and reaches 0.3236 m (`docs/paper-scenario.md`).
    match build_err(&p, &["robot.min_radius=0.15"]) {
        ScenarioError::PathOutsideWorkspace {
            field,
            t,
            radius,
            min_radius,
            ..
        } => {
            assert_eq!(field, "trajectory");
            assert_eq!(min_radius, 0.15);
            assert!(radius < 0.15 && radius > 0.1236 - 1e-4, "{radius}");
            assert!((0.0..=60.0).contains(&t));
        }
        other => panic!("{other}"),
    }
    match build_err(&p, &["robot.reach_max=0.3"]) {
        ScenarioError::PathOutsideWorkspace {
            radius, max_radius, ..
        } => {
            assert_eq!(max_radius, 0.3);
            assert!(radius > 0.3 && radius < 0.3236 + 1e-4, "{radius}");
        }
        other => panic!("{other}"),
    }
    // BadReference: a two-link circle partly beyond the arm's reach (l1 + l2 = 1 m).
    let two = registry::scenario("two-link-demo").unwrap();
    assert!(matches!(
        build_err(&two, &["robot.l1=0.5", "robot.l2=0.5"]),
        ScenarioError::BadReference { .. }
    ));
    // UnstableSampling: at 1 kHz, Ts K / M_min,1 = 1e-3 * 100 / I_min for the
    // swing joint (gamma, psi, z = joints 0, 1, 2), with
    // I_min = m_B r_B^2 / 2 + m_R L^2 / 12 = 0.01 + 1/48 (`docs/paper-scenario.md`);
    // the reach and stroke joints see m_R = 1 kg: 1e-3 * 100 / 1 = 0.1 < 2.
    match build_err(&p, &["sim.ts=1e-3"]) {
        ScenarioError::UnstableSampling {
            field,
            joint,
            k,
            ts,
            m_min,
            ratio,
            max_ts,
            max_k,
        } => {
            let i_min = 0.01 + 1.0 / 48.0;
            assert_eq!(field, "controller.nn1.k[1]");
            assert_eq!(joint, 1);
            assert_eq!((k, ts), (100.0, 1e-3));
            assert!((m_min - i_min).abs() < 1e-15);
            assert!((ratio - 0.1 / i_min).abs() < 1e-12);
            assert!((max_ts - 2.0 * i_min / 100.0).abs() < 1e-15);
            assert!((max_k - 2.0 * i_min / 1e-3).abs() < 1e-10);
        }
        other => panic!("{other}"),
    }
    // ... unless allowed, or for the continuous loop.
    set(&p, &["sim.ts=1e-3", "sim.allow_unstable_sampling=true"])
        .unwrap()
        .validate()
        .unwrap();
    set(&p, &["sim.ts=1e-3", "sim.runner=continuous"])
        .unwrap()
        .validate()
        .unwrap();
    // BadSet.
    for expr in ["sim.ts", "=1", "sim..ts=1", "q0[7]=1", "sim.ts.x=1"] {
        assert!(
            matches!(set(&p, &[expr]), Err(ScenarioError::BadSet { .. })),
            "{expr}"
        );
    }
    // Rejected: a width the basis refuses (s^2 < 1e-12), a check this crate leaves to rbf-net.
    match build_err(&p, &["controller.nn1.network.basis.s=1e-7"]) {
        ScenarioError::Rejected { field, message } => {
            assert_eq!(field, "controller.nn1.network.basis");
            assert!(!message.is_empty());
        }
        other => panic!("{other}"),
    }
}

#[test]
fn huge_counts_and_sizes_are_refused_by_name_or_accepted() {
    let p = paper();
    // (edit, the field a refusal names; None: a valid scenario)
    for (expr, refused) in [
        ("sim.duration=1e15", Some("sim.duration")),
        ("sim.substeps=9223372036854775807", Some("sim.substeps")),
        // Logs only the last sample.
        ("sim.log_every=9223372036854775807", None),
        (
            "controller.nn1.network.basis.n_per_input=9223372036854775807",
            Some("controller.nn1.network.basis.n_per_input"),
        ),
        (
            "controller.nn1.joints=[9223372036854775807]",
            Some("controller.nn1.joints[0]"),
        ),
        // duration / ts overflows the sample count.
        ("sim.ts=5e-324", Some("sim.duration")),
        // Clamped to the run (below).
        ("sim.window=1e308", None),
        // The weight m_R g overflows.
        ("robot.m_r=1e308", Some("robot")),
        // Ts K / M_min >= 2.
        (
            "controller.nn1.k=[1e308, 1e308]",
            Some("controller.nn1.k[0]"),
        ),
    ] {
        let r = set(&p, &[expr]).and_then(|s| s.validate());
        match (r, refused) {
            (Ok(()), None) => {}
            (Err(e), Some(field)) => assert_eq!(field_of(&e), Some(field), "{expr}: {e}"),
            (r, _) => panic!("{expr}: expected {refused:?}, got {r:?}"),
        }
    }
    // A huge but valid window is clamped to the run.
    let built = set(&p, &["sim.window=1e308", "sim.duration=1"])
        .unwrap()
        .build()
        .unwrap();
    assert_eq!(built.window_start_k, 0);
}
