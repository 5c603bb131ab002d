//! The Python exceptions and the mapping of the libraries' errors onto them.
//!
//! - [`ScenarioError`] (a `ValueError`): a scenario, a study, a `set`
//!   override or a run's options refused; the message is the Rust error's,
//!   which names the field (`controller.nn1.k[0]`, `sim.duration`,
//!   `vary[2].hi`).
//! - [`ModelError`] (a `ValueError`): a robot model refused (its
//!   parameters, a URDF file or text, a point the inverse kinematics cannot
//!   reach); the message names the parameter, link or joint.
//! - `OSError`: a file that cannot be written (the message names it).
//! - `ValueError`: an argument of the wrong shape, dtype or with a
//!   non-finite value (the message names the argument and the expected
//!   shape), from [`convert`](crate::convert).

use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    nnrobot,
    ScenarioError,
    PyValueError,
    "A scenario, a study, a `set` override or a run's options were refused; the message names the field (e.g. `controller.nn1.k[0]`)."
);

pyo3::create_exception!(
    nnrobot,
    ModelError,
    PyValueError,
    "A robot model was refused (its parameters, a URDF file or text), or its inverse kinematics refused a point; the message names the parameter, link or joint."
);

/// A refused scenario.
pub(crate) fn scenario_error(e: &sim::ScenarioError) -> PyErr {
    ScenarioError::new_err(e.to_string())
}

/// A refused robot model.
pub(crate) fn model_error(e: &robot_model::ModelError) -> PyErr {
    ModelError::new_err(e.to_string())
}

/// An error of the simulation library.
pub(crate) fn sim_error(e: &sim::SimError) -> PyErr {
    use sim::SimError as E;
    match e {
        E::Scenario(s) => scenario_error(s),
        E::Kinematics { .. } => ModelError::new_err(e.to_string()),
        E::Io(_) | E::File { .. } => PyOSError::new_err(e.to_string()),
        E::InvalidParameter { .. }
        | E::DimensionMismatch { .. }
        | E::InvalidCount { .. }
        | E::UnknownName { .. } => ScenarioError::new_err(e.to_string()),
        _ => PyRuntimeError::new_err(e.to_string()),
    }
}

/// An error of a run that writes its outputs.
pub(crate) fn run_error(e: &sim_cli::RunError) -> PyErr {
    match e {
        sim_cli::RunError::Sim(s) => sim_error(s),
        other => ScenarioError::new_err(other.to_string()),
    }
}

/// An error of a study.
pub(crate) fn sweep_error(e: &sim_cli::sweep::SweepCliError) -> PyErr {
    use sim_cli::sweep::SweepCliError as E;
    match e {
        E::Sim(s) => sim_error(s),
        E::Pool { .. } => PyRuntimeError::new_err(e.to_string()),
        other => ScenarioError::new_err(other.to_string()),
    }
}

/// A `ValueError` for argument `name`.
pub(crate) fn arg_error(name: &str, message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{name}: {message}"))
}
