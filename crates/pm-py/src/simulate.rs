//! Scenarios from Python (built-in names, dicts, TOML files), the closed-loop run with
//! its records collected into preallocated buffers, and the parallel coefficient sweep.

use std::path::PathBuf;

use pm_control::config::ScenarioError;
use pm_control::metrics::Metrics;
use pm_control::scenario::{
    run_scenario, run_scenario_with, ControllerKind, Outcome, PlantSpec, Record, Scenario, ScenarioName,
};
use pm_model::kinematics::Planar2Link;
use pm_model::muscle::{PRESSURE_MAX_KPA, PRESSURE_MIN_KPA};
use pm_model::{ModelError, Real};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use rayon::prelude::*;
use toml::Value;

use crate::convert::{arr1, arr2, arr3, to_toml};
use crate::errors::{err, model, scenario};

/// Loads a scenario: a built-in name, a dict in the TOML structure, or a path to a TOML
/// file (a `str` ending in `.toml` or any `os.PathLike`).
pub fn resolve(obj: &Bound<'_, PyAny>) -> PyResult<Scenario> {
    if let Ok(loaded) = obj.cast::<LoadedScenario>() {
        return Ok(loaded.get().sc);
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut value = to_toml(d.as_any(), "")?;
        if let Value::Table(t) = &mut value {
            t.entry("name").or_insert_with(|| Value::String("custom".into()));
        }
        let sc: Scenario =
            value.try_into().map_err(|e: toml::de::Error| err(format!("bad scenario: {}", e.message().trim())))?;
        sc.validate().map_err(model)?;
        return Ok(sc);
    }
    if let Ok(s) = obj.cast::<PyString>() {
        let s: String = s.extract()?;
        let s = s.as_str();
        if ScenarioName::parse(s).is_some() || !s.ends_with(".toml") {
            return Scenario::by_name(s).map_err(scenario);
        }
        return from_file(PathBuf::from(s));
    }
    if obj.hasattr("__fspath__")? {
        let p: PathBuf = obj.extract().map_err(|_| err("scenario path must be a str path"))?;
        return from_file(p);
    }
    Err(err("scenario must be a built-in name, a dict, or a path to a .toml file"))
}

fn from_file(path: PathBuf) -> PyResult<Scenario> {
    let text = std::fs::read_to_string(&path)
        .map_err(|e| err(format!("cannot read scenario file `{}`: {e}", path.display())))?;
    Scenario::from_toml(&text).map_err(|e| err(format!("{}: {e}", path.display())))
}

fn switch_controller(sc: Scenario, name: &str) -> PyResult<Scenario> {
    let Some(kind) = ControllerKind::parse(name) else {
        let all: Vec<&str> = ControllerKind::ALL.iter().map(|k| k.as_str()).collect();
        return Err(err(format!("unknown controller `{name}`; controllers: {}", all.join(", "))));
    };
    if !sc.accepts(kind) {
        let ok: Vec<&str> = ControllerKind::ALL.iter().filter(|k| sc.accepts(**k)).map(|k| k.as_str()).collect();
        return Err(err(format!(
            "controller `{name}` is not applicable to scenario `{}`; it accepts: {}",
            sc.name,
            ok.join(", ")
        )));
    }
    sc.with_controller(kind).map_err(model)
}

/// Applies one override `key = value` through `Scenario::set`. A trailing underscore is
/// dropped so that Python keywords can be passed (`lambda_=10` sets `lambda`).
pub fn apply_override(sc: &mut Scenario, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
    let key = key.strip_suffix('_').unwrap_or(key);
    if value.is_none() {
        return Err(err(format!("`{key}`: None is not a value")));
    }
    let v = to_toml(value, key)?;
    sc.set(key, v).map_err(|e| match e {
        // Model errors name the leaf (`k[0]`); say which override caused it.
        ScenarioError::Model(m) if !m.parameter().contains(key) => err(format!("`{key}`: {m}")),
        other => scenario(other),
    })
}

