//! Law: a study file is refused with a typed error naming the field (and
//! the path or value) whenever a field, a distribution or a dotted path
//! does not fit, before any case runs; a case's seed, drawn values,
//! noise seed and row depend on the master seed and the case index alone
//! (not on which other cases ran, nor in what order); shards of N
//! partition the cases and come from the flag, Slurm's or an Indexed Job's
//! variables, each refusal naming the value and its source; and the
//! example study `paper-sweep.toml` parses and its first cases run.

use std::path::Path;

use sim::headline::CaseStatus;
use sim::sweep::{CaseRow, Dist, Shard, Study, SweepError, case_seed, summarize};

fn scenarios_dir() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios"))
}

fn study(text: &str) -> Result<Study, SweepError> {
    Study::from_toml_str(text, scenarios_dir(), "test.toml")
}

const HEAD: &str = "name = \"t\"\nbase = \"paper\"\ncases = 4\nseed = 7\n";

fn with_head(rest: &str) -> Result<Study, SweepError> {
    study(&format!("{HEAD}{rest}"))
}

/// A short study: 0.2 s runs.
const SHORT: &str = "[set]\n\"sim.duration\" = 0.2\n\"sim.window\" = 0.1\n";

#[test]
fn the_example_parses_and_its_first_cases_run() {
    let path = scenarios_dir().join("paper-sweep.toml");
    let s = Study::from_file(&path).unwrap();
    assert_eq!(s.name(), "paper-sweep");
    assert_eq!(s.cases(), 64);
    let labels: Vec<&str> = s.controllers().iter().map(|c| c.label.as_str()).collect();
    assert_eq!(labels, ["nn", "pd-smc", "pd", "pd-g", "ct"]);
    assert!(s.vary().iter().any(|v| v.path == "plant.mass_scale"));
    // The same file with short runs (the [set] override changed): its
    // first two cases under every controller.
    let text = std::fs::read_to_string(&path).unwrap();
    let short = text
        .replace("\"sim.duration\" = 20.0", "\"sim.duration\" = 0.2")
        .replace("\"sim.window\" = 10.0", "\"sim.window\" = 0.1");
    assert_ne!(short, text);
    let s = Study::from_toml_str(&short, scenarios_dir(), "paper-sweep.toml")
        .unwrap()
        .with_cases(2)
        .unwrap();
    for case in 0..2 {
        for c in 0..labels.len() {
            let row = s.run_case(case, c, None);
            assert_eq!(row.status, CaseStatus::Completed, "{row:?}");
            assert_eq!(row.values.len(), s.vary().len());
            assert!(row.metric("rms_last").is_some_and(f64::is_finite));
        }
    }
    // The case has noise, seeded from its case seed.
    let draw = s.draw(1);
    let sc = s.case_scenario(&draw, &s.controllers()[0]).unwrap();
    assert_eq!(sc.noise.as_ref().map(|n| n.seed), Some(draw.noise_seed));
    assert!(sc.plant.mass_scale.is_some());
}

