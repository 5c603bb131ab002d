//! The `sim` command-line tool: run, list and show scenarios; evaluate a robot's model.
//!
//! A thin layer over the libraries (`sim::registry`, `sim::scenario`,
//! `sim_cli::output`). Exit codes: 0 success, 1 run failure or divergence,
//! 2 bad usage, invalid scenario or a run above the limits, 130 interrupted
//! (SIGINT or SIGTERM: the run stops at the next sample and writes its
//! outputs up to there; a second signal ends the process at once).

// Elementary functions come from `libm`, never the C library (clippy.toml).
#![deny(clippy::disallowed_methods)]

mod model;

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use clap::{Args, Parser, Subcommand};
use sim::scenario::VariantName;
use sim::{Scenario, SimError, registry};
use sim_cli::{ProgressMode, RunError, RunOptions, prepare};

/// Simulate neural-network adaptive control of robot manipulators.
///
/// Without a command, runs the paper scenario (`sim run paper`) and writes
/// its outputs to out/paper.
#[derive(Parser, Debug)]
#[command(name = "sim", version, about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a scenario and write its outputs (time series, summary, figures, index.html).
    Run(RunArgs),
    /// List the built-in scenarios.
    List,
    /// Print a scenario as resolved TOML (every default explicit); `sim run` accepts it back.
    Show(ShowArgs),
    /// Evaluate a robot's dynamics (M, h, G, inverse and forward dynamics) at the states of a CSV file.
    Model(model::ModelArgs),
    /// Run a Monte Carlo study (see docs/sweeps.md): every case under every controller, in parallel.
    ///
    /// Writes a journal as the runs finish (`--resume` continues it), then
    /// cases.csv, summary.json, summary.md, ecdf.svg and index.html. Exits 0
    /// when every run ended (a diverged or invalid case is a row), 1 for an
    /// I/O error, 2 for an invalid study or shard, 130 when interrupted (the
    /// finished runs are kept and written).
    Sweep(sim_cli::sweep::SweepArgs),
    /// Merge the output folders of a study's shards into the outputs of one run.
    Merge(sim_cli::sweep::MergeArgs),
    /// Run every (scenario, controller) pair in parallel and compare their headline metrics.
    ///
    /// Prints a Markdown table and writes compare.md, compare.csv,
    /// compare.json, compare.svg and index.html. Exits 0 when every pair ran,
    /// whatever its status (a diverged or invalid pair is a row of the
    /// table), 2 for an unknown scenario or controller, 130 when
    /// interrupted (the pairs that finished are written).
    Compare(CompareArgs),
    /// Regenerate the reproduction report (docs/reproduction.md, its HTML and figures).
    Report(ReportArgs),
}

#[derive(Args, Debug)]
struct ReportArgs {
    /// Where reproduction.md, reproduction.html and reproduction/ go.
    #[arg(long, value_name = "DIR", default_value = "docs")]
    out: PathBuf,
    /// Scratch folder for the runs' own outputs.
    #[arg(long, value_name = "DIR", default_value = "out/report")]
    work: PathBuf,
    /// Runs at once [default: every core].
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
    /// Print only the files written.
    #[arg(long, short)]
    quiet: bool,
}

fn report(args: &ReportArgs) -> Result<(), Failure> {
    use sim_cli::report::{ReportError, ReportOptions, generate};
    let opts = ReportOptions {
        out_dir: args.out.clone(),
        work_dir: args.work.clone(),
        jobs: args
            .jobs
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())),
        stop: Some(stop_on_signals()?),
    };
    match generate(&opts) {
        Ok(files) => {
            for f in files
                .iter()
                .filter(|f| !args.quiet || f.extension().is_some_and(|e| e == "md"))
            {
                println!("{}", f.display());
            }
            Ok(())
        }
        Err(ReportError::Interrupted) => Err(Failure::Interrupted(
            "report interrupted; nothing was rewritten".into(),
        )),
        Err(e) => Err(Failure::Run(e.to_string())),
    }
}

