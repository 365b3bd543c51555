//! A second, independent collection path for the bit-identity test: the scenario is
//! run through `pm_control` with the plain records stored as they come, and the arrays
//! are built from them afterwards (not through the buffers `simulate` uses).

use pm_control::scenario::{run_scenario, Record, Scenario};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{arr1, arr2};
use crate::errors::{model, scenario};

/// FNV-1a over the little-endian bytes of `words`.
pub fn fnv1a(words: impl IntoIterator<Item = u64>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for w in words {
        for b in w.to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

/// The words hashed per period: bits of `t`, `θ`, `θ̇`, `θ*`, `Δp` (joints) and the
/// pressures (muscles), the order of the `golden_dump` example's lines.
pub fn record_words(r: &Record<f64>, joints: usize, muscles: usize) -> Vec<u64> {
    let mut w = vec![r.t.to_bits()];
    for v in [&r.theta, &r.dtheta, &r.theta_ref, &r.command] {
        w.extend(v[..joints].iter().map(|x| x.to_bits()));
    }
    w.extend(r.pressure[..muscles].iter().map(|x| x.to_bits()));
    w
}

/// Runs the built-in `name` in f64 and returns `t`, `theta`, `dtheta`, `theta_ref`,
/// `dtheta_ref`, `ddtheta_ref`, `dp`, `perturbation`, `pressure` and the FNV-1a
/// `checksum` (hex) of the records.
#[pyfunction]
#[pyo3(name = "_debug_run_checksum")]
pub fn debug_run_checksum<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyDict>> {
    let sc = Scenario::by_name(name).map_err(scenario)?;
    let records = py
        .detach(move || {
            let mut v: Vec<Record<f64>> = Vec::new();
            run_scenario::<f64, _>(&sc, |r| v.push(*r)).map(|_| v)
        })
        .map_err(model)?;
    let (j, m) = (sc.joints(), sc.muscles());
    let col = |f: &dyn Fn(&Record<f64>) -> &[f64], k: usize| -> Vec<f64> {
        records.iter().flat_map(|r| f(r)[..k].to_vec()).collect()
    };
    let d = PyDict::new(py);
    d.set_item("t", arr1(py, records.iter().map(|r| r.t).collect()))?;
    d.set_item("theta", arr2(py, col(&|r| &r.theta, j), j)?)?;
    d.set_item("dtheta", arr2(py, col(&|r| &r.dtheta, j), j)?)?;
    d.set_item("theta_ref", arr2(py, col(&|r| &r.theta_ref, j), j)?)?;
    d.set_item("dtheta_ref", arr2(py, col(&|r| &r.dtheta_ref, j), j)?)?;
    d.set_item("ddtheta_ref", arr2(py, col(&|r| &r.ddtheta_ref, j), j)?)?;
    d.set_item("dp", arr2(py, col(&|r| &r.command, j), j)?)?;
    d.set_item("perturbation", arr2(py, col(&|r| &r.perturbation, j), j)?)?;
    d.set_item("pressure", arr2(py, col(&|r| &r.pressure, m), m)?)?;
    let sum = fnv1a(records.iter().flat_map(|r| record_words(r, j, m)));
    d.set_item("checksum", format!("{sum:016x}"))?;
    Ok(d)
}
