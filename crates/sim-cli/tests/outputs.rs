//! Law: a run writes a CSV with exactly the rows `docs/paper-scenario.md`
//! prescribes (k mod log_every == 0 plus the last sample), complete and
//! finite even after a divergence; a summary.json with the status; a
//! scenario.toml that repeats the run bit-identically; the figures and an
//! index.html that shows them; and no temporary files.

use std::fs;
use std::path::{Path, PathBuf};

use sim::registry;
use sim::scenario::Scenario;
use sim_cli::{RunOptions, run_scenario};

fn out_dir(test: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("io_outputs")
        .join(test);
    let _ = fs::remove_dir_all(&d);
    d
}

fn opts(dir: &Path, figures: bool) -> RunOptions {
    RunOptions {
        out_dir: Some(dir.to_path_buf()),
        figures,
        html: true,
        ..RunOptions::default()
    }
}

/// Parse the CSV: header and rows of numbers.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = fs::read_to_string(path).unwrap();
    assert!(text.ends_with('\n'), "the last row is complete");
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| {
            let r: Vec<f64> = l.split(',').map(|v| v.parse::<f64>().unwrap()).collect();
            assert_eq!(r.len(), header.len(), "complete row: {l}");
            assert!(r.iter().all(|v| v.is_finite()), "finite row: {l}");
            r
        })
        .collect();
    (header, rows)
}

fn no_temp_files(dir: &Path) {
    for e in fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.starts_with('.'), "temporary file left behind: {name}");
    }
}