/// Edits applied to a scenario before it is validated, in this order:
/// --controller, --duration, then every --set.
#[derive(Args, Debug, Default)]
struct Edits {
    /// Replace the controller by a named one: the paper's family or a
    /// model-based baseline (see `sim list`).
    #[arg(long, value_name = "NAME", value_parser = VariantName::NAMES)]
    controller: Option<String>,
    /// Replace the run length (s); must be a whole number of samples.
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Set a value by dotted path, e.g. `sim.ts=1e-4`, `controller.nn1.k[0]=50`,
    /// `plant.friction.viscous=[0.1,0.1,0.1]` (a TOML literal, else a string). Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

#[derive(Args, Debug)]
struct RunArgs {
    /// A built-in scenario name (see `sim list`) or a scenario TOML file.
    scenario: String,
    #[command(flatten)]
    edits: Edits,
    /// Output folder [default: out/<scenario name>].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Do not draw the SVG figures (nor list them in index.html).
    #[arg(long)]
    no_figures: bool,
    /// Print only where the outputs went.
    #[arg(long, short)]
    quiet: bool,
    /// Run the portable kernels instead of AVX2 + FMA: the same bits, more
    /// slowly (for checking that a run does not depend on the CPU).
    #[arg(long)]
    portable: bool,
    /// Run the sampled loop on one thread. By default, on a machine with two
    /// threads or more, the reference and the recording of the samples run
    /// on a second thread beside the controller and the plant: the same
    /// bits, in less wall time.
    #[arg(long)]
    single_thread: bool,
    /// Show a progress bar on stderr (only ever drawn on a terminal): `auto`
    /// for runs estimated to take more than 2 s, `always`, or `never`.
    /// `--quiet` implies `never`.
    #[arg(long, value_name = "WHEN", default_value = "auto", value_parser = ["auto", "always", "never"])]
    progress: String,
    /// Run even above the limits of the estimate made before the first step
    /// (10^10 samples, 10 GB of output).
    #[arg(long)]
    allow_large: bool,
}

#[derive(Args, Debug)]
struct ShowArgs {
    /// A built-in scenario name (see `sim list`) or a scenario TOML file.
    scenario: String,
    #[command(flatten)]
    edits: Edits,
}

#[derive(Args, Debug)]
struct CompareArgs {
    /// Built-in scenario names or scenario TOML files [default: every built-in].
    scenarios: Vec<String>,
    /// Comma-separated controllers: the names `sim run --controller` takes, or
    /// `as-written` for a scenario's own explicit sub-controllers [default:
    /// every one that applies].
    #[arg(long, value_name = "A,B,...", value_delimiter = ',')]
    controllers: Option<Vec<String>>,
    /// Replace every run's length (s); must be a whole number of samples.
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = sim_cli::compare::DEFAULT_OUT)]
    out: PathBuf,
    /// Print only where the outputs went.
    #[arg(long, short)]
    quiet: bool,
    /// Pairs run at once, each on one thread [default: the machine's threads].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    jobs: Option<u32>,
}

/// A failure and its exit code.
enum Failure {
    /// Bad usage, invalid scenario or a run above the limits: exit 2.
    Invalid(String),
    /// The run failed (I/O) or diverged: exit 1.
    Run(String),
    /// The run was interrupted: exit 130.
    Interrupted(String),
}

impl From<RunError> for Failure {
    fn from(e: RunError) -> Self {
        match e {
            RunError::Sim(e) => e.into(),
            other => Failure::Invalid(other.to_string()),
        }
    }
}

impl From<sim::ScenarioError> for Failure {
    fn from(e: sim::ScenarioError) -> Self {
        Failure::Invalid(e.to_string())
    }
}

impl From<SimError> for Failure {
    fn from(e: SimError) -> Self {
        match e {
            SimError::Scenario(e) => Failure::Invalid(e.to_string()),
            other => Failure::Run(other.to_string()),
        }
    }
}

fn load(name: &str, edits: &Edits) -> Result<Scenario, Failure> {
    let mut s = registry::load(name)?;
    if let Some(c) = &edits.controller {
        s = s.with_controller(c.parse::<VariantName>()?);
    }
    if let Some(d) = edits.duration {
        s = s.with_duration(d);
    }
    Ok(s.with_sets(&edits.set)?)
}

fn run(args: &RunArgs) -> Result<(), Failure> {
    let scenario = load(&args.scenario, &args.edits)?;
    if args.portable {
        rbf_net::accel::set_vector_kernels(false);
    }
    let defaults = RunOptions::default();
    let opts = RunOptions {
        out_dir: args.out.clone(),
        figures: !args.no_figures,
        html: true,
        pipeline: if args.single_thread {
            None
        } else {
            defaults.pipeline
        },
        limits: if args.allow_large {
            None
        } else {
            defaults.limits
        },
        progress: match (args.quiet, args.progress.as_str()) {
            (true, _) | (_, "never") => ProgressMode::Never,
            (_, "always") => ProgressMode::Always,
            _ => ProgressMode::Auto,
        },
        stop: Some(stop_on_signals()?),
    };
    let prepared = prepare(&scenario, &opts)?;
    if !args.quiet {
        eprintln!("{}: {}", prepared.name(), prepared.estimate());
    }
    let report = prepared.run(&opts)?;
    if args.quiet {
        println!("{}", report.out_dir.display());
    } else {
        print!("{}", report.summary_table());
        println!(
            "open {} to see the figures and metrics",
            report.out_dir.join("index.html").display()
        );
    }
    if report.completed() {
        Ok(())
    } else if report.interrupted() {
        Err(Failure::Interrupted(format!(
            "scenario `{}` interrupted at t = {} s; its outputs up to then are in {}",
            report.name,
            report.outcome.t_end,
            report.out_dir.display()
        )))
    } else {
        Err(Failure::Run(format!(
            "scenario `{}` diverged (see {})",
            report.name,
            report.out_dir.join("summary.json").display()
        )))
    }
}

