//! `sim sweep` and `sim merge`: Monte Carlo studies run in parallel, in
//! shards, resumable, and their outputs.
//!
//! [`run_study`] runs the rows of a [`Study`] (library `sim::sweep`: each
//! case under each controller) on a local rayon pool ([`run_rows`]),
//! appends each finished row to the journal ([`journal`]) and writes the
//! final files ([`outputs`]: `cases.csv`, `summary.json`, `summary.md`,
//! `ecdf.svg`, `index.html`) from the sorted rows, so the files are the
//! same bytes whatever `--jobs` and whatever order the rows finish in
//! (but `summary.json`'s `wall_time_s`). A stop (SIGINT, SIGTERM) ends the
//! running rows, which are not journaled; the outputs then describe the
//! finished rows and say `"status": "partial"`, and `--resume` completes
//! the study. Once every row is there the journal is rewritten in row
//! order, so that every file of a finished folder (but `wall_time_s`) is
//! the same bytes whatever the thread count. A shard `K/N` runs the cases `index % N == K` into
//! `<out>/shard-K-of-N` and writes `shard.json` there; [`merge`] turns the
//! shards' folders into the outputs of one unsharded run, byte for byte.
//!
//! The file format and the outputs are described in `docs/sweeps.md`.

mod exec;
pub mod figure;
pub mod journal;
mod merge;
pub mod outputs;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use sim::SimError;
use sim::sweep::{CaseRow, Shard, Study, SweepError};

pub use exec::{default_jobs, run_rows};
use journal::{Journal, Manifest};
pub use merge::merge;
use outputs::{Results, write_all};

use crate::ProgressMode;
use crate::output::atomic::{create_dir, write_atomic};

/// A shard's manifest file in its folder.
pub const SHARD_JSON: &str = "shard.json";

/// Why a sweep or a merge did not run or finish.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepCliError {
    /// The study file, `--cases` or the shard was refused.
    #[error(transparent)]
    Study(#[from] SweepError),
    /// A journal that cannot be resumed (another study, another shard,
    /// a line that does not parse).
    #[error("journal `{path}`: {reason}", path = path.display())]
    Journal {
        /// The journal's path.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A folder given to `sim merge` holds no journal (nor shard folders).
    #[error(
        "`{dir}` holds no {file} (nor shard-K-of-N folders with one): not the output folder of a sweep",
        dir = dir.display(),
        file = journal::JOURNAL
    )]
    NoJournal {
        /// The folder.
        dir: PathBuf,
    },
    /// `sim merge` was given no folder.
    #[error("nothing to merge: give the shards' folders")]
    NoInput,
    /// A folder given to `sim merge` is of another study.
    #[error("`{dir}` is of study {found}, not of {expected}", dir = dir.display())]
    MergeMismatch {
        /// The folder.
        dir: PathBuf,
        /// Its study.
        found: String,
        /// The study of the first folder.
        expected: String,
    },
    /// The folders given to `sim merge` do not hold every row exactly once.
    #[error("{}", merge_rows_message(*expected, missing, duplicated, hint))]
    MergeRows {
        /// The number of rows of the study.
        expected: u64,
        /// The rows absent, `(case, controller)`.
        missing: Vec<(u64, String)>,
        /// The rows found more than once, with the folders holding them.
        duplicated: Vec<(u64, String, Vec<PathBuf>)>,
        /// Which shards seem absent, or empty.
        hint: String,
    },
    /// A file could not be read or written.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The worker threads could not be started.
    #[error("cannot start {jobs} worker threads: {reason}")]
    Pool {
        /// The threads asked for.
        jobs: usize,
        /// The system's message.
        reason: String,
    },
}

