//! `cargo xtask slurm [--keep-running] [--cases N]`: the Monte Carlo sweep
//! on a real Slurm cluster of one node, this machine, checked against the
//! same study run in one process (`--stop` stops a cluster left running).
//!
//! Steps: install Slurm and munge from Debian's packages if a program is
//! missing ([`install`]); start munged, slurmctld and slurmd from a
//! `slurm.conf` written into `target/slurm/` and wait for the node to be
//! idle ([`cluster`]); build `sim` in release; submit the example study
//! (`crates/sim/scenarios/paper-sweep.toml`, cut to `--cases N`, 16 by
//! default) as an array job of 4 shards and a merge job that depends on
//! it, preempt one running task (`scontrol requeue`) and check that its
//! second run resumed its journal, and wait for both jobs ([`jobs`]); run
//! the same study in one process; check that the merged outputs are those
//! of the one process, byte for byte but for `summary.json`'s
//! `wall_time_s` ([`compare`]); stop the daemons and print one line,
//! `PASS` with the timings. Any failure exits non-zero with what failed
//! and the tails of the logs that say why.
//!
//! Design: the test is a real cluster, not a mock of Slurm's environment
//! variables, because what it guards is the path a user takes: the batch
//! script of `docs/cluster.md`, `sim sweep` finding its shard in
//! `SLURM_ARRAY_TASK_ID` / `SLURM_ARRAY_TASK_COUNT` with no `--shard`
//! argument, the `afterok` dependency, a task stopped and requeued that
//! continues with `--resume`, and shards that run two at a time on two
//! CPUs and in any order. Everything it starts is private to the state
//! folder (munged's key and socket too) and is stopped on every way out,
//! a signal included (a watchdog process); with `--keep-running` the
//! cluster stays up for experiments (`SLURM_CONF=target/slurm/slurm.conf`)
//! until `cargo xtask slurm --stop` or the next run. No systemd: the
//! daemons are plain child processes.

mod cluster;
mod compare;
mod install;
mod jobs;

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

use cluster::{Cluster, Layout, Lock, Node};
use jobs::Sweep;

/// The study the test runs, relative to the workspace root.
const STUDY: &str = "crates/sim/scenarios/paper-sweep.toml";

/// The array's tasks: more shards than CPUs, so that tasks wait for one
/// another and finish out of order.
const SHARDS: u32 = 4;

/// The cases the study is cut to without `--cases`: 48 runs of 20 s,
/// about 15 s of the whole test on two CPUs.
const DEFAULT_CASES: u32 = 16;

/// The usage line.
const USAGE: &str = "usage: cargo xtask slurm [--keep-running] [--cases N] | --stop";

/// What the command line asks for.
#[derive(Debug, Clone, PartialEq)]
struct Options {
    /// Leave the cluster running at the end.
    keep_running: bool,
    /// The cases the study is cut to.
    cases: u32,
    /// Only stop a cluster left running, and exit.
    stop: bool,
    /// Be the watchdog of the run with this process id (internal).
    watch: Option<u32>,
}

impl Options {
    /// Parse the arguments after `slurm`.
    fn parse(args: &[String]) -> Result<Self, String> {
        let mut opts = Self {
            keep_running: false,
            cases: DEFAULT_CASES,
            stop: false,
            watch: None,
        };
        let mut args = args.iter();
        while let Some(arg) = args.next() {
            match arg.as_str() {
                "--keep-running" => opts.keep_running = true,
                "--stop" => opts.stop = true,
                "--cases" => {
                    let value = args.next().ok_or("--cases needs a number")?;
                    opts.cases =
                        value.parse().ok().filter(|&n| n > 0).ok_or_else(|| {
                            format!("--cases: `{value}` is not a positive number")
                        })?;
                }
                "--watch" => {
                    let value = args.next().ok_or("--watch needs a process id")?;
                    let pid = value.parse().map_err(|_| format!("--watch: `{value}`"))?;
                    opts.watch = Some(pid);
                }
                other => return Err(format!("unknown argument `{other}`")),
            }
        }
        if opts.stop && opts.keep_running {
            return Err("--stop and --keep-running exclude each other".to_owned());
        }
        Ok(opts)
    }
}

