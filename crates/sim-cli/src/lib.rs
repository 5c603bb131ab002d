//! # sim-cli
//!
//! The `sim` command-line tool and what a run writes: the time-series CSV,
//! `summary.json`, the resolved `scenario.toml`, SVG figures and an offline
//! `index.html` ([`run_scenario`]).
//!
//! **Key design decision:** the `sim` library simulates and knows no file
//! format but its scenarios; this crate turns a run into files, through
//! `sim`'s [`Recorder`](sim::Recorder) seam, and holds the command line's
//! dependencies (clap, csv, plotters, serde_json). Every file is written
//! atomically: a temporary file beside it, renamed when complete.
#![deny(missing_docs)]
// Elementary functions come from `libm`, never the C library (clippy.toml).
#![deny(clippy::disallowed_methods)]

pub mod compare;
mod error;
pub mod estimate;
pub mod output;
pub mod progress;
pub mod report;
pub mod sweep;

pub use error::RunError;
pub use estimate::{Estimate, Limits};
pub use output::{Prepared, ProgressMode, RunOptions, RunReport, prepare, run_scenario};