#[test]
fn refusals_name_the_field() {
    let cases: &[(&str, &str)] = &[
        ("name = \"t\"\nbase = \"paper\"\ncases = 4\n", "seed"),
        ("name = \"t\"\ncases = 4\nseed = 1\n", "base"),
        (
            "name = \"t\"\nbase = \"paper\"\ncases = 0\nseed = 1\n",
            "cases",
        ),
        (
            "name = \"t\"\nbase = \"paper\"\ncases = 4\nseed = -1\n",
            "seed",
        ),
        (
            "name = \"t\"\nbase = \"paper\"\ncases = 4\nseed = 1\ncolour = 1\n",
            "colour",
        ),
        (
            "name = \"a/b\"\nbase = \"paper\"\ncases = 4\nseed = 1\n",
            "name",
        ),
    ];
    for (text, field) in cases {
        let e = study(text).unwrap_err();
        assert!(e.to_string().contains(field), "{text}: {e}");
    }
    let vary = |body: &str| with_head(&format!("[[vary]]\npath = \"sim.window\"\n{body}"));
    let e = vary("dist = \"uniform\"\nlo = 2.0\nhi = 1.0\n").unwrap_err();
    assert!(
        matches!(&e, SweepError::InvalidValue { field, .. } if field == "vary[0].hi"),
        "{e}"
    );
    let e = vary("dist = \"log-uniform\"\nlo = 0.0\nhi = 1.0\n").unwrap_err();
    assert!(matches!(&e, SweepError::InvalidValue { field, .. } if field == "vary[0].lo"));
    let e = vary("dist = \"uniform\"\nlo = 0.0\n").unwrap_err();
    assert!(matches!(&e, SweepError::MissingField { field } if field == "vary[0].hi"));
    let e = vary("dist = \"uniform\"\nlo = 0.0\nhi = 1.0\nsd = 1.0\n").unwrap_err();
    assert!(matches!(&e, SweepError::UnknownField { field, .. } if field == "vary[0].sd"));
    let e = vary("dist = \"triangular\"\n").unwrap_err();
    assert!(matches!(&e, SweepError::InvalidValue { field, value, .. }
        if field == "vary[0].dist" && value.contains("triangular")));
    let e = vary("dist = \"normal\"\nmean = 0.0\nsd = 1.0\nlo = 6.0\n").unwrap_err();
    assert!(matches!(&e, SweepError::InvalidValue { field, .. } if field == "vary[0].lo"));
    let e = vary("dist = \"normal\"\nmean = 0.0\nsd = 0.0\n").unwrap_err();
    assert!(matches!(&e, SweepError::InvalidValue { field, .. } if field == "vary[0].sd"));
    let e = vary("dist = \"choice\"\nvalues = []\n").unwrap_err();
    assert!(matches!(&e, SweepError::InvalidValue { field, .. } if field == "vary[0].values"));
    let e = vary("dist = \"uniform\"\nlo = \"a\"\nhi = 1.0\n").unwrap_err();
    assert!(matches!(&e, SweepError::WrongType { field, .. } if field == "vary[0].lo"));

    // Paths: an unknown key, an index out of range, a value of the wrong
    // type among a choice's values, a bad fixed override.
    let e = with_head("[[vary]]\npath = \"sim.duration\"\ndist = \"uniform\"\nlo = 1.0\nhi = 2.0\n[[vary]]\npath = \"plant.foo\"\ndist = \"uniform\"\nlo = 0.0\nhi = 1.0\n").unwrap_err();
    assert!(
        matches!(&e, SweepError::BadPath { field, path, .. } if field == "vary[1].path" && path == "plant.foo"),
        "{e}"
    );
    assert!(e.to_string().contains("foo"), "{e}");
    let e = with_head("[[vary]]\npath = \"q0[7]\"\ndist = \"uniform\"\nlo = 0.0\nhi = 1.0\n")
        .unwrap_err();
    assert!(
        matches!(&e, SweepError::BadPath { path, .. } if path == "q0[7]"),
        "{e}"
    );
    let e = with_head(
        "[[vary]]\npath = \"sim.integrator\"\ndist = \"choice\"\nvalues = [\"rk4\", \"leapfrog\"]\n",
    )
    .unwrap_err();
    assert!(
        matches!(&e, SweepError::BadPath { field, .. } if field == "vary[0].values[1]"),
        "{e}"
    );
    let e = with_head("[set]\n\"sim.bogus\" = 1\n").unwrap_err();
    assert!(
        matches!(&e, SweepError::BadPath { field, .. } if field == "set.\"sim.bogus\""),
        "{e}"
    );
    let e = with_head("[set]\n\"sim.ts\" = 1e-4\n[[vary]]\npath = \"sim.ts\"\ndist = \"uniform\"\nlo = 1e-4\nhi = 2e-4\n").unwrap_err();
    assert!(
        matches!(&e, SweepError::DuplicatePath { field, path, .. } if field == "vary[0].path" && path == "sim.ts"),
        "{e}"
    );

    // Controllers: unknown, twice, empty.
    let e = with_head("controllers = [\"nn\", \"lqr\"]\n").unwrap_err();
    assert!(
        matches!(&e, SweepError::BadController { field, name, .. } if field == "controllers[1]" && name == "lqr"),
        "{e}"
    );
    let e = with_head("controllers = [\"pd\", \"pd\"]\n").unwrap_err();
    assert!(matches!(&e, SweepError::BadController { field, .. } if field == "controllers[1]"));
    assert!(with_head("controllers = []\n").is_err());
    // An unknown base scenario.
    let e = study("name = \"t\"\nbase = \"no-such-scenario\"\ncases = 1\nseed = 1\n").unwrap_err();
    assert!(
        matches!(&e, SweepError::Base { base, .. } if base == "no-such-scenario"),
        "{e}"
    );
    // Not TOML.
    assert!(matches!(study("name = "), Err(SweepError::Parse { .. })));
    // --cases 0.
    let e = with_head("").unwrap().with_cases(0).unwrap_err();
    assert!(e.to_string().contains("--cases"), "{e}");
}

