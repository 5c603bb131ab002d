//! The sweep as Slurm jobs: the batch scripts, their submission, and
//! waiting for them to finish.
//!
//! The shards are one array job whose tasks run `sim sweep` with no
//! `--shard` argument, so that each finds its shard in
//! `SLURM_ARRAY_TASK_ID` and `SLURM_ARRAY_TASK_COUNT` as on a real cluster;
//! the merge is a second job that depends on the array (`afterok`).
//! Without an accounting database, a finished job is known only to
//! slurmctld, which keeps it for `MinJobAge` (an hour here): its state is
//! read from `scontrol show job` while the run polls.

use std::fs;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::cluster::Cluster;
use super::{Fail, quote};

/// The journal's file name in a shard's folder (`sim sweep` appends one
/// line per finished row).
const JOURNAL: &str = "journal.jsonl";

/// A job's states after which it no longer changes.
const FINAL_STATES: &[&str] = &[
    "COMPLETED",
    "FAILED",
    "CANCELLED",
    "TIMEOUT",
    "NODE_FAIL",
    "PREEMPTED",
    "BOOT_FAIL",
    "DEADLINE",
    "OUT_OF_MEMORY",
];

/// What the jobs run and where their files go.
#[derive(Debug, Clone)]
pub(super) struct Sweep {
    /// The `sim` binary.
    pub(super) sim: PathBuf,
    /// The study file.
    pub(super) study: PathBuf,
    /// The number of cases the study is cut to.
    pub(super) cases: u32,
    /// The number of shards, the array's tasks.
    pub(super) shards: u32,
    /// The folder of the scripts, the shards' and the merge's outputs and
    /// the jobs' logs.
    pub(super) dir: PathBuf,
}

impl Sweep {
    /// The folder every task writes into: `sim sweep` puts shard `K` of
    /// `N` in its subfolder `shard-K-of-N`.
    pub(super) fn shards_dir(&self) -> PathBuf {
        self.dir.join("shards")
    }
    /// The folder of shard `k`.
    pub(super) fn shard(&self, k: u32) -> PathBuf {
        self.shards_dir()
            .join(format!("shard-{k}-of-{}", self.shards))
    }
    /// The merged outputs.
    pub(super) fn merged(&self) -> PathBuf {
        self.dir.join("merged")
    }
    /// The outputs of the same study run in one process.
    pub(super) fn single(&self) -> PathBuf {
        self.dir.join("single")
    }
    /// The jobs' standard output and error.
    pub(super) fn logs(&self) -> PathBuf {
        self.dir.join("logs")
    }
    /// The log of shard `k`'s task.
    pub(super) fn shard_log(&self, k: u32) -> PathBuf {
        self.logs().join(format!("shard-{k}.out"))
    }
    /// The log of the merge job.
    pub(super) fn merge_log(&self) -> PathBuf {
        self.logs().join("merge.out")
    }
}

/// The array job's batch script: one task per shard, each running
/// `sim sweep` with no `--shard` into the shards' common folder, with
/// `--resume` so that a requeued task continues its journal.
pub(super) fn array_script(s: &Sweep) -> String {
    let logs = s.logs().display().to_string();
    format!(
        "#!/bin/sh
# The study's shards: task K of the array runs shard K of {shards}, which
# `sim sweep` reads from SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT,
# into its subfolder shard-K-of-{shards} of --out.
#SBATCH --job-name=sweep
#SBATCH --array=0-{last}
#SBATCH --cpus-per-task=1
#SBATCH --requeue
#SBATCH --output={logs}/shard-%a.out
#SBATCH --open-mode=append
set -eu
exec {sim} sweep {study} --cases {cases} --jobs \"$SLURM_CPUS_PER_TASK\" \\
    --out {out} --resume
",
        shards = s.shards,
        last = s.shards - 1,
        sim = quote(&s.sim.display().to_string()),
        study = quote(&s.study.display().to_string()),
        cases = s.cases,
        out = quote(&s.shards_dir().display().to_string()),
    )
}

/// The merge job's batch script: `sim merge` of the shards' folder.
pub(super) fn merge_script(s: &Sweep) -> String {
    format!(
        "#!/bin/sh
# The shards merged into the outputs of one run; submitted with
# --dependency=afterok:<the array's id>.
#SBATCH --job-name=sweep-merge
#SBATCH --cpus-per-task=1
#SBATCH --output={log}
set -eu
exec {sim} merge {shards} --out {merged} -q
",
        log = s.merge_log().display(),
        sim = quote(&s.sim.display().to_string()),
        shards = quote(&s.shards_dir().display().to_string()),
        merged = quote(&s.merged().display().to_string()),
    )
}

