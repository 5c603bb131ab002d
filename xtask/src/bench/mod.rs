//! `cargo xtask bench [--quick] [--save NAME | --against NAME]`: run every
//! crate's criterion benches and report the few numbers that say how fast the
//! paper run is, in one table.
//!
//! The benches print dozens of criterion ids; the question "is this revision
//! faster" needs about ten of them: both networks' bases, the controller
//! step, the RK4 plant step, one sample, the 60 s loop on one and on two
//! threads, a sweep's executor on one and on two threads, `sim run paper`
//! end to end, and the real-time factors that follow. [`ROWS`] maps each to the criterion id that measures it. The
//! table is printed and written to `target/bench/report.md` and
//! `target/bench/report.json`.
//!
//! The options are criterion's own, passed to every bench binary:
//! `--quick` is criterion's quick mode (two measurements per bench, a look
//! rather than a result), `--save NAME` is `--save-baseline NAME`, and
//! `--against NAME` is `--baseline-lenient NAME`, which adds a change
//! column. Lenient, not `--baseline`: a bench the baseline's revision lacks
//! is then run without a comparison instead of aborting its bench binary.
//! Every run without `--against` saves into criterion's default baseline,
//! `base`; a name of one's own survives later runs.
//!
//! Each row reads `target/criterion/<id>/new/estimates.json` (the median, in
//! ns), and with `--against` also `<id>/<NAME>/estimates.json` and
//! `<id>/change/estimates.json` (criterion's confidence interval of the
//! change). A file older than this run is a bench that did not run now: its
//! row is reported as missing, never filled in from an earlier run. The
//! median is not the middle figure criterion prints, which is the slope of
//! time against iterations when criterion samples linearly.

mod read;
mod render;
mod rows;

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::{Instant, SystemTime};

use serde_json::Value;

use read::{Reading, read_row};
use render::{render_json, render_markdown};
use rows::{ROWS, Row};

/// The command line.
#[derive(Debug, Default, PartialEq)]
struct Options {
    quick: bool,
    save: Option<String>,
    against: Option<String>,
}

const USAGE: &str = "usage: cargo xtask bench [--quick] [--save NAME | --against NAME]";

/// Parse `args` (after `bench`).
fn parse_args(args: &[String]) -> Result<Options, String> {
    let mut opts = Options::default();
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        let (flag, inline) = match arg.split_once('=') {
            Some((f, v)) => (f, Some(v.to_owned())),
            None => (arg.as_str(), None),
        };
        let slot = match flag {
            "--quick" if inline.is_none() => {
                opts.quick = true;
                continue;
            }
            "--save" => &mut opts.save,
            "--against" => &mut opts.against,
            _ => return Err(format!("unknown argument `{arg}`")),
        };
        let name = match inline.or_else(|| it.next().cloned()) {
            Some(name) => name,
            None => return Err(format!("`{flag}` needs a baseline name")),
        };
        check_baseline_name(&name)?;
        *slot = Some(name);
    }
    if opts.save.is_some() && opts.against.is_some() {
        return Err("`--save` and `--against` exclude each other (criterion)".to_owned());
    }
    Ok(opts)
}

/// A baseline is a folder next to criterion's own `new` and `change`.
fn check_baseline_name(name: &str) -> Result<(), String> {
    let plain = name
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if name.is_empty() || !plain || name.starts_with('.') {
        return Err(format!(
            "baseline name `{name}`: use letters, digits, `-`, `_`, `.`"
        ));
    }
    if matches!(name, "new" | "change" | "report") {
        return Err(format!(
            "baseline name `{name}` is one of criterion's folders"
        ));
    }
    Ok(())
}

/// The arguments every bench binary gets after `--`.
fn criterion_args(opts: &Options) -> Vec<String> {
    let mut args = Vec::new();
    if opts.quick {
        args.push("--quick".to_owned());
    }
    if let Some(name) = &opts.save {
        args.extend(["--save-baseline".to_owned(), name.clone()]);
    }
    if let Some(name) = &opts.against {
        args.extend(["--baseline-lenient".to_owned(), name.clone()]);
    }
    args
}

