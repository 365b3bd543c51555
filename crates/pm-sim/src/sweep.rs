//! The coefficient sweep (the chapter 7 worst-case search): run `i` simulates the scenario
//! with its muscle sets drawn uniformly within `±spread` of nominal from the stream of
//! `(seed, i)` alone, so a sweep's result does not depend on how its index range is cut into
//! calls, threads or machines. Worst-run selection ranks diverged runs worst. With the
//! `rayon` feature, draws run on a thread pool.
//!
//! A sweep may also cover several noise seeds and the scenario's own plant: with
//! `noise_seeds = n`, run `i` is plant `i / n` with `sim.seed + i % n`, and with
//! `include_base` plant 0 is the scenario's own muscle sets and plant `p ≥ 1` is draw `p − 1`
//! (one call evaluates a controller on the plant it was built for and on the draws, each
//! under several perturbation sequences). With the defaults (`n = 1`, no base) run `i` is
//! draw `i` under the scenario's `sim.seed`.

#[cfg(feature = "lanes")]
extern crate alloc;

use pm_model::random::CoefficientSampler;
use pm_model::{MuscleCoefficients, Real};

use crate::error::ScenarioError;
use crate::metrics::Metrics;
use core::sync::atomic::{AtomicBool, Ordering};

#[cfg(feature = "lanes")]
use crate::lanes::runs::LaneLoop;
#[cfg(feature = "std")]
use crate::replay::ReferenceTable;
use crate::run::run_scenario_until;
use crate::scenario::{CoefficientSet, PlantSpec, Scenario};

/// The precision a sweep simulates its runs in (the metrics are accumulated in `f64`
/// either way).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Default)]
pub enum Precision {
    /// Double precision (the default).
    #[default]
    F64,
    /// Single precision, as a microcontroller's FPU runs the controller.
    F32,
}

/// The lanes of an `f64` sweep (`crate::lanes`; docs/sweeps.md, "SIMD lanes").
#[cfg(feature = "lanes")]
pub type LanesF64 = wide::f64x2;

/// The lanes of an `f32` sweep.
#[cfg(feature = "lanes")]
pub type LanesF32 = wide::f32x4;

/// What a sweep draws.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct CoefficientSweep {
    /// Relative half-width of the uniform draws (0.5: ±50 %).
    pub spread: f64,
    /// Seed of the draws.
    pub seed: u64,
    /// Noise seeds per plant (≥ 1): run `i` uses `sim.seed + i % noise_seeds`.
    pub noise_seeds: u64,
    /// Whether plant 0 is the scenario's own (then plant `p ≥ 1` is draw `p − 1`).
    pub include_base: bool,
    /// The precision of the runs.
    pub precision: Precision,
    /// Whether runs the SIMD lanes cover are stepped several at once (with the `lanes`
    /// feature; the same results to the bit as one at a time).
    pub lanes: bool,
}

/// One run of a sweep.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct SweepRun {
    /// Its metrics.
    pub metrics: Metrics<2>,
    /// The simulated muscle sets (one, or shoulder and elbow; unused sets are zero).
    pub coefficients: [[f64; 8]; 2],
    /// The coefficient draw, or `None` for the scenario's own plant.
    pub draw: Option<u64>,
    /// The run's `sim.seed`.
    pub noise_seed: u64,
}

impl Scenario {
    /// This scenario with its simulated muscle sets drawn uniformly within `±spread` of
    /// nominal, draw `index` of the stream seeded by `seed`.
    pub fn with_drawn_coefficients(mut self, spread: f64, seed: u64, index: u64) -> Result<Self, ScenarioError> {
        let stream = seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let mut sampler = CoefficientSampler::<f64>::try_new(MuscleCoefficients::nominal(), spread, stream)?;
        let mut draw = || CoefficientSet::Custom { coefficients: sampler.sample().as_array() };
        match &mut self.plant {
            PlantSpec::HangingMass { muscle, .. } | PlantSpec::OneJoint { muscle, .. } => *muscle = draw(),
            PlantSpec::Arm2 { shoulder, elbow, .. } => {
                *shoulder = draw();
                *elbow = draw();
            }
        }
        Ok(self)
    }
}

