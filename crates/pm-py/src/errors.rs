//! The one exception of the package, `pmctl.PmctlError`, and the mapping of every Rust
//! error (and every bad argument) onto it with the Rust message, which names the parameter.

use pm_model::ModelError;
use pm_sim::config::ConfigError;
use pm_sim::ScenarioError;
use pyo3::exceptions::PyValueError;
use pyo3::PyErr;

pyo3::create_exception!(
    pmctl,
    PmctlError,
    PyValueError,
    "Every error of pmctl: a refused parameter, an unknown scenario or key, a bad shape.\n\n\
     The message names the parameter."
);

/// A `PmctlError` with the given message, on one line (control characters of a quoted
/// name or value escaped).
pub fn err(msg: impl Into<String>) -> PyErr {
    let msg = msg.into();
    PmctlError::new_err(pm_sim::config::one_line(&msg).into_owned())
}

/// A model error as a `PmctlError`.
pub fn model(e: ModelError) -> PyErr {
    err(e.to_string())
}

/// A scenario error as a `PmctlError`.
pub fn scenario(e: ScenarioError) -> PyErr {
    err(e.to_string())
}

/// A configuration (TOML, override) error as a `PmctlError`.
pub fn config(e: ConfigError) -> PyErr {
    err(e.to_string())
}
