//! Laws: before the first step a run is estimated (samples, wall time,
//! output size within a fifth of what it writes) and refused above the
//! limits, with the estimate and the option that allows it, before anything
//! is written; every I/O failure names the path and the operation and
//! leaves no temporary file; the progress bar is drawn on a terminal only,
//! and never with `-q`.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod support;

use sim::registry;
use sim_cli::{Limits, RunError, RunOptions, prepare, run_scenario};
use support::{hidden_files, stderr};

fn work_dir(test: &str) -> PathBuf {
    support::work_dir("guards", test)
}

fn sim(args: &[&str]) -> Output {
    support::sim_in(Path::new("."), args)
}

#[test]
fn a_run_above_the_limits_is_refused_before_anything_is_written() {
    let d = work_dir("too_large");
    let out = d.join("o");
    let o = sim(&[
        "run",
        "paper",
        "--duration",
        "1e9",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    for part in [
        "refusing to run `paper`",
        "10,000,000,000,000 samples",
        "TB of output",
        "--allow-large",
    ] {
        assert!(err.contains(part), "`{part}` missing from: {err}");
    }
    assert!(!out.exists(), "something was written");

    // The same through the library, with limits of one's own.
    let paper = registry::scenario("paper").unwrap();
    let small = RunOptions {
        limits: Some(Limits {
            max_samples: 1_000,
            ..Limits::default()
        }),
        ..RunOptions::default()
    };
    match prepare(&paper, &small) {
        Err(RunError::TooLarge { estimate, .. }) => assert_eq!(estimate.samples, 600_000),
        other => panic!("expected TooLarge, got {other:?}"),
    }
    let any = RunOptions {
        limits: None,
        ..RunOptions::default()
    };
    assert!(prepare(&paper, &any).is_ok());
}

#[test]
fn the_estimate_is_close_to_the_run() {
    let d = work_dir("estimate");
    let paper = registry::scenario("paper").unwrap().with_duration(10.0);
    let opts = RunOptions {
        out_dir: Some(d.join("o")),
        figures: false,
        html: false,
        ..RunOptions::default()
    };
    let report = run_scenario(&paper, &opts).unwrap();
    let e = report.estimate;
    assert_eq!(
        (e.samples, e.rows, e.trial_samples),
        (100_000, 1_001, 20_000)
    );
    let written = fs::metadata(d.join("o/timeseries.csv")).unwrap().len() as f64;
    let ratio = e.output_bytes as f64 / written;
    assert!(
        (0.8..1.25).contains(&ratio),
        "estimated {} B, wrote {written} B",
        e.output_bytes
    );
    assert!(e.wall_s.is_finite() && e.wall_s > 0.0);
}

#[test]
fn io_failures_name_the_path_and_the_operation() {
    let o = sim(&[
        "run",
        "paper",
        "--duration",
        "1",
        "--out",
        "/proc/forbidden/x",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("cannot create the folder `/proc/forbidden/x`"),
        "{}",
        stderr(&o)
    );

    // The time series cannot take its place: a folder is in the way.
    let d = work_dir("io");
    let out = d.join("o");
    fs::create_dir_all(out.join("timeseries.csv")).unwrap();
    let o = sim(&[
        "run",
        "paper",
        "--duration",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let want = format!(
        "cannot move into place `{}`",
        out.join("timeseries.csv").display()
    );
    assert!(stderr(&o).contains(&want), "{}", stderr(&o));
    let left = hidden_files(&out);
    assert!(left.is_empty(), "left behind: {left:?}");
}

/// Run `sim` with `args` on a pseudo-terminal (util-linux `script`) and
/// return everything it drew there.
fn on_a_terminal(d: &Path, args: &str) -> String {
    let typescript = d.join("typescript");
    let command = format!("{} {args}", env!("CARGO_BIN_EXE_sim"));
    let status = Command::new("script")
        .args(["-q", "-e", "-c", &command])
        .arg(&typescript)
        .env("TERM", "xterm")
        .status()
        .expect("run script (util-linux)");
    assert!(status.success(), "{command}");
    String::from_utf8_lossy(&fs::read(&typescript).unwrap()).into_owned()
}

#[test]
fn the_progress_bar_is_drawn_on_a_terminal_only() {
    let d = work_dir("progress");
    let out = d.join("o");
    let run = format!(
        "run paper --duration 20 --no-figures --progress always --out {}",
        out.display()
    );
    let drawn = on_a_terminal(&d, &run);
    assert!(drawn.contains("samples  t = "), "no bar in: {drawn}");
    assert!(drawn.contains("/ 20.0 s"), "{drawn}");
    // -q draws nothing but the output folder.
    let quiet = on_a_terminal(&d, &format!("{run} -q"));
    assert!(!quiet.contains("samples  t = "), "{quiet}");
    // Not a terminal: nothing either.
    let args: Vec<&str> = run.split(' ').collect();
    let piped = sim(&args);
    assert_eq!(piped.status.code(), Some(0));
    assert!(
        !stderr(&piped).contains("samples  t = "),
        "{}",
        stderr(&piped)
    );
}
