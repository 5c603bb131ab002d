//! Monte Carlo studies (`sim sweep`): every case of a study file under every
//! controller, in parallel, as the columns of `cases.csv`.
//!
//! The rows run on `sim-cli`'s pool ([`run_rows`]); with `out`,
//! [`run_study`] runs them and writes the study's folder (journal,
//! `cases.csv`, `summary.json`, `summary.md`, `ecdf.svg`, `index.html`).
//! Either way the returned columns are parsed from the bytes of
//! `cases.csv` that `sim-cli`'s [`cases_csv`] makes of the sorted rows, so
//! they are that file's columns, value for value.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use numpy::PyArray1;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use sim::sweep::{CaseRow, Shard, Study};
use sim_cli::ProgressMode;
use sim_cli::sweep::journal::Manifest;
use sim_cli::sweep::outputs::{Results, cases_csv};
use sim_cli::sweep::{SweepCliError, SweepOptions, default_jobs, run_rows, run_study};

use crate::convert::type_name;
use crate::errors::{ScenarioError, arg_error, sweep_error};
use crate::run::run_interruptible;

/// The shard argument: `"K/N"` or a pair `(K, N)`.
fn shard_arg(shard: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Shard>> {
    let Some(shard) = shard.filter(|s| !s.is_none()) else {
        return Ok(None);
    };
    let refused = |e: sim::sweep::SweepError| ScenarioError::new_err(e.to_string());
    if let Ok(text) = shard.cast::<PyString>() {
        return Shard::parse(text.to_str()?, "shard")
            .map(Some)
            .map_err(refused);
    }
    let (k, n): (u64, u64) = shard.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "shard: expected \"K/N\" or a pair (K, N) of non-negative integers, got {}",
            type_name(shard)
        ))
    })?;
    Shard::new(k, n, "shard").map(Some).map_err(refused)
}

/// One column of `cases.csv` as a NumPy array: integers (`case`: int64,
/// `seed`: uint64), strings (`controller`, `status`, `reason`), for a
/// varied path (`varied`) the narrowest of int64, float64, bool and str
/// that holds every cell, and floats for the metrics (NaN where a row has
/// none).
fn column<'py>(
    py: Python<'py>,
    name: &str,
    varied: bool,
    cells: &[String],
) -> PyResult<Bound<'py, PyAny>> {
    let strings = |cells: &[String]| -> PyResult<Bound<'py, PyAny>> {
        let np = py.import("numpy")?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("dtype", "str")?;
        np.call_method("array", (cells.to_vec(),), Some(&kwargs))
    };
    let bad = |what: &str| arg_error("sweep", format!("cases.csv column `{name}`: {what}"));
    match name {
        "case" => {
            let v = cells
                .iter()
                .map(|c| c.parse::<i64>())
                .collect::<Result<Vec<_>, _>>()
                .map_err(|_| bad("not an integer"))?;
            Ok(PyArray1::from_vec(py, v).into_any())
        }
        "seed" => {
            let v = cells
                .iter()
                .map(|c| c.parse::<u64>())
                .collect::<Result<Vec<_>, _>>()
                .map_err(|_| bad("not an integer"))?;
            Ok(PyArray1::from_vec(py, v).into_any())
        }
        "controller" | "status" | "reason" => strings(cells),
        _ => {
            if varied
                && let Ok(v) = cells
                    .iter()
                    .map(|c| c.parse::<i64>())
                    .collect::<Result<Vec<_>, _>>()
            {
                return Ok(PyArray1::from_vec(py, v).into_any());
            }
            let floats: Result<Vec<f64>, _> = cells
                .iter()
                .map(|c| {
                    if c.is_empty() {
                        Ok(f64::NAN)
                    } else {
                        c.parse::<f64>()
                    }
                })
                .collect();
            if let Ok(v) = floats {
                return Ok(PyArray1::from_vec(py, v).into_any());
            }
            if !varied {
                return Err(bad("not a number"));
            }
            if cells.iter().all(|c| c == "true" || c == "false") {
                let v: Vec<bool> = cells.iter().map(|c| c == "true").collect();
                return Ok(PyArray1::from_vec(py, v).into_any());
            }
            strings(cells)
        }
    }
}

