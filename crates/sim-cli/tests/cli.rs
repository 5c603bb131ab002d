//! Law: the `sim` binary exits 0 on success, 1 when a run diverges or
//! fails, 2 on bad usage or an invalid scenario; `list` names every
//! built-in; `show` prints TOML that `run` accepts back; `--set` edits the
//! scenario; bare `sim` runs the paper scenario and reproduces its reference
//! values (`docs/paper-scenario.md`); `--portable` (no AVX2 + FMA kernels) writes
//! the same bytes.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Output;

mod support;

use sim::registry;
use sim::scenario::Scenario;
use support::stderr;

fn work_dir(test: &str) -> PathBuf {
    support::work_dir("io_cli", test)
}

fn sim(dir: &Path, args: &[&str]) -> Output {
    support::sim_in(dir, args)
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exited normally")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn help_for_every_command() {
    let d = work_dir("help");
    for args in [
        &["--help"][..],
        &["run", "--help"],
        &["list", "--help"],
        &["show", "--help"],
        &["--version"],
    ] {
        let o = sim(&d, args);
        assert_eq!(code(&o), 0, "{args:?}: {}", stderr(&o));
        assert!(!stdout(&o).is_empty());
    }
    let run_help = stdout(&sim(&d, &["run", "--help"]));
    for flag in ["--controller", "--duration", "--out", "--set"] {
        assert!(run_help.contains(flag), "run --help lacks {flag}");
    }
}

#[test]
fn list_names_every_builtin() {
    let d = work_dir("list");
    let o = sim(&d, &["list"]);
    assert_eq!(code(&o), 0);
    let out = stdout(&o);
    for name in registry::names() {
        assert!(
            out.lines().any(|l| l.starts_with(name)),
            "{name} not listed:\n{out}"
        );
    }
}

