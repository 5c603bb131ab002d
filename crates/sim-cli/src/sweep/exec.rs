//! Running a study's rows in parallel.
//!
//! The rows (a case under one controller) go to a local rayon pool of
//! `jobs` threads; each worker takes the next row in order from a shared
//! counter (so the rows spread evenly to the end and the finished ones
//! form nearly a prefix) and runs it single-threaded through
//! [`Study::run_case`]. The calling thread receives each finished row
//! and hands it to `on_row` (the journal, the progress bar). A raised
//! `stop` ends the running rows, which are dropped, and no new row
//! starts; an error from `on_row` does the same and is returned.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;

use sim::headline::CaseStatus;
use sim::sweep::{CaseRow, Study};

use super::SweepCliError;

/// The number of worker threads when none is asked for: the machine's.
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Run the rows `(case, controller)` of `study` on `jobs` threads, giving
/// each finished row to `on_row` (on the calling thread, in the order they
/// finish). Returns whether every row ran (false once `stop` was raised
/// before the last one finished).
pub fn run_rows<E>(
    study: &Study,
    rows: &[(u64, usize)],
    jobs: usize,
    stop: Option<&AtomicBool>,
    mut on_row: impl FnMut(CaseRow) -> Result<(), E>,
) -> Result<bool, E>
where
    E: From<SweepCliError>,
{
    let jobs = jobs.clamp(1, rows.len().max(1));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .thread_name(|i| format!("sweep-{i}"))
        .build()
        .map_err(|e| {
            E::from(SweepCliError::Pool {
                jobs,
                reason: e.to_string(),
            })
        })?;
    let next = AtomicUsize::new(0);
    let abort = AtomicBool::new(false);
    let halted =
        || abort.load(Ordering::Relaxed) || stop.is_some_and(|s| s.load(Ordering::Relaxed));
    let (tx, rx) = mpsc::channel::<CaseRow>();
    let mut result = Ok(());
    let mut received = 0usize;
    std::thread::scope(|scope| {
        scope.spawn(|| {
            pool.scope(|s| {
                for _ in 0..jobs {
                    let tx = tx.clone();
                    let (next, halted) = (&next, &halted);
                    s.spawn(move |_| {
                        loop {
                            let i = next.fetch_add(1, Ordering::Relaxed);
                            let Some(&(case, controller)) = rows.get(i) else {
                                break;
                            };
                            if halted() {
                                break;
                            }
                            let row = study.run_case(case, controller, stop);
                            if row.status == CaseStatus::Interrupted || tx.send(row).is_err() {
                                break;
                            }
                        }
                    });
                }
            });
            drop(tx);
        });
        for row in rx.iter() {
            if result.is_err() {
                continue;
            }
            received += 1;
            if let Err(e) = on_row(row) {
                abort.store(true, Ordering::Relaxed);
                result = Err(e);
            }
        }
    });
    result.map(|()| received == rows.len())
}
