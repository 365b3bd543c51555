//! Sweep chunks as the distributed and parameter sweeps call them: one call runs one chunk
//! of a coefficient sweep or of a parameter sweep (the chunk's rows as a float array), on a
//! given number of threads (a Dask worker's), GIL released. Conversions only: pm-sim runs.

use std::sync::atomic::{AtomicBool, Ordering};

use numpy::PyReadonlyArray2;
use pm_sim::metrics::MetricsAccumulator;
use pm_sim::param_sweep::{ParamSweep, RunError};
use pm_sim::sweep::{CoefficientSweep, SweepRun};
use pm_sim::{Scenario, ScenarioError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{arr1, arr3};
use crate::errors::{config, err, scenario};
use crate::simulate::{metric_columns, LoadedScenario};

/// A chunk's work, on `out`, until `cancel` is set.
type Work<'a, E> = dyn Fn(&mut [SweepRun], &AtomicBool) -> Result<(), E> + Sync + 'a;

/// Runs `work` over `n` blank runs with the GIL released on a scoped thread (in a pool of
/// `threads`, or rayon's global pool for `None`), while this thread watches for Ctrl-C and
/// cancels the work. `Interrupted` after a signal returns the signal's exception.
fn run_detached<E: Send>(
    py: Python<'_>,
    n: usize,
    threads: Option<usize>,
    work: &Work<'_, E>,
    interrupted: fn(&E) -> bool,
) -> PyResult<Result<Vec<SweepRun>, E>> {
    let pool = match threads {
        Some(0) => return Err(err("`threads` must be at least 1")),
        Some(t) if t > 1 => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .map_err(|e| err(format!("cannot start {t} threads: {e}")))?,
        ),
        _ => None,
    };
    let cancel = AtomicBool::new(false);
    let mut signal: Option<PyErr> = None;
    let ran = py.detach(|| {
        std::thread::scope(|scope| {
            let (done, finished) = std::sync::mpsc::channel();
            let (cancel, pool) = (&cancel, &pool);
            scope.spawn(move || {
                let blank = SweepRun {
                    metrics: MetricsAccumulator::new(0.0, 0.0).finish(false),
                    coefficients: [[0.0; 8]; 2],
                    draw: None,
                    noise_seed: 0,
                };
                let mut runs = vec![blank; n];
                let r = match pool {
                    Some(p) => p.install(|| work(&mut runs, cancel)),
                    None => work(&mut runs, cancel),
                };
                let _ = done.send(r.map(|_| runs));
            });
            loop {
                match finished.recv_timeout(std::time::Duration::from_millis(20)) {
                    Ok(result) => break Some(result),
                    Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => break None,
                    Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                        if signal.is_none() {
                            if let Err(e) = Python::attach(|py| py.check_signals()) {
                                signal = Some(e);
                                cancel.store(true, Ordering::Relaxed);
                            }
                        }
                    }
                }
            }
        })
    });
    match (ran, signal) {
        (Some(Err(e)), Some(s)) if interrupted(&e) => Err(s),
        (_, Some(s)) => Err(s),
        (Some(r), None) => Ok(r),
        (None, None) => Err(err("internal: a sweep thread stopped without a result")),
    }
}

/// The result dict of a chunk: metric columns, ranking, coefficients.
fn chunk_dict<'py>(py: Python<'py>, base: &Scenario, runs: &[SweepRun]) -> PyResult<Bound<'py, PyDict>> {
    let sets = base.coefficient_sets().0;
    let coefficients: Vec<f64> = runs.iter().flat_map(|r| r.coefficients[..sets].iter().flatten().copied()).collect();
    let d = PyDict::new(py);
    d.set_item("metrics", metric_columns(py, runs, base.joints())?)?;
    d.set_item("ranking", arr1::<f64>(py, runs.iter().map(|r| r.metrics.ranking_error()).collect()))?;
    d.set_item("coefficients", arr3(py, coefficients, sets, 8)?)?;
    let draws = runs.iter().map(|r| r.draw.map_or(-1, |i| i64::try_from(i).unwrap_or(i64::MAX))).collect();
    d.set_item("draw", arr1::<i64>(py, draws))?;
    d.set_item("noise_seed", arr1::<u64>(py, runs.iter().map(|r| r.noise_seed).collect()))?;
    Ok(d)
}

/// The sweep `(spread, seed)` over `noise_seeds` noise seeds, with or without the base plant.
pub(crate) fn sweep_plan(
    base: &Scenario,
    spread: f64,
    seed: u64,
    noise_seeds: u64,
    include_base: bool,
) -> PyResult<CoefficientSweep> {
    let sweep = CoefficientSweep::try_new(base, spread, seed).map_err(scenario)?;
    Ok(sweep.with_noise_seeds(noise_seeds).map_err(scenario)?.with_base(include_base))
}

fn count(start: u64, count: u64) -> PyResult<usize> {
    start.checked_add(count).ok_or_else(|| err("sweep: index overflow"))?;
    usize::try_from(count).map_err(|_| err("sweep: too many runs for one call"))
}

