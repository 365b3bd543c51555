//! Sweeps over named parameters (`toml` feature): run `i` simulates the base scenario with
//! row `i` of a value table set on the sweep's keys (any numeric key [`Scenario::set`]
//! accepts: `mass`, `noise_dbw`, `k`, `amplitude`, `initial_position[0]`, `sim.seed`, …), and
//! optionally its muscle sets drawn as in [`CoefficientSweep`] from `(seed, i)`.
//!
//! The keys are resolved once, by `Scenario::set`'s rules, to positions in a recorded tape
//! of the base scenario; a run replays the tape with its values in those positions
//! (the crate's `tape` module), which gives the scenario `Scenario::set` would give, without a TOML
//! round trip per run. Each run's scenario depends only on its row (and `(seed, i)`), so the
//! result does not depend on how the table is cut into calls, threads or machines.

extern crate std;

use core::sync::atomic::{AtomicBool, Ordering};
use std::collections::BTreeSet;
use std::format;
use std::string::{String, ToString};
use std::vec::Vec;

use pm_control::Controller;
use pm_model::reference::ReferenceSource;
use pm_model::Plant;

use crate::config::{ConfigError, SIM_KEYS};
use crate::error::ScenarioError;
use crate::record::Diagnostics;
use crate::replay::ReferenceTable;
use crate::scenario::{LoopParts, LoopVisitor, Scenario};
use crate::sweep::{CoefficientSweep, SweepRun};
use crate::tape::{Tape, Tok};

/// The kind of number a key sets.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Slot {
    Float,
    Unsigned,
    Signed,
}

/// A parameter sweep over a base scenario: its keys, compiled.
#[derive(Clone, Debug)]
pub struct ParamSweep {
    base: Scenario,
    tape: Tape,
    keys: Vec<String>,
    /// Every set token: (position on the tape, key index, kind), ascending by position.
    targets: Vec<(usize, usize, Slot)>,
    /// A key moves the reference or the horizon: the path's reachability is checked per run.
    check_path: bool,
    draws: Option<CoefficientSweep>,
}

/// A run of a parameter sweep that could not be built or run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunError {
    /// The run's index in the sweep.
    pub index: u64,
    /// Why.
    pub error: ConfigError,
}

impl core::fmt::Display for RunError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "run {}: {}", self.index, self.error)
    }
}

impl std::error::Error for RunError {}

/// The TOML leaf a tape path belongs to: the path up to its first array index (TOML, and
/// so [`Scenario::set`], treats an array as one value).
fn toml_leaf(path: &str) -> &str {
    path.split_once('[').map_or(path, |(head, _)| head)
}

/// `key` split into its name and an optional trailing element index (`k[1]`).
fn split_index(key: &str) -> Result<(&str, Option<usize>), ConfigError> {
    let Some(head) = key.strip_suffix(']') else { return Ok((key, None)) };
    let (name, idx) = head.rsplit_once('[').ok_or_else(|| ConfigError::Unknown(format!("bad parameter `{key}`")))?;
    let i = idx.parse::<usize>().map_err(|_| ConfigError::Unknown(format!("bad index in parameter `{key}`")))?;
    Ok((name, Some(i)))
}

/// Reads the initial state a scenario starts from.
struct InitialPosition;

impl LoopVisitor<f64> for InitialPosition {
    type Output = [f64; 2];

    fn visit<P, C, R, const N: usize, const M: usize>(
        self,
        parts: LoopParts<'_, f64, P, C, R, N, M>,
    ) -> Result<[f64; 2], ScenarioError>
    where
        P: Plant<f64, N, M> + Copy,
        C: Controller<f64, N, M>,
        C::Output: Diagnostics<f64, N, M>,
        R: ReferenceSource<f64, N>,
    {
        let mut p = [0.0; 2];
        for (i, slot) in p.iter_mut().enumerate().take(N) {
            *slot = parts.x0.position[i];
        }
        Ok(p)
    }
}