impl CoefficientSweep {
    /// A sweep of draws under the scenario's `sim.seed`; the spread is checked by a first draw.
    pub fn try_new(base: &Scenario, spread: f64, seed: u64) -> Result<Self, ScenarioError> {
        base.with_drawn_coefficients(spread, seed, 0)?;
        Ok(Self { spread, seed, noise_seeds: 1, include_base: false, precision: Precision::F64, lanes: true })
    }

    /// This sweep over `noise_seeds ≥ 1` noise seeds per plant.
    pub fn with_noise_seeds(mut self, noise_seeds: u64) -> Result<Self, ScenarioError> {
        if noise_seeds == 0 {
            return Err(pm_model::ModelError::NotPositive("noise_seeds").into());
        }
        self.noise_seeds = noise_seeds;
        Ok(self)
    }

    /// This sweep with (or without) the scenario's own plant as plant 0.
    pub fn with_base(mut self, include_base: bool) -> Self {
        self.include_base = include_base;
        self
    }

    /// This sweep in precision `precision`.
    pub fn with_precision(mut self, precision: Precision) -> Self {
        self.precision = precision;
        self
    }

    /// This sweep with (`true`, the default) or without SIMD lanes.
    pub fn with_lanes(mut self, lanes: bool) -> Self {
        self.lanes = lanes;
        self
    }

    /// The draw (`None`: the scenario's own plant) and the noise seed of run `index`.
    pub fn plan(&self, base: &Scenario, index: u64) -> (Option<u64>, u64) {
        let n = self.noise_seeds.max(1);
        let (plant, noise) = (index / n, index % n);
        let draw = match (self.include_base, plant) {
            (true, 0) => None,
            (true, p) => Some(p - 1),
            (false, p) => Some(p),
        };
        (draw, base.sim.seed.wrapping_add(noise))
    }

    /// The scenario of run `index` (to rerun it).
    pub fn scenario(&self, base: &Scenario, index: u64) -> Result<Scenario, ScenarioError> {
        let (draw, noise_seed) = self.plan(base, index);
        let mut sc = match draw {
            Some(d) => base.with_drawn_coefficients(self.spread, self.seed, d)?,
            None => *base,
        };
        sc.sim.seed = noise_seed;
        Ok(sc)
    }

    /// Run `index` in precision `T`.
    pub fn run<T: Real>(&self, base: &Scenario, index: u64) -> Result<SweepRun, ScenarioError> {
        self.run_until::<T>(base, index, &AtomicBool::new(false))
    }

    /// Run `index`, given up ([`ScenarioError::Interrupted`]) once `cancel` is set.
    pub fn run_until<T: Real>(
        &self,
        base: &Scenario,
        index: u64,
        cancel: &AtomicBool,
    ) -> Result<SweepRun, ScenarioError> {
        self.run_by(base, index, cancel, |sc| run_scenario_until::<T>(sc, || cancel.load(Ordering::Relaxed)))
    }

    /// Run `index`, its scenario run by `run`.
    #[inline]
    fn run_by(
        &self,
        base: &Scenario,
        index: u64,
        cancel: &AtomicBool,
        run: impl FnOnce(&Scenario) -> Result<crate::run::Outcome, ScenarioError>,
    ) -> Result<SweepRun, ScenarioError> {
        if cancel.load(Ordering::Relaxed) {
            return Err(ScenarioError::Interrupted);
        }
        let sc = self.scenario(base, index)?;
        let out = run(&sc)?;
        Ok(self.sweep_run(base, index, &sc, out.metrics))
    }

    /// Run `index`'s record: its scenario `sc`'s drawn muscles and its `metrics`.
    fn sweep_run(&self, base: &Scenario, index: u64, sc: &Scenario, metrics: Metrics<2>) -> SweepRun {
        let (draw, noise_seed) = self.plan(base, index);
        SweepRun { metrics, coefficients: sc.coefficient_sets().1, draw, noise_seed }
    }

