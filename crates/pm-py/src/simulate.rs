//! Scenarios from Python (built-in names, dicts, TOML files), the recorded run and the
//! parallel coefficient sweep: conversions only; pm-sim runs, records and ranks.

use std::path::PathBuf;

use numpy::{PyArray2, PyArrayMethods};
use pm_sim::config::ConfigError;
use pm_sim::metrics::{MetricKind, MetricValue, Metrics};
use pm_sim::record::{Buffer, Group, Kind, Layout, COLUMNS};
use pm_sim::sweep::{Precision, SweepRun};
use pm_sim::{ControllerKind, Outcome, PlantKind, Scenario, ScenarioError, ScenarioName};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use toml::Value;

use crate::convert::{arr1, arr2, to_toml};
use crate::errors::{config, err, scenario};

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
        return Scenario::from_value(value).map_err(config);
    }
    if let Ok(s) = obj.cast::<PyString>() {
        let s: String = s.extract()?;
        let s = s.as_str();
        if ScenarioName::parse(s).is_some() || !s.ends_with(".toml") {
            return Scenario::by_name(s).map_err(config);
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
    sc.with_controller(kind).map_err(|e| match e {
        ScenarioError::NotApplicable { .. } => err(format!("scenario `{}`: {e}", sc.name)),
        other => scenario(other),
    })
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
        // Parameter errors name the leaf (`k[0]`); say which override caused it.
        ConfigError::Scenario(s) if !s.parameter().contains(key) => err(format!("`{key}`: {s}")),
        other => config(other),
    })
}

/// A resolved scenario, ready to run (the extension's handle; `pmctl.simulate` and
/// `pmctl.sweep` build one).
#[pyclass(frozen, module = "pmctl._pmctl")]
pub struct LoadedScenario {
    sc: Scenario,
}

impl LoadedScenario {
    /// The resolved scenario.
    pub(crate) fn scenario(&self) -> Scenario {
        self.sc
    }

    /// A handle of a scenario built in Rust.
    pub(crate) fn from_scenario(sc: Scenario) -> Self {
        Self { sc }
    }
}

/// A precision by name (`"f64"`, `"f32"`).
pub(crate) fn precision(p: &str) -> PyResult<Precision> {
    match p {
        "f64" | "float64" => Ok(Precision::F64),
        "f32" | "float32" => Ok(Precision::F32),
        _ => Err(err(format!("precision must be \"f64\" or \"f32\", got {p:?}"))),
    }
}

/// Largest record buffer `run` allocates (bytes); longer runs are refused, not attempted.
const MAX_RECORD_BYTES: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;

/// Refuses runs whose records would not fit in memory (the buffers are preallocated).
fn check_record_size(sc: &Scenario, layout: &Layout) -> PyResult<()> {
    let periods = sc.sim.duration / sc.sim.dt;
    let bytes = periods * (8 * layout.floats + layout.flags) as f64;
    if bytes.is_finite() && bytes <= MAX_RECORD_BYTES {
        return Ok(());
    }
    Err(err(format!(
        "`duration`/`dt`: {periods:.3e} periods would need {:.3e} GiB of records (limit {:.0} GiB); \
         shorten the run or use `sweep` (metrics only)",
        bytes / 1024f64.powi(3),
        MAX_RECORD_BYTES / 1024f64.powi(3)
    )))
}

/// Metrics as a dict in schema order: per-joint lists of `joints` floats, scalars, counts, flags.
pub fn metrics_dict<'py>(py: Python<'py>, m: &Metrics<2>, joints: usize) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for key in Metrics::<2>::KEYS {
        match m.get(key.name) {
            Some(MetricValue::PerJoint(v)) => d.set_item(key.name, v[..joints].to_vec())?,
            Some(MetricValue::Scalar(v)) => d.set_item(key.name, v)?,
            Some(MetricValue::Count(v)) => d.set_item(key.name, v)?,
            Some(MetricValue::Flag(v)) => d.set_item(key.name, v)?,
            None => return Err(err(format!("internal: metric `{}` has no value", key.name))),
        }
    }
    Ok(d)
}

