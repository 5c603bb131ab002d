//! The journal (`journal.jsonl`): the study's manifest on the first line,
//! then one row per finished run, appended and flushed as each completes.
//!
//! Each line is one JSON object written with a single `write` call, so a
//! crash leaves at most a torn last line (no newline), which
//! [`Journal::open`] ignores and cuts off before appending. Numbers that
//! must survive exactly (the metrics) are written as strings in Rust's
//! shortest round-trip form and parsed back with `str::parse`, which is
//! exact; the seeds are JSON integers. A row is only ever written for a run
//! that ended (completed, diverged, invalid or failed), never for one that
//! a signal stopped.

use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sim::headline::CaseStatus;
use sim::sweep::{CaseRow, Shard, Study};

use super::SweepCliError;
use crate::output::atomic::file_error;

/// The journal's file name in an output folder.
pub const JOURNAL: &str = "journal.jsonl";

/// The format tag on a journal's first line.
pub const FORMAT: &str = "sim-sweep-journal-1";

/// A `[set]` entry as the outputs show it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SetInfo {
    /// The dotted path.
    pub path: String,
    /// The TOML literal.
    pub value: String,
}

/// A `[[vary]]` entry as the outputs show it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct VaryInfo {
    /// The dotted path.
    pub path: String,
    /// The distribution, every number exact.
    pub dist: String,
}

/// A shard as the outputs show it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShardInfo {
    /// The shard index.
    pub k: u64,
    /// The number of shards.
    pub n: u64,
}

/// What a journal, a shard and the outputs say about the study: enough
/// for `sim merge` to write the outputs without the study file. Every
/// number is text or an integer, so it reads back exactly.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`FORMAT`].
    pub format: String,
    /// [`Study::hash`].
    pub study_hash: String,
    /// The study's name.
    pub name: String,
    /// Its description.
    pub description: String,
    /// The study file as given.
    pub file: String,
    /// The base scenario as written.
    pub base: String,
    /// The master seed.
    pub seed: u64,
    /// The number of cases.
    pub cases: u64,
    /// The controllers' labels, in order.
    pub controllers: Vec<String>,
    /// The fixed overrides.
    pub set: Vec<SetInfo>,
    /// The varied paths.
    pub vary: Vec<VaryInfo>,
    /// Whether each case's noise is seeded from its case seed.
    pub noise_seeded: bool,
    /// The shard, if this is one.
    pub shard: Option<ShardInfo>,
}

impl Manifest {
    /// The manifest of `study` run as `shard`.
    pub fn of(study: &Study, shard: Option<Shard>) -> Self {
        Self {
            format: FORMAT.into(),
            study_hash: study.hash(),
            name: study.name().into(),
            description: study.description().into(),
            file: study.file().into(),
            base: study.base().into(),
            seed: study.seed(),
            cases: study.cases(),
            controllers: study
                .controllers()
                .iter()
                .map(|c| c.label.clone())
                .collect(),
            set: study
                .sets()
                .iter()
                .map(|(path, value)| SetInfo {
                    path: path.clone(),
                    value: value.clone(),
                })
                .collect(),
            vary: study
                .vary()
                .iter()
                .map(|v| VaryInfo {
                    path: v.path.clone(),
                    dist: v.dist.describe(),
                })
                .collect(),
            noise_seeded: study.seeds_noise(),
            shard: shard.map(|s| ShardInfo { k: s.k, n: s.n }),
        }
    }

    /// The shard, as the library's type.
    pub fn shard(&self) -> Option<Shard> {
        self.shard.map(|s| Shard { k: s.k, n: s.n })
    }

    /// The case indices this manifest's run covers.
    pub fn case_indices(&self) -> Vec<u64> {
        match self.shard() {
            Some(s) => s.indices(self.cases).collect(),
            None => (0..self.cases).collect(),
        }
    }
}

/// One journal line after the first.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Line {
    case: u64,
    controller: String,
    seed: u64,
    values: Vec<String>,
    status: String,
    reason: Option<String>,
    metrics: Vec<(String, String)>,
}

/// `row` as a journal line (with its newline).
pub fn encode(row: &CaseRow, manifest: &Manifest) -> String {
    let line = Line {
        case: row.case,
        controller: manifest
            .controllers
            .get(row.controller)
            .cloned()
            .unwrap_or_default(),
        seed: row.seed,
        values: row.values.clone(),
        status: row.status.as_str().into(),
        reason: row.reason.clone(),
        metrics: row
            .metrics
            .iter()
            .map(|(n, v)| (n.clone(), format!("{v}")))
            .collect(),
    };
    // Serializing plain strings and integers cannot fail.
    let mut s = serde_json::to_string(&line).unwrap_or_default();
    s.push('\n');
    s
}

