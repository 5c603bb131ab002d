//! The logged time series: its column layout, the CSV recorder and the
//! in-memory recorder the figures are drawn from.
//!
//! Both recorders keep the rows `docs/paper-scenario.md` prescribes: every
//! `log_every`-th sample (`k mod log_every == 0`) plus the last sample
//! `k = N - 1`. A row is written only if every value in it is finite, so a
//! diverging run leaves a valid CSV of complete, finite rows.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::output::atomic::AtomicFile;
use sim::SimError;
use sim::record::{Recorder, SampleRecord};

/// The columns of a time-series row (see the [module docs](crate::output)).
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    names: Vec<String>,
    dof: usize,
    task_dim: usize,
    n_summaries: usize,
}

impl Columns {
    /// The layout for a robot with these joint and task-axis names and these
    /// sub-controller names (one per adaptive summary).
    pub fn new(joints: &[&str], axes: &[&str], controllers: &[String]) -> Self {
        let mut names = vec!["t".to_string()];
        let mut add = |prefix: &str, list: &[&str], suffix: &str| {
            for n in list {
                names.push(format!("{prefix}{n}{suffix}"));
            }
        };
        add("q_", joints, "");
        add("qd_", joints, "");
        add("q_d_", joints, "");
        add("qd_d_", joints, "");
        add("", axes, "");
        add("", axes, "_d");
        add("e_", joints, "");
        add("e_p_", axes, "");
        add("u_", joints, "");
        for c in controllers {
            names.push(format!("eps_hat_{c}"));
        }
        for c in controllers {
            names.push(format!("theta_norm_{c}"));
        }
        Self {
            names,
            dof: joints.len(),
            task_dim: axes.len(),
            n_summaries: controllers.len(),
        }
    }

    /// Column names, in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Number of joints of the layout.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Dimension of the task space of the layout.
    pub fn task_dim(&self) -> usize {
        self.task_dim
    }

    /// Number of columns.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether there are no columns (never: `t` is always there).
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Index of a column by name.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Write the row of sample `s` into `out` (length [`len`](Self::len));
    /// `false` if a value is not finite (or the record does not fit the
    /// layout), in which case the row must not be used.
    pub fn fill(&self, s: &SampleRecord<'_>, out: &mut [f64]) -> bool {
        let (n, m) = (self.dof, self.task_dim);
        if s.q.len() != n
            || s.qd.len() != n
            || s.q_d.len() != n
            || s.qd_d.len() != n
            || s.u.len() != n
            || s.p.len() != m
            || s.p_d.len() != m
            || s.summaries.len() != self.n_summaries
            || out.len() != self.names.len()
        {
            return false;
        }
        let mut i = 0;
        let mut put = |v: f64| {
            out[i] = v;
            i += 1;
        };
        put(s.t);
        s.q.iter().for_each(|&v| put(v));
        s.qd.iter().for_each(|&v| put(v));
        s.q_d.iter().for_each(|&v| put(v));
        s.qd_d.iter().for_each(|&v| put(v));
        s.p.iter().for_each(|&v| put(v));
        s.p_d.iter().for_each(|&v| put(v));
        s.q.iter().zip(s.q_d).for_each(|(&a, &b)| put(a - b));
        s.p.iter().zip(s.p_d).for_each(|(&a, &b)| put(a - b));
        s.u.iter().for_each(|&v| put(v));
        s.summaries.iter().for_each(|x| put(x.eps_hat));
        s.summaries.iter().for_each(|x| put(x.weight_norm));
        out.iter().all(|v| v.is_finite())
    }
}

/// Whether sample `k` of `n` is a logged row.
#[inline]
pub fn is_logged(k: u64, n_samples: u64, log_every: u64) -> bool {
    k.is_multiple_of(log_every.max(1)) || k + 1 == n_samples
}

/// Append `v` to `buf` so that it parses back to the same `f64`: plain
/// decimal for moderate magnitudes, scientific notation otherwise.
pub fn push_f64(buf: &mut String, v: f64) {
    let a = v.abs();
    // Both forms are Rust's shortest round-trip representations.
    let _ = if v == 0.0 || (1e-5..1e16).contains(&a) {
        write!(buf, "{v}")
    } else {
        write!(buf, "{v:e}")
    };
}

