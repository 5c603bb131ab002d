//! `headline::evaluate`: a run's status and named metrics are those of the
//! full run's `Metrics`, and a refused scenario is an `Invalid` case with
//! the refusal's reason, never a panic.

use sim::headline::{CaseStatus, evaluate, metric_names};
use sim::metrics::MetricsRecorder;
use sim::registry;

#[test]
fn metrics_are_those_of_the_recorder() {
    let s = registry::scenario("paper").unwrap().with_duration(0.5);
    let h = evaluate(&s, None);
    assert_eq!(h.status, CaseStatus::Completed);
    assert_eq!(h.joint_names, ["gamma", "psi", "z"]);
    let names: Vec<String> = h.values.iter().map(|(n, _)| n.clone()).collect();
    assert_eq!(names, metric_names(&h.joint_names));

    let mut built = s.resolved().unwrap().build().unwrap();
    let mut rec = MetricsRecorder::new(3, 3, built.n_samples(), built.window_start_k, 1e-4);
    let outcome = built.run(&mut rec).unwrap();
    let m = rec.finish(&outcome);
    assert_eq!(h.get("rms_psi"), Some(m.joint_rms[1]));
    assert_eq!(h.get("max_last_z"), Some(m.joint_max_abs_window[2]));
    assert_eq!(h.get("chat_gamma"), Some(m.chattering[0]));
    let norm = (m.joint_rms.iter().map(|x| x * x).sum::<f64>()).sqrt();
    assert!((h.get("rms").unwrap() - norm).abs() <= 1e-15 * norm);
    assert_eq!(h.get("effort"), Some(m.effort.iter().sum()));
}

#[test]
fn refused_and_diverged_cases_say_why() {
    let s = registry::scenario("paper")
        .unwrap()
        .with_sets(&["sim.ts=-1"])
        .unwrap();
    let h = evaluate(&s, None);
    assert_eq!(h.status, CaseStatus::Invalid);
    assert!(h.reason.as_deref().unwrap().contains("sim.ts"), "{h:?}");
    assert!(h.values.is_empty());

    let s = registry::scenario("paper-1khz-unstable")
        .unwrap()
        .with_duration(5.0);
    let h = evaluate(&s, None);
    assert_eq!(h.status, CaseStatus::Diverged, "{h:?}");
    assert!(h.reason.as_deref().unwrap().starts_with("diverged at k = "));
}