/// A flag that SIGINT and SIGTERM raise; a second signal, with the flag
/// already raised, ends the process with 130 at once.
fn stop_on_signals() -> Result<Arc<AtomicBool>, Failure> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let flag = Arc::new(AtomicBool::new(false));
    for sig in [SIGINT, SIGTERM] {
        // Registered first, so that it sees the flag before the second
        // registration raises it: it fires only from the second signal on.
        signal_hook::flag::register_conditional_shutdown(sig, 130, Arc::clone(&flag))
            .and_then(|_| signal_hook::flag::register(sig, Arc::clone(&flag)))
            .map_err(|e| Failure::Run(format!("cannot handle signal {sig}: {e}")))?;
    }
    Ok(flag)
}

fn compare(args: &CompareArgs) -> Result<(), Failure> {
    use sim_cli::compare::{self, CompareError, Controller};
    let usage = |e: CompareError| Failure::Invalid(e.to_string());
    let scenarios = compare::load_scenarios(&args.scenarios).map_err(usage)?;
    let controllers = match &args.controllers {
        Some(names) => compare::parse_controllers(names).map_err(usage)?,
        None => Controller::all(),
    };
    let pairs = compare::pairs(&scenarios, &controllers, args.duration);
    let jobs = args.jobs.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        |j| j as usize,
    );
    let stop = stop_on_signals()?;
    let started = std::time::Instant::now();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let total = pairs.len();
    let on_done = |row: &compare::Row, wall: std::time::Duration| {
        let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        if !args.quiet {
            eprintln!(
                "[{k}/{total}] {} / {}: {} ({:.2} s)",
                row.scenario,
                row.controller,
                row.headline.status.as_str(),
                wall.as_secs_f64()
            );
        }
    };
    let result = compare::run(&pairs, jobs, Some(&stop), &on_done)
        .map_err(|e| Failure::Run(e.to_string()))?;
    compare::write(&result, &args.out).map_err(|e| Failure::Run(e.to_string()))?;
    if args.quiet {
        println!("{}", args.out.display());
    } else {
        print!("{}", compare::markdown(&result));
        eprintln!(
            "{} of {total} pairs in {:.1} s wall ({jobs} jobs); open {}",
            result.rows.len(),
            started.elapsed().as_secs_f64(),
            args.out.join("index.html").display()
        );
    }
    if result.interrupted() {
        return Err(Failure::Interrupted(format!(
            "compare interrupted: {} of {total} pairs ran ({} stopped before the end); the outputs in {} hold those",
            result.rows.len(),
            result.interrupted_rows(),
            args.out.display()
        )));
    }
    Ok(())
}

impl From<sim_cli::sweep::SweepCliError> for Failure {
    fn from(e: sim_cli::sweep::SweepCliError) -> Self {
        match e.exit_code() {
            1 => Failure::Run(e.to_string()),
            _ => Failure::Invalid(e.to_string()),
        }
    }
}

fn sweep(args: &sim_cli::sweep::SweepArgs) -> Result<(), Failure> {
    let report = sim_cli::sweep::sweep_command(args, Some(stop_on_signals()?))?;
    if report.interrupted {
        return Err(Failure::Interrupted(format!(
            "sweep interrupted: {} of {} runs done; run the same command with --resume to finish",
            report.results.rows.len(),
            report.results.expected
        )));
    }
    Ok(())
}

fn list() -> Result<(), Failure> {
    let width = registry::names().iter().map(|n| n.len()).max().unwrap_or(0);
    for b in registry::BUILT_INS {
        let description = Scenario::from_toml_str(b.toml).map(|s| s.description)?;
        println!("{:<width$}  {description}", b.name);
    }
    Ok(())
}

fn show(args: &ShowArgs) -> Result<(), Failure> {
    let scenario = load(&args.scenario, &args.edits)?;
    let resolved = scenario.resolved()?;
    resolved.validate()?;
    print!("{}", resolved.to_toml_string()?);
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        None => run(&RunArgs {
            scenario: "paper".into(),
            edits: Edits::default(),
            out: None,
            no_figures: false,
            quiet: false,
            portable: false,
            single_thread: false,
            allow_large: false,
            progress: "auto".into(),
        }),
        Some(Command::Run(args)) => run(args),
        Some(Command::List) => list(),
        Some(Command::Show(args)) => show(args),
        Some(Command::Model(args)) => model::run(args),
        Some(Command::Sweep(args)) => sweep(args),
        Some(Command::Merge(args)) => sim_cli::sweep::merge_command(args)
            .map(drop)
            .map_err(Failure::from),
        Some(Command::Compare(args)) => compare(args),
        Some(Command::Report(args)) => report(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Invalid(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
        Err(Failure::Run(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(1)
        }
        Err(Failure::Interrupted(msg)) => {
            eprintln!("{msg}");
            ExitCode::from(130)
        }
    }
}
