//! Runs of one base scenario `L` at a time (a coefficient sweep's): each lane its own drawn
//! plant (and noise seed), the same controller, reference and start; the metrics of each
//! lane accumulated as the scalar run accumulates them
//! ([`MetricsAccumulator::record_period`]).
//!
//! A lane that leaves what the lanes cover (an angle outside the direct `sin_cos` range, a
//! controller fault, a state that is no longer finite, which the scalar loop reports as
//! diverged) or whose scenario does not build has no metrics here: the caller runs it alone
//! (`crate::sweep` does), so that every run's result is the scalar run's, bit for bit.

extern crate alloc;

use alloc::vec::Vec;
use nalgebra::Vector2;
use pm_control::Controller;
use pm_model::random::GaussianPerturbation;
use pm_model::reference::ReferenceSource;
use pm_model::{Arm2, JointReference, JointState, Plant, Real};

use super::arm::{advance, coefficients, Body, Held, State};
use super::smc::{after, SmcLanes};
use super::Lanes;
use crate::error::ScenarioError;
use crate::metrics::{outside_valid_pressure, Metrics, MetricsAccumulator, PeriodMetrics};
use crate::record::Diagnostics;
use crate::replay::ReferenceTable;
use crate::scenario::{ControllerSpec, LoopParts, LoopVisitor, PlantSpec, ReferenceSpec, Scenario};

/// Most lanes of a vector (`f32x8`).
pub const MAX_LANES: usize = 8;

/// The loop every run of a sweep of one base scenario shares, in lanes of `V`.
#[derive(Clone, Debug)]
pub struct LaneLoop<V: Lanes> {
    smc: SmcLanes<V>,
    body: Body<V>,
    /// The reference of every period, as the loop asks for it (two at a time).
    rows: Vec<JointReference<V::S, 2>>,
    x0: JointState<V::S, 2>,
    dt: V::S,
    /// The metrics' period and window start (`f64`, as the scalar run's).
    metrics: (f64, f64),
    noise: bool,
}

/// What the lanes read of a scenario's built loop.
struct Built<T: Real> {
    model: Arm2<T>,
    plant: Arm2<T>,
    x0: JointState<T, 2>,
    dt: T,
    rows: Option<Vec<JointReference<T, 2>>>,
}

/// Reads the arm, the start and the period of a loop (and, with `rows`, its references);
/// `None` for a loop the lanes do not cover (a rig, heat drift, not the two-joint arm).
struct Read {
    rows: bool,
}

impl<T: Real> LoopVisitor<T> for Read {
    type Output = Option<Built<T>>;

    fn visit<P, C, R, const N: usize, const M: usize>(
        self,
        parts: LoopParts<'_, T, P, C, R, N, M>,
    ) -> Result<Self::Output, ScenarioError>
    where
        P: Plant<T, N, M> + Copy,
        C: Controller<T, N, M>,
        C::Output: Diagnostics<T, N, M>,
        R: ReferenceSource<T, N>,
    {
        let (Some(arms), None, None, 2) = (parts.arms, &parts.rig, &parts.heat, N) else {
            return Ok(None);
        };
        let two = |v: &nalgebra::SVector<T, N>| Vector2::new(v[0], v[1]);
        let x0 = JointState::new(two(&parts.x0.position), two(&parts.x0.velocity));
        let dt = parts.controller.period();
        let rows = if self.rows {
            // The times the loop asks for, computed as it computes them, in its pairs.
            let periods = parts.scenario.periods();
            let mut rows = Vec::with_capacity(periods + 1);
            let mut k = 0;
            while k < periods {
                let pair = parts.reference.reference_pair(dt * T::lit(k as f64), dt * T::lit((k + 1) as f64));
                for r in pair.into_iter().take(periods - k) {
                    // An unreachable point makes a reference fault: the scalar loop's business.
                    match r {
                        Ok(r) if r.is_finite() => rows.push(JointReference {
                            position: two(&r.position),
                            velocity: two(&r.velocity),
                            acceleration: two(&r.acceleration),
                        }),
                        _ => return Ok(None),
                    }
                }
                k += 2;
            }
            Some(rows)
        } else {
            None
        };
        Ok(Some(Built { model: *arms.model, plant: *arms.plant, x0, dt, rows }))
    }
}

impl<V: Lanes> LaneLoop<V> {
    /// The lanes of `base`'s loop, or `None` where they do not cover it: they take the
    /// two-joint arm on a path, under the SMC with constant laws and the nominal allocation,
    /// with the ideal rig, one RK4 step per period, no heat drift, no scheduled switch, and
    /// runs of at most [`ReferenceTable::MAX_PERIODS`] periods (the lanes hold every
    /// period's reference and check for Ctrl-C between runs only; longer runs go one at a
    /// time, with the table's first periods and the loop's own interrupt checks).
    pub fn for_scenario(base: &Scenario) -> Option<Self> {
        // L ≤ 32 lane bits in a `u32`, and the noise draws' array.
        const { assert!(V::L <= MAX_LANES) };
        let sim = &base.sim;
        let plain = base.periods() <= ReferenceTable::MAX_PERIODS
            && base.switch.is_none()
            && base.sensor.is_none()
            && base.valve.is_none()
            && base.faults.is_empty()
            && sim.heat.is_none()
            && sim.substeps == 1
            && matches!(base.plant, PlantSpec::Arm2 { .. })
            && matches!(base.reference, ReferenceSpec::Path(_));
        let (true, ControllerSpec::Smc(params) | ControllerSpec::Fsmc(params)) = (plain, &base.controller) else {
            return None;
        };
        let built = base.visit::<V::S, _>(Read { rows: true }).ok()??;
        let smc = SmcLanes::of(&built.model, params)?;
        Some(Self {
            smc,
            body: Body::of(&built.model),
            rows: built.rows?,
            x0: built.x0,
            dt: built.dt,
            metrics: (sim.dt, sim.transient),
            noise: sim.noise_dbw > f64::NEG_INFINITY,
        })
    }