    /// Runs `start, start + 1, …` into `out` in order, on this thread, until `cancel` is
    /// set: several at once in SIMD lanes where they cover the scenario (the `lanes`
    /// feature), otherwise one after the other. Allocation-free without `std`; with it, the
    /// path's references are recorded once for all the runs (the `replay` module; the same
    /// metrics to the bit).
    pub fn run_into(
        &self,
        base: &Scenario,
        start: u64,
        out: &mut [SweepRun],
        cancel: &AtomicBool,
    ) -> Result<(), ScenarioError> {
        #[cfg(feature = "lanes")]
        if let Some(done) = self.run_lanes(base, start, out, cancel, false) {
            return done;
        }
        #[cfg(feature = "std")]
        let table = match self.precision {
            Precision::F64 => ReferenceTable::for_runs(base, out.len()),
            Precision::F32 => None,
        };
        for (i, slot) in (start..).zip(out.iter_mut()) {
            #[cfg(feature = "std")]
            {
                *slot = self.run_scalar(base, i, table.as_ref(), cancel)?;
            }
            #[cfg(not(feature = "std"))]
            {
                *slot = match self.precision {
                    Precision::F64 => self.run_until::<f64>(base, i, cancel)?,
                    Precision::F32 => self.run_until::<f32>(base, i, cancel)?,
                };
            }
        }
        Ok(())
    }

    /// As [`Self::run_into`], on rayon's thread pool.
    #[cfg(feature = "rayon")]
    pub fn par_run_into(
        &self,
        base: &Scenario,
        start: u64,
        out: &mut [SweepRun],
        cancel: &AtomicBool,
    ) -> Result<(), ScenarioError> {
        use rayon::prelude::*;
        #[cfg(feature = "lanes")]
        if let Some(done) = self.run_lanes(base, start, out, cancel, true) {
            return done;
        }
        let table = match self.precision {
            Precision::F64 => ReferenceTable::for_runs(base, out.len()),
            Precision::F32 => None,
        };
        out.par_iter_mut().enumerate().try_for_each(|(i, slot)| {
            *slot = self.run_scalar(base, start + i as u64, table.as_ref(), cancel)?;
            Ok(())
        })
    }

    /// Run `index` one at a time in the sweep's precision (in `f64` replayed from `table`).
    #[cfg(feature = "std")]
    fn run_scalar(
        &self,
        base: &Scenario,
        index: u64,
        table: Option<&ReferenceTable>,
        cancel: &AtomicBool,
    ) -> Result<SweepRun, ScenarioError> {
        match self.precision {
            Precision::F64 => self.run_replayed(base, index, table, cancel),
            Precision::F32 => self.run_until::<f32>(base, index, cancel),
        }
    }

    /// The runs in SIMD lanes (on rayon's pool if `parallel`), or `None` where the lanes do
    /// not cover `base` (or the sweep has them off, or there is a single run).
    #[cfg(feature = "lanes")]
    fn run_lanes(
        &self,
        base: &Scenario,
        start: u64,
        out: &mut [SweepRun],
        cancel: &AtomicBool,
        parallel: bool,
    ) -> Option<Result<(), ScenarioError>> {
        if !self.lanes || out.len() < 2 {
            return None;
        }
        match self.precision {
            Precision::F64 => {
                Some(self.in_lanes(&LaneLoop::<LanesF64>::for_scenario(base)?, base, start, out, cancel, parallel))
            }
            Precision::F32 => {
                Some(self.in_lanes(&LaneLoop::<LanesF32>::for_scenario(base)?, base, start, out, cancel, parallel))
            }
        }
    }

