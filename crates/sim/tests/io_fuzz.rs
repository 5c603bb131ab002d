//! Law: whatever the input (arbitrary bytes, random TOML, the paper scenario
//! with one value replaced by nan, inf, 0, a negative, a huge number or a
//! wrong type), parsing, validation and a short run never panic: the
//! scenario is refused with an error, or the run produces finite output.

use proptest::prelude::*;
use sim::record::NullRecorder;
use sim::registry;
use sim::scenario::Scenario;
use sim::{Recorder, SampleRecord, SimError};

/// Checks every recorded value is finite.
struct FiniteCheck {
    samples: u64,
}

impl Recorder for FiniteCheck {
    fn record(&mut self, s: &SampleRecord<'_>) -> Result<(), SimError> {
        let all = [s.q, s.qd, s.q_d, s.qd_d, s.p, s.p_d, s.u];
        assert!(s.t.is_finite());
        for v in all {
            assert!(
                v.iter().all(|x| x.is_finite()),
                "non-finite value recorded at k = {}",
                s.k
            );
        }
        for a in s.summaries {
            assert!(a.eps_hat.is_finite() && a.weight_norm.is_finite());
        }
        self.samples += 1;
        Ok(())
    }
}

/// Parse, validate and (if valid) run for at most `duration`; panics only if
/// the code under test does, or if a valid run records a non-finite value.
fn exercise(text: &str, duration: f64) {
    let Ok(s) = Scenario::from_toml_str(text) else {
        return;
    };
    exercise_scenario(s, Some(duration));
}

fn exercise_scenario(s: Scenario, duration: Option<f64>) {
    let _ = s.to_toml_string();
    let _ = s.resolved();
    let s = match duration {
        Some(d) => s.with_duration(d),
        None => s,
    };
    let Ok(mut built) = s.build() else { return };
    let mut check = FiniteCheck { samples: 0 };
    // An `Err` (a reference point refused mid-run) is fine; a panic is not.
    if let Ok(outcome) = built.run(&mut (&mut check, NullRecorder)) {
        if outcome.status == sim::runner::RunStatus::Completed {
            assert!(outcome.q.iter().chain(&outcome.qd).all(|v| v.is_finite()));
            assert_eq!(outcome.samples_run, built.n_samples());
        }
        assert_eq!(outcome.samples_run, check.samples);
    }
}

/// Every numeric leaf of a TOML document, as a dotted `--set` path.
fn leaf_paths(v: &toml::Value, prefix: String, out: &mut Vec<String>) {
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                leaf_paths(v, p, out);
            }
        }
        toml::Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                leaf_paths(v, format!("{prefix}[{i}]"), out);
            }
        }
        _ => out.push(prefix),
    }
}

fn paper_leaves() -> Vec<String> {
    let r = registry::scenario("paper").unwrap().resolved().unwrap();
    let doc: toml::Value = toml::Value::try_from(&r).unwrap();
    let mut out = Vec::new();
    leaf_paths(&doc, String::new(), &mut out);
    out
}

const REPLACEMENTS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "0",
    "0.0",
    "-1",
    "-1e-3",
    "1e300",
    "-1e300",
    "1e-300",
    "9223372036854775807",
    "\"text\"",
    "true",
    "[]",
    "[1.0]",
    "{}",
    "5e-324",
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        exercise(&text, 0.01);
    }

    #[test]
    fn random_toml(
        keys in proptest::collection::vec(
            (prop_oneof![
                Just("sim.ts"), Just("sim.duration"), Just("sim.substeps"), Just("sim.log_every"),
                Just("robot.m_r"), Just("robot.l"), Just("robot.kind"), Just("controller.variant"),
                Just("noise.seed"), Just("noise.q_std"), Just("plant.torque_limit"), Just("q0"),
                Just("trajectory.kind"), Just("sim.runner"), Just("sim.integrator"),
            ],
            prop_oneof![
                any::<f64>().prop_map(|v| format!("{v:?}")),
                any::<i64>().prop_map(|v| v.to_string()),
                Just("\"two-link\"".to_string()), Just("\"pd\"".to_string()), Just("\"joint\"".to_string()),
                Just("\"continuous\"".to_string()), Just("\"euler\"".to_string()),
                Just("[0.2, 0.5, 0.0]".to_string()), Just("nan".to_string()),
            ]),
            0..5,
        )
    ) {
        // Assemble `table.key = value` lines into a TOML document.
        let mut text = String::new();
        for (key, value) in &keys {
            match key.split_once('.') {
                Some((table, leaf)) => text.push_str(&format!("[{table}]\n{leaf} = {value}\n")),
                None => text = format!("{key} = {value}\n{text}"),
            }
        }
        exercise(&text, 0.01);
    }

    #[test]
    fn paper_with_one_value_replaced(index in any::<prop::sample::Index>(), repl in 0..REPLACEMENTS.len()) {
        let leaves = paper_leaves();
        let leaf = &leaves[index.index(leaves.len())];
        let expr = format!("{leaf}={}", REPLACEMENTS[repl]);
        let base = registry::scenario("paper").unwrap().with_duration(0.005);
        if let Ok(s) = base.with_sets(&[expr.as_str()]) {
            exercise_scenario(s, None);
        }
    }
}

#[test]
fn every_leaf_of_the_paper_with_every_replacement() {
    // The exhaustive version of the property above, on a very short run.
    let base = registry::scenario("paper").unwrap().with_duration(0.001);
    let mut refused = 0;
    let mut ran = 0;
    for leaf in paper_leaves() {
        for r in REPLACEMENTS {
            let expr = format!("{leaf}={r}");
            match base.with_sets(&[expr.as_str()]).and_then(|s| s.build()) {
                Err(_) => refused += 1,
                Ok(mut built) => {
                    let mut check = FiniteCheck { samples: 0 };
                    let _ = built.run(&mut check);
                    ran += 1;
                }
            }
        }
    }
    // Most replacements are invalid; some (e.g. a huge q0 entry) are valid.
    assert!(refused > 0 && ran > 0, "refused {refused}, ran {ran}");
}