    /// The metrics of `runs` (variants of the base that differ in their muscle sets and
    /// `sim.seed` only), the first `L` stepped together; one entry a run, `None` for a run
    /// the lanes did not finish (no scenario, one that does not build, one that left the
    /// lanes' ground, or one past the first `L`), which the caller runs alone.
    pub fn metrics(&self, runs: &[Option<Scenario>]) -> Vec<Option<Metrics<2>>> {
        let n = runs.len().min(V::L);
        if n == 0 {
            return Vec::new();
        }
        let beyond = core::iter::repeat_n(None, runs.len() - n);
        // Each lane's plant, as its scalar run builds it; a lane without one runs alone.
        let mut rerun = 0u32;
        let mut plants: Vec<Arm2<V::S>> = Vec::with_capacity(n);
        let mut noise: Vec<GaussianPerturbation<V::S, 2>> = Vec::with_capacity(n);
        for (i, sc) in runs.iter().take(n).enumerate() {
            let built = sc.as_ref().and_then(|sc| sc.visit::<V::S, _>(Read { rows: false }).ok().flatten());
            let gen = sc.as_ref().and_then(|sc| GaussianPerturbation::from_dbw(sc.sim.noise_dbw, sc.sim.seed).ok());
            match (built, gen) {
                (Some(b), Some(g)) if b.x0 == self.x0 && b.dt == self.dt => {
                    plants.push(b.plant);
                    noise.push(g);
                }
                _ => {
                    rerun |= 1 << i;
                    plants.push(Arm2::nominal());
                    noise.push(GaussianPerturbation::none());
                }
            }
        }
        let coefficients = coefficients::<V>(&plants);
        let accumulators = self.run_lanes(&coefficients, &mut noise, n, &mut rerun);
        let finished = accumulators.iter().enumerate().map(|(i, a)| (rerun & (1 << i) == 0).then(|| a.finish(false)));
        finished.chain(beyond).collect()
    }

    /// The loop of `n` lanes: their metrics; lanes that leave the lanes' ground are added to
    /// `rerun`.
    fn run_lanes(
        &self,
        coefficients: &super::arm::Coefficients<V>,
        noise: &mut [GaussianPerturbation<V::S, 2>],
        n: usize,
        rerun: &mut u32,
    ) -> Vec<MetricsAccumulator<2>> {
        let zero = V::splat(V::S::lit(0.0));
        let dt = V::splat(self.dt);
        let mut accumulators = alloc::vec![MetricsAccumulator::<2>::new(self.metrics.0, self.metrics.1); n];
        let lanes = (1u32 << n) - 1;
        // Lanes still running: not handed to the scalar code.
        let mut alive = lanes & !*rerun;
        let mut x = State::gather(|_| self.x0);
        let mut memory = self.smc.initial_state();
        let mut deflating = [V::none(); 4];
        let mut previous = None;
        let mut at_stop = [V::none(); 2];
        for (k, r) in self.rows.iter().enumerate() {
            if alive == 0 {
                break;
            }
            let t = (self.dt * V::S::lit(k as f64)).to_f64();
            let a = self.smc.step(&mut memory, &x, r);
            *rerun |= alive & !a.ok.mask_bits();
            alive &= a.ok.mask_bits();
            let p = a.pressures;
            let prev = previous.unwrap_or(p);
            deflating = core::array::from_fn(|i| after(deflating[i], prev[i], p[i]));
            previous = Some(p);
            let perturbation = if self.noise {
                let mut draws = [Vector2::zeros(); MAX_LANES];
                for (d, g) in draws.iter_mut().zip(noise.iter_mut()) {
                    *d = g.sample();
                }
                [V::from_fn(|i| draws[i][0]), V::from_fn(|i| draws[i][1])]
            } else {
                [zero; 2]
            };
            let error = [x.q[0] - V::splat(r.position[0]), x.q[1] - V::splat(r.position[1])];
            let (stop0, stop1, saturated) = (at_stop[0].mask_bits(), at_stop[1].mask_bits(), a.saturated.mask_bits());
            for (i, acc) in accumulators.iter_mut().enumerate() {
                if alive & (1 << i) == 0 {
                    continue;
                }
                acc.record_period(&PeriodMetrics {
                    t,
                    error: [error[0].lane(i).to_f64(), error[1].lane(i).to_f64()],
                    command: [a.command[0].lane(i).to_f64(), a.command[1].lane(i).to_f64()],
                    at_stop: [stop0 & (1 << i) != 0, stop1 & (1 << i) != 0],
                    saturated: saturated & (1 << i) != 0,
                    outside_valid_pressure: p.iter().fold(false, |any, p| any | outside_valid_pressure(p.lane(i))),
                    fault: false,
                    reference_fault: false,
                });
            }
            let held = Held { pressures: p, deflating, perturbation };
            let stepped = advance(&self.body, coefficients, &mut x, &held, dt);
            at_stop = stepped.at_stop;
            // A state that is not finite ends the scalar run (diverged); it comes after an
            // angle out of the direct range in all but contrived cases, and either way the
            // scalar code gives that run's result.
            let kept = stepped.in_direct_range.and(x.finite()).mask_bits();
            *rerun |= alive & !kept;
            alive &= kept;
        }
        accumulators
    }
}