/// Write `text` to `path` as an executable script.
pub(super) fn write_script(path: &Path, text: &str) -> Result<(), Fail> {
    use std::os::unix::fs::PermissionsExt;
    fs::write(path, text)
        .and_then(|()| fs::set_permissions(path, fs::Permissions::from_mode(0o755)))
        .map_err(|e| Fail::new(format!("cannot write {}: {e}", path.display())))
}

/// Submit `script` with `sbatch --parsable ARGS` from `dir`; the job's id.
pub(super) fn submit(
    cluster: &mut Cluster,
    script: &Path,
    args: &[&str],
    dir: &Path,
) -> Result<String, Fail> {
    let script_arg = script.display().to_string();
    let mut all = vec!["--parsable"];
    all.extend(args);
    all.push(&script_arg);
    eprintln!("   sbatch {}", all.join(" "));
    let out = cluster
        .command("sbatch")
        .args(&all)
        .current_dir(dir)
        .output()
        .map_err(|e| Fail::new(format!("cannot run sbatch: {e}")))?;
    if !out.status.success() {
        return Err(cluster.fail(format!(
            "sbatch {} failed ({}): {}",
            all.join(" "),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    // `--parsable` prints `id` or `id;cluster`.
    let text = String::from_utf8_lossy(&out.stdout);
    let id = text.trim().split(';').next().unwrap_or("").to_owned();
    if id.is_empty() || !id.bytes().all(|b| b.is_ascii_digit()) {
        return Err(Fail::new(format!(
            "sbatch printed no job id: `{}`",
            text.trim()
        )));
    }
    cluster.submitted(&id);
    Ok(id)
}

/// One record of `scontrol show job -o`: a job, an array task, or an
/// array's tasks not started yet.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Record {
    /// The array task's id (`3`, or `2-3` for tasks still pending), or the
    /// job's id for a job that is not an array.
    pub(super) task: String,
    /// `JobState`.
    pub(super) state: String,
    /// `ExitCode` (`status:signal`).
    pub(super) exit: String,
    /// `Reason`.
    pub(super) reason: String,
    /// `Restarts`: how many times the job was requeued.
    pub(super) restarts: u32,
}

impl Record {
    /// Whether the job or task will not change any more.
    pub(super) fn is_final(&self) -> bool {
        FINAL_STATES.contains(&self.state.as_str())
    }
}

/// The records of `scontrol show job -o` output, one per line.
pub(super) fn parse_records(text: &str) -> Vec<Record> {
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|line| {
            let field = |key: &str| {
                line.split_whitespace()
                    .find_map(|t| t.strip_prefix(key)?.strip_prefix('='))
                    .unwrap_or("")
                    .to_owned()
            };
            let task = match field("ArrayTaskId") {
                t if t.is_empty() => field("JobId"),
                t => t,
            };
            Record {
                task,
                state: field("JobState"),
                exit: field("ExitCode"),
                reason: field("Reason"),
                restarts: field("Restarts").parse().unwrap_or(0),
            }
        })
        .collect()
}

/// "2 RUNNING, 2 PENDING": how many records are in each state, in the
/// order the states first appear.
fn tally(records: &[Record]) -> String {
    let mut counts: Vec<(&str, usize)> = Vec::new();
    for r in records {
        // A pending range such as `2-3` counts its tasks.
        let n = match r.task.split_once('-') {
            Some((a, b)) => match (a.parse::<usize>(), b.parse::<usize>()) {
                (Ok(a), Ok(b)) if b >= a => b - a + 1,
                _ => 1,
            },
            None => 1,
        };
        match counts.iter_mut().find(|(s, _)| *s == r.state) {
            Some((_, c)) => *c += n,
            None => counts.push((&r.state, n)),
        }
    }
    let parts: Vec<String> = counts.iter().map(|(s, c)| format!("{c} {s}")).collect();
    parts.join(", ")
}

/// Poll job `id` until every record is final, printing each change of its
/// states; the final records, or a failure after `timeout`.
pub(super) fn wait(
    cluster: &mut Cluster,
    id: &str,
    what: &str,
    timeout: Duration,
) -> Result<Vec<Record>, Fail> {
    let start = Instant::now();
    let mut last = String::new();
    loop {
        cluster.check_daemons()?;
        let text = cluster
            .query("scontrol", &["show", "job", "-o", id])
            .map_err(|e| cluster.fail(format!("{what} (job {id}): {e}")))?;
        let records = parse_records(&text);
        if records.is_empty() {
            return Err(cluster.fail(format!("{what} (job {id}): scontrol shows no job")));
        }
        let now = tally(&records);
        if now != last {
            eprintln!(
                "   {:5.1} s  {what} (job {id}): {now}",
                start.elapsed().as_secs_f64()
            );
            last = now;
        }
        if records.iter().all(Record::is_final) {
            return Ok(records);
        }
        if start.elapsed() > timeout {
            return Err(cluster.fail(format!(
                "{what} (job {id}) not done after {} s: {last}",
                timeout.as_secs()
            )));
        }
        std::thread::sleep(Duration::from_millis(500));
    }
}

/// Fail unless every record is COMPLETED; the failure names the others and
/// shows their logs (`log` gives a record's log file).
pub(super) fn check_completed(
    records: &[Record],
    what: &str,
    log: impl Fn(&Record) -> PathBuf,
) -> Result<(), Fail> {
    let bad: Vec<&Record> = records.iter().filter(|r| r.state != "COMPLETED").collect();
    if bad.is_empty() {
        return Ok(());
    }
    let list: Vec<String> = bad
        .iter()
        .map(|r| {
            format!(
                "task {} {} (exit {}, reason {})",
                r.task, r.state, r.exit, r.reason
            )
        })
        .collect();
    let mut fail = Fail::new(format!("{what}: {}", list.join("; ")));
    for r in bad {
        fail = fail.with_tail(&format!("task {}'s output", r.task), &log(r));
    }
    Err(fail)
}

/// A task of the array stopped and requeued while it ran.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Preemption {
    /// The task's id, its shard.
    pub(super) task: u32,
    /// The rows its journal held when it was stopped.
    pub(super) rows: usize,
}

/// The rows of the journal in `dir` (its complete lines but the first,
/// the manifest); 0 if there is none.
fn journal_rows(dir: &Path) -> usize {
    fs::read(dir.join(JOURNAL))
        .map(|j| j.iter().filter(|&&b| b == b'\n').count().saturating_sub(1))
        .unwrap_or(0)
}

/// One record of `scontrol show job -o ID` (a job or one array task).
fn record(cluster: &Cluster, id: &str) -> Result<Record, Fail> {
    let text = cluster
        .query("scontrol", &["show", "job", "-o", id])
        .map_err(|e| cluster.fail(format!("job {id}: {e}")))?;
    parse_records(&text)
        .into_iter()
        .next()
        .ok_or_else(|| cluster.fail(format!("scontrol shows no job {id}")))
}

/// Preempt a task of `array` as a cluster would: once a task runs with at
/// least one row in its journal, `scontrol requeue` it (Slurm stops it
/// with SIGTERM and queues it again), then let it start again at once
/// (a requeued batch job is otherwise held for two minutes). The task
/// then runs the same script, and `--resume` keeps its journal's rows.
/// `None` if every task finished before one could be caught running.
pub(super) fn preempt_one(
    cluster: &mut Cluster,
    s: &Sweep,
    array: &str,
    timeout: Duration,
) -> Result<Option<Preemption>, Fail> {
    let start = Instant::now();
    let (task, rows) = 'found: loop {
        cluster.check_daemons()?;
        let text = cluster
            .query("scontrol", &["show", "job", "-o", array])
            .map_err(|e| cluster.fail(format!("shards (job {array}): {e}")))?;
        let records = parse_records(&text);
        if !records.is_empty() && records.iter().all(Record::is_final) {
            return Ok(None);
        }
        for r in records.iter().filter(|r| r.state == "RUNNING") {
            if let Ok(k) = r.task.parse::<u32>() {
                let rows = journal_rows(&s.shard(k));
                if rows > 0 {
                    break 'found (k, rows);
                }
            }
        }
        if start.elapsed() > timeout {
            return Err(cluster.fail(format!(
                "no task of job {array} journaled a row in {} s",
                timeout.as_secs()
            )));
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let id = format!("{array}_{task}");
    eprintln!("   preempting task {task} (rows journaled: {rows}): scontrol requeue {id}");
    cluster
        .query("scontrol", &["requeue", &id])
        .map_err(|e| cluster.fail(e))?;
    let start = Instant::now();
    loop {
        let r = record(cluster, &id)?;
        if r.state == "PENDING" {
            break;
        }
        if start.elapsed() > Duration::from_secs(30) {
            return Err(cluster.fail(format!(
                "task {id} not queued again 30 s after its requeue (state {})",
                r.state
            )));
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    cluster
        .query(
            "scontrol",
            &["update", &format!("jobid={id}"), "StartTime=now"],
        )
        .map_err(|e| cluster.fail(e))?;
    Ok(Some(Preemption { task, rows }))
}

/// Check that the preempted task ran twice and that its second run took
/// at least the rows journaled before the stop from its journal, as its
/// log says (`... (R run now, J from journals) ...`); the log's line.
pub(super) fn check_resumed(
    records: &[Record],
    p: &Preemption,
    log: &Path,
) -> Result<String, Fail> {
    let task = p.task.to_string();
    let restarts = records
        .iter()
        .find(|r| r.task == task)
        .map_or(0, |r| r.restarts);
    if restarts == 0 {
        return Err(
            Fail::new(format!("task {task} was requeued but did not restart"))
                .with_tail(&format!("task {task}'s output"), log),
        );
    }
    let text = fs::read_to_string(log).unwrap_or_default();
    let line = text.lines().rev().find(|l| l.contains(" from journals"));
    let taken = line.and_then(|l| {
        let before = l.split(" from journals").next()?;
        before
            .rsplit(|c: char| !c.is_ascii_digit())
            .next()?
            .parse::<usize>()
            .ok()
    });
    match (line, taken) {
        (Some(line), Some(n)) if n >= p.rows => Ok(line.trim().to_owned()),
        (Some(line), Some(n)) => Err(Fail::new(format!(
            "task {task} resumed {n} rows from its journal, fewer than the {} it held: `{}`",
            p.rows,
            line.trim()
        ))
        .with_tail(&format!("task {task}'s output"), log)),
        _ => Err(Fail::new(format!(
            "the log of the requeued task {task} does not say how many rows came from its journal"
        ))
        .with_tail(&format!("task {task}'s output"), log)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_array_tasks_pending_ranges_and_plain_jobs() {
        let text = "\
JobId=5 ArrayJobId=1 ArrayTaskId=1 JobName=sweep UserId=root(0) JobState=RUNNING Reason=None Dependency=(null) ExitCode=0:0
JobId=1 ArrayJobId=1 ArrayTaskId=2-3 JobName=sweep JobState=PENDING Reason=Resources ExitCode=0:0
JobId=4 ArrayJobId=1 ArrayTaskId=0 JobName=sweep JobState=COMPLETED Reason=None ExitCode=0:0
";
        let records = parse_records(text);
        assert_eq!(records.len(), 3);
        assert_eq!(records[1].task, "2-3");
        assert_eq!(records[1].reason, "Resources");
        assert_eq!(tally(&records), "1 RUNNING, 2 PENDING, 1 COMPLETED");
        assert!(!records.iter().all(Record::is_final));
        let merge = parse_records(
            "JobId=6 JobName=m JobState=FAILED Reason=NonZeroExitCode ExitCode=1:0\n",
        );
        assert_eq!(merge[0].task, "6");
        assert!(merge[0].is_final());
        let err = check_completed(&merge, "merge", |_| PathBuf::from("/nonexistent")).unwrap_err();
        assert!(
            err.message().contains("task 6 FAILED (exit 1:0"),
            "{}",
            err.message()
        );
    }

    #[test]
    fn the_array_script_passes_no_shard_argument() {
        let s = Sweep {
            sim: PathBuf::from("/t/release/sim"),
            study: PathBuf::from("/w/paper-sweep.toml"),
            cases: 16,
            shards: 4,
            dir: PathBuf::from("/t/slurm/sweep"),
        };
        let script = array_script(&s);
        assert!(script.contains("#SBATCH --array=0-3\n"), "{script}");
        assert!(
            script.contains("--out '/t/slurm/sweep/shards' --resume\n"),
            "{script}"
        );
        assert!(!script.contains("--shard"), "{script}");
        let merge = merge_script(&s);
        assert!(
            merge.contains("merge '/t/slurm/sweep/shards' --out '/t/slurm/sweep/merged' -q"),
            "{merge}"
        );
    }
}
