//! `cargo xtask <command>`: project automation as a plain workspace binary
//! (no build scripts, no extra tools), one module per subcommand.
//!
//! Commands:
//! - `ci`: what CI runs, the one definition (fmt check, clippy with warnings
//!   as errors, the test suite with the lock file and a fixed property-test
//!   seed, the examples, `verify --quick`, `asm`, `report --check`, the
//!   Python package and its tests, `slurm`); `.ci/run` installs what a fresh machine lacks
//!   and calls it.
//! - `asm`: the release build's wide-register compilations of the fused
//!   kernel use no 512-bit register (`objdump`).
//! - `bench`: every crate's criterion benches, then one table of the paper
//!   run's costs (`target/bench/report.md`, `.json`), optionally saved as or
//!   compared with a named baseline.
//! - `verify`: the verification suite (crate `verify`): the properties the
//!   controller's argument rests on, by proptest, with a report in
//!   `target/verify/`.
//! - `report`: regenerate the reproduction report (`docs/reproduction.md`,
//!   its HTML and figures) by `sim report`; `--check` compares a fresh one
//!   with the committed one, byte for byte.
//! - `slurm`: the Monte Carlo sweep on a one-node Slurm cluster started on
//!   this machine (Slurm and munge installed from Debian's packages if
//!   missing), its merged outputs checked against one process's.

mod asm;
mod bench;
mod ci;
mod report;
mod slurm;
mod verify;

use std::process::ExitCode;

const USAGE: &str = "usage: cargo xtask <command>

commands:
  ci      what CI runs: fmt --check, clippy -D warnings, cargo test, the examples,
          verify --quick, asm, report --check, the Python package's tests, slurm
  asm     the fused kernel's wide compilations emit no 512-bit instruction
  bench   the criterion benches and one table of the paper run's costs
          [--quick] [--save NAME | --against NAME]
  verify  the verification suite: boundedness and the laws behind it, by proptest
          [--quick] [--cases N] [--seed S] [--only NAME] [--list]
  report  regenerate docs/reproduction.md, its HTML and figures (sim report)
          [--check: compare a fresh report with the committed one]
  slurm   the sweep as array jobs on a one-node Slurm cluster of this machine,
          merged and compared with one process [--keep-running] [--cases N];
          --stop stops a cluster left running
  help    this text";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("ci") => ci::run(),
        Some("asm") => asm::run(),
        Some("bench") => bench::run(&args[1..]),
        Some("verify") => verify::run(&args[1..]),
        Some("report") => report::run(&args[1..]),
        Some("slurm") => slurm::run(&args[1..]),
        Some("help") | Some("--help") | Some("-h") => {
            println!("{USAGE}");
            ExitCode::SUCCESS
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