impl ParamSweep {
    /// Compiles `keys` against `base`. Keys follow [`Scenario::set`]'s rules (a `[sim]` name,
    /// a unique leaf name of the controller, plant or reference, or a dotted path); `key[i]`
    /// sets one element of an array, a bare array key every element; `initial_position`
    /// may be swept from a scenario that starts on its reference (the start made explicit,
    /// the same state). With `draws`, each run's muscle sets are drawn after the keys are set.
    pub fn try_new(base: &Scenario, keys: &[&str], draws: Option<CoefficientSweep>) -> Result<Self, ConfigError> {
        let mut base = *base;
        if base.sim.initial_position.is_none()
            && keys.iter().any(|k| {
                let name = split_index(k).map_or(*k, |(n, _)| n);
                name == "initial_position" || name == "sim.initial_position"
            })
        {
            base.sim.initial_position = Some(base.visit::<f64, _>(InitialPosition)?);
        }
        let tape = Tape::record(&base).map_err(|e| ConfigError::Parse(e.to_string()))?;
        let mut targets = Vec::new();
        let mut check_path = false;
        for (k, key) in keys.iter().enumerate() {
            if keys[..k].contains(key) {
                return Err(ConfigError::Parse(format!("parameter `{key}` is given twice")));
            }
            for (pos, path, slot) in resolve(&tape, key)? {
                if draws.is_some() && path.contains(".coefficients") {
                    return Err(ConfigError::Parse(format!(
                        "`{key}` sets muscle coefficients, which the coefficient draws replace; sweep one or the other"
                    )));
                }
                check_path |= path.starts_with("reference.") || path == "sim.duration" || path == "sim.dt";
                targets.push((pos, k, slot));
            }
        }
        targets.sort_by_key(|t| t.0);
        if let Some(w) = targets.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(ConfigError::Parse(format!(
                "parameters `{}` and `{}` set the same value",
                keys[w[0].1], keys[w[1].1]
            )));
        }
        Ok(Self { base, tape, keys: keys.iter().map(|k| k.to_string()).collect(), targets, check_path, draws })
    }

    /// The keys, in the order of a row's values.
    pub fn keys(&self) -> &[String] {
        &self.keys
    }

    /// The base scenario the rows are set on.
    pub fn base(&self) -> &Scenario {
        &self.base
    }

    /// The scenario of run `index`, with `values` (one per key) set.
    pub fn scenario(&self, values: &[f64], index: u64) -> Result<Scenario, ConfigError> {
        if values.len() != self.keys.len() {
            return Err(ConfigError::Parse(format!(
                "a row needs {} values (one per parameter), got {}",
                self.keys.len(),
                values.len()
            )));
        }
        let mut patch = Vec::with_capacity(self.targets.len());
        for &(pos, k, slot) in &self.targets {
            let v = values[k];
            let tok = match slot {
                Slot::Float => Tok::F64(v),
                Slot::Unsigned if v.fract() == 0.0 && (0.0..9.2e18).contains(&v) => Tok::U64(v as u64),
                Slot::Signed if v.fract() == 0.0 && v.abs() < 9.2e18 => Tok::I64(v as i64),
                _ => {
                    return Err(ConfigError::Parse(format!("`{}` needs an integer, got {v}", self.keys[k])));
                }
            };
            patch.push((pos, tok));
        }
        let sc: Scenario =
            self.tape.replay(&patch).map_err(|e| ConfigError::Parse(format!("{}: {e}", self.row(values))))?;
        if self.check_path {
            sc.check_path().map_err(|e| ConfigError::Scenario(e.into()))?;
        }
        match self.draws {
            Some(d) => Ok(sc.with_drawn_coefficients(d.spread, d.seed, index)?),
            None => Ok(sc),
        }
    }

    fn row(&self, values: &[f64]) -> String {
        let parts: Vec<String> = self.keys.iter().zip(values).map(|(k, v)| format!("{k} = {v}")).collect();
        parts.join(", ")
    }

    /// Run `index` with `values`, given up once `cancel` is set.
    pub fn run_until(&self, values: &[f64], index: u64, cancel: &AtomicBool) -> Result<SweepRun, RunError> {
        self.run_replayed(values, index, None, cancel)
    }

    /// [`Self::run_until`] with the base's references replayed from `table` when the run
    /// keeps the base's path and period (the same metrics to the bit, [`crate::replay`]).
    pub fn run_replayed(
        &self,
        values: &[f64],
        index: u64,
        table: Option<&ReferenceTable>,
        cancel: &AtomicBool,
    ) -> Result<SweepRun, RunError> {
        let fail = |error: ConfigError| RunError { index, error };
        if cancel.load(Ordering::Relaxed) {
            return Err(fail(ScenarioError::Interrupted.into()));
        }
        let sc = self.scenario(values, index).map_err(fail)?;
        let out = crate::replay::run_metrics(&sc, table, || cancel.load(Ordering::Relaxed)).map_err(|e| {
            fail(match e {
                ScenarioError::Interrupted => e.into(),
                other => ConfigError::Parse(format!("{} ({})", other, self.row(values))),
            })
        })?;
        Ok(SweepRun {
            metrics: out.metrics,
            coefficients: sc.coefficient_sets().1,
            noise_seed: sc.sim.seed,
            draw: self.draws.as_ref().map(|_| index),
        })
    }

    /// Runs `start, start + 1, …` with the rows of `values` (row-major, one value per key)
    /// into `out`, in order, one after the other.
    pub fn run_into(
        &self,
        start: u64,
        values: &[f64],
        out: &mut [SweepRun],
        cancel: &AtomicBool,
    ) -> Result<(), RunError> {
        let d = self.keys.len().max(1);
        self.check_table(start, values, out.len())?;
        let table = ReferenceTable::for_runs(&self.base, out.len());
        for (i, slot) in out.iter_mut().enumerate() {
            *slot = self.run_replayed(&values[i * d..(i + 1) * d], start + i as u64, table.as_ref(), cancel)?;
        }
        Ok(())
    }

    /// As [`Self::run_into`], on rayon's thread pool.
    #[cfg(feature = "rayon")]
    pub fn par_run_into(
        &self,
        start: u64,
        values: &[f64],
        out: &mut [SweepRun],
        cancel: &AtomicBool,
    ) -> Result<(), RunError> {
        use rayon::prelude::*;
        let d = self.keys.len().max(1);
        self.check_table(start, values, out.len())?;
        let table = ReferenceTable::for_runs(&self.base, out.len());
        out.par_iter_mut().enumerate().try_for_each(|(i, slot)| {
            *slot = self.run_replayed(&values[i * d..(i + 1) * d], start + i as u64, table.as_ref(), cancel)?;
            Ok(())
        })
    }

    fn check_table(&self, start: u64, values: &[f64], runs: usize) -> Result<(), RunError> {
        if values.len() != runs * self.keys.len() || self.keys.is_empty() {
            return Err(RunError {
                index: start,
                error: ConfigError::Parse(format!(
                    "the value table has {} numbers; {} runs of {} parameters need {}",
                    values.len(),
                    runs,
                    self.keys.len(),
                    runs * self.keys.len()
                )),
            });
        }
        Ok(())
    }
}

