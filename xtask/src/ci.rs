//! `cargo xtask ci`: what CI runs, the one definition (`.ci/run` installs
//! what the machine lacks and calls this): formatting, lints, the tests,
//! the examples, `verify --quick`, `asm`, `report --check` (the committed
//! reproduction report is what `sim report` writes), `python` (below), and
//! last `slurm` (the sweep on a
//! one-node Slurm cluster, which installs Slurm itself if missing). Stops
//! at the first failure.
//!
//! Property tests draw their cases from `PROPTEST_RNG_SEED`: set here to a
//! fixed seed unless the caller chose one, so that a CI run is reproducible
//! (locally, `cargo test` alone draws fresh cases every run).
//!
//! The Python package (`python/`, `nnrobot`) is built and tested here, as
//! one step: a fresh virtual environment `target/ci-venv` (from `python3`,
//! or `$PYTHON`), `pip install ./python` with the test dependencies (pip
//! builds the wheel with maturin from PyPI, in the workspace's target
//! directory), then `python -m pytest python/tests -q` with `NNROBOT_SIM`
//! pointing at the release `sim` the steps before built. The package's
//! release build reuses the release build of the steps before (sim-cli
//! asks the features PyO3 and rust-numpy ask of shared crates, so both
//! builds give them the same metadata): only the bindings' own crates
//! compile.

use std::path::{Path, PathBuf};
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
    // In the test profile, which `cargo test` has just built them in: a
    // release build of the examples would unify the dev-dependencies'
    // features into the tree and rebuild it again for the release `sim`.
    for example in EXAMPLES {
        steps.push(vec![
            "run",
            "--profile",
            "test",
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
    if python() != ExitCode::SUCCESS {
        return ExitCode::FAILURE;
    }
    eprintln!("== cargo xtask slurm");
    crate::slurm::run(&[])
}

/// The virtual environment of the Python step, under the workspace root.
const PYTHON_VENV: &str = "target/ci-venv";

/// What the Python step installs: the package and what its tests use
/// (mujoco for the MuJoCo examples' tests).
const PYTHON_PACKAGES: &[&str] = &[
    "./python",
    "pytest",
    "numpy",
    "pandas",
    "matplotlib",
    "mujoco",
];

/// Run `program args` in `root` with `envs`; false (after saying why) if it
/// could not start or failed.
fn run_in(root: &Path, program: &Path, args: &[&str], envs: &[(&str, &str)]) -> bool {
    let shown = format!("{} {}", program.display(), args.join(" "));
    eprintln!("== {shown}");
    match Command::new(program)
        .args(args)
        .envs(envs.iter().copied())
        .current_dir(root)
        .status()
    {
        Ok(status) if status.success() => true,
        Ok(status) => {
            eprintln!("cargo xtask ci: `{shown}` failed ({status})");
            false
        }
        Err(err) => {
            eprintln!("cargo xtask ci: could not run `{shown}`: {err}");
            false
        }
    }
}

/// The Python step (module docs): a fresh venv, `pip install ./python` and
/// the test dependencies, pytest.
fn python() -> ExitCode {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let root = root.canonicalize().unwrap_or(root);
    let python = PathBuf::from(std::env::var("PYTHON").unwrap_or_else(|_| "python3".to_owned()));
    let venv_python = root.join(PYTHON_VENV).join("bin").join("python");
    let sim = root.join("target").join("release").join("sim");
    let sim = sim.to_string_lossy();
    let mut install = vec![
        "-m",
        "pip",
        "install",
        "--quiet",
        "--disable-pip-version-check",
    ];
    install.extend_from_slice(PYTHON_PACKAGES);
    let ok = run_in(&root, &python, &["-m", "venv", "--clear", PYTHON_VENV], &[])
        && run_in(
            &root,
            &venv_python,
            &install,
            &[("CARGO_TERM_COLOR", "never")],
        )
        && run_in(
            &root,
            &venv_python,
            &["-m", "pytest", "python/tests", "-q"],
            &[("NNROBOT_SIM", &sim)],
        );
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
