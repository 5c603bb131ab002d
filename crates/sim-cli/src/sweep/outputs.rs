//! A study's final files: `cases.csv`, `summary.json`, `summary.md`,
//! `ecdf.svg` and `index.html`, each written atomically from the sorted
//! rows (so the same rows give the same bytes, whatever order they were
//! computed in). `summary.json`'s `wall_time_s` is the only value that
//! differs between two runs of one study.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;
use sim::headline::CaseStatus;
use sim::sweep::stats::metric_names;
use sim::sweep::{CaseRow, ControllerSummary, MetricStats, summarize};

use super::SweepCliError;
use super::figure::{FIGURE, KEY_METRICS, ecdf_svg};
use super::journal::{Manifest, SetInfo, ShardInfo, VaryInfo};
use crate::output::CRATE_VERSION;
use crate::output::atomic::write_atomic;

/// The CSV of every row.
pub const CASES_CSV: &str = "cases.csv";
/// The summary, machine-readable.
pub const SUMMARY_JSON: &str = "summary.json";
/// The summary, as Markdown tables.
pub const SUMMARY_MD: &str = "summary.md";
/// The report page.
pub const INDEX_HTML: &str = "index.html";

/// The finished rows of a run (or a merge) and what they belong to.
#[derive(Debug, Clone)]
pub struct Results {
    /// The study (and shard) the rows are of.
    pub manifest: Manifest,
    /// The finished rows, sorted by (case, controller).
    pub rows: Vec<CaseRow>,
    /// The number of rows a complete run has.
    pub expected: u64,
    /// The summary of each controller.
    pub summaries: Vec<ControllerSummary>,
}

impl Results {
    /// `rows` (in any order) of `manifest`'s run, sorted and summarized.
    pub fn new(manifest: Manifest, mut rows: Vec<CaseRow>) -> Self {
        rows.sort_by_key(CaseRow::key);
        let expected = manifest.case_indices().len() as u64 * manifest.controllers.len() as u64;
        let summaries = summarize(&manifest.controllers, &rows);
        Self {
            manifest,
            rows,
            expected,
            summaries,
        }
    }

    /// Whether every row of the run is there.
    pub fn complete(&self) -> bool {
        self.rows.len() as u64 == self.expected
    }

    /// Rows that did not complete (diverged, invalid, failed).
    pub fn failures(&self) -> u64 {
        self.summaries.iter().map(|s| s.counts.failures()).sum()
    }
}

/// A number in a cell: shortest round-trip form; nothing for a
/// non-finite value (never `NaN` written as a number).
fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        String::new()
    }
}

/// `cases.csv`: `case, controller, seed`, one column per varied path, `status`,
/// `reason`, then every metric (empty cells where a row has none).
pub fn cases_csv(r: &Results) -> Result<Vec<u8>, SweepCliError> {
    let names = metric_names(&r.rows);
    let mut w = csv::Writer::from_writer(Vec::new());
    let csv_err = |e: csv::Error| SweepCliError::Sim(sim::SimError::Io(std::io::Error::other(e)));
    let mut header: Vec<String> = vec!["case".into(), "controller".into(), "seed".into()];
    header.extend(r.manifest.vary.iter().map(|v| v.path.clone()));
    header.extend(["status".to_string(), "reason".to_string()]);
    header.extend(names.iter().cloned());
    w.write_record(&header).map_err(csv_err)?;
    for row in &r.rows {
        let mut rec: Vec<String> = vec![
            row.case.to_string(),
            r.manifest.controllers[row.controller].clone(),
            row.seed.to_string(),
        ];
        rec.extend(row.values.iter().cloned());
        rec.push(row.status.as_str().into());
        rec.push(row.reason.clone().unwrap_or_default());
        rec.extend(
            names
                .iter()
                .map(|n| row.metric(n).map(num).unwrap_or_default()),
        );
        w.write_record(&rec).map_err(csv_err)?;
    }
    w.into_inner()
        .map_err(|e| SweepCliError::Sim(sim::SimError::Io(std::io::Error::other(e.to_string()))))
}