#[test]
fn a_case_depends_on_its_index_alone() {
    let text = format!(
        "{HEAD}controllers = [\"pd\", \"nn\"]\n{SHORT}\
         [[vary]]\npath = \"plant.mass_scale\"\ndist = \"normal\"\nmean = 1.0\nsd = 0.1\nlo = 0.8\nhi = 1.2\n\
         [[vary]]\npath = \"noise.q_std\"\ndist = \"log-uniform\"\nlo = 1e-6\nhi = 1e-4\n\
         [[vary]]\npath = \"sim.integrator\"\ndist = \"choice\"\nvalues = [\"rk4\", \"euler\"]\n"
    );
    let s = study(&text).unwrap();
    // The draws: from the case seed alone; --cases keeps the sequence.
    let more = study(&text).unwrap().with_cases(100).unwrap();
    for i in 0..4 {
        assert_eq!(s.draw(i), more.draw(i));
        assert_eq!(s.draw(i).seed, case_seed(7, i));
    }
    assert_ne!(s.draw(0).values, s.draw(1).values);
    assert_ne!(s.draw(0).noise_seed, s.draw(1).noise_seed);
    // Rows: the same whatever ran before, in any order.
    let forward: Vec<CaseRow> = (0..4).map(|i| s.run_case(i, 1, None)).collect();
    let backward: Vec<CaseRow> = (0..4).rev().map(|i| s.run_case(i, 1, None)).collect();
    for (a, b) in forward.iter().zip(backward.iter().rev()) {
        assert_eq!(a, b);
        assert_eq!(a.status, CaseStatus::Completed, "{a:?}");
    }
    // The paired comparison: both controllers see the same values.
    assert_eq!(s.run_case(2, 0, None).values, forward[2].values);
    // A study that fixes noise.seed keeps it.
    let fixed = study(&format!(
        "{text}[[vary]]\npath = \"noise.seed\"\ndist = \"choice\"\nvalues = [5]\n"
    ))
    .unwrap();
    assert!(!fixed.seeds_noise());
    let sc = fixed
        .case_scenario(&fixed.draw(3), &fixed.controllers()[0])
        .unwrap();
    assert_eq!(sc.noise.map(|n| n.seed), Some(5));
    // The hash: the same study text gives the same; another case count,
    // seed or distribution another.
    assert_eq!(s.hash(), study(&text).unwrap().hash());
    assert_ne!(s.hash(), more.hash());
    assert_ne!(
        s.hash(),
        study(&text.replace("seed = 7", "seed = 8")).unwrap().hash()
    );
    assert_ne!(
        s.hash(),
        study(&text.replace("sd = 0.1", "sd = 0.11"))
            .unwrap()
            .hash()
    );
}

#[test]
fn invalid_draws_are_rows_not_errors() {
    let s = with_head(&format!(
        "{SHORT}[[vary]]\npath = \"sim.ts\"\ndist = \"choice\"\nvalues = [1e-4, -1.0]\n"
    ))
    .unwrap();
    let rows: Vec<CaseRow> = (0..4).map(|i| s.run_case(i, 0, None)).collect();
    let invalid: Vec<&CaseRow> = rows
        .iter()
        .filter(|r| r.status == CaseStatus::Invalid)
        .collect();
    assert!(!invalid.is_empty() && invalid.len() < 4, "{rows:?}");
    for r in &invalid {
        assert!(r.reason.as_deref().unwrap().contains("sim.ts"), "{r:?}");
        assert!(r.metrics.is_empty());
    }
    let summary = summarize(&["nn".into()], &rows);
    assert_eq!(summary[0].counts.invalid, invalid.len() as u64);
    let rms = summary[0]
        .metrics
        .iter()
        .find(|(n, _)| n == "rms")
        .unwrap()
        .1;
    assert_eq!(rms.n, (4 - invalid.len()) as u64);
}