/// The columns of `cases.csv` of `results`, in the file's order.
fn columns<'py>(py: Python<'py>, results: &Results) -> PyResult<Bound<'py, PyDict>> {
    let bytes = cases_csv(results).map_err(|e| sweep_error(&e))?;
    let mut reader = csv::Reader::from_reader(bytes.as_slice());
    let csv_error = |e: csv::Error| arg_error("sweep", format!("cases.csv: {e}"));
    let header: Vec<String> = reader
        .headers()
        .map_err(csv_error)?
        .iter()
        .map(str::to_string)
        .collect();
    let mut cells: Vec<Vec<String>> = vec![Vec::new(); header.len()];
    for record in reader.records() {
        let record = record.map_err(csv_error)?;
        for (col, cell) in cells.iter_mut().zip(record.iter()) {
            col.push(cell.to_string());
        }
    }
    let d = PyDict::new(py);
    for (name, col) in header.iter().zip(&cells) {
        let varied = results.manifest.vary.iter().any(|v| &v.path == name);
        d.set_item(name, column(py, name, varied, col)?)?;
    }
    Ok(d)
}

/// Run a Monte Carlo study file (`sim sweep`, docs/sweeps.md): every case
/// under every controller of the study, on `jobs` threads (default: the
/// machine's), each run on one thread with the GIL released. Returns one
/// NumPy array per column of the study's `cases.csv`, in its order: `case`
/// (int64), `controller` (str), `seed` (uint64), one per varied path (int64,
/// float64, bool or str, the narrowest that holds its values), `status` and
/// `reason` (str), then every metric (float64, NaN where a row has none).
///
/// `cases` runs cases 0..cases-1 of the study's sequence instead of its
/// count; `shard` (`"K/N"` or `(K, N)`) only the cases with
/// `index % N == K`; `out` also writes the study's folder (journal,
/// `cases.csv`, `summary.json`, `summary.md`, `ecdf.svg`, `index.html`; a
/// shard into `out/shard-K-of-N`). Raises ScenarioError for a study, case
/// count or shard that is refused (naming the field), OSError when `out`
/// cannot be written. Ctrl-C stops the running rows and raises
/// KeyboardInterrupt (with `out`, the folder then holds the finished rows,
/// which `sim sweep --resume` continues).
#[pyfunction]
#[pyo3(signature = (file, *, cases=None, shard=None, jobs=None, out=None))]
pub(crate) fn sweep<'py>(
    py: Python<'py>,
    file: PathBuf,
    cases: Option<u64>,
    shard: Option<&Bound<'py, PyAny>>,
    jobs: Option<usize>,
    out: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let refused = |e: sim::sweep::SweepError| ScenarioError::new_err(e.to_string());
    let mut study = Study::from_file(&file).map_err(refused)?;
    if let Some(n) = cases {
        study = study.with_cases(n).map_err(refused)?;
    }
    let shard = shard_arg(shard)?;
    let jobs = match jobs {
        Some(0) => return Err(arg_error("jobs", "must be at least 1")),
        Some(j) => j,
        None => default_jobs(),
    };
    let stop = Arc::new(AtomicBool::new(false));
    let (results, raised) = match out {
        Some(dir) => {
            let opts = SweepOptions {
                out_dir: Some(dir),
                jobs: Some(jobs),
                shard,
                resume: false,
                progress: ProgressMode::Never,
                stop: Some(Arc::clone(&stop)),
            };
            let (report, raised) = run_interruptible(py, &stop, || run_study(&study, &opts));
            (report.map_err(|e| sweep_error(&e))?.results, raised)
        }
        None => {
            let manifest = Manifest::of(&study, shard);
            let pending: Vec<(u64, usize)> = manifest
                .case_indices()
                .into_iter()
                .flat_map(|case| (0..study.controllers().len()).map(move |c| (case, c)))
                .collect();
            let (rows, raised) = run_interruptible(py, &stop, || {
                let mut rows: Vec<CaseRow> = Vec::with_capacity(pending.len());
                run_rows(
                    &study,
                    &pending,
                    jobs,
                    Some(&stop),
                    |row| -> Result<(), SweepCliError> {
                        rows.push(row);
                        Ok(())
                    },
                )
                .map(|_| rows)
            });
            let rows = rows.map_err(|e| sweep_error(&e))?;
            (Results::new(manifest, rows), raised)
        }
    };
    if let Some(e) = raised {
        return Err(e);
    }
    columns(py, &results)
}
