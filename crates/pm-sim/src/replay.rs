//! A joint reference evaluated once and replayed by many runs.
//!
//! Every run of a coefficient sweep follows the same path with the same period: only the
//! simulated muscles differ. Its joint references (the path, its derivatives and the
//! inverse kinematics: about a fifth of a two-joint period's work) are therefore recorded
//! once per sweep call ([`ReferenceTable::record`]) and replayed by each run
//! ([`Replayed`]). A replayed run is the live run bit for bit: the table holds the values
//! the live source returned at the very times the loop asks for (`t_k = dt·k`, in pairs, as
//! [`crate::closed_loop::run_with`] asks), errors included; a time it did not record is
//! asked of the live source.
//!
//! The table is `f64` (sweeps run in `f64`) and lives on the heap (`std` feature): it is a
//! sweep's tool, not the firmware's.

extern crate alloc;

use alloc::vec::Vec;
use core::cell::Cell;

use nalgebra::SVector;
use pm_control::Controller;
use pm_model::reference::ReferenceSource;
use pm_model::{JointReference, ModelError, Plant};

use crate::error::ScenarioError;
use crate::record::Diagnostics;
use crate::scenario::{LoopParts, LoopVisitor, ReferenceSpec, Scenario};

/// One recorded reference: position, velocity, acceleration of up to two joints.
type Row = Result<[f64; 6], ModelError>;

/// The references of one scenario at `t_k = dt·k`, `k = 0, 1, …`, recorded from its live
/// source.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceTable {
    /// The loop's period (the controller's, as the loop computes `t_k`).
    dt: f64,
    rows: Vec<Row>,
    /// What it was recorded from.
    spec: ReferenceSpec,
}

impl ReferenceTable {
    /// Most periods a table holds (3.7 MB, 655 s at 100 Hz): a long run's later periods are
    /// asked of the live source, so that a table stays a small part of a sweep's memory.
    pub const MAX_PERIODS: usize = 1 << 16;

    /// Records `sc`'s reference over its run, or its first [`Self::MAX_PERIODS`] periods
    /// (an even number of periods, as the loop asks for them in pairs).
    pub fn record(sc: &Scenario) -> Result<Self, ScenarioError> {
        sc.visit::<f64, _>(Record)
    }

    /// The table for `runs` runs of `base` and its variants: `None` when there is nothing
    /// to share (fewer than two runs), the reference is too cheap to be worth a table (a
    /// hold, the chapter 6 sines), or the base cannot be built (each run then reports its
    /// own error, as without a table).
    pub fn for_runs(base: &Scenario, runs: usize) -> Option<Self> {
        if runs < 2 || !matches!(base.reference, ReferenceSpec::Path(_)) {
            return None;
        }
        Self::record(base).ok()
    }

    /// The period the table was recorded at.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Periods recorded.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// No periods recorded.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Whether the table holds `sc`'s reference: the same path specification and period.
    pub fn is_for(&self, sc: &Scenario) -> bool {
        self.spec == sc.reference && self.dt == sc.sim.dt
    }

    /// Row `k` as a reference of `N` joints.
    #[inline]
    fn row<const N: usize>(&self, k: usize) -> Result<JointReference<f64, N>, ModelError> {
        let r = self.rows[k]?;
        let v = |o: usize| SVector::<f64, N>::from_fn(|i, _| r[o + i]);
        Ok(JointReference { position: v(0), velocity: v(2), acceleration: v(4) })
    }
}

/// Records the reference of the loop it is handed.
struct Record;

impl LoopVisitor<f64> for Record {
    type Output = ReferenceTable;

