//! Running a scenario: its loop with the metrics accumulated online, and optionally every
//! period handed to a sink (a [`crate::record::Recorder`], a test's closure).

use pm_control::Controller;
use pm_model::reference::ReferenceSource;
use pm_model::{Plant, Real};

use crate::closed_loop::{run, run_with, LoopSettings, RunSummary, Sink, StepRecord};
use crate::error::ScenarioError;
use crate::metrics::{Metrics, MetricsAccumulator};
use crate::record::Diagnostics;
use crate::scenario::{LoopParts, LoopVisitor, Scenario};

/// What a scenario run measured.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Joints of the plant (1 or 2); entries past it in `metrics` are zero.
    pub joints: usize,
    /// Muscles of the plant.
    pub muscles: usize,
    /// Closed-loop metrics (with `diverged`).
    pub metrics: Metrics<2>,
    /// The chapter 6 uncertainty `(δ_f, δ_b)` actually simulated (one-joint plants).
    pub uncertainty: Option<(f64, f64)>,
}

impl Outcome {
    /// The state became non-finite and the run stopped.
    pub fn diverged(&self) -> bool {
        self.metrics.diverged
    }
}

impl<T: Real, P, C, R, const N: usize, const M: usize> LoopParts<'_, T, P, C, R, N, M>
where
    P: Plant<T, N, M> + Copy,
    C: Controller<T, N, M>,
    R: ReferenceSource<T, N>,
{
    /// Runs the loop for the scenario's duration, feeding every period to `sink` and to the
    /// metrics; stops early if the sink says it was interrupted. Allocation-free.
    pub fn run<S: Sink<T, N, M, C::Output>>(&mut self, sink: &mut S) -> (Metrics<N>, RunSummary<T, N>) {
        let sim = &self.scenario.sim;
        let mut both = WithMetrics { metrics: MetricsAccumulator::<N>::new(sim.dt, sim.transient), sink };
        let settings = LoopSettings { periods: self.scenario.periods(), substeps: sim.substeps };
        let summary = match &self.rig {
            None => run(
                self.plant,
                self.controller,
                self.reference,
                self.x0,
                settings,
                &mut self.noise,
                self.heat.as_ref(),
                &mut both,
            ),
            Some(rig) => run_with(
                self.plant,
                self.controller,
                self.reference,
                self.x0,
                settings,
                &mut self.noise,
                self.heat.as_ref(),
                &mut rig.start(),
                &mut both,
            ),
        };
        (both.metrics.finish(summary.diverged), summary)
    }

    /// The outcome of `metrics` for this scenario.
    pub fn outcome(&self, metrics: &Metrics<N>) -> Result<Outcome, ScenarioError> {
        let sc = self.scenario;
        let uncertainty = match sc.plant {
            crate::scenario::PlantSpec::OneJoint { uncertainty, .. } => Some(sc.limb_uncertainty(uncertainty)?),
            _ => None,
        };
        Ok(Outcome { joints: N, muscles: M, metrics: metrics.widen(), uncertainty })
    }
}

/// A sink and the metrics, fed together; interrupted when the sink is.
struct WithMetrics<'s, const N: usize, S> {
    metrics: MetricsAccumulator<N>,
    sink: &'s mut S,
}

impl<T: Real, const N: usize, const M: usize, O, S> Sink<T, N, M, O> for WithMetrics<'_, N, S>
where
    O: pm_control::ControlOutput<T, N, M>,
    S: Sink<T, N, M, O>,
{
    #[inline(always)]
    fn record(&mut self, r: &StepRecord<T, N, M, O>) {
        self.metrics.record(r);
        self.sink.record(r);
    }

    #[inline]
    fn interrupted(&mut self) -> bool {
        self.sink.interrupted()
    }
}

/// A sink that records nothing and is interrupted when `stop()` says so.
pub struct Interruptible<F>(pub F);

impl<T: Real, const N: usize, const M: usize, O, F: FnMut() -> bool> Sink<T, N, M, O> for Interruptible<F> {
    #[inline(always)]
    fn record(&mut self, _: &StepRecord<T, N, M, O>) {}

    #[inline]
    fn interrupted(&mut self) -> bool {
        (self.0)()
    }
}

/// Runs a scenario's loop for its metrics only.
pub(crate) struct MetricsOnly<F>(pub(crate) F);

impl<T: Real, F: FnMut() -> bool> LoopVisitor<T> for MetricsOnly<F> {
    type Output = Outcome;

    fn visit<P, C, R, const N: usize, const M: usize>(
        self,
        mut parts: LoopParts<'_, T, P, C, R, N, M>,
    ) -> Result<Outcome, ScenarioError>
    where
        P: Plant<T, N, M> + Copy,
        C: Controller<T, N, M>,
        C::Output: Diagnostics<T, N, M>,
        R: ReferenceSource<T, N>,
    {
        let (m, summary) = parts.run(&mut Interruptible(self.0));
        if summary.interrupted {
            return Err(ScenarioError::Interrupted);
        }
        parts.outcome(&m)
    }
}

/// Runs `sc` in precision `T` and returns its metrics. Allocation-free.
pub fn run_scenario<T: Real>(sc: &Scenario) -> Result<Outcome, ScenarioError> {
    sc.visit::<T, _>(MetricsOnly(|| false))
}

/// As [`run_scenario`], asking `stop` every few thousand periods whether to give up
/// ([`ScenarioError::Interrupted`]).
pub fn run_scenario_until<T: Real>(sc: &Scenario, stop: impl FnMut() -> bool) -> Result<Outcome, ScenarioError> {
    sc.visit::<T, _>(MetricsOnly(stop))
}

struct Check;

impl<T: Real> LoopVisitor<T> for Check {
    type Output = ();

    fn visit<P, C, R, const N: usize, const M: usize>(
        self,
        _: LoopParts<'_, T, P, C, R, N, M>,
    ) -> Result<(), ScenarioError>
    where
        P: Plant<T, N, M> + Copy,
        C: Controller<T, N, M>,
        C::Output: Diagnostics<T, N, M>,
        R: ReferenceSource<T, N>,
    {
        Ok(())
    }
}

impl Scenario {
    /// Checks every parameter by building the plant, controller, reference, perturbation
    /// and heat drift once (in `f64` and `f32`: a value may fit one precision only), and that
    /// an end-effector path stays reachable over the run. With `std`, the last paths found
    /// reachable are remembered, so a scenario loaded again does not sample its path again.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.validate_parts()?;
        Ok(self.check_path_memoized()?)
    }

    /// [`Self::validate`] without the path's reachability (which samples the path).
    pub fn validate_parts(&self) -> Result<(), ScenarioError> {
        self.visit::<f64, _>(Check)?;
        self.visit::<f32, _>(Check)
    }
}