#[derive(Serialize)]
struct StudyJson<'a> {
    name: &'a str,
    description: &'a str,
    file: &'a str,
    base: &'a str,
    hash: &'a str,
    seed: u64,
    cases: u64,
    controllers: &'a [String],
    set: &'a [SetInfo],
    vary: &'a [VaryInfo],
    noise_seeded: bool,
    shard: Option<ShardJson>,
}

#[derive(Serialize)]
struct ShardJson {
    k: u64,
    n: u64,
    cases: u64,
}

#[derive(Serialize)]
struct MetricJson<'a> {
    metric: &'a str,
    #[serde(flatten)]
    stats: MetricStats,
}

#[derive(Serialize)]
struct ControllerJson<'a> {
    controller: &'a str,
    completed: u64,
    diverged: u64,
    invalid: u64,
    failed: u64,
    metrics: Vec<MetricJson<'a>>,
}

#[derive(Serialize)]
struct SummaryJson<'a> {
    study: StudyJson<'a>,
    crate_version: &'a str,
    status: &'a str,
    rows_expected: u64,
    rows_done: u64,
    statistics: &'a str,
    controllers: Vec<ControllerJson<'a>>,
    files: &'a [String],
    wall_time_s: f64,
}

fn study_json(m: &Manifest) -> StudyJson<'_> {
    StudyJson {
        name: &m.name,
        description: &m.description,
        file: &m.file,
        base: &m.base,
        hash: &m.study_hash,
        seed: m.seed,
        cases: m.cases,
        controllers: &m.controllers,
        set: &m.set,
        vary: &m.vary,
        noise_seeded: m.noise_seeded,
        shard: m.shard.map(|ShardInfo { k, n }| ShardJson {
            k,
            n,
            cases: m.case_indices().len() as u64,
        }),
    }
}

const STATISTICS: &str = "over the completed rows of each controller: n, mean, p50 and p95 (nearest rank), worst (largest)";

/// `summary.json` (module docs of [`sweep`](super)).
pub fn summary_json(r: &Results, files: &[String], wall_time_s: f64) -> String {
    let controllers = r
        .summaries
        .iter()
        .map(|s| ControllerJson {
            controller: &s.controller,
            completed: s.counts.completed,
            diverged: s.counts.diverged,
            invalid: s.counts.invalid,
            failed: s.counts.failed,
            metrics: s
                .metrics
                .iter()
                .map(|(n, st)| MetricJson {
                    metric: n,
                    stats: *st,
                })
                .collect(),
        })
        .collect();
    let json = SummaryJson {
        study: study_json(&r.manifest),
        crate_version: CRATE_VERSION,
        status: if r.complete() { "complete" } else { "partial" },
        rows_expected: r.expected,
        rows_done: r.rows.len() as u64,
        statistics: STATISTICS,
        controllers,
        files,
        wall_time_s,
    };
    let mut s = serde_json::to_string_pretty(&json).unwrap_or_default();
    s.push('\n');
    s
}

/// A statistic in a table: 4 significant digits, `-` for none.
fn short(x: Option<f64>) -> String {
    match x {
        Some(v) if v.is_finite() => format!("{v:.3e}"),
        _ => "-".into(),
    }
}

fn shard_text(m: &Manifest) -> String {
    match m.shard {
        Some(s) => format!(
            "shard {}/{} ({} of {} cases)",
            s.k,
            s.n,
            m.case_indices().len(),
            m.cases
        ),
        None => "whole study".into(),
    }
}