/// The bench targets of the workspace's packages (`cargo metadata`).
fn bench_targets(cargo: &str) -> Result<Vec<String>, String> {
    let out = Command::new(cargo)
        .args(["metadata", "--no-deps", "--format-version", "1", "--locked"])
        .output()
        .map_err(|e| format!("could not run cargo metadata: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "cargo metadata failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let meta: Value =
        serde_json::from_slice(&out.stdout).map_err(|e| format!("cargo metadata: {e}"))?;
    Ok(bench_names(&meta))
}

/// The names of the targets of kind `bench` in `cargo metadata` output.
fn bench_names(meta: &Value) -> Vec<String> {
    let mut names = Vec::new();
    for package in meta["packages"].as_array().into_iter().flatten() {
        for target in package["targets"].as_array().into_iter().flatten() {
            let is_bench = target["kind"]
                .as_array()
                .is_some_and(|k| k.iter().any(|k| k == "bench"));
            if let (true, Some(name)) = (is_bench, target["name"].as_str()) {
                names.push(name.to_owned());
            }
        }
    }
    names
}

/// Where criterion writes: `CRITERION_HOME`, or `<target>/criterion`.
fn criterion_dir(target: &Path) -> PathBuf {
    std::env::var_os("CRITERION_HOME")
        .map(PathBuf::from)
        .unwrap_or_else(|| target.join("criterion"))
}

/// Run the benches, read, print, write.
pub fn run(args: &[String]) -> ExitCode {
    let opts = match parse_args(args) {
        Ok(o) => o,
        Err(msg) => {
            eprintln!("cargo xtask bench: {msg}\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    let target = crate::asm::target_dir();
    let target = std::fs::canonicalize(&target).unwrap_or(target);
    let criterion = criterion_dir(&target);
    if let Some(name) = &opts.against {
        let any = ROWS.iter().any(|r| {
            criterion
                .join(r.dir())
                .join(name)
                .join("estimates.json")
                .exists()
        });
        if !any {
            eprintln!(
                "cargo xtask bench: no baseline `{name}` under {} (save one with --save {name})",
                criterion.display()
            );
            return ExitCode::FAILURE;
        }
    }
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let benches = match bench_targets(&cargo) {
        Ok(b) => b,
        Err(msg) => {
            eprintln!("cargo xtask bench: {msg}");
            return ExitCode::FAILURE;
        }
    };
    let mut cmd_args = vec!["bench", "--locked", "--workspace", "--no-fail-fast"]
        .into_iter()
        .map(str::to_owned)
        .collect::<Vec<_>>();
    for b in &benches {
        cmd_args.extend(["--bench".to_owned(), b.clone()]);
    }
    cmd_args.push("--".to_owned());
    cmd_args.extend(criterion_args(&opts));

    let start = Instant::now();
    let since = SystemTime::now();
    eprintln!("== cargo {}", cmd_args.join(" "));
    let status = Command::new(&cargo).args(&cmd_args).status();
    let benches_ok = matches!(status, Ok(s) if s.success());
    if !benches_ok {
        eprintln!("cargo xtask bench: the benches failed ({status:?}); reporting what ran");
    }

    let rows: Vec<(Row, Reading)> = ROWS
        .iter()
        .map(|r| (*r, read_row(&criterion, r, since, opts.against.as_deref())))
        .collect();
    let wall_s = start.elapsed().as_secs_f64();
    let markdown = render_markdown(&rows, &opts, wall_s);
    let json = render_json(&rows, &opts, benches_ok, wall_s);
    println!("\n{markdown}");

    let out = target.join("bench");
    let written = std::fs::create_dir_all(&out)
        .and_then(|()| std::fs::write(out.join("report.md"), &markdown))
        .and_then(|()| std::fs::write(out.join("report.json"), format!("{json:#}\n")));
    if let Err(err) = written {
        eprintln!(
            "cargo xtask bench: could not write {}: {err}",
            out.display()
        );
        return ExitCode::FAILURE;
    }
    eprintln!(
        "cargo xtask bench: wrote {}/report.{{md,json}}",
        out.display()
    );
    let missing = rows
        .iter()
        .filter(|(_, r)| matches!(r, Reading::Missing(_)))
        .count();
    if !benches_ok || missing > 0 {
        if missing > 0 {
            eprintln!("cargo xtask bench: {missing} row(s) missing");
        }
        return ExitCode::FAILURE;
    }
    ExitCode::SUCCESS
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn args(s: &[&str]) -> Vec<String> {
        s.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn parses_the_options_and_maps_them_to_criterion() {
        let o = parse_args(&args(&["--quick", "--save", "a"])).unwrap();
        assert_eq!(
            o,
            Options {
                quick: true,
                save: Some("a".into()),
                against: None
            }
        );
        assert_eq!(
            criterion_args(&o),
            args(&["--quick", "--save-baseline", "a"])
        );
        let o = parse_args(&args(&["--against=v1.2"])).unwrap();
        assert_eq!(criterion_args(&o), args(&["--baseline-lenient", "v1.2"]));
        assert_eq!(
            criterion_args(&parse_args(&[]).unwrap()),
            Vec::<String>::new()
        );
    }

    #[test]
    fn refuses_bad_options() {
        let both = parse_args(&args(&["--save", "a", "--against", "b"])).unwrap_err();
        assert!(both.contains("exclude each other"), "{both}");
        assert_eq!(
            parse_args(&args(&["--save"])).unwrap_err(),
            "`--save` needs a baseline name"
        );
        assert_eq!(
            parse_args(&args(&["--fast"])).unwrap_err(),
            "unknown argument `--fast`"
        );
        assert!(parse_args(&args(&["--save", "new"])).is_err());
        assert!(parse_args(&args(&["--against", "../x"])).is_err());
        assert!(parse_args(&args(&["--quick=1"])).is_err());
    }

    #[test]
    fn finds_the_bench_targets_in_cargo_metadata() {
        let meta = json!({ "packages": [
            { "targets": [
                { "name": "sim", "kind": ["lib"] },
                { "name": "sample", "kind": ["bench"] },
            ]},
            { "targets": [{ "name": "io", "kind": ["bench"] }] },
            { "targets": [{ "name": "xtask", "kind": ["bin"] }] },
        ]});
        assert_eq!(bench_names(&meta), args(&["sample", "io"]));
    }
}