fn merge_rows_message(
    expected: u64,
    missing: &[(u64, String)],
    duplicated: &[(u64, String, Vec<PathBuf>)],
    hint: &str,
) -> String {
    const SHOWN: usize = 20;
    let mut s = String::from("cannot merge:");
    if !missing.is_empty() {
        let list: Vec<String> = missing
            .iter()
            .take(SHOWN)
            .map(|(c, k)| format!("case {c} under {k}"))
            .collect();
        let _ = write!(
            s,
            " {} of {expected} rows are missing ({}{})",
            missing.len(),
            list.join(", "),
            if missing.len() > SHOWN { ", ..." } else { "" }
        );
        if !hint.is_empty() {
            let _ = write!(s, "; {hint}");
        }
        s.push(';');
    }
    if !duplicated.is_empty() {
        let list: Vec<String> = duplicated
            .iter()
            .take(SHOWN)
            .map(|(c, k, dirs)| {
                let dirs: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
                format!("case {c} under {k} in {}", dirs.join(" and "))
            })
            .collect();
        let _ = write!(
            s,
            " {} rows are there more than once ({}{});",
            duplicated.len(),
            list.join(", "),
            if duplicated.len() > SHOWN {
                ", ..."
            } else {
                ""
            }
        );
    }
    s.pop();
    s
}

impl SweepCliError {
    /// The exit code of `sim`: 1 for a file that cannot be read or
    /// written or threads that cannot start, 2 for the rest (an invalid
    /// study, shard or journal; folders that do not merge).
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Sim(_) | Self::Pool { .. } => 1,
            _ => 2,
        }
    }
}

/// `sim sweep`'s arguments.
#[derive(clap::Args, Debug, Clone)]
pub struct SweepArgs {
    /// The study file (TOML; see docs/sweeps.md).
    pub file: PathBuf,
    /// Run cases 0..N-1 of the study's sequence instead of the file's count.
    #[arg(long, value_name = "N")]
    pub cases: Option<u64>,
    /// Output folder [default: out/<study name>]; a shard writes into its
    /// subfolder shard-K-of-N.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Runs at once, each on one thread [default: the machine's threads].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub jobs: Option<u32>,
    /// Run only the cases with index % N == K [default: from
    /// SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT, or
    /// JOB_COMPLETION_INDEX and --shards, when set].
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// The number of shards, for a shard index from JOB_COMPLETION_INDEX
    /// (a Kubernetes Indexed Job).
    #[arg(long, value_name = "N")]
    pub shards: Option<u64>,
    /// Keep the rows of the folder's journal and run only the others (a
    /// folder without a journal starts afresh). Without it, a new journal
    /// replaces any old one.
    #[arg(long)]
    pub resume: bool,
    /// Print only where the outputs went.
    #[arg(long, short)]
    pub quiet: bool,
    /// Show a progress bar on stderr (only ever drawn on a terminal):
    /// `auto` when there is more than one run to do, `always`, or `never`.
    /// `--quiet` implies `never`.
    #[arg(long, value_name = "WHEN", default_value = "auto", value_parser = ["auto", "always", "never"])]
    pub progress: String,
}

/// `sim merge`'s arguments.
#[derive(clap::Args, Debug, Clone)]
pub struct MergeArgs {
    /// The shards' output folders (a folder holding shard-K-of-N folders
    /// stands for them).
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Output folder [default: out/<study name>].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print only where the outputs went.
    #[arg(long, short)]
    pub quiet: bool,
}

/// How to run a study.
#[derive(Debug, Clone, Default)]
pub struct SweepOptions {
    /// Output folder; `None` = `out/<study name>`. A shard's files go to
    /// its subfolder `shard-K-of-N`.
    pub out_dir: Option<PathBuf>,
    /// Runs at once; `None` = [`default_jobs`].
    pub jobs: Option<usize>,
    /// Run only this shard's cases.
    pub shard: Option<Shard>,
    /// Keep the journal's rows and run the others.
    pub resume: bool,
    /// When to show a progress bar.
    pub progress: ProgressMode,
    /// Stop once this flag is raised (SIGINT, SIGTERM).
    pub stop: Option<Arc<AtomicBool>>,
}

/// What a sweep or a merge did.
#[derive(Debug, Clone)]
pub struct SweepReport {
    /// Where the outputs went.
    pub out_dir: PathBuf,
    /// The rows and their summaries.
    pub results: Results,
    /// Rows run by this invocation.
    pub ran: usize,
    /// Rows taken from the journal (or, for a merge, from the shards).
    pub resumed: usize,
    /// Whether a stop ended the run before its last row.
    pub interrupted: bool,
    /// Wall time of this invocation (s).
    pub wall_time_s: f64,
    /// Files written.
    pub files: Vec<PathBuf>,
}

