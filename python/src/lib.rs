//! # nnrobot-py
//!
//! The native module `nnrobot._nnrobot` of the Python package `nnrobot`
//! (`python/nnrobot/`, which re-exports it and adds the pure-Python parts):
//! the built-in scenarios and their resolved TOML, runs with their metrics
//! and logged samples as NumPy arrays, a scenario's controller and reference
//! to step from Python, the robot models, and Monte Carlo studies.
//!
//! **Key design decision:** the bindings add no simulation code of their
//! own. A run is `sim`'s loop with `sim-cli`'s recorders (and, for an output
//! folder, `sim-cli`'s [`Prepared::run_recording`](sim_cli::Prepared::run_recording)),
//! the metrics document is `sim-cli`'s [`RunSummary`](sim_cli::output::RunSummary),
//! a controller step is [`Controller::evaluate_and_step`](adaptive_ctrl::Controller::evaluate_and_step)
//! with the [`Sample`](adaptive_ctrl::Sample) the sampled loop builds; so
//! what Python sees is what the `sim` tool writes, bit for bit. Every input
//! is checked (shape, dtype, finiteness) before it reaches the libraries,
//! and every refusal is a Python exception that names the argument or the
//! scenario field.
#![deny(missing_docs)]
// Elementary functions come from `libm`, never the C library (clippy.toml).
#![deny(clippy::disallowed_methods)]

mod controller;
mod convert;
mod errors;
mod robot;
mod run;
mod scenario;
mod sweep;

use pyo3::prelude::*;

/// The native module (`nnrobot._nnrobot`).
#[pymodule]
fn _nnrobot(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("ScenarioError", py.get_type::<errors::ScenarioError>())?;
    m.add("ModelError", py.get_type::<errors::ModelError>())?;
    m.add_function(wrap_pyfunction!(scenario::scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::controllers, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::show, m)?)?;
    m.add_function(wrap_pyfunction!(run::run_raw, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<controller::Controller>()?;
    m.add_class::<controller::Reference>()?;
    m.add_class::<robot::Robot>()?;
    Ok(())
}
