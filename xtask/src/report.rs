//! `cargo xtask report [--check]`: regenerate the reproduction report,
//! `docs/reproduction.md`, `docs/reproduction.html` and the figures in
//! `docs/reproduction/`, by `sim report` (crate sim-cli's `report` module,
//! which runs what the report needs).
//!
//! With `--check` the report is generated into `target/report/check/`
//! instead and compared, file by file and byte for byte, with the
//! committed one: a difference, a missing or an extra file fails, naming
//! the file. The report contains no wall time and no path of the machine,
//! so a clean checkout regenerates it exactly; CI runs the check.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// The files of a report folder: the two pages and every figure.
fn report_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = vec![
        PathBuf::from("reproduction.md"),
        PathBuf::from("reproduction.html"),
    ];
    if let Ok(entries) = std::fs::read_dir(dir.join("reproduction")) {
        let mut figs: Vec<PathBuf> = entries
            .filter_map(Result::ok)
            .map(|e| Path::new("reproduction").join(e.file_name()))
            .collect();
        figs.sort();
        files.extend(figs);
    }
    files
}

/// Build `sim` and run `sim report --out OUT --work target/report/work`.
fn generate(root: &Path, out: &Path) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let status = Command::new(&cargo)
        .args(["build", "--release", "--locked", "-p", "sim-cli"])
        .current_dir(root)
        .status()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err(format!(
            "`cargo build --release -p sim-cli` failed ({status})"
        ));
    }
    let sim = root.join("target/release/sim");
    let status = Command::new(&sim)
        .arg("report")
        .arg("--out")
        .arg(out)
        .arg("--work")
        .arg(root.join("target/report/work"))
        .arg("--quiet")
        .current_dir(root)
        .status()
        .map_err(|e| format!("cannot run {}: {e}", sim.display()))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("`sim report` failed ({status})"))
    }
}

/// Compare the report in `fresh` with the one in `committed`.
fn compare(committed: &Path, fresh: &Path) -> Vec<String> {
    let mut problems = Vec::new();
    let (old, new) = (report_files(committed), report_files(fresh));
    for f in &old {
        if !new.contains(f) {
            problems.push(format!(
                "{} is committed but no longer generated",
                f.display()
            ));
        }
    }
    for f in &new {
        let (a, b) = (committed.join(f), fresh.join(f));
        match (std::fs::read(&a), std::fs::read(&b)) {
            (Err(_), _) => problems.push(format!("{} is generated but not committed", a.display())),
            (Ok(x), Ok(y)) if x != y => problems.push(format!(
                "{} differs from the generated {}",
                a.display(),
                b.display()
            )),
            (Ok(_), Err(e)) => problems.push(format!("cannot read {}: {e}", b.display())),
            _ => {}
        }
    }
    problems
}

/// `cargo xtask report [--check]`.
pub fn run(args: &[String]) -> ExitCode {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    let check = match args {
        [] => false,
        [a] if a == "--check" => true,
        _ => {
            eprintln!("usage: cargo xtask report [--check]");
            return ExitCode::from(2);
        }
    };
    let docs = root.join("docs");
    let out = if check {
        root.join("target/report/check")
    } else {
        docs.clone()
    };
    if check {
        let _ = std::fs::remove_dir_all(&out);
    }
    if let Err(e) = generate(&root, &out) {
        eprintln!("cargo xtask report: {e}");
        return ExitCode::FAILURE;
    }
    if !check {
        eprintln!(
            "cargo xtask report: wrote {}",
            docs.join("reproduction.md").display()
        );
        return ExitCode::SUCCESS;
    }
    let problems = compare(&docs, &out);
    if problems.is_empty() {
        eprintln!("cargo xtask report --check: the committed report is what `sim report` writes");
        ExitCode::SUCCESS
    } else {
        for p in &problems {
            eprintln!("cargo xtask report --check: {p}");
        }
        eprintln!("regenerate it with `cargo xtask report` and commit the result");
        ExitCode::FAILURE
    }
}
