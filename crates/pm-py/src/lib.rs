//! `pmctl._pmctl`: the Python extension of the `pmctl` package.
//!
//! A thin binding: every computation runs in the Rust core (`pm-model`, `pm-control`);
//! this crate converts arguments, releases the GIL around whole runs and sweeps, and
//! returns numpy arrays. The Python-facing API (`pmctl.simulate`, `pmctl.sweep`, the
//! `Result` classes) is in `python/pmctl`.

mod controllers;
mod convert;
mod debug;
mod errors;
mod models;
mod simulate;

use pyo3::prelude::*;

/// Rust core of pmctl: models, controllers and the closed loop.
#[pymodule]
fn _pmctl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("PmctlError", py.get_type::<errors::PmctlError>())?;
    m.add_function(wrap_pyfunction!(simulate::scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::controllers, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::scenario_toml, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::scenario_parameters, m)?)?;
    m.add_function(wrap_pyfunction!(controllers::fuzzy_bandwidth, m)?)?;
    m.add_function(wrap_pyfunction!(debug::debug_run_checksum, m)?)?;
    m.add_class::<simulate::LoadedScenario>()?;
    m.add_class::<models::Muscle>()?;
    m.add_class::<models::HangingMass>()?;
    m.add_class::<models::OneJointLimb>()?;
    m.add_class::<models::Arm2>()?;
    m.add_class::<controllers::SmcController>()?;
    m.add_class::<controllers::FsmcController>()?;
    m.add_class::<controllers::IsmcController>()?;
    m.add_class::<controllers::Smc1Controller>()?;
    m.add_class::<controllers::PidController>()?;
    m.add_class::<controllers::StateFeedbackController>()?;
    Ok(())
}