/// A failure: what went wrong, and the files whose last lines say why.
#[derive(Debug)]
pub(crate) struct Fail {
    /// What went wrong.
    message: String,
    /// The files to show the end of, each with what it is.
    tails: Vec<(String, PathBuf)>,
}

impl Fail {
    /// A failure saying `message`.
    fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            tails: Vec::new(),
        }
    }

    /// Show the last lines of `path` (`label` says what it is) with the
    /// message, if it exists and is not empty.
    fn with_tail(mut self, label: &str, path: &Path) -> Self {
        self.tails.push((label.to_owned(), path.to_path_buf()));
        self
    }

    /// What went wrong.
    #[cfg(test)]
    fn message(&self) -> &str {
        &self.message
    }

    /// Print the message and the tails to standard error.
    fn print(&self) {
        eprintln!("cargo xtask slurm: FAIL: {}", self.message);
        for (label, path) in &self.tails {
            let text = tail(path, 25);
            if !text.trim().is_empty() {
                eprintln!("---- {label}, {} (end) ----\n{text}", path.display());
            }
        }
    }
}

/// The last `n` lines of the file at `path` (empty if it cannot be read).
fn tail(path: &Path, n: usize) -> String {
    let text = std::fs::read(path).unwrap_or_default();
    let text = String::from_utf8_lossy(&text);
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}

/// `s` quoted for the shell (single quotes, `'` written as `'\''`).
fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// Run the test with `args`; see the module doc.
pub fn run(args: &[String]) -> ExitCode {
    let opts = match Options::parse(args) {
        Ok(opts) => opts,
        Err(e) => {
            eprintln!("cargo xtask slurm: {e}\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    if let Some(pid) = opts.watch {
        if let Ok(layout) = layout() {
            cluster::watch(&layout, pid);
        }
        return ExitCode::SUCCESS;
    }
    let result = if opts.stop { stop() } else { test(&opts) };
    match result {
        Ok(line) => {
            println!("{line}");
            ExitCode::SUCCESS
        }
        Err(fail) => {
            fail.print();
            ExitCode::FAILURE
        }
    }
}

/// The workspace's root folder.
fn workspace_root() -> PathBuf {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    root.canonicalize().unwrap_or(root)
}

/// The state folder, `target/slurm/` (created, absolute).
fn layout() -> Result<Layout, Fail> {
    let dir = crate::asm::target_dir().join("slurm");
    std::fs::create_dir_all(&dir)
        .map_err(|e| Fail::new(format!("cannot create {}: {e}", dir.display())))?;
    let dir = dir
        .canonicalize()
        .map_err(|e| Fail::new(format!("cannot resolve {}: {e}", dir.display())))?;
    Ok(Layout { dir })
}

/// `--stop`: stop a cluster left running in the state folder.
fn stop() -> Result<String, Fail> {
    let layout = layout()?;
    let _lock = Lock::take(&layout)?;
    Ok(
        if cluster::stop_leftovers(&layout.dir, "the cluster left running") {
            "cargo xtask slurm: stopped".to_owned()
        } else {
            format!(
                "cargo xtask slurm: no cluster running in {}",
                layout.dir.display()
            )
        },
    )
}

/// Seconds since `start`, for messages.
fn secs(start: Instant) -> f64 {
    start.elapsed().as_secs_f64()
}

/// Build `sim` in release; its path.
fn build_sim() -> Result<PathBuf, Fail> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let args = [
        "build",
        "--release",
        "--locked",
        "-p",
        "sim-cli",
        "--bin",
        "sim",
    ];
    eprintln!("== cargo {}", args.join(" "));
    let status = Command::new(&cargo)
        .args(args)
        .current_dir(workspace_root())
        .status()
        .map_err(|e| Fail::new(format!("cannot run cargo: {e}")))?;
    if !status.success() {
        return Err(Fail::new(format!(
            "the release build of sim failed ({status})"
        )));
    }
    let sim = crate::asm::target_dir().join("release").join("sim");
    Ok(sim.canonicalize().unwrap_or(sim))
}

/// How long the array may take: generous for a study of `cases` cases on
/// two CPUs, short enough that a hang does not eat CI's budget.
fn array_timeout(cases: u32) -> Duration {
    Duration::from_secs(60 + 8 * u64::from(cases))
}

/// Run the same study in one process, outside Slurm, into `s.single()`.
fn run_single(s: &Sweep) -> Result<(), Fail> {
    let out_dir = s.single();
    let mut cmd = Command::new(&s.sim);
    cmd.arg("sweep")
        .arg(&s.study)
        .args(["--cases", &s.cases.to_string(), "--out"])
        .arg(&out_dir)
        .arg("-q")
        .stdin(Stdio::null());
    // Nothing of an allocation this command may run inside says "shard".
    for (key, _) in std::env::vars_os() {
        let key = key.to_string_lossy();
        if key.starts_with("SLURM_") || key == "JOB_COMPLETION_INDEX" {
            cmd.env_remove(&*key);
        }
    }
    eprintln!(
        "== {} sweep {} --cases {} --out {} -q",
        s.sim.display(),
        s.study.display(),
        s.cases,
        out_dir.display()
    );
    let out = cmd
        .output()
        .map_err(|e| Fail::new(format!("cannot run {}: {e}", s.sim.display())))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(Fail::new(format!(
            "the sweep in one process failed ({}):\n{}{}",
            out.status,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        )))
    }
}