    #[cfg(feature = "lanes")]
    fn in_lanes<V: crate::lanes::Lanes>(
        &self,
        lanes: &LaneLoop<V>,
        base: &Scenario,
        start: u64,
        out: &mut [SweepRun],
        cancel: &AtomicBool,
        parallel: bool,
    ) -> Result<(), ScenarioError>
    where
        LaneLoop<V>: Sync,
    {
        let chunk =
            |c: usize, chunk: &mut [SweepRun]| self.lane_chunk(lanes, base, start + (c * V::L) as u64, chunk, cancel);
        #[cfg(feature = "rayon")]
        if parallel {
            use rayon::prelude::*;
            return out.par_chunks_mut(V::L).enumerate().try_for_each(|(c, runs)| chunk(c, runs));
        }
        let _ = parallel;
        out.chunks_mut(V::L).enumerate().try_for_each(|(c, runs)| chunk(c, runs))
    }

    /// Runs `start, …` (at most `L`) together in lanes; a run the lanes do not finish runs
    /// alone (rare: without a reference table).
    #[cfg(feature = "lanes")]
    fn lane_chunk<V: crate::lanes::Lanes>(
        &self,
        lanes: &LaneLoop<V>,
        base: &Scenario,
        start: u64,
        out: &mut [SweepRun],
        cancel: &AtomicBool,
    ) -> Result<(), ScenarioError> {
        if cancel.load(Ordering::Relaxed) {
            return Err(ScenarioError::Interrupted);
        }
        let scenarios: alloc::vec::Vec<Option<Scenario>> =
            (start..).take(out.len()).map(|i| self.scenario(base, i).ok()).collect();
        let metrics = lanes.metrics(&scenarios);
        for (i, ((slot, sc), m)) in out.iter_mut().zip(&scenarios).zip(metrics).enumerate() {
            let index = start + i as u64;
            *slot = match (sc, m) {
                (Some(sc), Some(metrics)) => self.sweep_run(base, index, sc, metrics),
                _ => self.run_scalar(base, index, None, cancel)?,
            };
        }
        Ok(())
    }

    /// Run `index` in `f64`, its reference replayed from `table` when there is one.
    #[cfg(feature = "std")]
    pub fn run_replayed(
        &self,
        base: &Scenario,
        index: u64,
        table: Option<&ReferenceTable>,
        cancel: &AtomicBool,
    ) -> Result<SweepRun, ScenarioError> {
        self.run_by(base, index, cancel, |sc| crate::replay::run_metrics(sc, table, || cancel.load(Ordering::Relaxed)))
    }
}

/// The index of the worst run: the largest [`Metrics::ranking_error`] (diverged runs rank
/// worst, then empty windows); ties go to the first. `None` for no runs.
pub fn worst_index<'a>(metrics: impl IntoIterator<Item = &'a Metrics<2>>) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, m) in metrics.into_iter().enumerate() {
        let e = m.ranking_error();
        if best.is_none_or(|(_, b)| e > b) {
            best = Some((i, e));
        }
    }
    best.map(|(i, _)| i)
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::scenario::ScenarioName;

    #[test]
    fn noise_seeds_and_base_plan_the_runs() {
        let mut base = Scenario::builtin(ScenarioName::Ch8Circle);
        base.sim.seed = 10;
        let plain = CoefficientSweep::try_new(&base, 0.3, 7).unwrap();
        assert_eq!(plain.plan(&base, 4), (Some(4), 10), "defaults: run i is draw i under sim.seed");
        let sw = plain.with_noise_seeds(3).unwrap().with_base(true);
        let plans: std::vec::Vec<_> = (0..7).map(|i| sw.plan(&base, i)).collect();
        assert_eq!(
            plans,
            [(None, 10), (None, 11), (None, 12), (Some(0), 10), (Some(0), 11), (Some(0), 12), (Some(1), 10)]
        );
        assert_eq!(sw.scenario(&base, 1).unwrap().plant, base.plant, "plant 0 is the scenario's own");
        assert_eq!(sw.scenario(&base, 5).unwrap(), {
            let mut d = base.with_drawn_coefficients(0.3, 7, 0).unwrap();
            d.sim.seed = 12;
            d
        });
        assert!(plain.with_noise_seeds(0).is_err());
    }
}
