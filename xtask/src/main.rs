//! `cargo xtask <command>`: project automation as a plain workspace binary
//! (no build scripts, no extra tools), one module per subcommand.
//!
//! Commands today:
//! - `ci`: what `.ci/run` runs (fmt check, clippy with warnings as errors,
//!   the test suite, `asm`), so a developer can run CI locally in one step.
//! - `asm`: the release build's wide-register compilations of the fused
//!   kernel use no 512-bit register (`objdump`; `.ci/run` runs it too).
//!
//! `verify` (proptest boundedness properties) and `bench` (control-loop
//! timing) are planned subcommands; they are not implemented yet and the
//! tool says so instead of pretending.

mod asm;
mod ci;

use std::process::ExitCode;

const USAGE: &str = "usage: cargo xtask <command>

commands:
  ci      cargo fmt --check, clippy -D warnings, cargo test, asm (as .ci/run)
  asm     the fused kernel's wide compilations emit no 512-bit instruction
  help    this text";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("ci") => ci::run(),
        Some("asm") => asm::run(),
        Some("help") | Some("--help") | Some("-h") => {
            println!("{USAGE}");
            ExitCode::SUCCESS
        }
        Some(cmd @ ("verify" | "bench")) => {
            eprintln!("cargo xtask {cmd}: not implemented yet (planned by a later issue)");
            ExitCode::from(2)
        }
        Some(other) => {
            eprintln!("cargo xtask: unknown command `{other}`\n\n{USAGE}");
            ExitCode::from(2)
        }
        None => {
            eprintln!("{USAGE}");
            ExitCode::from(2)
        }
    }
}