/// The sweep's metrics as columns: `(n, joints)` per-joint arrays, `(n,)` others.
pub(crate) fn metric_columns<'py>(py: Python<'py>, runs: &[SweepRun], joints: usize) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for key in Metrics::<2>::KEYS {
        let values = runs.iter().map(|r| r.metrics.get(key.name));
        match key.kind {
            MetricKind::PerJoint => {
                let mut v = Vec::with_capacity(runs.len() * joints);
                for m in values {
                    if let Some(MetricValue::PerJoint(x)) = m {
                        v.extend_from_slice(&x[..joints]);
                    }
                }
                d.set_item(key.name, arr2(py, v, joints)?)?;
            }
            MetricKind::Scalar => {
                let v = values.map(|m| if let Some(MetricValue::Scalar(x)) = m { x } else { f64::NAN }).collect();
                d.set_item(key.name, arr1::<f64>(py, v))?;
            }
            MetricKind::Count => {
                let v = values.map(|m| if let Some(MetricValue::Count(x)) = m { x as i64 } else { -1 }).collect();
                d.set_item(key.name, arr1::<i64>(py, v))?;
            }
            MetricKind::Flag => {
                let v = values.map(|m| matches!(m, Some(MetricValue::Flag(true)))).collect();
                d.set_item(key.name, arr1::<bool>(py, v))?;
            }
        }
    }
    Ok(d)
}

/// The layout as `(name, buffer, offset, width, group, kind)` rows for Python to take views.
fn layout_rows<'py>(py: Python<'py>, layout: &Layout) -> PyResult<Bound<'py, PyList>> {
    let rows = PyList::empty(py);
    for (c, slot) in layout.columns() {
        let buffer = match slot.buffer {
            Buffer::Floats => "floats",
            Buffer::Flags => "flags",
        };
        rows.append((c.name, buffer, slot.offset, slot.width, group_name(c.group), kind_name(c.kind)))?;
    }
    Ok(rows)
}

fn group_name(g: Group) -> &'static str {
    match g {
        Group::Trajectory => "trajectory",
        Group::Loop => "loop",
        Group::Controller => "controller",
        Group::ModelComparison => "model_comparison",
        Group::Rig => "rig",
    }
}

fn kind_name(k: Kind) -> &'static str {
    match k {
        Kind::Float => "float",
        Kind::Flag => "flag",
        Kind::Bits => "bits",
    }
}

/// The record schema: `(name, width, kind, group, unit, doc)` of every column pmctl records.
#[pyfunction]
pub fn record_schema() -> Vec<(&'static str, &'static str, &'static str, &'static str, &'static str, &'static str)> {
    COLUMNS
        .iter()
        .map(|c| {
            let width = match c.width {
                pm_sim::record::Width::One => "one",
                pm_sim::record::Width::Joints => "joints",
                pm_sim::record::Width::Muscles => "muscles",
                pm_sim::record::Width::JointMatrix => "joints x joints",
            };
            (c.name, width, kind_name(c.kind), group_name(c.group), c.unit, c.doc)
        })
        .collect()
}

/// The metrics schema: `(name, kind, unit, doc)` of every metric, in order.
#[pyfunction]
pub fn metric_schema() -> Vec<(&'static str, &'static str, &'static str, &'static str)> {
    Metrics::<2>::KEYS
        .iter()
        .map(|k| {
            let kind = match k.kind {
                MetricKind::PerJoint => "per_joint",
                MetricKind::Scalar => "scalar",
                MetricKind::Count => "count",
                MetricKind::Flag => "flag",
            };
            (k.name, kind, k.unit, k.doc)
        })
        .collect()
}

