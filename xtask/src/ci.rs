//! `cargo xtask ci`: what CI runs, the one definition (`.ci/run` installs
//! what the machine lacks and calls this): formatting, lints, the tests,
//! the examples, `verify --quick`, `asm`, `report --check` (the committed
//! reproduction report is what `sim report` writes), and last `slurm` (the sweep on a
//! one-node Slurm cluster, which installs Slurm itself if missing). Stops
//! at the first failure.
//!
//! Property tests draw their cases from `PROPTEST_RNG_SEED`: set here to a
//! fixed seed unless the caller chose one, so that a CI run is reproducible
//! (locally, `cargo test` alone draws fresh cases every run).

use std::process::{Command, ExitCode};

/// The seed of the property tests when the caller sets none.
const PROPTEST_SEED: &str = "20261212";

/// The examples CI runs to the end (each checks its own result).
const EXAMPLES: &[&str] = &["paper_run", "cart_pendulum", "custom_law"];

/// The CI steps, in order: each is a cargo invocation.
fn steps() -> Vec<Vec<&'static str>> {
    let mut steps = vec![
        vec!["fmt", "--all", "--check"],
        vec![
            "clippy",
            "--workspace",
            "--all-targets",
            "--locked",
            "--",
            "-D",
            "warnings",
        ],
        // The README's test command, with the lock file enforced.
        vec!["test", "--workspace", "--locked"],
    ];
    for example in EXAMPLES {
        steps.push(vec![
            "run",
            "--release",
            "--locked",
            "-p",
            "sim-cli",
            "--example",
            example,
        ]);
    }
    // The verification suite, short variant, after the tests.
    steps.push(vec![
        "run",
        "--release",
        "--locked",
        "-p",
        "verify",
        "--",
        "--quick",
    ]);
    steps
}

/// Run every step, then the `asm` check; report the first that fails.
pub fn run() -> ExitCode {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let seed = std::env::var("PROPTEST_RNG_SEED").unwrap_or_else(|_| PROPTEST_SEED.to_owned());
    eprintln!("== PROPTEST_RNG_SEED={seed}");
    for step in steps() {
        eprintln!("== cargo {}", step.join(" "));
        let status = Command::new(&cargo)
            .args(&step)
            .env("PROPTEST_RNG_SEED", &seed)
            .env("CARGO_TERM_COLOR", "never")
            .status();
        match status {
            Ok(status) if status.success() => {}
            Ok(status) => {
                eprintln!(
                    "cargo xtask ci: `cargo {}` failed ({status})",
                    step.join(" ")
                );
                return ExitCode::FAILURE;
            }
            Err(err) => {
                eprintln!("cargo xtask ci: could not run cargo: {err}");
                return ExitCode::FAILURE;
            }
        }
    }
    eprintln!("== cargo xtask asm");
    if crate::asm::run() != ExitCode::SUCCESS {
        return ExitCode::FAILURE;
    }
    eprintln!("== cargo xtask report --check");
    if crate::report::run(&["--check".to_owned()]) != ExitCode::SUCCESS {
        return ExitCode::FAILURE;
    }
    eprintln!("== cargo xtask slurm");
    crate::slurm::run(&[])
}