#[test]
fn paper_short_run_writes_everything() {
    let dir = out_dir("paper");
    // 0.25 s = 2,500 samples: rows k = 0, 100, ..., 2400 and the last, 2499.
    let s = registry::scenario("paper").unwrap().with_duration(0.25);
    let report = run_scenario(&s, &opts(&dir, true)).unwrap();
    assert!(report.completed());
    for f in [
        "timeseries.csv",
        "summary.json",
        "scenario.toml",
        "index.html",
        "fig3_positions.svg",
        "fig4_errors.svg",
        "fig5_path.svg",
        "fig6_joints.svg",
        "fig7_torques.svg",
        "adaptation.svg",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    no_temp_files(&dir);

    let (header, rows) = read_csv(&dir.join("timeseries.csv"));
    let expected_header = "t,q_gamma,q_psi,q_z,qd_gamma,qd_psi,qd_z,q_d_gamma,q_d_psi,q_d_z,qd_d_gamma,qd_d_psi,qd_d_z,\
x,y,z,x_d,y_d,z_d,e_gamma,e_psi,e_z,e_p_x,e_p_y,e_p_z,u_gamma,u_psi,u_z,eps_hat_nn1,eps_hat_nn2,\
theta_norm_nn1,theta_norm_nn2";
    assert_eq!(header.join(","), expected_header);
    let ks: Vec<u64> = rows.iter().map(|r| (r[0] / 1e-4).round() as u64).collect();
    let mut expected: Vec<u64> = (0..2500).step_by(100).collect();
    expected.push(2499);
    assert_eq!(ks, expected);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    // Row 0: the paper's initial state and reference (`docs/paper-scenario.md`).
    let r0 = &rows[0];
    assert_eq!(r0[col("q_gamma")], 0.3);
    assert_eq!(r0[col("q_psi")], 0.7);
    assert_eq!(r0[col("q_z")], 0.1);
    assert!((r0[col("q_d_gamma")] - 0.08f64.sqrt()).abs() < 1e-15);
    assert!((r0[col("q_d_psi")] - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
    assert_eq!(r0[col("q_d_z")], 0.0);
    assert_eq!(r0[col("x_d")], 0.2);
    assert_eq!(r0[col("y_d")], 0.2);
    assert_eq!(
        r0[col("eps_hat_nn1")],
        0.0,
        "row k shows eps_hat before the update"
    );
    assert_eq!(r0[col("theta_norm_nn2")], 0.0);
    // Errors are differences of the logged columns.
    for r in &rows {
        assert_eq!(r[col("e_psi")], r[col("q_psi")] - r[col("q_d_psi")]);
        assert_eq!(r[col("e_p_x")], r[col("x")] - r[col("x_d")]);
        assert!((r[col("x")] - r[col("q_gamma")] * r[col("q_psi")].cos()).abs() < 1e-15);
    }

    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["status"], "completed");
    assert_eq!(json["scenario"], "paper");
    assert_eq!(json["crate_version"], env!("CARGO_PKG_VERSION"));
    assert!(json["diverged"].is_null());
    assert!(json["wall_time_s"].as_f64().unwrap() >= 0.0);
    assert_eq!(json["timeseries_rows"], rows.len() as u64);
    assert_eq!(
        json["joint_names"],
        serde_json::json!(["gamma", "psi", "z"])
    );
    assert_eq!(json["controller_names"], serde_json::json!(["nn1", "nn2"]));
    assert_eq!(json["metrics"]["samples"], 2500);
    assert_eq!(json["metrics"]["joint_rms"].as_array().unwrap().len(), 3);

    let html = fs::read_to_string(dir.join("index.html")).unwrap();
    for f in [
        "fig3_positions.svg",
        "fig5_path.svg",
        "adaptation.svg",
        "summary.json",
        "timeseries.csv",
    ] {
        assert!(
            html.contains(&format!("\"{f}\"")),
            "index.html does not link {f}"
        );
    }
    assert!(html.contains("gamma") && html.contains("nn2"));
    let svg = fs::read_to_string(dir.join("fig3_positions.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("t (s)") && svg.contains("x (m)"));
}

#[test]
fn scenario_toml_repeats_the_run_bit_identically() {
    let (a, b) = (out_dir("repeat_a"), out_dir("repeat_b"));
    let s = registry::scenario("paper-noise")
        .unwrap()
        .with_duration(0.3);
    let first = run_scenario(&s, &opts(&a, false)).unwrap();
    let again = Scenario::from_file(&a.join("scenario.toml")).unwrap();
    let toml = fs::read_to_string(a.join("scenario.toml")).unwrap();
    assert!(
        toml.contains(env!("CARGO_PKG_VERSION")),
        "the version is recorded"
    );
    let second = run_scenario(&again, &opts(&b, false)).unwrap();
    assert_eq!(
        fs::read(a.join("timeseries.csv")).unwrap(),
        fs::read(b.join("timeseries.csv")).unwrap()
    );
    assert_eq!(first.metrics, second.metrics);
    assert_eq!(
        fs::read(a.join("scenario.toml")).unwrap(),
        fs::read(b.join("scenario.toml")).unwrap()
    );
}

#[test]
fn divergence_leaves_a_valid_csv() {
    let dir = out_dir("diverge");
    let s = registry::scenario("paper-1khz-unstable")
        .unwrap()
        .with_duration(3.0);
    let report = run_scenario(&s, &opts(&dir, true)).unwrap();
    assert!(!report.completed(), "the 1 kHz loop must diverge");
    let (_, rows) = read_csv(&dir.join("timeseries.csv"));
    let t_div = match &report.outcome.status {
        sim::runner::RunStatus::Diverged { t, .. } => *t,
        other => panic!("{other:?}"),
    };
    assert!(!rows.is_empty());
    assert!(rows.last().unwrap()[0] < t_div);
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["status"], "diverged");
    assert!(json["diverged"]["t"].as_f64().unwrap() > 0.0);
    assert!(!json["diverged"]["reason"].as_str().unwrap().is_empty());
    no_temp_files(&dir);
}

#[test]
fn every_builtin_runs_briefly() {
    for name in registry::names() {
        let dir = out_dir(&format!("builtin_{name}"));
        let s = registry::scenario(name).unwrap().with_duration(0.02);
        let report = run_scenario(&s, &opts(&dir, false)).unwrap_or_else(|e| panic!("{name}: {e}"));
        let (_, rows) = read_csv(&dir.join("timeseries.csv"));
        if name.contains("unstable") {
            // Meant to show the sampled-data instability: it must diverge.
            assert!(!report.completed(), "{name} should diverge");
            continue;
        }
        assert!(report.completed(), "{name}: {:?}", report.outcome.status);
        assert!(rows.len() >= 2, "{name}");
        assert!(report.metrics.joint_rms.iter().all(|v| v.is_finite()));
    }
}

#[test]
fn invalid_scenario_writes_nothing() {
    let dir = out_dir("invalid");
    let s = registry::scenario("paper").unwrap().with_duration(-1.0);
    assert!(matches!(
        run_scenario(&s, &opts(&dir, true)),
        Err(sim_cli::RunError::Sim(sim::SimError::Scenario(_)))
    ));
    assert!(!dir.exists());
}

/// Law: a recorder handed to `Prepared::run_recording` sees every sample of
/// the run (so the rows of `timeseries.csv`, value for value) and changes no
/// output; `RunSummary::to_json` of the run's values is the `summary.json`
/// written (the document a library caller gets without writing files).
#[test]
fn an_extra_recorder_sees_the_run_and_changes_no_output() {
    use sim::Recorder;
    use sim::record::SampleRecord;
    use sim_cli::output::RunSummary;
    use sim_cli::output::timeseries::{Columns, is_logged};

    struct Rows {
        columns: Columns,
        log_every: u64,
        samples: u64,
        rows: Vec<Vec<f64>>,
    }
    impl Recorder for Rows {
        fn wants_summaries(&self, k: u64, n: u64) -> bool {
            is_logged(k, n, self.log_every)
        }
        fn record(&mut self, s: &SampleRecord<'_>) -> Result<(), sim::SimError> {
            self.samples += 1;
            let mut row = vec![0.0; self.columns.len()];
            if is_logged(s.k, s.n_samples, self.log_every) && self.columns.fill(s, &mut row) {
                self.rows.push(row);
            }
            Ok(())
        }
    }

    let s = registry::scenario("paper").unwrap().with_duration(0.25);
    let plain = out_dir("extra_recorder_plain");
    run_scenario(&s, &opts(&plain, false)).unwrap();
    let dir = out_dir("extra_recorder");
    let o = opts(&dir, false);
    let prepared = sim_cli::prepare(&s, &o).unwrap();
    let built = prepared.built();
    let joints: Vec<String> = {
        use robot_model::RobotDynamics;
        built
            .plant
            .robot()
            .joints()
            .iter()
            .map(|j| j.name().to_string())
            .collect()
    };
    let j: Vec<&str> = joints.iter().map(String::as_str).collect();
    let mut rec = Rows {
        columns: Columns::new(&j, built.axis_names(), &built.part_names),
        log_every: built.log_every,
        samples: 0,
        rows: Vec::new(),
    };
    assert_eq!(built.n_samples(), 2500);
    let report = prepared.run_recording(&o, &mut rec).unwrap();
    assert!(report.completed());
    assert_eq!(rec.samples, 2500);
    let csv = fs::read(dir.join("timeseries.csv")).unwrap();
    assert_eq!(csv, fs::read(plain.join("timeseries.csv")).unwrap());
    let (_, rows) = read_csv(&dir.join("timeseries.csv"));
    assert_eq!(rec.rows, rows);

    let files: Vec<String> = report
        .files
        .iter()
        .map(|f| f.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    let text = RunSummary {
        scenario: &report.name,
        description: &s.description,
        status: &report.outcome.status,
        wall_time_s: report.wall_time_s,
        joint_names: &report.joint_names,
        axis_names: &report.axis_names,
        controller_names: &report.controller_names,
        timeseries_rows: rows.len() as u64,
        files: &files,
        metrics: &report.metrics,
    }
    .to_json()
    .unwrap();
    assert_eq!(text, fs::read_to_string(dir.join("summary.json")).unwrap());
}