#[pymethods]
impl LoadedScenario {
    /// Resolves `scenario` and applies, in order, the controller switch, the rig's tables
    /// (`rig`: `sensor`, `valve`, `faults`, `supervisor`, `switch`; `None` values keep the
    /// scenario's), the noise level, the seed and the overrides (`Scenario::set`).
    #[staticmethod]
    #[pyo3(signature = (scenario, controller=None, noise_dbw=None, seed=None, overrides=None, rig=None))]
    fn load(
        scenario: &Bound<'_, PyAny>,
        controller: Option<&str>,
        noise_dbw: Option<f64>,
        seed: Option<&Bound<'_, PyAny>>,
        overrides: Option<&Bound<'_, PyDict>>,
        rig: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut sc = resolve(scenario)?;
        if let Some(c) = controller {
            sc = switch_controller(sc, c)?;
        }
        if let Some(tables) = rig {
            for (k, v) in tables.iter() {
                let key: String = k.extract().map_err(|_| err("rig table names must be strings"))?;
                if v.is_none() {
                    continue;
                }
                let value = to_toml(&v, &key)?;
                sc.set_table(&key, value).map_err(config)?;
            }
        }
        if let Some(n) = noise_dbw {
            sc.set("noise_dbw", Value::Float(n)).map_err(config)?;
        }
        if let Some(s) = seed {
            sc.sim.seed = s
                .extract::<u64>()
                .ok()
                .filter(|s| *s <= pm_sim::scenario::MAX_SEED)
                .ok_or_else(|| err(format!("`seed` must be an integer in [0, {}]", pm_sim::scenario::MAX_SEED)))?;
            sc.validate_parts().map_err(crate::errors::scenario)?;
        }
        if let Some(o) = overrides {
            for (k, v) in o.iter() {
                let key: String = k.extract().map_err(|_| err("override keys must be strings"))?;
                apply_override(&mut sc, &key, &v)?;
            }
        }
        // The path's reachability over the whole run, once the run is known.
        sc.validate().map_err(crate::errors::scenario)?;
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

    /// The plant's kind (`hanging-mass`, `one-joint`, `arm2`).
    #[getter]
    fn plant(&self) -> &'static str {
        self.sc.plant_kind().as_str()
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

    /// The scenario of run `index` of the sweep `(spread, seed, noise_seeds, include_base)`
    /// (see `sweep`): with the defaults, its muscle sets drawn within `±spread` of nominal
    /// (draw `index`).
    #[pyo3(signature = (spread, seed, index, noise_seeds=1, include_base=false))]
    fn drawn(&self, spread: f64, seed: u64, index: u64, noise_seeds: u64, include_base: bool) -> PyResult<Self> {
        let sweep = crate::sweeps::sweep_plan(&self.sc, spread, seed, noise_seeds, include_base)?;
        Ok(Self { sc: sweep.scenario(&self.sc, index).map_err(scenario)? })
    }

    /// Runs the closed loop (GIL released) and records every period: returns the row
    /// buffers (`floats` `(periods, F)`, `flags` `(periods, B)` bytes), the layout rows
    /// `(name, buffer, offset, width, group, kind)`, the metrics and what the run needs to
    /// be read (bound, limits, link lengths, the scenario's TOML).
    #[pyo3(signature = (compare_model=false, precision="f64"))]
    fn run<'py>(&self, py: Python<'py>, compare_model: bool, precision: &str) -> PyResult<Bound<'py, PyDict>> {
        let prec = self::precision(precision)?;
        let sc = self.sc;
        let layout = sc.layout(compare_model).map_err(scenario)?;
        check_record_size(&sc, &layout)?;
        let n = sc.periods();
        // The row buffers are numpy arrays from the start (the recorder writes every value of
        // every row it records): `numpy.empty` neither zeroes them nor copies them afterwards.
        let np = py.import("numpy")?;
        let floats = np.call_method1("empty", ((n, layout.floats), "float64"))?.cast_into::<PyArray2<f64>>()?;
        let flags = np.call_method1("empty", ((n, layout.flags), "uint8"))?.cast_into::<PyArray2<u8>>()?;
        let mut signal: Option<PyErr> = None;
        let ran = {
            let (mut fw, mut bw) = (floats.try_readwrite()?, flags.try_readwrite()?);
            let (fs, bs) = (fw.as_slice_mut()?, bw.as_slice_mut()?);
            py.detach(|| -> Result<(Outcome, usize), ScenarioError> {
                // Ctrl-C: Python's signal handlers run when the loop asks (every few ms).
                let mut stop = || match Python::attach(|py| py.check_signals()) {
                    Ok(()) => false,
                    Err(e) => {
                        signal = Some(e);
                        true
                    }
                };
                match prec {
                    Precision::F64 => sc.record_into_until::<f64>(compare_model, fs, bs, &mut stop),
                    Precision::F32 => sc.record_into_until::<f32>(compare_model, fs, bs, &mut stop),
                }
            })
        };
        let (outcome, rows) = match (ran, signal) {
            (Err(ScenarioError::Interrupted), Some(e)) => return Err(e),
            (r, _) => r.map_err(scenario)?,
        };
        let (j, m) = (sc.joints(), sc.muscles());
        let d = PyDict::new(py);
        d.set_item("scenario", sc.name.as_str())?;
        d.set_item("controller", sc.controller.kind().as_str())?;
        d.set_item("plant", sc.plant_kind().as_str())?;
        d.set_item("joints", j)?;
        d.set_item("muscles", m)?;
        d.set_item("dt", sc.sim.dt)?;
        // Rows past `periods` (a run that diverged) were not written: read `[:periods]` only.
        d.set_item("periods", rows)?;
        d.set_item("floats", floats)?;
        d.set_item("flags", flags)?;
        d.set_item("layout", layout_rows(py, &layout)?)?;
        d.set_item("metrics", metrics_dict(py, &outcome.metrics, j)?)?;
        match sc.theorem_bound() {
            Some(b) => d.set_item("bound", arr1(py, b[..j].to_vec()))?,
            None => d.set_item("bound", py.None())?,
        }
        d.set_item("pressure_limits", arr1(py, sc.pressure_limits().to_vec()))?;
        d.set_item("uncertainty", outcome.uncertainty)?;
        if sc.plant_kind() == PlantKind::Arm2 {
            let (l1, l2) = pm_model::kinematics::Planar2Link::<f64>::default().lengths();
            d.set_item("link_lengths", arr1(py, vec![l1, l2]))?;
        } else {
            d.set_item("link_lengths", py.None())?;
        }
        d.set_item("config_toml", sc.to_toml())?;
        set_info(&d, &sc)?;
        Ok(d)
    }

    /// Runs the closed loop (GIL released) for its metrics only, recording nothing: the
    /// loop a sweep runs for each draw (`pm_sim::run_scenario`). Returns the metrics dict
    /// of [`Self::run`].
    #[pyo3(signature = (precision="f64"))]
    fn run_metrics<'py>(&self, py: Python<'py>, precision: &str) -> PyResult<Bound<'py, PyDict>> {
        let prec = self::precision(precision)?;
        let sc = self.sc;
        let mut signal: Option<PyErr> = None;
        let ran = py.detach(|| {
            let stop = || match Python::attach(|py| py.check_signals()) {
                Ok(()) => false,
                Err(e) => {
                    signal = Some(e);
                    true
                }
            };
            match prec {
                Precision::F64 => pm_sim::run::run_scenario_until::<f64>(&sc, stop),
                Precision::F32 => pm_sim::run::run_scenario_until::<f32>(&sc, stop),
            }
        });
        let outcome = match (ran, signal) {
            (Err(ScenarioError::Interrupted), Some(e)) => return Err(e),
            (r, _) => r.map_err(scenario)?,
        };
        metrics_dict(py, &outcome.metrics, sc.joints())
    }

    /// What the scenario is, as typed values (see [`scenario_info`]).
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        set_info(&d, &self.sc)?;
        Ok(d)
    }

    /// Runs `start .. start + count` of the coefficient sweep in parallel (GIL released);
    /// metrics only. Run `i` is plant `i / noise_seeds` under `sim.seed + i % noise_seeds`;
    /// with `include_base` plant 0 is the scenario's own and plant `p ≥ 1` draw `p − 1`.
    /// Returns `{"metrics": {key: array}, "coefficients": (count, sets, 8), "ranking":
    /// (count,), "draw": (count,) (−1 for the scenario's plant), "noise_seed": (count,)}`;
    /// the worst run has the largest ranking ([`Metrics::ranking_error`]: diverged runs
    /// `+∞`, empty windows the largest finite float). `precision` `"f64"` or `"f32"`.
    #[pyo3(signature = (spread, seed, start, count, noise_seeds=1, include_base=false, precision="f64"))]
    #[allow(clippy::too_many_arguments)]
    fn sweep<'py>(
        &self,
        py: Python<'py>,
        spread: f64,
        seed: u64,
        start: u64,
        count: u64,
        noise_seeds: u64,
        include_base: bool,
        precision: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        crate::sweeps::coefficient_chunk(
            py,
            &self.sc,
            spread,
            seed,
            start,
            count,
            None,
            noise_seeds,
            include_base,
            precision,
        )
    }

    /// Pickled as its TOML text (Dask ships it to workers that way); unpickling reads it back
    /// with `Scenario::from_toml`, which round-trips every value exactly.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let rebuild = py.import("pmctl._pmctl")?.getattr("scenario_from_toml")?;
        Ok((rebuild, (self.sc.to_toml(),)))
    }

    fn __repr__(&self) -> String {
        format!("LoadedScenario({:?}, controller={:?})", self.sc.name.as_str(), self.sc.controller.kind().as_str())
    }
}