/// `summary.md`: the study, the status counts and each controller's
/// statistics of every metric.
pub fn summary_md(r: &Results) -> String {
    let m = &r.manifest;
    let mut s = String::new();
    let _ = writeln!(s, "# Study `{}`\n", m.name);
    if !m.description.is_empty() {
        let _ = writeln!(s, "{}\n", m.description);
    }
    let _ = writeln!(
        s,
        "- file: `{}`; base scenario: `{}`\n- seed {}, {} cases, {}; hash `{}`\n- controllers: {}",
        m.file,
        m.base,
        m.seed,
        m.cases,
        shard_text(m),
        m.study_hash,
        m.controllers.join(", ")
    );
    for set in &m.set {
        let _ = writeln!(s, "- set `{}` = `{}`", set.path, set.value);
    }
    for v in &m.vary {
        let _ = writeln!(s, "- vary `{}` ~ {}", v.path, v.dist);
    }
    let _ = writeln!(
        s,
        "- status: {} ({} of {} rows)\n",
        if r.complete() { "complete" } else { "PARTIAL" },
        r.rows.len(),
        r.expected
    );
    let _ = writeln!(
        s,
        "| controller | completed | diverged | invalid | failed |\n|---|---:|---:|---:|---:|"
    );
    for c in &r.summaries {
        let k = &c.counts;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            c.controller, k.completed, k.diverged, k.invalid, k.failed
        );
    }
    let _ = writeln!(s, "\nStatistics {STATISTICS}.");
    for c in &r.summaries {
        let _ = writeln!(
            s,
            "\n## {}\n\n| metric | n | mean | p50 | p95 | worst |\n|---|---:|---:|---:|---:|---:|",
            c.controller
        );
        for (name, st) in &c.metrics {
            let _ = writeln!(
                s,
                "| {name} | {} | {} | {} | {} | {} |",
                st.n,
                short(st.mean),
                short(st.p50),
                short(st.p95),
                short(st.worst)
            );
        }
    }
    s
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The totals shown in `index.html` (every metric is in `summary.md`).
const HTML_METRICS: [&str; 5] = ["rms", "rms_last", "max_u", "effort", "chat"];

