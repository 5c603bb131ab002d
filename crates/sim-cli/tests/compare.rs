//! Law: `sim compare` reports for every (scenario, controller) pair exactly
//! the headline that `sim::headline::evaluate` gives for that pair (every
//! variant, plus `as-written` for a scenario with explicit sub-controllers
//! only), in the pairs' order; its files are the same bytes whatever the
//! number of jobs; a pair the validator refuses is a row with its reason and
//! the command still exits 0; an unknown controller or scenario is bad usage
//! (exit 2) naming it and the known ones; the CSV has one row per pair and
//! one column per named metric, empty where a robot lacks the joint; a stop
//! flag raised before the start runs nothing and says so.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::atomic::AtomicBool;

mod support;

use sim::headline::{CaseStatus, evaluate, metric_names};
use sim::scenario::VariantName;
use sim_cli::compare::{self, AS_WRITTEN, Controller};
use support::stderr;

/// Short runs: 200 samples at the paper's Ts.
const DURATION: f64 = 0.02;
const DURATION_ARG: &str = "0.02";

fn work_dir(test: &str) -> PathBuf {
    support::work_dir("compare", test)
}

fn sim(dir: &Path, args: &[&str]) -> Output {
    support::sim_in(dir, args)
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exited normally")
}

/// The cells of the Markdown row of `scenario` under `controller`.
fn md_row(md: &str, scenario: &str, controller: &str) -> Vec<String> {
    md.lines()
        .map(|l| {
            l.trim_matches('|')
                .split(" |")
                .map(|c| c.trim().to_string())
                .collect::<Vec<_>>()
        })
        .find(|cells| cells.len() > 2 && cells[0] == scenario && cells[1] == controller)
        .unwrap_or_else(|| panic!("no row {scenario} / {controller} in\n{md}"))
}

#[test]
fn the_table_holds_what_evaluate_gives() {
    let names = ["paper", "two-link-demo", "paper-robust"];
    let scenarios = compare::load_scenarios(&names).unwrap();
    let pairs = compare::pairs(&scenarios, &Controller::all(), Some(DURATION));
    // Every variant for each; as-written only for explicit sub-controllers.
    assert_eq!(pairs.len(), 3 * VariantName::ALL.len() + 1);
    let c = compare::run(&pairs, 2, None, &|_, _| {}).unwrap();
    assert_eq!(c.rows.len(), pairs.len());
    assert!(!c.interrupted());

    let mut expected = Vec::new();
    for (name, s) in names.iter().zip(&scenarios) {
        for v in VariantName::ALL {
            let h = evaluate(&s.clone().with_controller(v).with_duration(DURATION), None);
            expected.push((name.to_string(), v.as_str().to_string(), h));
        }
        if *name == "paper-robust" {
            let h = evaluate(&s.clone().with_duration(DURATION), None);
            expected.push((name.to_string(), AS_WRITTEN.to_string(), h));
        }
    }
    // Same rows, in scenario then controller order.
    let got: Vec<_> = c
        .rows
        .iter()
        .map(|r| (r.scenario.clone(), r.controller.clone(), r.headline.clone()))
        .collect();
    assert_eq!(got, expected);
    for r in &c.rows {
        assert_eq!(r.headline.status, CaseStatus::Completed, "{r:?}");
    }
    assert!(c.row("paper", AS_WRITTEN).is_none());

    // The files carry the same numbers: the CSV's bits, the Markdown's 4
    // significant digits.
    let d = work_dir("evaluate");
    compare::write(&c, &d).unwrap();
    let mut csv = ::csv::Reader::from_path(d.join("compare.csv")).unwrap();
    let header = csv.headers().unwrap().clone();
    let records: Vec<_> = csv.records().map(Result::unwrap).collect();
    let md = fs::read_to_string(d.join("compare.md")).unwrap();
    assert_eq!(md, compare::markdown(&c));
    let md_header = md_row(&md, "scenario", "controller");
    for (r, rec) in c.rows.iter().zip(&records) {
        assert_eq!(
            (&rec[0], &rec[1]),
            (r.scenario.as_str(), r.controller.as_str())
        );
        for (name, v) in &r.headline.values {
            let i = header.iter().position(|h| h == name).unwrap();
            assert_eq!(
                rec[i].parse::<f64>().unwrap().to_bits(),
                v.to_bits(),
                "{name}"
            );
        }
        let cells = md_row(&md, &r.scenario, &r.controller);
        for total in ["rms", "rms_last", "max_u", "effort", "chat"] {
            let i = md_header.iter().position(|h| h == total).unwrap();
            assert_eq!(cells[i], format!("{:.3e}", r.headline.get(total).unwrap()));
        }
        let i = md_header.iter().position(|h| h == "rms_last_J").unwrap();
        let joined: Vec<String> = r
            .headline
            .joint_names
            .iter()
            .map(|j| format!("{:.3e}", r.headline.get(&format!("rms_last_{j}")).unwrap()))
            .collect();
        assert_eq!(cells[i], joined.join(" / "));
    }
}

