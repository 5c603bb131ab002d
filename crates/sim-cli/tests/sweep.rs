//! Law: `sim sweep` writes the same bytes (every file, `summary.json` but
//! its `wall_time_s`) whatever `--jobs` and whatever order the rows finish
//! in; N shards merged by `sim merge` are the bytes of one unsharded run,
//! and a missing or duplicated shard is refused with the rows it lacks or
//! repeats; a shard comes from Slurm's variables when no flag is given;
//! SIGINT stops a sweep with exit 130 and a valid journal, and `--resume`
//! then finishes it into the bytes of an uninterrupted run (a torn last
//! journal line ignored); a journal of another study is refused; a case
//! that is invalid is a failure row with its reason and empty cells; bad
//! studies and shards exit 2 naming the field or the value's source.

mod support;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::thread::sleep;
use std::time::{Duration, Instant};

fn work_dir(test: &str) -> PathBuf {
    support::work_dir("sweep", test)
}

/// A study of `cases` cases of `duration`-s paper runs under `controllers`,
/// varying the mass error, the noise and the integrator.
fn study_text(cases: u32, duration: f64, controllers: &str) -> String {
    format!(
        "name = \"t\"\ndescription = \"test study\"\nbase = \"paper\"\ncases = {cases}\nseed = 11\n\
controllers = [{controllers}]\n\
[set]\n\"sim.duration\" = {duration:?}\n\"sim.window\" = {:?}\n\
[[vary]]\npath = \"plant.mass_scale\"\ndist = \"uniform\"\nlo = 0.8\nhi = 1.2\n\
[[vary]]\npath = \"noise.q_std\"\ndist = \"log-uniform\"\nlo = 1e-6\nhi = 1e-4\n\
[[vary]]\npath = \"sim.integrator\"\ndist = \"choice\"\nvalues = [\"rk4\", \"euler\"]\n",
        duration / 2.0
    )
}

fn write_study(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("study.toml");
    fs::write(&p, text).unwrap();
    p
}

/// `sim` with `args` in `dir`, no shard in the environment.
fn sim(dir: &Path, args: &[&str]) -> Output {
    sim_env(dir, args, &[])
}

fn sim_env(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sim"));
    c.args(args).current_dir(dir);
    for v in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "SLURM_ARRAY_TASK_STEP",
        "JOB_COMPLETION_INDEX",
    ] {
        c.env_remove(v);
    }
    c.envs(env.iter().copied());
    c.output().expect("run sim")
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "exit {:?}: {}",
        o.status.code(),
        support::stderr(o)
    );
}

/// The files of an output folder: name and bytes, `summary.json` without
/// its `wall_time_s` line.
fn outputs(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            let mut bytes = fs::read(&p).unwrap();
            if name == "summary.json" {
                let text = String::from_utf8(bytes).unwrap();
                assert_eq!(text.matches("\"wall_time_s\"").count(), 1);
                bytes = text
                    .lines()
                    .filter(|l| !l.contains("\"wall_time_s\""))
                    .collect::<Vec<_>>()
                    .join("\n")
                    .into_bytes();
            }
            (name, bytes)
        })
        .collect();
    files.sort();
    files
}