/// A resolved scenario, ready to run (the extension's handle; `pmctl.simulate` and
/// `pmctl.sweep` build one).
#[pyclass(frozen, module = "pmctl._pmctl")]
pub struct LoadedScenario {
    sc: Scenario,
}

#[derive(Copy, Clone)]
enum Precision {
    F64,
    F32,
}

/// Records of a run, collected into buffers preallocated for the whole run.
struct Columns {
    joints: usize,
    muscles: usize,
    compare: bool,
    t: Vec<f64>,
    theta: Vec<f64>,
    dtheta: Vec<f64>,
    theta_ref: Vec<f64>,
    dtheta_ref: Vec<f64>,
    ddtheta_ref: Vec<f64>,
    error: Vec<f64>,
    dp: Vec<f64>,
    perturbation: Vec<f64>,
    surface: Vec<f64>,
    equivalent: Vec<f64>,
    switching: Vec<f64>,
    bandwidth: Vec<f64>,
    gain: Vec<f64>,
    integral: Vec<f64>,
    at_stop: Vec<bool>,
    pressure: Vec<f64>,
    saturated: Vec<bool>,
    heat_scale: Vec<f64>,
    faults: Vec<u8>,
    reference_fault: Vec<bool>,
    a_hat: Vec<f64>,
    a: Vec<f64>,
    g_hat: Vec<f64>,
    g: Vec<f64>,
    end_effector: Vec<f64>,
    end_effector_ref: Vec<f64>,
}

#[inline]
fn f<T: Real>(x: &[T]) -> impl Iterator<Item = f64> + '_ {
    x.iter().map(|v| v.to_f64())
}

impl Columns {
    fn new(sc: &Scenario, compare: bool) -> Self {
        let n = sc.periods();
        let (j, m) = (sc.joints(), sc.muscles());
        let v = |k: usize| Vec::with_capacity(n * k);
        let c = |k: usize| if compare { Vec::with_capacity(n * k) } else { Vec::new() };
        Self {
            joints: j,
            muscles: m,
            compare,
            t: v(1),
            theta: v(j),
            dtheta: v(j),
            theta_ref: v(j),
            dtheta_ref: v(j),
            ddtheta_ref: v(j),
            error: v(j),
            dp: v(j),
            perturbation: v(j),
            surface: v(j),
            equivalent: v(j),
            switching: v(j),
            bandwidth: v(j),
            gain: v(j),
            integral: v(j),
            at_stop: Vec::with_capacity(n * j),
            pressure: v(m),
            saturated: Vec::with_capacity(n * m),
            heat_scale: v(m),
            faults: Vec::with_capacity(n),
            reference_fault: Vec::with_capacity(n),
            a_hat: c(2),
            a: c(2),
            g_hat: c(4),
            g: c(4),
            end_effector: Vec::new(),
            end_effector_ref: Vec::new(),
        }
    }

    #[inline]
    fn push<T: Real>(&mut self, r: &Record<T>) {
        let (j, m) = (self.joints, self.muscles);
        self.t.push(r.t.to_f64());
        self.theta.extend(f(&r.theta[..j]));
        self.dtheta.extend(f(&r.dtheta[..j]));
        self.theta_ref.extend(f(&r.theta_ref[..j]));
        self.dtheta_ref.extend(f(&r.dtheta_ref[..j]));
        self.ddtheta_ref.extend(f(&r.ddtheta_ref[..j]));
        for i in 0..j {
            self.error.push(r.theta[i].to_f64() - r.theta_ref[i].to_f64());
        }
        self.dp.extend(f(&r.command[..j]));
        self.perturbation.extend(f(&r.perturbation[..j]));
        self.surface.extend(f(&r.surface[..j]));
        self.equivalent.extend(f(&r.equivalent[..j]));
        self.switching.extend(f(&r.switching[..j]));
        self.bandwidth.extend(f(&r.bandwidth[..j]));
        self.gain.extend(f(&r.gain[..j]));
        self.integral.extend(f(&r.integral[..j]));
        self.at_stop.extend_from_slice(&r.at_stop[..j]);
        self.pressure.extend(f(&r.pressure[..m]));
        self.saturated.extend_from_slice(&r.saturated[..m]);
        self.heat_scale.extend(f(&r.heat_scale[..m]));
        self.faults.push(r.faults);
        self.reference_fault.push(r.reference_fault);
        if self.compare {
            match &r.model_error {
                Some(c) => {
                    self.a_hat.extend(f(&c.a_hat));
                    self.a.extend(f(&c.a));
                    self.g_hat.extend(f(&c.g_hat));
                    self.g.extend(f(&c.g));
                }
                None => {
                    self.a_hat.extend([f64::NAN; 2]);
                    self.a.extend([f64::NAN; 2]);
                    self.g_hat.extend([f64::NAN; 4]);
                    self.g.extend([f64::NAN; 4]);
                }
            }
        }
    }