#[test]
fn show_round_trips_through_run() {
    let d = work_dir("show");
    let o = sim(&d, &["show", "paper", "--set", "controller.nn1.k[1]=80"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let text = stdout(&o);
    let shown = Scenario::from_toml_str(&text).unwrap();
    let expected = registry::scenario("paper")
        .unwrap()
        .with_sets(&["controller.nn1.k[1]=80"])
        .unwrap()
        .resolved()
        .unwrap();
    assert_eq!(shown, expected);
    let file = d.join("shown.toml");
    fs::write(&file, &text).unwrap();
    let out = d.join("out");
    let o = sim(
        &d,
        &[
            "run",
            file.to_str().unwrap(),
            "--duration",
            "0.02",
            "--out",
            out.to_str().unwrap(),
            "-q",
        ],
    );
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(summary(&out)["status"], "completed");
    // The shown TOML of a file is the same document again.
    let again = sim(&d, &["show", file.to_str().unwrap()]);
    assert_eq!(stdout(&again), text);
}

#[test]
fn run_with_sets_writes_outputs() {
    let d = work_dir("run_set");
    let out = d.join("o");
    let o = sim(
        &d,
        &[
            "run",
            "paper",
            "--duration",
            "0.05",
            "--set",
            "sim.log_every=10",
            "--set",
            "plant.friction.viscous=[0.1, 0.01, 0.1]",
            "--controller",
            "pd-smc",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(stdout(&o).contains("gamma"), "the summary table is printed");
    for f in [
        "timeseries.csv",
        "summary.json",
        "scenario.toml",
        "index.html",
        "fig3_positions.svg",
        "fig7_torques.svg",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // 500 samples, a row every 10 (k = 0..490) plus the last (k = 499).
    let csv = fs::read_to_string(out.join("timeseries.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 50 + 1);
    let s = Scenario::from_file(&out.join("scenario.toml")).unwrap();
    assert_eq!(s.sim.log_every, 10);
    assert_eq!(s.controller.parts[0].0, "smc1");
    assert!(s.plant.friction.is_some());
    let j = summary(&out);
    assert_eq!(j["controller_names"], serde_json::json!(["smc1", "smc2"]));
    // `sim run <out>/scenario.toml` repeats the run bit for bit.
    let again = d.join("again");
    let o = sim(
        &d,
        &[
            "run",
            out.join("scenario.toml").to_str().unwrap(),
            "--out",
            again.to_str().unwrap(),
            "-q",
        ],
    );
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    for f in ["timeseries.csv", "scenario.toml"] {
        assert_eq!(
            fs::read(out.join(f)).unwrap(),
            fs::read(again.join(f)).unwrap(),
            "{f} differs"
        );
    }
    assert_eq!(summary(&again)["metrics"], j["metrics"]);
}

#[test]
fn default_out_dir_is_out_name() {
    let d = work_dir("default_out");
    let o = sim(
        &d,
        &[
            "run",
            "paper-friction",
            "--duration",
            "0.01",
            "--no-figures",
        ],
    );
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(d.join("out/paper-friction/summary.json").is_file());
    assert!(!d.join("out/paper-friction/fig3_positions.svg").exists());
}

#[test]
fn bad_usage_and_invalid_scenarios_exit_2() {
    let d = work_dir("exit2");
    let cases: &[&[&str]] = &[
        &["frobnicate"],
        &["run"],
        &["run", "no-such-scenario"],
        &["run", "missing-file.toml"],
        &["run", "paper", "--controller", "bogus"],
        &["run", "paper", "--duration", "abc"],
        &["run", "paper", "--duration", "0.00015"],
        &["run", "paper", "--set", "sim.ts=-1"],
        &["run", "paper", "--set", "sim.ts=1e-3"],
        &["run", "paper", "--set", "nokey"],
        &["run", "paper", "--set", "sim.bogus=1"],
        &["show", "paper", "--set", "robot.m_r=0"],
    ];
    for args in cases {
        let o = sim(&d, args);
        assert_eq!(code(&o), 2, "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).is_empty(), "{args:?} explains itself");
    }
    // The message names the field (the swing gain: the joint with the
    // smallest inertia) and the bound.
    let o = sim(&d, &["run", "paper", "--set", "sim.ts=1e-3"]);
    let err = stderr(&o);
    assert!(
        err.contains("controller.nn1.k[1]") && err.contains("sim.ts"),
        "{err}"
    );
    assert!(
        !d.join("out").exists(),
        "nothing written for invalid scenarios"
    );
}

#[test]
fn divergence_exits_1_with_status_diverged() {
    let d = work_dir("exit1");
    let out = d.join("o");
    let o = sim(
        &d,
        &[
            "run",
            "paper-1khz-unstable",
            "--duration",
            "2",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    let j = summary(&out);
    assert_eq!(j["status"], "diverged");
    assert!(j["diverged"]["reason"].is_string());
    assert!(out.join("timeseries.csv").is_file());
}

/// `sim` alone is the README's main command: the full paper run. Its
/// summary must match the reference values of `docs/paper-scenario.md`.
#[test]
fn bare_sim_runs_the_paper() {
    let d = work_dir("bare");
    let o = sim(&d, &[]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(stdout(&o).contains("out/paper") || stdout(&o).contains("out\\paper"));
    let j = summary(&d.join("out/paper"));
    assert_eq!(j["status"], "completed");
    let m = &j["metrics"];
    let get = |k: &str, i: usize| m[k][i].as_f64().unwrap();
    // `docs/paper-scenario.md` "Reference values", to about 1e-9 relative.
    let cases = [
        ("joint_rms_window", 0, 2.4739581436e-05),
        ("joint_rms_window", 1, 1.9885175324e-06),
        ("joint_rms_window", 2, 2.2763719772e-03),
        ("joint_rms", 2, 5.9720970750e-03),
        ("chattering", 1, 1.8444174180e-02),
        ("eps_hat_final", 0, 2.0019533593e-02),
        ("weight_norm_final", 0, 1.6548970184e-03),
        ("eps_hat_final", 1, 1.2207234129e+00),
        ("weight_norm_final", 1, 1.4422197425e+00),
        ("q_final", 0, 0.282852796128),
        ("q_final", 1, 0.785400188429),
        ("q_final", 2, 1.297974116817),
    ];
    for (key, i, expected) in cases {
        let got = get(key, i);
        assert!(
            ((got - expected) / expected).abs() < 1e-9,
            "{key}[{i}] = {got}, reference {expected}"
        );
    }
    let csv = fs::read_to_string(d.join("out/paper/timeseries.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + 6000 + 1,
        "rows k = 0, 100, ..., 599900 and 599999"
    );
}

/// Run each case (scenario, duration, expected status, extra arguments)
/// without and with `flag`; both runs must exit as expected and write the
/// same `summary.json` (wall time aside) and `timeseries.csv`, byte for byte.
fn same_bytes_with_and_without(test: &str, flag: &str, cases: &[(&str, &str, &str, &[&str])]) {
    let d = work_dir(test);
    for &(name, duration, status, extra) in cases {
        let mut outs = Vec::new();
        for with in [false, true] {
            let out = d.join(format!("{name}-{with}"));
            let out_s = out.to_str().unwrap();
            let mut args = vec!["run", name, "--duration", duration, "--no-figures", "-q"];
            args.extend(["--out", out_s]);
            args.extend(extra);
            if with {
                args.push(flag);
            }
            let o = sim(&d, &args);
            let expected = if status == "completed" { 0 } else { 1 };
            assert_eq!(code(&o), expected, "{name} {args:?}: {}", stderr(&o));
            let mut j = summary(&out);
            assert_eq!(j["status"], status, "{name}");
            j.as_object_mut().unwrap().remove("wall_time_s");
            let csv = fs::read(out.join("timeseries.csv")).unwrap();
            outs.push((j, csv));
        }
        assert!(outs[0].1.len() > 1000, "{name}: a real time series");
        assert_eq!(outs[0].0, outs[1].0, "{name} {flag}: summary.json differs");
        assert!(
            outs[0].1 == outs[1].1,
            "{name} {flag}: timeseries.csv differs"
        );
    }
}

/// `--portable` runs the portable kernels instead of AVX2 + FMA: every
/// output file of the run is the same, byte for byte (the summary's wall
/// time aside), on scenarios that reach the separable basis, both weight
/// passes, noise, the boundary layer and projection, the continuous loop,
/// the joint basis and the two-link arm. Skipped on a CPU without AVX2 +
/// FMA, where both runs would be portable.
#[test]
#[cfg_attr(
    not(vector_cpu),
    ignore = "this CPU has no AVX2 + FMA: both runs would take the portable kernels"
)]
fn portable_kernels_write_the_same_bytes() {
    same_bytes_with_and_without(
        "portable",
        "--portable",
        &[
            ("paper", "10", "completed", &[]),
            ("paper-noise", "2", "completed", &[]),
            ("paper-robust", "2", "completed", &[]),
            ("paper-continuous", "0.5", "completed", &[]),
            ("paper-joint-basis", "0.2", "completed", &[]),
            ("two-link-demo", "2", "completed", &[]),
        ],
    );
}

/// `--single-thread` (the sampled loop on one thread) and the default (on a
/// machine with two threads or more, references and recording on a second
/// thread) write the same bytes (summary.json's wall time aside), on
/// scenarios with noise (a row every 7 samples), plant effects, a
/// divergence (a row every sample), the continuous loop and the two-link
/// arm. On a one-core machine both runs use one thread and the test checks
/// only determinism.
#[test]
fn single_thread_writes_the_same_bytes() {
    same_bytes_with_and_without(
        "single-thread",
        "--single-thread",
        &[
            ("paper", "10", "completed", &[]),
            (
                "paper-noise",
                "2",
                "completed",
                &["--set", "sim.log_every=7"],
            ),
            ("paper-robust", "2", "completed", &[]),
            (
                "paper-1khz-unstable",
                "2",
                "diverged",
                &["--set", "sim.log_every=1"],
            ),
            ("paper-continuous", "0.5", "completed", &[]),
            ("two-link-demo", "2", "completed", &[]),
        ],
    );
}