fn assert_same(a: &Path, b: &Path) {
    let (fa, fb) = (outputs(a), outputs(b));
    let names = |f: &[(String, Vec<u8>)]| f.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(names(&fa), names(&fb), "{} vs {}", a.display(), b.display());
    for ((n, x), (_, y)) in fa.iter().zip(&fb) {
        assert!(
            x == y,
            "{n} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn the_same_bytes_whatever_the_thread_count() {
    let d = work_dir("jobs");
    let f = write_study(&d, &study_text(6, 0.2, "\"nn\", \"pd\""));
    ok(&sim(
        &d,
        &["sweep", "study.toml", "--jobs", "1", "--out", "one", "-q"],
    ));
    ok(&sim(
        &d,
        &["sweep", "study.toml", "--jobs", "2", "--out", "two", "-q"],
    ));
    ok(&sim(
        &d,
        &["sweep", "study.toml", "--jobs", "3", "--out", "three", "-q"],
    ));
    assert_same(&d.join("one"), &d.join("two"));
    assert_same(&d.join("one"), &d.join("three"));
    let names: Vec<String> = outputs(&d.join("one"))
        .into_iter()
        .map(|(n, _)| n)
        .collect();
    assert_eq!(
        names,
        [
            "cases.csv",
            "ecdf.svg",
            "index.html",
            "journal.jsonl",
            "summary.json",
            "summary.md"
        ]
    );
    assert!(support::hidden_files(&d.join("two")).is_empty());
    // cases.csv: sorted by case then controller, one column per varied path.
    let csv = fs::read_to_string(d.join("one/cases.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        header[..8],
        [
            "case",
            "controller",
            "seed",
            "plant.mass_scale",
            "noise.q_std",
            "sim.integrator",
            "status",
            "reason"
        ]
    );
    assert!(header.contains(&"rms_last") && header.contains(&"chat_gamma"));
    let keys: Vec<(String, String)> = lines
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (c[0].to_string(), c[1].to_string())
        })
        .collect();
    assert_eq!(keys.len(), 12);
    assert_eq!(keys[0], ("0".into(), "nn".into()));
    assert_eq!(keys[1], ("0".into(), "pd".into()));
    assert_eq!(keys[11], ("5".into(), "pd".into()));
    let s = summary(&d.join("one"));
    assert_eq!(s["status"], "complete");
    assert_eq!(s["study"]["cases"], 6);
    assert_eq!(s["study"]["shard"], serde_json::Value::Null);
    assert_eq!(s["controllers"][0]["controller"], "nn");
    assert_eq!(s["controllers"][0]["completed"], 6);
    let _ = f;
}

#[test]
fn shards_merged_are_one_run() {
    let d = work_dir("shards");
    write_study(&d, &study_text(7, 0.2, "\"nn\", \"pd-smc\""));
    ok(&sim(&d, &["sweep", "study.toml", "--out", "whole", "-q"]));
    for k in 0..3 {
        let shard = format!("{k}/3");
        ok(&sim(
            &d,
            &[
                "sweep",
                "study.toml",
                "--shard",
                &shard,
                "--out",
                "parts",
                "-q",
            ],
        ));
    }
    let shard1 = d.join("parts/shard-1-of-3");
    let sj: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(shard1.join("shard.json")).unwrap()).unwrap();
    assert_eq!((sj["k"].as_u64(), sj["n"].as_u64()), (Some(1), Some(3)));
    assert_eq!(sj["case_indices"], serde_json::json!([1, 4]));
    assert_eq!(summary(&shard1)["study"]["shard"]["k"], 1);
    // The shards' folders, or the folder holding them.
    ok(&sim(
        &d,
        &[
            "merge",
            "parts/shard-0-of-3",
            "parts/shard-1-of-3",
            "parts/shard-2-of-3",
            "--out",
            "merged",
            "-q",
        ],
    ));
    assert_same(&d.join("whole"), &d.join("merged"));
    ok(&sim(&d, &["merge", "parts", "--out", "merged2", "-q"]));
    assert_same(&d.join("whole"), &d.join("merged2"));

    // A missing shard: the rows it lacks are named.
    let o = sim(
        &d,
        &[
            "merge",
            "parts/shard-0-of-3",
            "parts/shard-2-of-3",
            "--out",
            "bad",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    let err = support::stderr(&o);
    assert!(
        err.contains("missing") && err.contains("case 1 under nn"),
        "{err}"
    );
    assert!(err.contains("shard 1/3"), "{err}");
    assert!(!d.join("bad/summary.json").exists());
    // A duplicated shard: the rows found twice are named, with the folders.
    let o = sim(
        &d,
        &[
            "merge",
            "parts/shard-0-of-3",
            "parts/shard-1-of-3",
            "parts/shard-2-of-3",
            "parts/shard-1-of-3",
            "--out",
            "bad",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    let err = support::stderr(&o);
    assert!(
        err.contains("more than once") && err.contains("case 4 under pd-smc"),
        "{err}"
    );
    // Another study's shard.
    write_study(&d, &study_text(7, 0.2, "\"nn\""));
    ok(&sim(
        &d,
        &[
            "sweep",
            "study.toml",
            "--shard",
            "1/3",
            "--out",
            "other",
            "-q",
        ],
    ));
    let o = sim(
        &d,
        &[
            "merge",
            "parts/shard-0-of-3",
            "other/shard-1-of-3",
            "parts/shard-2-of-3",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        support::stderr(&o).contains("is of study"),
        "{}",
        support::stderr(&o)
    );
    // Not a sweep's folder.
    let o = sim(&d, &["merge", "nowhere"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(support::stderr(&o).contains("journal.jsonl"));
}

#[test]
fn slurm_array_variables_give_the_shard() {
    let d = work_dir("slurm");
    write_study(&d, &study_text(4, 0.1, "\"pd\""));
    for k in ["0", "1"] {
        ok(&sim_env(
            &d,
            &["sweep", "study.toml", "--out", "parts", "-q"],
            &[("SLURM_ARRAY_TASK_ID", k), ("SLURM_ARRAY_TASK_COUNT", "2")],
        ));
    }
    assert!(d.join("parts/shard-0-of-2/shard.json").is_file());
    assert!(d.join("parts/shard-1-of-2/shard.json").is_file());
    ok(&sim(&d, &["merge", "parts", "--out", "merged", "-q"]));
    ok(&sim(&d, &["sweep", "study.toml", "--out", "whole", "-q"]));
    assert_same(&d.join("whole"), &d.join("merged"));
    // Bad values name their source.
    let o = sim_env(
        &d,
        &["sweep", "study.toml"],
        &[
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(support::stderr(&o).contains("SLURM_ARRAY_TASK_ID"));
    let o = sim_env(
        &d,
        &["sweep", "study.toml"],
        &[("JOB_COMPLETION_INDEX", "0")],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(support::stderr(&o).contains("--shards"));
    let o = sim(&d, &["sweep", "study.toml", "--shard", "2/x"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        support::stderr(&o).contains("`x` from --shard"),
        "{}",
        support::stderr(&o)
    );
}

/// Every line of a journal is complete JSON; the number of rows.
fn journal_rows(dir: &Path) -> usize {
    let text = fs::read_to_string(dir.join("journal.jsonl")).unwrap();
    assert!(text.ends_with('\n'));
    let mut lines = text.lines();
    let head: serde_json::Value = serde_json::from_str(lines.next().unwrap()).unwrap();
    assert!(head["study_hash"].is_string());
    lines
        .map(|l| {
            let row: serde_json::Value = serde_json::from_str(l).unwrap();
            assert_ne!(row["status"], "interrupted");
        })
        .count()
}

#[test]
fn sigint_keeps_the_finished_rows_and_resume_completes_them() {
    let d = work_dir("sigint");
    write_study(&d, &study_text(8, 10.0, "\"nn\""));
    let out = d.join("out");
    let child = Command::new(env!("CARGO_BIN_EXE_sim"))
        .args(["sweep", "study.toml", "--jobs", "2", "--out"])
        .arg(&out)
        .current_dir(&d)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start sim");
    // Wait for the first finished row.
    let started = Instant::now();
    loop {
        let lines = fs::read_to_string(out.join("journal.jsonl")).map_or(0, |t| t.lines().count());
        if lines >= 2 {
            break;
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no row finished"
        );
        sleep(Duration::from_millis(10));
    }
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("run kill");
    assert!(sent.success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("--resume"), "{err}");
    let done = journal_rows(&out);
    assert!((1..8).contains(&done), "{done} rows");
    let s = summary(&out);
    assert_eq!(s["status"], "partial");
    assert_eq!(s["rows_done"].as_u64(), Some(done as u64));
    assert!(support::hidden_files(&out).is_empty());

    // A torn last line (a crash mid-write) is ignored.
    let mut text = fs::read_to_string(out.join("journal.jsonl")).unwrap();
    text.push_str("{\"case\":7,\"contro");
    fs::write(out.join("journal.jsonl"), text).unwrap();
    let o = sim(
        &d,
        &["sweep", "study.toml", "--out", "out", "--resume", "-q"],
    );
    ok(&o);
    assert_eq!(journal_rows(&out), 8);
    ok(&sim(&d, &["sweep", "study.toml", "--out", "ref", "-q"]));
    assert_same(&out, &d.join("ref"));
    // Resuming a finished study runs nothing and changes nothing.
    ok(&sim(
        &d,
        &["sweep", "study.toml", "--out", "out", "--resume", "-q"],
    ));
    assert_same(&out, &d.join("ref"));

    // The journal of another study is refused.
    write_study(&d, &study_text(8, 10.0, "\"pd\""));
    let o = sim(&d, &["sweep", "study.toml", "--out", "out", "--resume"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        support::stderr(&o).contains("another study"),
        "{}",
        support::stderr(&o)
    );
}

#[test]
fn invalid_cases_are_failure_rows() {
    let d = work_dir("invalid");
    let text = "name = \"bad-ts\"\nbase = \"paper\"\ncases = 6\nseed = 3\n\
[set]\n\"sim.duration\" = 0.1\n\
[[vary]]\npath = \"sim.ts\"\ndist = \"choice\"\nvalues = [1e-4, -1.0]\n";
    write_study(&d, text);
    ok(&sim(&d, &["sweep", "study.toml", "--out", "out", "-q"]));
    let csv = fs::read_to_string(d.join("out/cases.csv")).unwrap();
    let invalid: Vec<&str> = csv.lines().filter(|l| l.contains(",invalid,")).collect();
    assert!(!invalid.is_empty(), "{csv}");
    for l in &invalid {
        assert!(l.contains("sim.ts"), "{l}");
        assert!(l.ends_with(",,,,"), "metric cells are empty: {l}");
        assert!(!l.contains("NaN"));
    }
    let s = summary(&d.join("out"));
    assert_eq!(s["controllers"][0]["controller"], "nn");
    assert_eq!(
        s["controllers"][0]["invalid"].as_u64(),
        Some(invalid.len() as u64)
    );
}

#[test]
fn bad_studies_exit_2_naming_the_field() {
    let d = work_dir("bad");
    let cases = [
        (
            "[[vary]]\npath = \"plant.nope\"\ndist = \"uniform\"\nlo = 0.0\nhi = 1.0\n",
            "plant.nope",
        ),
        (
            "[[vary]]\npath = \"sim.ts\"\ndist = \"uniform\"\nlo = 1.0\nhi = 0.5\n",
            "vary[0].hi",
        ),
        ("controllers = [\"nn\", \"mpc\"]\n", "controllers[1]"),
    ];
    for (rest, needle) in cases {
        write_study(
            &d,
            &format!("name = \"b\"\nbase = \"paper\"\ncases = 2\nseed = 1\n{rest}"),
        );
        let o = sim(&d, &["sweep", "study.toml"]);
        assert_eq!(o.status.code(), Some(2), "{rest}");
        assert!(
            support::stderr(&o).contains(needle),
            "{}",
            support::stderr(&o)
        );
        assert!(
            !d.join("out").exists(),
            "nothing is written for a bad study"
        );
    }
    let o = sim(&d, &["sweep", "no-such-file.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(support::stderr(&o).contains("no-such-file.toml"));
    write_study(&d, "name = \"b\"\nbase = \"paper\"\ncases = 2\nseed = 1\n");
    let o = sim(&d, &["sweep", "study.toml", "--cases", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(support::stderr(&o).contains("--cases"));
}