    /// Forward kinematics of `θ` and `θ*` for the arm.
    fn finish(&mut self) {
        if self.joints != 2 {
            return;
        }
        let kin = Planar2Link::<f64>::default();
        let fk = |q: &[f64]| {
            let p = kin.forward(&nalgebra::Vector2::new(q[0], q[1]));
            [p[0], p[1]]
        };
        self.end_effector = self.theta.chunks_exact(2).flat_map(fk).collect();
        self.end_effector_ref = self.theta_ref.chunks_exact(2).flat_map(fk).collect();
    }
}

/// Largest record buffer `run` allocates (bytes); longer runs are refused, not attempted.
const MAX_RECORD_BYTES: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;

/// Refuses runs whose records would not fit in memory (the buffers are preallocated).
fn check_record_size(sc: &Scenario, compare: bool) -> PyResult<()> {
    let periods = sc.sim.duration / sc.sim.dt;
    let (j, m) = (sc.joints() as f64, sc.muscles() as f64);
    let row = 8.0 * (1.0 + 13.0 * j + 2.0 * m) + j + m + 2.0 + if compare { 96.0 } else { 0.0 };
    let bytes = periods * row;
    if bytes.is_finite() && bytes <= MAX_RECORD_BYTES {
        return Ok(());
    }
    Err(err(format!(
        "`duration`/`dt`: {periods:.3e} periods would need {:.1} GiB of records (limit {:.0} GiB); \
         shorten the run or use `sweep` (metrics only)",
        bytes / 1024f64.powi(3),
        MAX_RECORD_BYTES / 1024f64.powi(3)
    )))
}

/// The pressure limits the controller applies (kPa).
fn pressure_limits(sc: &Scenario) -> [f64; 2] {
    sc.pressure_limits()
}

/// The simulated muscle sets: one for the hanging mass and the limb, shoulder and elbow for the arm.
fn coefficient_sets(sc: &Scenario) -> Vec<[f64; 8]> {
    let (n, sets) = sc.coefficient_sets();
    sets[..n].to_vec()
}

/// Metrics as a dict: per-joint lists of `joints` floats, scalars, counts and `diverged`.
pub fn metrics_dict<'py>(
    py: Python<'py>,
    m: &Metrics<2>,
    joints: usize,
    diverged: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let per = |v: &[f64; 2]| v[..joints].to_vec();
    d.set_item("max_error", per(&m.max_error))?;
    d.set_item("rms_error", per(&m.rms_error))?;
    d.set_item("max_error_total", per(&m.max_error_total))?;
    d.set_item("iae", per(&m.iae))?;
    d.set_item("effort_rms", per(&m.effort_rms))?;
    d.set_item("chattering", per(&m.chattering))?;
    d.set_item("time_at_joint_stop", per(&m.time_at_joint_stop))?;
    d.set_item("time_at_pressure_limit", m.time_at_pressure_limit)?;
    d.set_item("time_outside_valid_pressure", m.time_outside_valid_pressure)?;
    d.set_item("transient", m.transient)?;
    d.set_item("duration", m.duration)?;
    d.set_item("fault_periods", m.fault_periods)?;
    d.set_item("reference_fault_periods", m.reference_fault_periods)?;
    d.set_item("periods", m.periods)?;
    d.set_item("diverged", diverged)?;
    Ok(d)
}