#[derive(Serialize)]
struct ShardFile<'a> {
    study_hash: &'a str,
    k: u64,
    n: u64,
    cases: u64,
    case_indices: Vec<u64>,
    study: &'a Manifest,
}

/// `[####----] 40/192 runs  2 failed  12s elapsed  ETA 45s` on stderr
/// (hidden when stderr is not a terminal).
fn progress_bar(total: u64, done: u64, failures: usize) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template(
        "[{bar:30}] {pos}/{len} runs  {msg}  {elapsed} elapsed  ETA {eta}",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar())
    .progress_chars("#>-");
    bar.set_style(style);
    bar.set_message(format!("{failures} failed"));
    bar.set_position(done);
    bar.reset_eta();
    bar.enable_steady_tick(Duration::from_millis(200));
    bar
}

/// Run `study` (or `opts.shard` of it) and write its outputs (module docs).
///
/// Errors: a journal that is not this study's ([`SweepCliError::Journal`]),
/// a file that cannot be written ([`SweepCliError::Sim`]). A row that
/// diverges or is invalid is a result, not an error; a stop is not an
/// error either (the report says [`interrupted`](SweepReport::interrupted)).
pub fn run_study(study: &Study, opts: &SweepOptions) -> Result<SweepReport, SweepCliError> {
    let started = Instant::now();
    let base = opts
        .out_dir
        .clone()
        .unwrap_or_else(|| Path::new("out").join(study.name()));
    let out_dir = match opts.shard {
        Some(s) => base.join(s.folder_name()),
        None => base,
    };
    create_dir(&out_dir)?;
    let manifest = Manifest::of(study, opts.shard);
    let mut files = Vec::new();
    if let Some(s) = opts.shard {
        let shard = ShardFile {
            study_hash: &manifest.study_hash,
            k: s.k,
            n: s.n,
            cases: study.cases(),
            case_indices: manifest.case_indices(),
            study: &manifest,
        };
        let mut text = serde_json::to_string_pretty(&shard).unwrap_or_default();
        text.push('\n');
        files.push(write_atomic(&out_dir.join(SHARD_JSON), text.as_bytes())?);
    }
    let (mut journal, done) = Journal::open(&out_dir, &manifest, opts.resume)?;
    let resumed = done.len();
    let finished: std::collections::HashSet<(u64, usize)> = done.iter().map(CaseRow::key).collect();
    let pending: Vec<(u64, usize)> = manifest
        .case_indices()
        .into_iter()
        .flat_map(|case| (0..study.controllers().len()).map(move |c| (case, c)))
        .filter(|key| !finished.contains(key))
        .collect();
    let total = (resumed + pending.len()) as u64;
    let show = match opts.progress {
        ProgressMode::Never => false,
        ProgressMode::Auto => pending.len() > 1,
        ProgressMode::Always => true,
    };
    let mut rows = done;
    let mut failures = rows
        .iter()
        .filter(|r| r.status != sim::headline::CaseStatus::Completed)
        .count();
    let bar = show.then(|| progress_bar(total, resumed as u64, failures));
    let jobs = opts.jobs.unwrap_or_else(default_jobs);
    let all_ran = run_rows(
        study,
        &pending,
        jobs,
        opts.stop.as_deref(),
        |row: CaseRow| -> Result<(), SweepCliError> {
            journal.append(&row)?;
            if row.status != sim::headline::CaseStatus::Completed {
                failures += 1;
            }
            if let Some(bar) = &bar {
                bar.set_message(format!("{failures} failed"));
                bar.inc(1);
            }
            rows.push(row);
            Ok(())
        },
    );
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    let all_ran = all_ran?;
    let ran = rows.len() - resumed;
    let results = Results::new(manifest, rows);
    let journal_path = journal.path().to_path_buf();
    drop(journal);
    if results.complete() {
        // A finished journal is rewritten in row order, so that a folder's
        // every file is the same bytes whatever order the rows ran in.
        journal::write_whole(&out_dir, &results.manifest, &results.rows)?;
    }
    let wall_time_s = started.elapsed().as_secs_f64();
    files.extend(write_all(&out_dir, &results, wall_time_s)?);
    files.push(journal_path);
    Ok(SweepReport {
        out_dir,
        results,
        ran,
        resumed,
        interrupted: !all_ran,
        wall_time_s,
        files,
    })
}