/// One chunk of the coefficient sweep, `count` runs from `start`, on `threads` threads
/// (`1`: this call's thread only, as a Dask worker thread runs it; `None`: every core). Run
/// `i` is plant `i / noise_seeds` under `sim.seed + i % noise_seeds`; with `include_base`
/// plant 0 is the scenario's own and plant `p ≥ 1` draw `p − 1`. Runs in `precision`
/// (`"f64"`, `"f32"`), several at once in SIMD lanes where they cover the scenario.
#[allow(clippy::too_many_arguments)]
pub(crate) fn coefficient_chunk<'py>(
    py: Python<'py>,
    base: &Scenario,
    spread: f64,
    seed: u64,
    start: u64,
    count: u64,
    threads: Option<usize>,
    noise_seeds: u64,
    include_base: bool,
    precision: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let precision = crate::simulate::precision(precision)?;
    let sweep = sweep_plan(base, spread, seed, noise_seeds, include_base)?.with_precision(precision);
    let n = self::count(start, count)?;
    let serial = threads == Some(1);
    let work = |out: &mut [SweepRun], cancel: &AtomicBool| {
        if serial {
            sweep.run_into(base, start, out, cancel)
        } else {
            sweep.par_run_into(base, start, out, cancel)
        }
    };
    let runs = run_detached(py, n, threads, &work, |e| *e == ScenarioError::Interrupted)?.map_err(scenario)?;
    chunk_dict(py, base, &runs)
}

/// One chunk of the coefficient sweep (see `coefficient_chunk`): `{"metrics": {key:
/// array}, "coefficients": (count, sets, 8), "ranking": (count,), "draw": (count,) (−1 for
/// the scenario's plant), "noise_seed": (count,)}`; the worst run has the largest ranking
/// (diverged runs `+∞`, empty windows the largest finite float).
#[pyfunction]
#[pyo3(signature = (sc, spread, seed, start, count, threads=None, noise_seeds=1, include_base=false, precision="f64"))]
#[allow(clippy::too_many_arguments)]
pub fn sweep_chunk<'py>(
    py: Python<'py>,
    sc: &LoadedScenario,
    spread: f64,
    seed: u64,
    start: u64,
    count: u64,
    threads: Option<usize>,
    noise_seeds: u64,
    include_base: bool,
    precision: &str,
) -> PyResult<Bound<'py, PyDict>> {
    coefficient_chunk(py, &sc.scenario(), spread, seed, start, count, threads, noise_seeds, include_base, precision)
}

fn compile(sc: &LoadedScenario, keys: &[String], draws: Option<(f64, u64)>) -> PyResult<ParamSweep> {
    let base = sc.scenario();
    let draws = match draws {
        Some((spread, seed)) => Some(CoefficientSweep::try_new(&base, spread, seed).map_err(scenario)?),
        None => None,
    };
    let keys: Vec<&str> = keys.iter().map(|k| k.strip_suffix('_').unwrap_or(k)).collect();
    ParamSweep::try_new(&base, &keys, draws).map_err(config)
}

fn run_error(e: RunError) -> PyErr {
    err(e.to_string())
}

/// One chunk of a parameter sweep: run `start + i` sets `keys` to row `i` of `values`
/// (`(count, len(keys))`), and, with `spread`, draws its muscle sets from `(seed, start + i)`.
#[pyfunction]
#[pyo3(signature = (sc, keys, values, start, spread=None, seed=0, threads=None))]
pub fn param_sweep_chunk<'py>(
    py: Python<'py>,
    sc: &LoadedScenario,
    keys: Vec<String>,
    values: PyReadonlyArray2<'py, f64>,
    start: u64,
    spread: Option<f64>,
    seed: u64,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let ps = compile(sc, &keys, spread.map(|s| (s, seed)))?;
    let table = values.as_array();
    if table.ncols() != keys.len() {
        return Err(err(format!("values must have shape (n, {}), got (n, {})", keys.len(), table.ncols())));
    }
    let n = count(start, table.nrows() as u64)?;
    let flat: Vec<f64> = table.iter().copied().collect();
    let serial = threads == Some(1);
    let work = |out: &mut [SweepRun], cancel: &AtomicBool| {
        if serial {
            ps.run_into(start, &flat, out, cancel)
        } else {
            ps.par_run_into(start, &flat, out, cancel)
        }
    };
    let interrupted = |e: &RunError| e.error == pm_sim::config::ConfigError::Scenario(ScenarioError::Interrupted);
    let runs = run_detached(py, n, threads, &work, interrupted)?.map_err(run_error)?;
    chunk_dict(py, ps.base(), &runs)
}

/// The scenario of run `index` of a parameter sweep (its row `values` set, its muscle sets
/// drawn with `spread`), e.g. to rerun the worst.
#[pyfunction]
#[pyo3(signature = (sc, keys, values, index, spread=None, seed=0))]
pub fn param_sweep_scenario(
    sc: &LoadedScenario,
    keys: Vec<String>,
    values: Vec<f64>,
    index: u64,
    spread: Option<f64>,
    seed: u64,
) -> PyResult<LoadedScenario> {
    let ps = compile(sc, &keys, spread.map(|s| (s, seed)))?;
    Ok(LoadedScenario::from_scenario(ps.scenario(&values, index).map_err(config)?))
}

/// A scenario from its TOML text (how a pickled `LoadedScenario` is rebuilt on a worker).
#[pyfunction]
pub fn scenario_from_toml(text: &str) -> PyResult<LoadedScenario> {
    Ok(LoadedScenario::from_scenario(Scenario::from_toml(text).map_err(config)?))
}