const PER_JOINT: [&str; 7] =
    ["max_error", "rms_error", "max_error_total", "iae", "effort_rms", "chattering", "time_at_joint_stop"];

fn per_joint(m: &Metrics<2>, key: &str) -> [f64; 2] {
    match key {
        "max_error" => m.max_error,
        "rms_error" => m.rms_error,
        "max_error_total" => m.max_error_total,
        "iae" => m.iae,
        "effort_rms" => m.effort_rms,
        "chattering" => m.chattering,
        _ => m.time_at_joint_stop,
    }
}

impl LoadedScenario {
    fn precision(p: &str) -> PyResult<Precision> {
        match p {
            "f64" | "float64" => Ok(Precision::F64),
            "f32" | "float32" => Ok(Precision::F32),
            _ => Err(err(format!("precision must be \"f64\" or \"f32\", got {p:?}"))),
        }
    }
}

#[pymethods]
impl LoadedScenario {
    /// Resolves `scenario` and applies, in order, the controller switch, the noise level,
    /// the seed and the overrides (`Scenario::set`).
    #[staticmethod]
    #[pyo3(signature = (scenario, controller=None, noise_dbw=None, seed=None, overrides=None))]
    fn load(
        scenario: &Bound<'_, PyAny>,
        controller: Option<&str>,
        noise_dbw: Option<f64>,
        seed: Option<&Bound<'_, PyAny>>,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut sc = resolve(scenario)?;
        if let Some(c) = controller {
            sc = switch_controller(sc, c)?;
        }
        if let Some(n) = noise_dbw {
            sc.set("noise_dbw", Value::Float(n)).map_err(crate::errors::scenario)?;
        }
        if let Some(s) = seed {
            sc.sim.seed = s.extract::<u64>().map_err(|_| err("`seed` must be an integer in [0, 2**64)"))?;
        }
        if let Some(o) = overrides {
            for (k, v) in o.iter() {
                let key: String = k.extract().map_err(|_| err("override keys must be strings"))?;
                apply_override(&mut sc, &key, &v)?;
            }
        }
        Ok(Self { sc })
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.sc.name.as_str().to_string()
    }