/// End-effector positions `(n, 2)` of joint angles `(n, 2)` (the arm's forward kinematics).
#[pyfunction]
pub fn forward_kinematics<'py>(
    py: Python<'py>,
    theta: numpy::PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let q = theta.as_array();
    if q.ncols() != 2 {
        return Err(err(format!("theta must have shape (n, 2), got (n, {})", q.ncols())));
    }
    let kin = pm_model::kinematics::Planar2Link::<f64>::default();
    let mut out = Vec::with_capacity(q.nrows() * 2);
    for row in q.rows() {
        let p = kin.forward(&nalgebra::Vector2::new(row[0], row[1]));
        out.extend([p[0], p[1]]);
    }
    arr2(py, out, 2)
}

/// The typed facts of a scenario that listings, plots and reports show.
fn set_info(d: &Bound<'_, PyDict>, sc: &Scenario) -> PyResult<()> {
    let py = d.py();
    d.set_item("name", sc.name.as_str())?;
    d.set_item("description", ScenarioName::parse(sc.name.as_str()).map(|n| n.description()))?;
    d.set_item("plant", sc.plant_kind().as_str())?;
    d.set_item("controller", sc.controller.kind().as_str())?;
    let accepted: Vec<&str> = ControllerKind::ALL.iter().filter(|k| sc.accepts(**k)).map(|k| k.as_str()).collect();
    d.set_item("controllers", accepted)?;
    d.set_item("joints", sc.joints())?;
    d.set_item("muscles", sc.muscles())?;
    d.set_item("dt", sc.sim.dt)?;
    d.set_item("duration", sc.sim.duration)?;
    d.set_item("transient", sc.sim.transient)?;
    d.set_item("seed", sc.sim.seed)?;
    d.set_item("noise_dbw", sc.sim.noise_dbw)?;
    match sc.boundary_layer() {
        Some(phi) => d.set_item("boundary_layer", arr1(py, phi[..sc.joints()].to_vec()))?,
        None => d.set_item("boundary_layer", py.None())?,
    }
    Ok(())
}