fn decode(text: &str, manifest: &Manifest) -> Result<CaseRow, String> {
    let line: Line = serde_json::from_str(text).map_err(|e| e.to_string())?;
    let controller = manifest
        .controllers
        .iter()
        .position(|c| *c == line.controller)
        .ok_or_else(|| format!("unknown controller `{}`", line.controller))?;
    let status = CaseStatus::parse(&line.status)
        .ok_or_else(|| format!("unknown status `{}`", line.status))?;
    if status == CaseStatus::Interrupted {
        return Err("an interrupted run is not a result".into());
    }
    if line.case >= manifest.cases {
        return Err(format!(
            "case {} is not below {}",
            line.case, manifest.cases
        ));
    }
    let metrics = line
        .metrics
        .into_iter()
        .map(|(n, v)| {
            v.parse::<f64>()
                .map(|x| (n.clone(), x))
                .map_err(|_| format!("metric `{n}` = `{v}` is not a number"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(CaseRow {
        case: line.case,
        controller,
        seed: line.seed,
        values: line.values,
        status,
        reason: line.reason,
        metrics,
    })
}

/// A journal's content: its manifest and rows, in the order written.
#[derive(Debug, Clone)]
pub struct JournalContent {
    /// The first line.
    pub manifest: Manifest,
    /// The rows.
    pub rows: Vec<CaseRow>,
    /// Length of the complete lines (bytes); a torn line starts here.
    valid_len: u64,
}

fn journal_error(path: &Path, reason: impl Into<String>) -> SweepCliError {
    SweepCliError::Journal {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// Read the journal at `path`: `Ok(None)` if there is none or not even its
/// first line is complete. A torn last line is ignored; any other line
/// that does not parse, or a row given twice, is an error naming the line.
pub fn read(path: &Path) -> Result<Option<JournalContent>, SweepCliError> {
    let bytes = match fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(file_error("read", path)(e).into()),
    };
    let complete = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let text = String::from_utf8_lossy(&bytes[..complete]);
    let mut lines = text.lines();
    let Some(first) = lines.next() else {
        return Ok(None);
    };
    let manifest: Manifest = serde_json::from_str(first)
        .map_err(|e| journal_error(path, format!("line 1 is not a sweep manifest: {e}")))?;
    if manifest.format != FORMAT {
        return Err(journal_error(
            path,
            format!("format `{}`, expected `{FORMAT}`", manifest.format),
        ));
    }
    let mut rows: Vec<CaseRow> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for (i, line) in lines.enumerate() {
        let row = decode(line, &manifest)
            .map_err(|e| journal_error(path, format!("line {}: {e}", i + 2)))?;
        if !seen.insert(row.key()) {
            return Err(journal_error(
                path,
                format!(
                    "line {}: case {} under `{}` is there twice",
                    i + 2,
                    row.case,
                    manifest.controllers[row.controller]
                ),
            ));
        }
        rows.push(row);
    }
    Ok(Some(JournalContent {
        manifest,
        rows,
        valid_len: complete as u64,
    }))
}

/// A journal open for appending.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: File,
    manifest: Manifest,
}

impl Journal {
    /// Open the journal of `manifest`'s run in `dir`. With `resume`, an
    /// existing journal of the same study and shard is kept (a torn last
    /// line cut off) and its rows returned; one of another study or shard
    /// is refused. Without `resume` (or with no journal there), a new
    /// journal replaces any old one.
    pub fn open(
        dir: &Path,
        manifest: &Manifest,
        resume: bool,
    ) -> Result<(Self, Vec<CaseRow>), SweepCliError> {
        let path = dir.join(JOURNAL);
        let existing = if resume { read(&path)? } else { None };
        if let Some(content) = existing {
            let found = &content.manifest;
            if found.study_hash != manifest.study_hash {
                let cases = if found.cases == manifest.cases {
                    String::new()
                } else {
                    format!(
                        " (it has {} cases, this run {})",
                        found.cases, manifest.cases
                    )
                };
                return Err(journal_error(
                    &path,
                    format!(
                        "it belongs to another study (`{}`, hash {}), not to `{}` (hash {}) as it is now{cases}; \
                         resume with the study it was started with, or choose another --out",
                        found.name, found.study_hash, manifest.name, manifest.study_hash
                    ),
                ));
            }
            if found.shard != manifest.shard {
                let show = |s: Option<ShardInfo>| {
                    s.map_or("the whole study".to_string(), |s| {
                        format!("shard {}/{}", s.k, s.n)
                    })
                };
                return Err(journal_error(
                    &path,
                    format!(
                        "it is the journal of {}, not of {}",
                        show(found.shard),
                        show(manifest.shard)
                    ),
                ));
            }
            let file = OpenOptions::new()
                .write(true)
                .open(&path)
                .map_err(file_error("open", &path))?;
            // Cut a torn last line, then append after the complete ones.
            file.set_len(content.valid_len)
                .map_err(file_error("truncate", &path))?;
            let mut file = OpenOptions::new()
                .append(true)
                .open(&path)
                .map_err(file_error("open", &path))?;
            file.flush().map_err(file_error("write", &path))?;
            let journal = Self {
                path,
                file,
                manifest: manifest.clone(),
            };
            return Ok((journal, content.rows));
        }
        let mut file = File::create(&path).map_err(file_error("create", &path))?;
        let mut header = serde_json::to_string(manifest).unwrap_or_default();
        header.push('\n');
        file.write_all(header.as_bytes())
            .map_err(file_error("write", &path))?;
        Ok((
            Self {
                path,
                file,
                manifest: manifest.clone(),
            },
            Vec::new(),
        ))
    }

    /// Append `row` as one line, written at once.
    pub fn append(&mut self, row: &CaseRow) -> Result<(), SweepCliError> {
        let line = encode(row, &self.manifest);
        self.file
            .write_all(line.as_bytes())
            .and_then(|()| self.file.flush())
            .map_err(|e| file_error("write", &self.path)(e).into())
    }

    /// The journal's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Write a complete journal of `rows` (in their order) to `dir`
/// atomically: what `sim merge` leaves beside its outputs.
pub fn write_whole(
    dir: &Path,
    manifest: &Manifest,
    rows: &[CaseRow],
) -> Result<PathBuf, SweepCliError> {
    let mut text = serde_json::to_string(manifest).unwrap_or_default();
    text.push('\n');
    for r in rows {
        text.push_str(&encode(r, manifest));
    }
    Ok(crate::output::atomic::write_atomic(
        &dir.join(JOURNAL),
        text.as_bytes(),
    )?)
}