    /// The controller's name (`smc`, `fsmc`, …).
    #[getter]
    fn controller(&self) -> &'static str {
        self.sc.controller.kind().as_str()
    }

    /// Joints of the plant.
    #[getter]
    fn joints(&self) -> usize {
        self.sc.joints()
    }

    /// Muscles (groups) of the plant.
    #[getter]
    fn muscles(&self) -> usize {
        self.sc.muscles()
    }

    /// The scenario as TOML.
    fn to_toml(&self) -> String {
        self.sc.to_toml()
    }

    /// Every parameter path.
    fn parameter_paths(&self) -> Vec<String> {
        self.sc.parameter_paths()
    }

    /// This scenario with its muscle sets drawn within `±spread` of nominal (draw `index`).
    fn drawn(&self, spread: f64, seed: u64, index: u64) -> PyResult<Self> {
        Ok(Self { sc: self.sc.with_drawn_coefficients(spread, seed, index).map_err(model)? })
    }

    /// Runs the closed loop (GIL released) and returns every record as arrays.
    #[pyo3(signature = (compare_model=false, precision="f64"))]
    fn run<'py>(&self, py: Python<'py>, compare_model: bool, precision: &str) -> PyResult<Bound<'py, PyDict>> {
        let prec = Self::precision(precision)?;
        let sc = self.sc;
        let is_arm = matches!(sc.plant, PlantSpec::Arm2 { .. });
        let compare = compare_model && is_arm;
        check_record_size(&sc, compare)?;
        let (cols, outcome) = py
            .detach(move || -> Result<(Columns, Outcome), ModelError> {
                let mut cols = Columns::new(&sc, compare);
                let out = match prec {
                    Precision::F64 => run_scenario_with::<f64, _>(&sc, compare, |r| cols.push(r))?,
                    Precision::F32 => run_scenario_with::<f32, _>(&sc, compare, |r| cols.push(r))?,
                };
                cols.finish();
                Ok((cols, out))
            })
            .map_err(model)?;
        let (j, m) = (cols.joints, cols.muscles);
        let d = PyDict::new(py);
        d.set_item("scenario", sc.name.as_str())?;
        d.set_item("controller", sc.controller.kind().as_str())?;
        d.set_item("joints", j)?;
        d.set_item("muscles", m)?;
        d.set_item("dt", sc.sim.dt)?;
        d.set_item("t", arr1(py, cols.t))?;
        d.set_item("theta", arr2(py, cols.theta, j)?)?;
        d.set_item("dtheta", arr2(py, cols.dtheta, j)?)?;
        d.set_item("theta_ref", arr2(py, cols.theta_ref, j)?)?;
        d.set_item("dtheta_ref", arr2(py, cols.dtheta_ref, j)?)?;
        d.set_item("ddtheta_ref", arr2(py, cols.ddtheta_ref, j)?)?;
        d.set_item("error", arr2(py, cols.error, j)?)?;
        d.set_item("dp", arr2(py, cols.dp, j)?)?;
        d.set_item("perturbation", arr2(py, cols.perturbation, j)?)?;
        d.set_item("pressure", arr2(py, cols.pressure, m)?)?;
        d.set_item("saturated", arr2(py, cols.saturated, m)?)?;
        let diag = PyDict::new(py);
        diag.set_item("surface", arr2(py, cols.surface, j)?)?;
        diag.set_item("equivalent", arr2(py, cols.equivalent, j)?)?;
        diag.set_item("switching", arr2(py, cols.switching, j)?)?;
        diag.set_item("bandwidth", arr2(py, cols.bandwidth, j)?)?;
        diag.set_item("gain", arr2(py, cols.gain, j)?)?;
        diag.set_item("integral", arr2(py, cols.integral, j)?)?;
        diag.set_item("faults", arr1(py, cols.faults))?;
        diag.set_item("at_stop", arr2(py, cols.at_stop, j)?)?;
        diag.set_item("reference_fault", arr1(py, cols.reference_fault))?;
        diag.set_item("heat_scale", arr2(py, cols.heat_scale, m)?)?;
        d.set_item("diagnostics", diag)?;
        d.set_item("metrics", metrics_dict(py, &outcome.metrics, j, outcome.diverged)?)?;
        match sc.theorem_bound() {
            Some(b) => d.set_item("bound", arr1(py, b[..j].to_vec()))?,
            None => d.set_item("bound", py.None())?,
        }
        d.set_item("pressure_limits", arr1(py, pressure_limits(&sc).to_vec()))?;
        d.set_item("valid_pressure_range", (PRESSURE_MIN_KPA, PRESSURE_MAX_KPA))?;
        d.set_item("uncertainty", outcome.uncertainty)?;
        if compare {
            let mc = PyDict::new(py);
            mc.set_item("a_hat", arr2(py, cols.a_hat, 2)?)?;
            mc.set_item("a", arr2(py, cols.a, 2)?)?;
            mc.set_item("g_hat", arr3(py, cols.g_hat, 2, 2)?)?;
            mc.set_item("g", arr3(py, cols.g, 2, 2)?)?;
            d.set_item("model_comparison", mc)?;
        } else {
            d.set_item("model_comparison", py.None())?;
        }
        if is_arm {
            d.set_item("end_effector", arr2(py, cols.end_effector, 2)?)?;
            d.set_item("end_effector_ref", arr2(py, cols.end_effector_ref, 2)?)?;
            let (l1, l2) = Planar2Link::<f64>::default().lengths();
            d.set_item("link_lengths", arr1(py, vec![l1, l2]))?;
        } else {
            d.set_item("end_effector", py.None())?;
            d.set_item("end_effector_ref", py.None())?;
            d.set_item("link_lengths", py.None())?;
        }
        d.set_item("config_toml", sc.to_toml())?;
        Ok(d)
    }

    /// Runs draws `start .. start + count` of the coefficient sweep in parallel (GIL
    /// released); metrics only. Returns `{"metrics": {key: array}, "coefficients": (count, sets, 8)}`.
    fn sweep<'py>(
        &self,
        py: Python<'py>,
        spread: f64,
        seed: u64,
        start: u64,
        count: u64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let base = self.sc;
        base.with_drawn_coefficients(spread, seed, start).map_err(model)?;
        let end = start.checked_add(count).ok_or_else(|| err("sweep: index overflow"))?;
        let runs = py
            .detach(move || {
                (start..end)
                    .into_par_iter()
                    .map(|i| {
                        let sc = base.with_drawn_coefficients(spread, seed, i)?;
                        let out = run_scenario::<f64, _>(&sc, |_| {})?;
                        Ok((out, coefficient_sets(&sc)))
                    })
                    .collect::<Result<Vec<_>, ModelError>>()
            })
            .map_err(model)?;
        let j = base.joints();
        let sets = coefficient_sets(&base).len();
        let metrics = PyDict::new(py);
        for key in PER_JOINT {
            let v: Vec<f64> = runs.iter().flat_map(|(o, _)| per_joint(&o.metrics, key)[..j].to_vec()).collect();
            metrics.set_item(key, arr2(py, v, j)?)?;
        }
        let scalar = |f: fn(&Outcome) -> f64| runs.iter().map(|(o, _)| f(o)).collect::<Vec<f64>>();
        metrics.set_item("time_at_pressure_limit", arr1(py, scalar(|o| o.metrics.time_at_pressure_limit)))?;
        metrics.set_item("time_outside_valid_pressure", arr1(py, scalar(|o| o.metrics.time_outside_valid_pressure)))?;
        metrics.set_item("transient", arr1(py, scalar(|o| o.metrics.transient)))?;
        metrics.set_item("duration", arr1(py, scalar(|o| o.metrics.duration)))?;
        let count_of = |f: fn(&Outcome) -> usize| runs.iter().map(|(o, _)| f(o) as i64).collect::<Vec<i64>>();
        metrics.set_item("fault_periods", arr1(py, count_of(|o| o.metrics.fault_periods)))?;
        metrics.set_item("reference_fault_periods", arr1(py, count_of(|o| o.metrics.reference_fault_periods)))?;
        metrics.set_item("periods", arr1(py, count_of(|o| o.metrics.periods)))?;
        metrics.set_item("diverged", arr1(py, runs.iter().map(|(o, _)| o.diverged).collect::<Vec<bool>>()))?;
        let coefficients: Vec<f64> = runs.iter().flat_map(|(_, c)| c.iter().flatten().copied()).collect();
        let d = PyDict::new(py);
        d.set_item("metrics", metrics)?;
        d.set_item("coefficients", arr3(py, coefficients, sets, 8)?)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!("LoadedScenario({:?}, controller={:?})", self.sc.name.as_str(), self.sc.controller.kind().as_str())
    }
}

/// The built-in scenario names, in the dissertation's order.
#[pyfunction]
pub fn scenarios() -> Vec<&'static str> {
    ScenarioName::ALL.iter().map(|n| n.as_str()).collect()
}

/// The controller names.
#[pyfunction]
pub fn controllers() -> Vec<&'static str> {
    ControllerKind::ALL.iter().map(|n| n.as_str()).collect()
}

/// A scenario (built-in name, dict or TOML path) as TOML text, to copy and edit.
#[pyfunction]
pub fn scenario_toml(scenario: &Bound<'_, PyAny>) -> PyResult<String> {
    Ok(resolve(scenario)?.to_toml())
}

/// Every parameter path of a scenario (the keys accepted as overrides, dotted).
#[pyfunction]
pub fn scenario_parameters(scenario: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    Ok(resolve(scenario)?.parameter_paths())
}
