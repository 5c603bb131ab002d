//! `sim merge`: the shards of a study made one.
//!
//! Reads the journal of each folder (a folder without one but with
//! `shard-K-of-N` subfolders stands for those), checks that they are of
//! one study (the same hash) and that every row, case `0..cases` under
//! every controller, is there exactly once, and writes the outputs of an
//! unsharded run: the same bytes as one run of the whole study (but
//! `summary.json`'s `wall_time_s`), plus a journal of the rows in order.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use sim::sweep::CaseRow;

use super::journal::{self, JOURNAL, JournalContent};
use super::outputs::{Results, write_all};
use super::{SweepCliError, SweepReport};
use crate::output::atomic::{create_dir, file_error};

/// The folders `dir` stands for: itself if it holds a journal, else its
/// `shard-K-of-N` subfolders that do (by N, then K).
fn expand(dir: &Path) -> Result<Vec<PathBuf>, SweepCliError> {
    if dir.join(JOURNAL).is_file() {
        return Ok(vec![dir.to_path_buf()]);
    }
    let mut shards: Vec<((u64, u64), PathBuf)> = Vec::new();
    if dir.is_dir() {
        let entries = std::fs::read_dir(dir).map_err(file_error("list", dir))?;
        for e in entries {
            let e = e.map_err(file_error("list", dir))?;
            let name = e.file_name().to_string_lossy().into_owned();
            let parsed = name
                .strip_prefix("shard-")
                .and_then(|r| r.split_once("-of-"))
                .and_then(|(k, n)| Some((n.parse::<u64>().ok()?, k.parse::<u64>().ok()?)));
            if let Some(key) = parsed
                && e.path().join(JOURNAL).is_file()
            {
                shards.push((key, e.path()));
            }
        }
    }
    if shards.is_empty() {
        return Err(SweepCliError::NoJournal {
            dir: dir.to_path_buf(),
        });
    }
    shards.sort();
    Ok(shards.into_iter().map(|(_, p)| p).collect())
}

/// Merge the journals of `dirs` into the outputs of one unsharded run in
/// `out` (default `out/<study name>`).
pub fn merge(dirs: &[PathBuf], out: Option<&Path>) -> Result<SweepReport, SweepCliError> {
    let started = Instant::now();
    let mut folders = Vec::new();
    for d in dirs {
        folders.extend(expand(d)?);
    }
    let mut journals: Vec<(PathBuf, JournalContent)> = Vec::new();
    for f in folders {
        let content = journal::read(&f.join(JOURNAL))?
            .ok_or_else(|| SweepCliError::NoJournal { dir: f.clone() })?;
        journals.push((f, content));
    }
    let Some((first_dir, first)) = journals.first() else {
        return Err(SweepCliError::NoInput);
    };
    let first_dir = first_dir.clone();
    let mut manifest = first.manifest.clone();
    for (dir, j) in &journals {
        if j.manifest.study_hash != manifest.study_hash {
            return Err(SweepCliError::MergeMismatch {
                dir: dir.clone(),
                found: format!("`{}` (hash {})", j.manifest.name, j.manifest.study_hash),
                expected: format!(
                    "`{}` (hash {}) of {}",
                    manifest.name,
                    manifest.study_hash,
                    first_dir.display()
                ),
            });
        }
    }
    // Where each row came from.
    let mut found: BTreeMap<(u64, usize), Vec<PathBuf>> = BTreeMap::new();
    let mut rows: Vec<CaseRow> = Vec::new();
    for (dir, j) in journals.iter_mut() {
        for row in std::mem::take(&mut j.rows) {
            let places = found.entry(row.key()).or_default();
            places.push(dir.clone());
            if places.len() == 1 {
                rows.push(row);
            }
        }
    }
    let label = |c: usize| manifest.controllers[c].clone();
    let duplicated: Vec<(u64, String, Vec<PathBuf>)> = found
        .iter()
        .filter(|(_, places)| places.len() > 1)
        .map(|(&(case, c), places)| (case, label(c), places.clone()))
        .collect();
    let missing: Vec<(u64, String)> = (0..manifest.cases)
        .flat_map(|case| (0..manifest.controllers.len()).map(move |c| (case, c)))
        .filter(|key| !found.contains_key(key))
        .map(|(case, c)| (case, label(c)))
        .collect();
    if !missing.is_empty() || !duplicated.is_empty() {
        // Which shards of the inputs' count are absent, when they agree on one.
        let counts: Vec<Option<u64>> = journals
            .iter()
            .map(|(_, j)| j.manifest.shard.map(|s| s.n))
            .collect();
        let hint = match counts.first() {
            Some(&Some(n)) if counts.iter().all(|&c| c == Some(n)) && !missing.is_empty() => {
                let present: Vec<u64> = journals
                    .iter()
                    .filter_map(|(_, j)| j.manifest.shard.map(|s| s.k))
                    .collect();
                let absent: Vec<String> = (0..n)
                    .filter(|k| !present.contains(k))
                    .map(|k| format!("{k}/{n}"))
                    .collect();
                if absent.is_empty() {
                    format!(
                        "every shard of {n} is there, but some are incomplete: resume them with --resume"
                    )
                } else {
                    format!("no folder of shard {} among the inputs", absent.join(", "))
                }
            }
            _ => String::new(),
        };
        return Err(SweepCliError::MergeRows {
            expected: manifest.cases * manifest.controllers.len() as u64,
            missing,
            duplicated,
            hint,
        });
    }
    manifest.shard = None;
    let results = Results::new(manifest, rows);
    let out_dir = out.map_or_else(
        || Path::new("out").join(&results.manifest.name),
        Path::to_path_buf,
    );
    create_dir(&out_dir)?;
    let wall_time_s = started.elapsed().as_secs_f64();
    let mut files = write_all(&out_dir, &results, wall_time_s)?;
    files.push(journal::write_whole(
        &out_dir,
        &results.manifest,
        &results.rows,
    )?);
    Ok(SweepReport {
        out_dir,
        resumed: results.rows.len(),
        ran: 0,
        interrupted: false,
        wall_time_s,
        files,
        results,
    })
}