/// Formats the logged rows of a run as CSV lines (the header first).
#[derive(Debug, Clone)]
pub struct CsvLines {
    columns: Columns,
    row: Vec<f64>,
    line: String,
    log_every: u64,
    skipped: u64,
}

impl CsvLines {
    /// Lines of `columns`, one every `log_every` samples (plus the last).
    pub fn new(columns: Columns, log_every: u64) -> Self {
        Self {
            row: vec![0.0; columns.len()],
            line: String::with_capacity(32 * columns.len()),
            columns,
            log_every,
            skipped: 0,
        }
    }

    /// The header line, with its newline.
    pub fn header(&self) -> String {
        let mut h = self.columns.names().join(",");
        h.push('\n');
        h
    }

    /// Sample `s`'s line with its newline, if it is a logged row and every
    /// value in it is finite (a logged row that is not counts as skipped).
    /// Does not allocate.
    pub fn line(&mut self, s: &SampleRecord<'_>) -> Option<&str> {
        if !is_logged(s.k, s.n_samples, self.log_every) {
            return None;
        }
        if !self.columns.fill(s, &mut self.row) {
            self.skipped += 1;
            return None;
        }
        self.line.clear();
        for (i, &v) in self.row.iter().enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            push_f64(&mut self.line, v);
        }
        self.line.push('\n');
        Some(&self.line)
    }

    /// Whether sample `k` of `n_samples` is a logged row.
    pub fn is_logged(&self, k: u64, n_samples: u64) -> bool {
        is_logged(k, n_samples, self.log_every)
    }
}

/// Writes `timeseries.csv` as the run goes (atomically: the file appears
/// when [`commit`](Self::commit) is called, also after a divergence or an
/// interruption).
#[derive(Debug)]
pub struct CsvRecorder {
    file: AtomicFile,
    lines: CsvLines,
    rows: u64,
}

impl CsvRecorder {
    /// Create the file and write the header.
    pub fn create(path: &Path, columns: Columns, log_every: u64) -> Result<Self, SimError> {
        let lines = CsvLines::new(columns, log_every);
        let mut file = AtomicFile::create(path)?;
        file.write_all(lines.header().as_bytes())?;
        Ok(Self {
            file,
            lines,
            rows: 0,
        })
    }

    /// Rows written so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Logged samples dropped because a value was not finite.
    pub fn skipped(&self) -> u64 {
        self.lines.skipped
    }

    /// Flush and move the file into place.
    pub fn commit(self) -> Result<PathBuf, SimError> {
        self.file.commit()
    }
}

impl Recorder for CsvRecorder {
    fn wants_summaries(&self, k: u64, n_samples: u64) -> bool {
        self.lines.is_logged(k, n_samples)
    }

    fn record(&mut self, s: &SampleRecord<'_>) -> Result<(), SimError> {
        if let Some(line) = self.lines.line(s) {
            self.file.write_all(line.as_bytes())?;
            self.rows += 1;
        }
        Ok(())
    }
}

/// Formats the rows as [`CsvRecorder`] does and counts them and their
/// bytes, writing nothing (the trial run of an estimate).
#[derive(Debug, Clone)]
pub struct CsvSizer {
    lines: CsvLines,
    /// Rows formatted.
    pub rows: u64,
    /// Their bytes, newlines included.
    pub bytes: u64,
}

impl CsvSizer {
    /// A sizer for the rows of `columns` every `log_every` samples.
    pub fn new(columns: Columns, log_every: u64) -> Self {
        Self {
            lines: CsvLines::new(columns, log_every),
            rows: 0,
            bytes: 0,
        }
    }

    /// The header's bytes.
    pub fn header_bytes(&self) -> u64 {
        self.lines.header().len() as u64
    }
}

impl Recorder for CsvSizer {
    fn wants_summaries(&self, k: u64, n_samples: u64) -> bool {
        self.lines.is_logged(k, n_samples)
    }

    fn record(&mut self, s: &SampleRecord<'_>) -> Result<(), SimError> {
        if let Some(line) = self.lines.line(s) {
            self.bytes += line.len() as u64;
            self.rows += 1;
        }
        Ok(())
    }
}

/// Keeps the logged rows in memory (column-major) for the figures.
///
/// At most `capacity` rows are kept: when full, every other row is dropped
/// and only every second logged row is kept from then on (deterministic
/// decimation); the last sample is always kept.
#[derive(Debug, Clone)]
pub struct SeriesRecorder {
    columns: Columns,
    data: Vec<Vec<f64>>,
    row: Vec<f64>,
    last: Option<Vec<f64>>,
    log_every: u64,
    stride: u64,
    logged: u64,
    capacity: usize,
}

