//! Law: a run that receives SIGINT or SIGTERM stops at a sample boundary
//! and exits with 130, leaving no temporary file: `summary.json` says
//! `"interrupted"` with the sample `k` and time `t = k Ts` reached and the
//! metrics of those `k` samples, and `timeseries.csv` holds complete rows
//! up to there (the signals are real, sent to a real process).

mod support;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::thread::sleep;
use std::time::{Duration, Instant};

fn work_dir(test: &str) -> PathBuf {
    support::work_dir("interrupt", test)
}

/// Start a long run, wait until its time series has rows, send `signal`,
/// and return the exit code and stderr.
fn interrupt(dir: &Path, signal: &str, args: &[&str]) -> (i32, String) {
    let out = dir.join("out");
    let child = Command::new(env!("CARGO_BIN_EXE_sim"))
        .args([
            "run",
            "paper",
            "--duration",
            "3000",
            "--no-figures",
            "--out",
        ])
        .arg(&out)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start sim");
    // The temporary CSV appears once the loop runs; wait for some rows.
    let started = Instant::now();
    loop {
        let rows = fs::read_dir(&out)
            .ok()
            .into_iter()
            .flatten()
            .flatten()
            .any(|e| {
                e.file_name()
                    .to_string_lossy()
                    .starts_with(".timeseries.csv.tmp")
                    && e.metadata().is_ok_and(|m| m.len() > 100_000)
            });
        if rows {
            break;
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the run did not start writing"
        );
        sleep(Duration::from_millis(20));
    }
    let sent = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .expect("run kill");
    assert!(sent.success());
    let output = child.wait_with_output().expect("wait for sim");
    (
        output
            .status
            .code()
            .expect("exited, not killed by the signal"),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

fn check_outputs(out: &Path) {
    // No temporary file is left.
    let left = support::hidden_files(out);
    assert!(left.is_empty(), "left behind: {left:?}");
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "interrupted");
    let k = summary["interrupted"]["k"].as_u64().unwrap();
    let t = summary["interrupted"]["t"].as_f64().unwrap();
    assert!(k > 0 && k < 30_000_000, "k = {k}");
    // (serde_json's float parsing may be one ulp off the written number.)
    assert!((t - k as f64 * 1e-4).abs() <= 1e-12, "t = {t}, k = {k}");
    let m = &summary["metrics"];
    assert_eq!(m["samples"].as_u64(), Some(k));
    assert_eq!(m["completed"], false);
    assert_eq!(m["t_end"].as_f64(), Some(t));
    assert!(
        m["joint_rms"]
            .as_array()
            .unwrap()
            .iter()
            .all(|v| v.as_f64().is_some_and(f64::is_finite))
    );
    // The CSV: a header and one complete row per logged sample k' < k.
    let csv = fs::read_to_string(out.join("timeseries.csv")).unwrap();
    assert!(csv.ends_with('\n'));
    let mut lines = csv.lines();
    let width = lines.next().unwrap().split(',').count();
    let mut rows = 0u64;
    let mut last_t = -1.0;
    for line in lines {
        let values: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
        assert_eq!(values.len(), width);
        assert!(values.iter().all(|v| v.is_finite()));
        assert!(values[0] > last_t && values[0] < t);
        last_t = values[0];
        rows += 1;
    }
    assert_eq!(Some(rows), summary["timeseries_rows"].as_u64());
    assert_eq!(rows, k.div_ceil(100));
}

#[test]
fn sigint_stops_the_run_with_valid_outputs_and_exit_130() {
    let d = work_dir("sigint");
    let (code, err) = interrupt(&d, "-INT", &[]);
    assert_eq!(code, 130, "{err}");
    assert!(err.contains("interrupted at t = "), "{err}");
    check_outputs(&d.join("out"));
}

#[test]
fn sigterm_does_the_same_on_one_thread() {
    let d = work_dir("sigterm");
    let (code, err) = interrupt(&d, "-TERM", &["--single-thread"]);
    assert_eq!(code, 130, "{err}");
    check_outputs(&d.join("out"));
}
