//! The heap-free closed loop: plant, controller, reference, perturbation and heat drift,
//! with every period handed to a caller-provided sink.
//!
//! Per period `k` (time `t_k = k·dt`): the reference is evaluated, the controller steps on
//! the measured state, the pressures are held over the period (zero-order hold) while the
//! plant is advanced by RK4 in `substeps` steps with the perturbation `N_k` held, and the
//! end stops are applied. The sink sees the state at `t_k` and what was applied over
//! `[t_k, t_{k+1})`.

use nalgebra::SVector;
use pm_model::heat::{HeatDrift, HeatState};
use pm_model::random::GaussianPerturbation;
use pm_model::{Inflation, JointReference, JointState, Plant, Real};

use crate::controller::Controller;
use crate::output::ControlOutput;
use crate::reference::ReferenceSource;

/// Everything known about one control period.
#[derive(Copy, Clone, Debug)]
pub struct StepRecord<T: Real, const N: usize, const M: usize> {
    /// Period index `k`.
    pub k: usize,
    /// Time `t_k` (s).
    pub t: T,
    /// Measured state at `t_k`.
    pub state: JointState<T, N>,
    /// Reference at `t_k` (the last good one if `reference_fault`).
    pub reference: JointReference<T, N>,
    /// The controller's output, applied over the period.
    pub output: ControlOutput<T, N, M>,
    /// The perturbation `N_k` added to `θ̈` over the period.
    pub perturbation: SVector<T, N>,
    /// Which joints were on an end stop at `t_k`.
    pub at_stop: [bool; N],
    /// The reference could not be evaluated at `t_k` (unreachable point).
    pub reference_fault: bool,
    /// Coefficient scale of each muscle from heat drift (1 without it).
    pub heat_scale: [T; M],
    /// Inflation status of each simulated muscle over the period.
    pub status: [Inflation; M],
}

/// Receives every period of a run.
pub trait Sink<T: Real, const N: usize, const M: usize> {
    /// Called once per period, in order.
    fn record(&mut self, r: &StepRecord<T, N, M>);
}

impl<T: Real, const N: usize, const M: usize, F: FnMut(&StepRecord<T, N, M>)> Sink<T, N, M> for F {
    fn record(&mut self, r: &StepRecord<T, N, M>) {
        self(r)
    }
}

/// Two sinks fed together.
pub struct Tee<'a, A, B>(pub &'a mut A, pub &'a mut B);

impl<T: Real, const N: usize, const M: usize, A: Sink<T, N, M>, B: Sink<T, N, M>> Sink<T, N, M> for Tee<'_, A, B> {
    fn record(&mut self, r: &StepRecord<T, N, M>) {
        self.0.record(r);
        self.1.record(r);
    }
}

/// Settings of a run.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct LoopSettings {
    /// Number of control periods.
    pub periods: usize,
    /// RK4 steps per period (1 in the dissertation).
    pub substeps: u32,
}

/// How a run ended.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct RunSummary<T: Real, const N: usize> {
    /// Periods simulated.
    pub periods: usize,
    /// The state after the last period.
    pub final_state: JointState<T, N>,
    /// The plant state became non-finite and the run stopped early.
    pub diverged: bool,
}

/// Runs the closed loop from `x0`. Allocation-free; the perturbation generator is
/// advanced in place so that a caller can continue a run.
pub fn run<T, P, C, R, S, const N: usize, const M: usize>(
    plant: &P,
    controller: &C,
    reference: &R,
    x0: JointState<T, N>,
    settings: LoopSettings,
    perturbation: &mut GaussianPerturbation<T, N>,
    heat: Option<&HeatDrift<T>>,
    sink: &mut S,
) -> RunSummary<T, N>
where
    T: Real,
    P: Plant<T, N, M> + Copy,
    C: Controller<T, N, M>,
    R: ReferenceSource<T, N>,
    S: Sink<T, N, M>,
{
    let dt = controller.period();
    let mut x = x0;
    let mut cstate = controller.initial_state();
    let mut heat_state = HeatState::<T, M>::default();
    let base_muscles = plant.muscles();
    let mut last_ref = JointReference::hold(x0.position);
    let mut status = [Inflation::Inflating; M];
    let mut previous: Option<[T; M]> = None;
    let mut at_stop = [false; N];
    let mut diverged = false;
    let mut k = 0;
    while k < settings.periods {
        let t = dt * T::lit(k as f64);
        let (r, reference_fault) = match reference.reference(t) {
            Ok(r) if r.is_finite() => (r, false),
            _ => (last_ref, true),
        };
        last_ref = r;
        // The record is built around the step's output, so the output is not copied into it.
        let mut rec = StepRecord {
            k,
            t,
            state: x,
            reference: r,
            output: controller.step(&mut cstate, &x, &r),
            perturbation: SVector::zeros(),
            at_stop,
            reference_fault,
            heat_scale: [T::one(); M],
            status,
        };
        let p = rec.output.pressures;
        let prev = previous.unwrap_or(p);
        for i in 0..M {
            status[i] = status[i].after(prev[i], p[i]);
        }
        // Borrowed unless heat drift changes the muscles: the plant is not copied each period.
        let heated;
        let (stepped, heat_scale) = match heat {
            Some(h) => {
                let scale = h.update(&mut heat_state, &prev, &p);
                let mut m = base_muscles;
                for i in 0..M {
                    m[i] = m[i].scaled(scale[i]);
                }
                heated = plant.with_muscles(m);
                (&heated, scale)
            }
            None => (plant, [T::one(); M]),
        };
        previous = Some(p);
        let n = perturbation.sample();
        (rec.perturbation, rec.heat_scale, rec.status) = (n, heat_scale, status);
        sink.record(&rec);
        at_stop = stepped.advance(&mut x, &p, &status, &n, dt, settings.substeps);
        k += 1;
        if !x.is_finite() {
            diverged = true;
            break;
        }
    }
    RunSummary { periods: k, final_state: x, diverged }
}