impl SeriesRecorder {
    /// An empty series for `columns`, keeping at most `capacity` (>= 2) rows.
    pub fn new(columns: Columns, log_every: u64, capacity: usize) -> Self {
        Self {
            data: vec![Vec::new(); columns.len()],
            row: vec![0.0; columns.len()],
            columns,
            last: None,
            log_every,
            stride: 1,
            logged: 0,
            capacity: capacity.max(2),
        }
    }

    /// The layout.
    pub fn columns(&self) -> &Columns {
        &self.columns
    }

    /// Number of rows kept.
    pub fn len(&self) -> usize {
        self.data.first().map_or(0, Vec::len) + usize::from(self.last.is_some())
    }

    /// Whether no row was kept.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values of column `name`, in time order (empty if unknown).
    pub fn column(&self, name: &str) -> Vec<f64> {
        match self.columns.index(name) {
            Some(i) => {
                let mut v = self.data[i].clone();
                if let Some(last) = &self.last {
                    v.push(last[i]);
                }
                v
            }
            None => Vec::new(),
        }
    }

    fn decimate(&mut self) {
        for col in &mut self.data {
            let mut i = 0;
            col.retain(|_| {
                let keep = i % 2 == 0;
                i += 1;
                keep
            });
        }
        self.stride = self.stride.saturating_mul(2);
    }
}

impl Recorder for SeriesRecorder {
    fn wants_summaries(&self, k: u64, n_samples: u64) -> bool {
        is_logged(k, n_samples, self.log_every)
    }

    fn record(&mut self, s: &SampleRecord<'_>) -> Result<(), SimError> {
        if !is_logged(s.k, s.n_samples, self.log_every) {
            return Ok(());
        }
        if !self.columns.fill(s, &mut self.row) {
            return Ok(());
        }
        if s.k + 1 == s.n_samples {
            self.last = Some(self.row.clone());
            return Ok(());
        }
        let index = self.logged;
        self.logged += 1;
        if !index.is_multiple_of(self.stride) {
            return Ok(());
        }
        if self.data[0].len() + 1 >= self.capacity {
            self.decimate();
            if !index.is_multiple_of(self.stride) {
                return Ok(());
            }
        }
        for (col, &v) in self.data.iter_mut().zip(&self.row) {
            col.push(v);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    // Law: numbers are written so that they parse back bit-identically; the
    // logged rows are k mod log_every == 0 plus the last; the in-memory
    // series never exceeds its capacity and keeps time order.
    use super::*;

    #[test]
    fn numbers_round_trip() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -2.5e-7,
            1e-300,
            f64::MAX,
            f64::MIN_POSITIVE,
            0.1 + 0.2,
            123456789.123,
            1e16,
            -9.99e15,
        ] {
            let mut s = String::new();
            push_f64(&mut s, v);
            assert_eq!(
                s.parse::<f64>().unwrap().to_bits(),
                v.to_bits(),
                "{v} -> {s}"
            );
        }
    }

    #[test]
    fn logged_rows() {
        let rows: Vec<u64> = (0..250).filter(|&k| is_logged(k, 250, 100)).collect();
        assert_eq!(rows, vec![0, 100, 200, 249]);
        let rows: Vec<u64> = (0..201).filter(|&k| is_logged(k, 201, 100)).collect();
        assert_eq!(rows, vec![0, 100, 200]);
    }

    #[test]
    fn series_decimates_within_capacity() {
        let cols = Columns::new(&["a"], &["x"], &[]);
        let mut rec = SeriesRecorder::new(cols, 1, 10);
        let n = 1000;
        for k in 0..n {
            let v = [k as f64];
            let s = SampleRecord {
                k,
                n_samples: n,
                t: k as f64,
                q: &v,
                qd: &v,
                q_d: &v,
                qd_d: &v,
                p: &v,
                p_d: &v,
                u: &v,
                summaries: &[],
            };
            rec.record(&s).unwrap();
            assert!(rec.len() <= 10);
        }
        let t = rec.column("t");
        assert!(t.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(t[0], 0.0);
        assert_eq!(*t.last().unwrap(), (n - 1) as f64);
        assert!(t.len() >= 5);
    }
}
