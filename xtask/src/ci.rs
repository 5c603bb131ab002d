//! `cargo xtask ci`: the same steps as `.ci/run`, stopping at the first
//! failure: the cargo steps below, then `cargo xtask asm`.

use std::process::{Command, ExitCode};

/// The CI steps, in order: each is a cargo invocation.
const STEPS: &[&[&str]] = &[
    &["fmt", "--all", "--check"],
    &[
        "clippy",
        "--workspace",
        "--all-targets",
        "--",
        "-D",
        "warnings",
    ],
    &["test", "--workspace"],
];

/// Run every step, then the `asm` check; report the first that fails.
pub fn run() -> ExitCode {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    for step in STEPS {
        eprintln!("== cargo {}", step.join(" "));
        match Command::new(&cargo).args(*step).status() {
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
    crate::asm::run()
}