#[test]
fn shards_come_from_flags_and_the_environment() {
    let env = |vars: &'static [(&'static str, &'static str)]| {
        move |k: &str| {
            vars.iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| v.to_string())
        }
    };
    let none = env(&[]);
    assert_eq!(Shard::resolve(None, None, none).unwrap(), None);
    assert_eq!(
        Shard::resolve(Some("2/3"), None, none).unwrap(),
        Some(Shard { k: 2, n: 3 })
    );
    let slurm = env(&[
        ("SLURM_ARRAY_TASK_ID", "1"),
        ("SLURM_ARRAY_TASK_COUNT", "4"),
    ]);
    assert_eq!(
        Shard::resolve(None, None, slurm).unwrap(),
        Some(Shard { k: 1, n: 4 })
    );
    // The flag wins over the environment.
    assert_eq!(
        Shard::resolve(Some("0/2"), None, slurm).unwrap(),
        Some(Shard { k: 0, n: 2 })
    );
    // Ids from 1, in steps of 2: 1, 3, 5 are shards 0, 1, 2 of 3.
    let stepped = env(&[
        ("SLURM_ARRAY_TASK_ID", "5"),
        ("SLURM_ARRAY_TASK_COUNT", "3"),
        ("SLURM_ARRAY_TASK_MIN", "1"),
        ("SLURM_ARRAY_TASK_STEP", "2"),
    ]);
    assert_eq!(
        Shard::resolve(None, None, stepped).unwrap(),
        Some(Shard { k: 2, n: 3 })
    );
    let k8s = env(&[("JOB_COMPLETION_INDEX", "3")]);
    assert_eq!(
        Shard::resolve(None, Some(5), k8s).unwrap(),
        Some(Shard { k: 3, n: 5 })
    );
    // Refusals name the value and where it came from.
    let refused = |flag: Option<&str>,
                   shards: Option<u64>,
                   e: &dyn Fn(&str) -> Option<String>,
                   words: &[&str]| {
        let msg = Shard::resolve(flag, shards, e).unwrap_err().to_string();
        for w in words {
            assert!(msg.contains(w), "{msg} should name {w}");
        }
    };
    refused(None, None, &k8s, &["JOB_COMPLETION_INDEX", "--shards"]);
    refused(
        None,
        None,
        &env(&[("SLURM_ARRAY_TASK_ID", "2")]),
        &["SLURM_ARRAY_TASK_COUNT"],
    );
    refused(
        None,
        None,
        &env(&[
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]),
        &["4", "SLURM_ARRAY_TASK_ID"],
    );
    refused(
        None,
        None,
        &env(&[
            ("SLURM_ARRAY_TASK_ID", "one"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]),
        &["one", "SLURM_ARRAY_TASK_ID"],
    );
    refused(Some("3/3"), None, &none, &["3", "--shard"]);
    refused(Some("1/0"), None, &none, &["0", "--shard"]);
    refused(Some("1-3"), None, &none, &["1-3", "--shard"]);
    refused(None, Some(4), &none, &["--shards"]);
    refused(Some("1/3"), Some(4), &none, &["--shards", "4"]);
}

#[test]
fn distributions_are_what_the_file_says() {
    let s = with_head(
        "[[vary]]\npath = \"sim.window\"\ndist = \"normal\"\nmean = 5.0\nsd = 1\nhi = 6.0\n",
    )
    .unwrap();
    assert_eq!(
        s.vary()[0].dist,
        Dist::Normal {
            mean: 5.0,
            sd: 1.0,
            lo: None,
            hi: Some(6.0)
        }
    );
    assert_eq!(
        s.vary()[0].dist.describe(),
        "normal(mean = 5, sd = 1, hi = 6)"
    );
    // Nested [set] tables are dotted paths.
    let s = with_head("[set.sim]\nduration = 1.0\n").unwrap();
    assert_eq!(s.sets(), [("sim.duration".to_string(), "1.0".to_string())]);
}