/// The tape positions `key` sets, with their paths and kinds, by [`Scenario::set`]'s rules.
fn resolve<'t>(tape: &'t Tape, key: &str) -> Result<Vec<(usize, &'t str, Slot)>, ConfigError> {
    let unknown = || ConfigError::Unknown(format!("unknown parameter `{key}`"));
    // A full element path (`controller.pid.joints[0].kp`) names one number.
    let chosen: Vec<_> = match tape.leaves.iter().find(|l| l.path == key && l.path.contains('[')) {
        Some(leaf) => std::vec![leaf],
        None => {
            let (name, index) = split_index(key)?;
            let path = if name.contains('.') {
                name.to_string()
            } else if SIM_KEYS.contains(&name) || name == "initial_position" {
                format!("sim.{name}")
            } else {
                bare(tape, name)?.ok_or_else(unknown)?
            };
            let leaves: Vec<_> = tape.leaves.iter().filter(|l| toml_leaf(&l.path) == path).collect();
            if leaves.is_empty() {
                if tape.absent.iter().any(|a| a.path == path) {
                    return Err(ConfigError::Parse(format!(
                        "`{key}` is not set in this scenario; set it before sweeping it"
                    )));
                }
                return Err(unknown());
            }
            if leaves.iter().any(|l| l.path.len() > path.len() && l.path[path.len()..].contains('.')) {
                return Err(ConfigError::Parse(format!(
                    "`{key}` is an array of tables; sweep one of its numbers (`{}`)",
                    leaves[0].path
                )));
            }
            match index {
                None => leaves,
                Some(i) => {
                    let want = format!("{path}[{i}]");
                    let one: Vec<_> = leaves.into_iter().filter(|l| l.path == want).collect();
                    if one.is_empty() {
                        return Err(ConfigError::Parse(format!("`{key}`: no element {i} in `{path}`")));
                    }
                    one
                }
            }
        }
    };
    chosen
        .into_iter()
        .map(|leaf| {
            let slot = match &tape.toks[leaf.pos] {
                Tok::F64(_) => Slot::Float,
                Tok::U64(_) => Slot::Unsigned,
                Tok::I64(_) => Slot::Signed,
                other => {
                    let shown = match other {
                        Tok::Str(s) => s.clone(),
                        Tok::UnitVariant(s) => s.to_string(),
                        Tok::Bool(b) => b.to_string(),
                        t => format!("{t:?}"),
                    };
                    return Err(ConfigError::Parse(format!("`{key}` is not a number (it is `{shown}`)")));
                }
            };
            Ok((leaf.pos, leaf.path.as_str(), slot))
        })
        .collect()
}