/// The test; the PASS line.
fn test(opts: &Options) -> Result<String, Fail> {
    let total = Instant::now();
    if !install::is_root() {
        return Err(Fail::new(
            "the cluster's daemons run as root (SlurmUser=root, jobs as root): \
             run this as root",
        ));
    }
    let layout = layout()?;
    // Declared first, dropped last: the cluster stops before the folder is
    // released.
    let _lock = Lock::take(&layout)?;
    cluster::reset(&layout)?;
    cluster::start_watchdog(&layout)?;

    let start = Instant::now();
    let tools = install::ensure(&layout.dir.join("apt.log"))?;
    let install_s = secs(start);
    let version = install::version(&tools);

    let start = Instant::now();
    let sim = build_sim()?;
    let build_s = secs(start);
    let study = workspace_root().join(STUDY);
    if !study.is_file() {
        return Err(Fail::new(format!("no study file {}", study.display())));
    }

    let start = Instant::now();
    let node = Node::this_machine()?;
    eprintln!(
        "== starting {version} on {}: {} CPUs, {} MiB, slurmctld on port {}, slurmd on {} \
         (SLURM_CONF={})",
        node.name,
        node.cpus,
        node.memory_mib,
        node.ctld_port,
        node.slurmd_port,
        layout.conf().display()
    );
    let mut cluster = Cluster::start(layout.clone(), tools, &node)?;
    let up_s = secs(start);
    eprintln!("   node {} idle after {up_s:.1} s", node.name);

    let sweep = Sweep {
        sim,
        study,
        cases: opts.cases,
        shards: SHARDS,
        dir: layout.dir.join("sweep"),
    };
    std::fs::create_dir_all(sweep.logs())
        .map_err(|e| Fail::new(format!("cannot create {}: {e}", sweep.logs().display())))?;
    let array_path = sweep.dir.join("sweep.sbatch");
    let merge_path = sweep.dir.join("merge.sbatch");
    jobs::write_script(&array_path, &jobs::array_script(&sweep))?;
    jobs::write_script(&merge_path, &jobs::merge_script(&sweep))?;

    eprintln!(
        "== submitting {} cases of {STUDY} as {SHARDS} shards and their merge",
        opts.cases
    );
    let start = Instant::now();
    let array = jobs::submit(&mut cluster, &array_path, &[], &sweep.dir)?;
    let after = format!("--dependency=afterok:{array}");
    let merge = jobs::submit(&mut cluster, &merge_path, &[&after], &sweep.dir)?;
    let timeout = array_timeout(opts.cases);
    let preempted = jobs::preempt_one(&mut cluster, &sweep, &array, timeout)?;
    let records = jobs::wait(&mut cluster, &array, "shards", timeout)?;
    jobs::check_completed(&records, &format!("the shards (job {array})"), |r| {
        r.task
            .parse()
            .map_or_else(|_| sweep.logs(), |k| sweep.shard_log(k))
    })?;
    let array_s = secs(start);
    let resumed = match &preempted {
        Some(p) => {
            let line = jobs::check_resumed(&records, p, &sweep.shard_log(p.task))?;
            eprintln!("   task {} resumed: {line}", p.task);
            format!("task {} preempted and resumed", p.task)
        }
        None => {
            eprintln!("   every task finished before one could be preempted: resume not tested");
            "resume not tested".to_owned()
        }
    };
    let start = Instant::now();
    let records = jobs::wait(&mut cluster, &merge, "merge", Duration::from_secs(60))?;
    jobs::check_completed(&records, &format!("the merge (job {merge})"), |_| {
        sweep.merge_log()
    })?;
    let merge_s = secs(start);
    for k in 0..SHARDS {
        if !sweep.shard(k).is_dir() {
            return Err(Fail::new(format!(
                "shard {k} wrote no folder {}",
                sweep.shard(k).display()
            )));
        }
    }

    let start = Instant::now();
    run_single(&sweep)?;
    let single_s = secs(start);

    eprintln!(
        "== comparing {} with {}",
        sweep.merged().display(),
        sweep.single().display()
    );
    for line in compare::compare(&sweep.single(), &sweep.merged())? {
        eprintln!("   {line}");
    }

    if opts.keep_running {
        cluster.keep_running();
    }
    drop(cluster);
    if !opts.keep_running {
        let left = cluster::marked(&layout.dir);
        if !left.is_empty() {
            return Err(Fail::new(format!(
                "processes of the cluster still run after it stopped: {left:?}"
            )));
        }
    }
    let install = if install_s >= 1.0 {
        format!("install {install_s:.0} s, ")
    } else {
        String::new()
    };
    Ok(format!(
        "cargo xtask slurm: PASS: {} cases in {SHARDS} shards on {version} ({resumed}) merged \
         equal to one process ({install}build {build_s:.0} s, cluster up {up_s:.1} s, shards {array_s:.1} s, \
         merge {merge_s:.1} s, one process {single_s:.1} s; total {:.1} s)",
        opts.cases,
        secs(total)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `args` as owned strings.
    fn strings(args: &[&str]) -> Vec<String> {
        args.iter().map(|s| (*s).to_owned()).collect()
    }

    #[test]
    fn parses_the_options() {
        let o = Options::parse(&strings(&[])).unwrap();
        assert_eq!(
            (o.keep_running, o.cases, o.stop),
            (false, DEFAULT_CASES, false)
        );
        let o = Options::parse(&strings(&["--cases", "8", "--keep-running"])).unwrap();
        assert_eq!((o.keep_running, o.cases), (true, 8));
        assert!(Options::parse(&strings(&["--cases", "0"])).is_err());
        assert!(Options::parse(&strings(&["--cases"])).is_err());
        assert!(Options::parse(&strings(&["--stop", "--keep-running"])).is_err());
        assert!(Options::parse(&strings(&["--shards", "2"])).is_err());
        let o = Options::parse(&strings(&["--watch", "42"])).unwrap();
        assert_eq!(o.watch, Some(42));
        assert!(Options::parse(&strings(&["--watch", "me"])).is_err());
    }

    #[test]
    fn quotes_for_the_shell() {
        assert_eq!(quote("/a b/c"), "'/a b/c'");
        assert_eq!(quote("it's"), r"'it'\''s'");
    }
}