/// A scenario's typed facts: `name`, `description` (built-ins), `plant`, `controller`,
/// `controllers` (every controller its plant takes), `joints`, `muscles`, `dt`, `duration`,
/// `transient`, `seed`, `noise_dbw`, and the controller's `boundary_layer` Φ per joint
/// (`None` if it has none).
#[pyfunction]
pub fn scenario_info<'py>(py: Python<'py>, scenario: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let sc = resolve(scenario)?;
    let d = PyDict::new(py);
    set_info(&d, &sc)?;
    Ok(d)
}

/// Two `(n, 2)` arrays of points.
type Points<'py> = (Bound<'py, numpy::PyArray2<f64>>, Bound<'py, numpy::PyArray2<f64>>);

/// Elbow and hand positions `(n, 2)` each of joint angles `(n, 2)` (the arm drawn in plots).
#[pyfunction]
pub fn arm_points<'py>(py: Python<'py>, theta: numpy::PyReadonlyArray2<'py, f64>) -> PyResult<Points<'py>> {
    let q = theta.as_array();
    if q.ncols() != 2 {
        return Err(err(format!("theta must have shape (n, 2), got (n, {})", q.ncols())));
    }
    let kin = pm_model::kinematics::Planar2Link::<f64>::default();
    let (mut elbow, mut hand) = (Vec::with_capacity(q.nrows() * 2), Vec::with_capacity(q.nrows() * 2));
    for row in q.rows() {
        let th = nalgebra::Vector2::new(row[0], row[1]);
        let (e, h) = (kin.elbow(&th), kin.forward(&th));
        elbow.extend([e[0], e[1]]);
        hand.extend([h[0], h[1]]);
    }
    Ok((arr2(py, elbow, 2)?, arr2(py, hand, 2)?))
}

/// The built-in scenario names, in the dissertation's order.
#[pyfunction]
pub fn scenarios() -> Vec<&'static str> {
    ScenarioName::ALL.iter().map(|n| n.as_str()).collect()
}

/// The built-in scenarios with their one-line descriptions.
#[pyfunction]
pub fn scenario_descriptions() -> Vec<(&'static str, &'static str)> {
    ScenarioName::ALL.iter().map(|n| (n.as_str(), n.description())).collect()
}

/// The controller names.
#[pyfunction]
pub fn controllers() -> Vec<&'static str> {
    ControllerKind::ALL.iter().map(|n| n.as_str()).collect()
}

/// The controllers with their one-line descriptions.
#[pyfunction]
pub fn controller_descriptions() -> Vec<(&'static str, &'static str)> {
    ControllerKind::ALL.iter().map(|n| (n.as_str(), n.description())).collect()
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