#[test]
fn jobs_do_not_change_the_bytes() {
    let d = work_dir("jobs");
    let mut outs = Vec::new();
    for jobs in ["1", "2"] {
        let out = format!("out-{jobs}");
        let o = sim(
            &d,
            &[
                "compare",
                "paper",
                "two-link-demo",
                "paper-robust",
                "paper-1khz-unstable",
                "--duration",
                DURATION_ARG,
                "--jobs",
                jobs,
                "--out",
                &out,
                "-q",
            ],
        );
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), out);
        assert!(support::hidden_files(&d.join(&out)).is_empty());
        outs.push(d.join(out));
    }
    for f in [
        "compare.md",
        "compare.csv",
        "compare.json",
        "compare.svg",
        "index.html",
    ] {
        let a = fs::read(outs[0].join(f)).unwrap();
        let b = fs::read(outs[1].join(f)).unwrap();
        assert!(a == b, "{f} differs between --jobs 1 and --jobs 2");
    }
    // The divergent scenario's rows are results, with their reasons.
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(outs[0].join("compare.json")).unwrap()).unwrap();
    let nn = json["pairs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["scenario"] == "paper-1khz-unstable" && p["controller"] == "nn")
        .unwrap();
    assert_eq!(nn["status"], "diverged");
    assert!(nn["reason"].as_str().unwrap().contains("divergence_limit"));
}

#[test]
fn a_refused_pair_is_a_row_with_its_reason() {
    let d = work_dir("refused");
    // The paper at Ts = 1 ms without allow_unstable_sampling: the validator
    // refuses the PD gains.
    fs::write(
        d.join("slow.toml"),
        "name = \"slow\"\ndescription = \"paper at 1 kHz\"\n[sim]\nts = 1e-3\n",
    )
    .unwrap();
    let o = sim(
        &d,
        &[
            "compare",
            "slow.toml",
            "two-link-demo",
            "--controllers",
            "pd,nn",
            "--duration",
            DURATION_ARG,
            "--out",
            "cmp",
        ],
    );
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(d.join("cmp/compare.json")).unwrap()).unwrap();
    let pairs = json["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 4);
    for p in &pairs[..2] {
        assert_eq!(p["scenario"], "slow");
        assert_eq!(p["status"], "invalid");
        let reason = p["reason"].as_str().unwrap();
        assert!(reason.contains("sampled loop is unstable"), "{reason}");
        assert!(stdout.contains(reason), "{stdout}");
        assert_eq!(p["metrics"], serde_json::json!({}));
    }
    for p in &pairs[2..] {
        assert_eq!(p["status"], "completed");
        assert_eq!(p["reason"], serde_json::Value::Null);
    }
    assert!(md_row(&stdout, "slow", "pd")[2].starts_with("invalid"));
    let html = fs::read_to_string(d.join("cmp/index.html")).unwrap();
    assert!(html.contains("sampled loop is unstable"));
}

#[test]
fn unknown_names_are_bad_usage() {
    let d = work_dir("unknown");
    let o = sim(&d, &["compare", "paper", "--controllers", "nn,bogus"]);
    assert_eq!(code(&o), 2);
    let err = stderr(&o);
    assert!(err.contains("`bogus`"), "{err}");
    for v in VariantName::ALL {
        assert!(err.contains(v.as_str()), "{err}");
    }
    assert!(err.contains(AS_WRITTEN), "{err}");

    let o = sim(&d, &["compare", "no-such-scenario"]);
    assert_eq!(code(&o), 2);
    let err = stderr(&o);
    assert!(
        err.contains("no-such-scenario") && err.contains("paper"),
        "{err}"
    );
    assert!(!d.join("out").exists());
}

#[test]
fn the_csv_has_one_row_per_pair() {
    let d = work_dir("csv");
    let o = sim(
        &d,
        &[
            "compare",
            "paper",
            "two-link-demo",
            "--controllers",
            "pd,pd-smc,as-written",
            "--duration",
            DURATION_ARG,
            "--out",
            "cmp",
            "-q",
        ],
    );
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let mut r = ::csv::Reader::from_path(d.join("cmp/compare.csv")).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let rows: Vec<_> = r.records().map(Result::unwrap).collect();
    // Neither has explicit sub-controllers: no as-written row.
    let keys: Vec<(&str, &str)> = rows.iter().map(|r| (&r[0], &r[1])).collect();
    assert_eq!(
        keys,
        [
            ("paper", "pd"),
            ("paper", "pd-smc"),
            ("two-link-demo", "pd"),
            ("two-link-demo", "pd-smc")
        ]
    );
    // The metric columns: the cylinder's, then the two-link arm's new ones.
    let names = |j: &[&str]| metric_names(&j.iter().map(|s| s.to_string()).collect::<Vec<_>>());
    let mut expected: Vec<String> = ["scenario", "controller", "status", "reason", "t_end"]
        .map(String::from)
        .to_vec();
    expected.extend(names(&["gamma", "psi", "z"]));
    for n in names(&["q1", "q2"]) {
        if !expected.contains(&n) {
            expected.push(n);
        }
    }
    assert_eq!(header, expected);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for row in &rows {
        assert_eq!(&row[2], "completed");
        assert_eq!(row.len(), header.len());
        let two_link = &row[0] == "two-link-demo";
        assert_eq!(row[col("rms_gamma")].is_empty(), two_link);
        assert_eq!(row[col("rms_q1")].is_empty(), !two_link);
        assert!(row[col("rms_last")].parse::<f64>().unwrap() > 0.0);
    }
}

#[test]
fn a_stop_raised_before_the_start_runs_nothing() {
    let scenarios = compare::load_scenarios(&["paper"]).unwrap();
    let pairs = compare::pairs(&scenarios, &Controller::all(), Some(DURATION));
    let stop = AtomicBool::new(true);
    let c = compare::run(&pairs, 1, Some(&stop), &|_, _| {}).unwrap();
    assert!(c.rows.is_empty());
    assert_eq!(c.planned, pairs.len());
    assert!(c.interrupted());
    assert!(compare::markdown(&c).contains("Interrupted"));
}