impl SweepReport {
    /// A plain-text table of the outcome (what the CLI prints).
    pub fn table(&self) -> String {
        let r = &self.results;
        let m = &r.manifest;
        let mut s = String::new();
        let shard = m
            .shard
            .map_or(String::new(), |sh| format!(", shard {}/{}", sh.k, sh.n));
        let _ = writeln!(
            s,
            "study {}: {} of {} rows{shard} ({} run now, {} from journals), {} did not complete; {:.1} s wall",
            m.name,
            r.rows.len(),
            r.expected,
            self.ran,
            self.resumed,
            r.failures(),
            self.wall_time_s
        );
        let w = m.controllers.iter().map(|c| c.len()).fold(10, usize::max);
        let _ = writeln!(
            s,
            "\n{:<w$} {:>9} {:>8} {:>7} {:>6} {:>12} {:>12} {:>12} {:>12}",
            "controller",
            "completed",
            "diverged",
            "invalid",
            "failed",
            "rms_last p50",
            "rms_last p95",
            "max_u p95",
            "chat p50"
        );
        let fmt = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.4e}"));
        for c in &r.summaries {
            let get = |n: &str| c.metrics.iter().find(|(m, _)| m == n).map(|(_, s)| *s);
            let (rl, mu, ch) = (get("rms_last"), get("max_u"), get("chat"));
            let k = &c.counts;
            let _ = writeln!(
                s,
                "{:<w$} {:>9} {:>8} {:>7} {:>6} {:>12} {:>12} {:>12} {:>12}",
                c.controller,
                k.completed,
                k.diverged,
                k.invalid,
                k.failed,
                fmt(rl.and_then(|s| s.p50)),
                fmt(rl.and_then(|s| s.p95)),
                fmt(mu.and_then(|s| s.p95)),
                fmt(ch.and_then(|s| s.p50)),
            );
        }
        s
    }

    /// The CLI's closing lines: the table and where the outputs are, or
    /// with `quiet` the output folder alone.
    pub fn print(&self, quiet: bool) {
        if quiet {
            println!("{}", self.out_dir.display());
        } else {
            print!("{}", self.table());
            println!(
                "open {} to see the distributions and statistics",
                self.out_dir.join(outputs::INDEX_HTML).display()
            );
        }
    }
}

/// `sim sweep`: load the study, find the shard (flags, then the
/// environment), run it, print the outcome.
pub fn sweep_command(
    args: &SweepArgs,
    stop: Option<Arc<AtomicBool>>,
) -> Result<SweepReport, SweepCliError> {
    let mut study = Study::from_file(&args.file)?;
    if let Some(n) = args.cases {
        study = study.with_cases(n)?;
    }
    let shard = Shard::resolve(args.shard.as_deref(), args.shards, |v| {
        std::env::var(v).ok()
    })?;
    let opts = SweepOptions {
        out_dir: args.out.clone(),
        jobs: args.jobs.map(|j| j as usize),
        shard,
        resume: args.resume,
        progress: match (args.quiet, args.progress.as_str()) {
            (true, _) | (_, "never") => ProgressMode::Never,
            (_, "always") => ProgressMode::Always,
            _ => ProgressMode::Auto,
        },
        stop,
    };
    if !args.quiet {
        let runs = study.cases() * study.controllers().len() as u64;
        let shard = shard.map_or(String::new(), |s| {
            format!(
                ", shard {}/{} ({} cases)",
                s.k,
                s.n,
                s.indices(study.cases()).count()
            )
        });
        eprintln!(
            "{}: {} cases x {} controllers ({}) = {runs} runs{shard}, on {} threads",
            study.name(),
            study.cases(),
            study.controllers().len(),
            study
                .controllers()
                .iter()
                .map(|c| c.label.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            opts.jobs.unwrap_or_else(default_jobs)
        );
    }
    let report = run_study(&study, &opts)?;
    report.print(args.quiet);
    Ok(report)
}

/// `sim merge`: merge the folders and print the outcome.
pub fn merge_command(args: &MergeArgs) -> Result<SweepReport, SweepCliError> {
    let report = merge(&args.dirs, args.out.as_deref())?;
    report.print(args.quiet);
    Ok(report)
}