/// A bare name: the unique TOML leaf of that name in the controller's, then the plant's,
/// then the reference's table (as [`Scenario::set`] looks it up).
fn bare(tape: &Tape, name: &str) -> Result<Option<String>, ConfigError> {
    for section in ["controller.", "plant.", "reference."] {
        let hits: BTreeSet<&str> = tape
            .leaves
            .iter()
            .map(|l| toml_leaf(&l.path))
            .filter(|p| p.starts_with(section) && p.rsplit('.').next() == Some(name))
            .collect();
        match hits.len() {
            0 => continue,
            1 => return Ok(hits.into_iter().next().map(str::to_string)),
            _ => {
                let list: Vec<&str> = hits.into_iter().collect();
                return Err(ConfigError::Unknown(format!(
                    "parameter `{name}` is ambiguous; use one of: {}",
                    list.join(", ")
                )));
            }
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{ControllerKind, PlantSpec, ScenarioName};
    use toml::Value;

    /// For every numeric parameter path and bare name of every built-in (and each controller
    /// of the arm), the compiled key gives the scenario `Scenario::set` gives, or both refuse.
    #[test]
    fn compiled_keys_set_what_scenario_set_sets() {
        let mut scenarios: Vec<Scenario> = ScenarioName::ALL.iter().map(|n| Scenario::builtin(*n)).collect();
        for kind in ControllerKind::ALL {
            if let Ok(sc) = Scenario::builtin(ScenarioName::Ch8Circle).with_controller(kind) {
                scenarios.push(sc);
            }
        }
        let mut compared = 0;
        for sc in scenarios {
            for path in sc.parameter_paths() {
                let name = path.rsplit('.').next().unwrap_or(&path).to_string();
                for key in [path.clone(), name] {
                    let Ok(ps) = ParamSweep::try_new(&sc, &[key.as_str()], None) else {
                        // Refused keys: non-numbers, ambiguous names; `set` must not take a number for them either.
                        let mut s = sc;
                        assert!(s.set(&key, Value::Float(1.0)).is_err() || !is_number(&sc, &path), "{key}");
                        continue;
                    };
                    let old = first_number(&sc, &path);
                    for v in [old * 1.1 + 0.25, old * 0.9, old] {
                        let v = if matches!(ps.targets[0].2, Slot::Float) { v } else { v.round().abs() };
                        let value = if matches!(ps.targets[0].2, Slot::Float) {
                            Value::Float(v)
                        } else {
                            Value::Integer(v as i64)
                        };
                        let mut by_set = sc;
                        let set = by_set.set(&key, value);
                        let compiled = ps.scenario(&[v], 0);
                        match (set, compiled) {
                            (Ok(()), Ok(c)) => {
                                assert_eq!(c, by_set, "{} {key} = {v}", sc.name);
                                compared += 1;
                            }
                            // `initial_position` by its bare name is the sweep's addition.
                            (Err(_), Ok(c)) => assert!(
                                key == "initial_position" || c.validate_parts().is_err(),
                                "{} {key} = {v}: set refused",
                                sc.name
                            ),
                            // The sweep also checks the path's reachability, as loading a scenario does.
                            (Ok(()), Err(e)) => {
                                assert!(by_set.validate().is_err(), "{} {key} = {v}: compiled refused: {e}", sc.name)
                            }
                            (Err(_), Err(_)) => {}
                        }
                    }
                }
            }
        }
        assert!(compared > 200, "{compared}");
    }

    fn number(v: &Value) -> Option<f64> {
        match v {
            Value::Float(f) => Some(*f),
            Value::Integer(i) => Some(*i as f64),
            Value::Array(a) => a.first().and_then(number),
            _ => None,
        }
    }

    fn lookup(sc: &Scenario, path: &str) -> Option<Value> {
        let mut v = Value::try_from(*sc).ok()?;
        for p in path.split('.') {
            v = v.as_table()?.get(p)?.clone();
        }
        Some(v)
    }

    fn is_number(sc: &Scenario, path: &str) -> bool {
        lookup(sc, path).as_ref().and_then(number).is_some()
    }

    fn first_number(sc: &Scenario, path: &str) -> f64 {
        lookup(sc, path).as_ref().and_then(number).unwrap_or(0.0)
    }

    #[test]
    fn elements_initial_position_and_errors() {
        let base = Scenario::builtin(ScenarioName::Ch8Circle);
        let ps = ParamSweep::try_new(&base, &["amplitude[1]", "initial_position[0]", "seed"], None).unwrap();
        let sc = ps.scenario(&[0.05, -0.7, 7.0], 3).unwrap();
        let crate::scenario::ReferenceSpec::Path(p) = sc.reference else { panic!() };
        let crate::scenario::ReferenceSpec::Path(p0) = base.reference else { panic!() };
        assert_eq!(p.amplitude, [p0.amplitude[0], 0.05]);
        assert_eq!(sc.sim.seed, 7);
        let start = ps.base().sim.initial_position.unwrap();
        assert_eq!(sc.sim.initial_position, Some([-0.7, start[1]]));
        // Making the start explicit changes nothing: the same metrics as the built-in.
        let same = ps.scenario(&[p0.amplitude[1], start[0], 0.0], 0).unwrap();
        assert_eq!(
            crate::run_scenario::<f64>(&same).unwrap().metrics,
            crate::run_scenario::<f64>(&base).unwrap().metrics
        );
        assert!(ps.scenario(&[0.05, -0.7, 1.5], 0).unwrap_err().to_string().contains("integer"));
        assert!(ps.scenario(&[0.05], 0).is_err());
        // A path leaving the workspace is refused per run, naming the row.
        let far = ps.scenario(&[5.0, -0.7, 0.0], 0).unwrap_err().to_string();
        assert!(far.contains("workspace"), "{far}");
        for (keys, msg) in [
            (&["bogus"][..], "unknown parameter"),
            (&["k", "k"][..], "twice"),
            (&["k", "controller.ismc.gain.constant.k"][..], "same value"),
            (&["shoulder"][..], "not a number"),
            (&["k[5]"][..], "no element 5"),
        ] {
            let e = ParamSweep::try_new(&base, keys, None).unwrap_err().to_string();
            assert!(e.contains(msg), "{keys:?}: {e}");
        }
    }

    #[test]
    fn rows_and_draws_match_the_coefficient_sweep_and_chunking() {
        let mut base = Scenario::builtin(ScenarioName::Ch7Circle);
        base.set("duration", Value::Float(0.3)).unwrap();
        base.set("transient", Value::Float(0.1)).unwrap();
        let draws = CoefficientSweep::try_new(&base, 0.4, 5).unwrap();
        let ps = ParamSweep::try_new(&base, &["noise_dbw"], Some(draws)).unwrap();
        let cancel = AtomicBool::new(false);
        let blank = draws.run::<f64>(&base, 0).unwrap();
        let values = [f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY, 10.0];
        let mut out = [blank; 4];
        ps.run_into(0, &values, &mut out, &cancel).unwrap();
        for i in 0..3 {
            assert_eq!(out[i], draws.run::<f64>(&base, i as u64).unwrap(), "run {i}");
        }
        assert_ne!(out[3].metrics, draws.run::<f64>(&base, 3).unwrap().metrics);
        let mut tail = [blank; 2];
        ps.run_into(2, &values[2..], &mut tail, &cancel).unwrap();
        assert_eq!(tail, out[2..]);
        #[cfg(feature = "rayon")]
        {
            let mut par = [blank; 4];
            ps.par_run_into(0, &values, &mut par, &cancel).unwrap();
            assert_eq!(par, out);
        }
        assert!(matches!(base.plant, PlantSpec::Arm2 { .. }));
        let e = ps.run_into(7, &values[..3], &mut out[..2], &cancel).unwrap_err();
        assert_eq!(e.index, 7);
        let bad = ParamSweep::try_new(&base, &["transient"], None).unwrap();
        let e = bad.run_into(10, &[0.0, -1.0], &mut out[..2], &cancel).unwrap_err();
        assert_eq!(e.index, 11, "{e}");
        assert!(e.to_string().contains("transient"), "{e}");
    }
}
