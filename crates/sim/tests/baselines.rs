//! The model-based baselines inside scenarios:
//! - computed torque with the exact model, simulated in continuous time,
//!   tracks with the closed-form error `e(t) = A e^{-10 t} + B e^{-100 t}`
//!   of its poles (from `e(0)`, `edot(0)`), to the integrator's accuracy;
//! - a model and a plant both 20 % heavier track as the exact model does;
//! - `plant.mass_scale` is the robot with its masses scaled (same run to
//!   round-off under PD);
//! - the resolved form of each variant builds the same run, and bad values
//!   name their field.

use sim::Recorder;
use sim::headline::{CaseStatus, evaluate};
use sim::record::SampleRecord;
use sim::registry;
use sim::scenario::{Scenario, VariantName};

/// Every sample's joint error and rate.
#[derive(Default)]
struct Errors(Vec<(f64, Vec<f64>, Vec<f64>)>);

impl Recorder for Errors {
    fn record(&mut self, s: &SampleRecord<'_>) -> Result<(), sim::SimError> {
        let e = s.q.iter().zip(s.q_d).map(|(a, b)| a - b).collect();
        let ed = s.qd.iter().zip(s.qd_d).map(|(a, b)| a - b).collect();
        self.0.push((s.t, e, ed));
        Ok(())
    }
}

fn errors(s: &Scenario) -> Errors {
    let mut built = s.resolved().unwrap().build().unwrap();
    let mut rec = Errors::default();
    built.run(&mut rec).unwrap();
    rec
}

fn paper(controller: VariantName, sets: &[&str]) -> Scenario {
    registry::scenario("paper")
        .unwrap()
        .with_controller(controller)
        .with_duration(0.5)
        .with_sets(sets)
        .unwrap()
}

#[test]
fn exact_computed_torque_has_the_closed_form_error() {
    let s = paper(VariantName::ComputedTorque, &["sim.runner=\"continuous\""]);
    let rec = errors(&s);
    let (_, e0, ed0) = rec.0[0].clone();
    assert!(
        e0.iter().any(|e| e.abs() > 1e-2),
        "the run starts off the path: {e0:?}"
    );
    let mut worst: f64 = 0.0;
    for (t, e, _) in &rec.0 {
        for i in 0..3 {
            let b = -(ed0[i] + 10.0 * e0[i]) / 90.0;
            let a = e0[i] - b;
            let exact = a * (-10.0 * t).exp() + b * (-100.0 * t).exp();
            worst = worst.max((e[i] - exact).abs());
        }
    }
    assert!(
        worst < 1e-9,
        "largest deviation from the closed form: {worst}"
    );
}

#[test]
fn a_model_as_heavy_as_the_plant_is_exact() {
    let exact = errors(&paper(VariantName::ComputedTorque, &[]));
    let heavy = errors(&paper(
        VariantName::ComputedTorque,
        &[
            "plant.mass_scale=1.2",
            "controller.computed-torque.mass_scale=1.2",
        ],
    ));
    let heavy_plant = errors(&paper(
        VariantName::ComputedTorque,
        &["plant.mass_scale=1.2"],
    ));
    let dev = |a: &Errors, b: &Errors| {
        a.0.iter()
            .zip(&b.0)
            .flat_map(|(x, y)| x.1.iter().zip(&y.1).map(|(p, q)| (p - q).abs()))
            .fold(0.0f64, f64::max)
    };
    assert!(dev(&exact, &heavy) < 1e-12, "{}", dev(&exact, &heavy));
    // The test can fail: a plant the model does not know tracks otherwise.
    assert!(
        dev(&exact, &heavy_plant) > 1e-6,
        "{}",
        dev(&exact, &heavy_plant)
    );
}

#[test]
fn plant_mass_scale_is_the_heavier_robot() {
    let scaled = evaluate(&paper(VariantName::Pd, &["plant.mass_scale=1.3"]), None);
    let heavier = evaluate(
        &paper(VariantName::Pd, &["robot.m_r=1.3", "robot.m_b=2.6"]),
        None,
    );
    let nominal = evaluate(&paper(VariantName::Pd, &[]), None);
    for (name, v) in &scaled.values {
        let w = heavier.get(name).unwrap();
        assert!(
            (v - w).abs() <= 1e-9 * (1.0 + w.abs()),
            "{name}: {v} vs {w}"
        );
    }
    assert_ne!(scaled.get("rms_z"), nominal.get("rms_z"));
}

#[test]
fn resolved_variants_build_the_same_run() {
    for v in VariantName::ALL.into_iter().filter(|v| v.is_model_based()) {
        let s = paper(v, &[]);
        let text = s.resolved().unwrap().to_toml_string().unwrap();
        let back = Scenario::from_toml_str(&text).unwrap();
        assert!(back.controller.model_based.is_some(), "{text}");
        assert_eq!(evaluate(&s, None), evaluate(&back, None), "{v}");
    }
}

#[test]
fn bad_values_name_their_field() {
    let cases = [
        (
            "controller.computed-torque.mass_scale=-1",
            "controller.computed-torque.mass_scale",
        ),
        (
            "controller.computed-torque.kv=[1, 0, 1]",
            "controller.computed-torque.kv",
        ),
        ("plant.mass_scale=0", "plant.mass_scale"),
    ];
    for (set, field) in cases {
        let h = evaluate(&paper(VariantName::ComputedTorque, &[set]), None);
        assert_eq!(h.status, CaseStatus::Invalid, "{set}");
        assert!(h.reason.as_deref().unwrap().contains(field), "{set}: {h:?}");
    }
    let both = "variant = \"nn\"\n[controller.pd-gravity]\n";
    let s = Scenario::from_toml_str(&format!("[controller]\n{both}")).unwrap();
    let h = evaluate(&s, None);
    assert_eq!(h.status, CaseStatus::Invalid);
    assert!(h.reason.as_deref().unwrap().contains("controller"), "{h:?}");
    assert!(
        "ct-mass21"
            .parse::<VariantName>()
            .unwrap_err()
            .to_string()
            .contains("ct-mass20")
    );
}