    fn visit<P, C, R, const N: usize, const M: usize>(
        self,
        parts: LoopParts<'_, f64, P, C, R, N, M>,
    ) -> Result<ReferenceTable, ScenarioError>
    where
        P: Plant<f64, N, M> + Copy,
        C: Controller<f64, N, M>,
        C::Output: Diagnostics<f64, N, M>,
        R: ReferenceSource<f64, N>,
    {
        let dt = parts.controller.period();
        let periods = parts.scenario.periods().min(ReferenceTable::MAX_PERIODS);
        let mut rows = Vec::with_capacity(periods + 1);
        let row = |r: Result<JointReference<f64, N>, ModelError>| -> Row {
            let r = r?;
            let mut out = [0.0; 6];
            for i in 0..N {
                (out[i], out[2 + i], out[4 + i]) = (r.position[i], r.velocity[i], r.acceleration[i]);
            }
            Ok(out)
        };
        // The same times, computed the same way, and the same pairs as the loop's.
        let mut k = 0;
        while k < periods {
            let [now, then] = parts.reference.reference_pair(dt * (k as f64), dt * ((k + 1) as f64));
            rows.push(row(now));
            rows.push(row(then));
            k += 2;
        }
        Ok(ReferenceTable { dt, rows, spec: parts.scenario.reference })
    }
}

/// A reference source that replays `table` and asks `live` for any other time.
pub struct Replayed<'a, R> {
    live: &'a R,
    table: &'a ReferenceTable,
    /// The period expected next (the loop asks in order).
    next: Cell<usize>,
}

impl<'a, R> Replayed<'a, R> {
    /// Replays `table` (recorded from a source equal to `live`).
    pub fn new(live: &'a R, table: &'a ReferenceTable) -> Self {
        Self { live, table, next: Cell::new(0) }
    }

    /// The period whose time is exactly `t`, if recorded.
    #[inline]
    fn period_at(&self, t: f64) -> Option<usize> {
        let dt = self.table.dt;
        let k = self.next.get();
        if k < self.table.rows.len() && dt * (k as f64) == t {
            return Some(k);
        }
        let g = (t / dt).round();
        if g >= 0.0 && g < self.table.rows.len() as f64 && dt * g == t {
            Some(g as usize)
        } else {
            None
        }
    }
}

impl<R: ReferenceSource<f64, N>, const N: usize> ReferenceSource<f64, N> for Replayed<'_, R> {
    #[inline]
    fn reference(&self, t: f64) -> Result<JointReference<f64, N>, ModelError> {
        match self.period_at(t) {
            Some(k) => {
                self.next.set(k + 1);
                self.table.row(k)
            }
            None => self.live.reference(t),
        }
    }

    #[inline]
    fn reference_pair(&self, t0: f64, t1: f64) -> [Result<JointReference<f64, N>, ModelError>; 2] {
        match self.period_at(t0) {
            Some(k) if k + 1 < self.table.rows.len() && self.table.dt * ((k + 1) as f64) == t1 => {
                self.next.set(k + 2);
                [self.table.row(k), self.table.row(k + 1)]
            }
            _ => self.live.reference_pair(t0, t1),
        }
    }
}

/// Runs `sc` in `f64` for its metrics, its reference replayed from `table` where the table
/// is `sc`'s ([`ReferenceTable::is_for`]); asks `stop` as [`crate::run::run_scenario_until`].
pub fn run_metrics(
    sc: &Scenario,
    table: Option<&ReferenceTable>,
    stop: impl FnMut() -> bool,
) -> Result<crate::run::Outcome, ScenarioError> {
    match table {
        Some(table) if table.is_for(sc) => sc.visit::<f64, _>(ReplayedMetrics { table, stop }),
        _ => crate::run::run_scenario_until::<f64>(sc, stop),
    }
}

/// Runs a scenario's loop for its metrics with its reference replayed from a table.
struct ReplayedMetrics<'t, F> {
    table: &'t ReferenceTable,
    stop: F,
}

impl<F: FnMut() -> bool> LoopVisitor<f64> for ReplayedMetrics<'_, F> {
    type Output = crate::run::Outcome;

    fn visit<P, C, R, const N: usize, const M: usize>(
        self,
        parts: LoopParts<'_, f64, P, C, R, N, M>,
    ) -> Result<crate::run::Outcome, ScenarioError>
    where
        P: Plant<f64, N, M> + Copy,
        C: Controller<f64, N, M>,
        C::Output: Diagnostics<f64, N, M>,
        R: ReferenceSource<f64, N>,
    {
        if self.table.dt != parts.controller.period() {
            return crate::run::MetricsOnly(self.stop).visit(parts);
        }
        let live = parts.reference;
        let replayed = Replayed::new(live, self.table);
        crate::run::MetricsOnly(self.stop).visit(parts.with_reference(&replayed))
    }
}