/// `index.html`: the study, the counts, the totals' statistics, the figure.
pub fn index_html(r: &Results, figure: bool) -> String {
    let m = &r.manifest;
    let name = escape(&m.name);
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>sim sweep: {name}</title>\n<style>\n\
body {{ font-family: sans-serif; margin: 2em; max-width: 1100px; }}\n\
table {{ border-collapse: collapse; margin: 0.5em 0 1.5em 0; }}\n\
th, td {{ border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: right; font-variant-numeric: tabular-nums; }}\n\
th:first-child, td:first-child {{ text-align: left; }}\n\
img {{ max-width: 100%; border: 1px solid #ddd; margin: 0.5em 0; }}\n\
.ok {{ color: #087; font-weight: bold; }} .bad {{ color: #c30; font-weight: bold; }}\n\
</style>\n</head>\n<body>\n<h1>Study <code>{name}</code></h1>\n<p>{}</p>\n",
        escape(&m.description)
    );
    let status = if r.complete() {
        "<span class=\"ok\">complete</span>".to_string()
    } else {
        format!(
            "<span class=\"bad\">partial</span>: {} of {} rows (resume with <code>sim sweep {} --resume</code>)",
            r.rows.len(),
            r.expected,
            escape(&m.file)
        )
    };
    let _ = write!(
        h,
        "<p>Status: {status}. Base scenario <code>{}</code>, seed {}, {} cases, {}, under {}; sim {CRATE_VERSION}.</p>\n<ul>\n",
        escape(&m.base),
        m.seed,
        m.cases,
        escape(&shard_text(m)),
        escape(&m.controllers.join(", "))
    );
    for set in &m.set {
        let _ = writeln!(
            h,
            "<li>set <code>{}</code> = <code>{}</code></li>",
            escape(&set.path),
            escape(&set.value)
        );
    }
    for v in &m.vary {
        let _ = writeln!(
            h,
            "<li>vary <code>{}</code> ~ {}</li>",
            escape(&v.path),
            escape(&v.dist)
        );
    }
    let _ = write!(
        h,
        "</ul>\n<p>Files: <a href=\"{CASES_CSV}\">{CASES_CSV}</a> (one row per case and controller), \
<a href=\"{SUMMARY_JSON}\">{SUMMARY_JSON}</a>, <a href=\"{SUMMARY_MD}\">{SUMMARY_MD}</a> (every metric).</p>\n\
<h2>Rows</h2>\n<table>\n<tr><th>controller</th><th>completed</th><th>diverged</th><th>invalid</th><th>failed</th></tr>\n"
    );
    for c in &r.summaries {
        let k = &c.counts;
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&c.controller),
            k.completed,
            k.diverged,
            k.invalid,
            k.failed
        );
    }
    let _ = write!(
        h,
        "</table>\n<h2>Totals</h2>\n<p>Statistics {}.</p>\n<table>\n<tr><th>controller</th><th>metric</th><th>n</th><th>mean</th><th>p50</th><th>p95</th><th>worst</th></tr>\n",
        escape(STATISTICS)
    );
    for c in &r.summaries {
        for (name, st) in c
            .metrics
            .iter()
            .filter(|(n, _)| HTML_METRICS.contains(&n.as_str()))
        {
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                escape(&c.controller),
                escape(name),
                st.n,
                short(st.mean),
                short(st.p50),
                short(st.p95),
                short(st.worst)
            );
        }
    }
    h.push_str("</table>\n");
    let failed: Vec<&CaseRow> = r
        .rows
        .iter()
        .filter(|row| row.status != CaseStatus::Completed)
        .collect();
    if !failed.is_empty() {
        h.push_str("<h2>Rows that did not complete</h2>\n<table>\n<tr><th>case</th><th>controller</th><th>status</th><th>reason</th></tr>\n");
        for row in failed.iter().take(50) {
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td style=\"text-align: left\">{}</td></tr>",
                row.case,
                escape(&m.controllers[row.controller]),
                row.status.as_str(),
                escape(row.reason.as_deref().unwrap_or(""))
            );
        }
        if failed.len() > 50 {
            let _ = writeln!(
                h,
                "<tr><td colspan=\"4\">... and {} more (see {CASES_CSV})</td></tr>",
                failed.len() - 50
            );
        }
        h.push_str("</table>\n");
    }
    if figure {
        let _ = writeln!(
            h,
            "<h2>Distributions</h2>\n<p>Empirical distribution functions of {} over the completed rows.</p>\n<p><img src=\"{FIGURE}\" alt=\"{FIGURE}\"></p>",
            KEY_METRICS.join(", ")
        );
    }
    h.push_str("</body>\n</html>\n");
    h
}

/// Write every final file of `r` into `dir`; returns them, `summary.json`
/// last.
pub fn write_all(dir: &Path, r: &Results, wall_time_s: f64) -> Result<Vec<PathBuf>, SweepCliError> {
    let mut files = vec![write_atomic(&dir.join(CASES_CSV), &cases_csv(r)?)?];
    files.push(write_atomic(
        &dir.join(SUMMARY_MD),
        summary_md(r).as_bytes(),
    )?);
    let svg = ecdf_svg(r)?;
    if let Some(svg) = &svg {
        files.push(write_atomic(&dir.join(FIGURE), svg.as_bytes())?);
    }
    files.push(write_atomic(
        &dir.join(INDEX_HTML),
        index_html(r, svg.is_some()).as_bytes(),
    )?);
    let mut names: Vec<String> = files
        .iter()
        .filter_map(|f| f.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    names.push(SUMMARY_JSON.into());
    files.push(write_atomic(
        &dir.join(SUMMARY_JSON),
        summary_json(r, &names, wall_time_s).as_bytes(),
    )?);
    Ok(files)
}
