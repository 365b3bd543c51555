//! The heap-free closed loop: plant, controller, reference, perturbation and heat drift,
//! the rig's sensors, valves and faults, with every period handed to a caller-provided sink.
//!
//! Per period `k` (time `t_k = k·dt`): the reference is evaluated, the rig's faults of the
//! period are evaluated, the sensors turn the true state into the measured one (sensor →
//! estimator), the controller steps on the measured state, the valves turn its set points
//! into the muscles' pressures (controller → valve → plant), those are held over the
//! period (zero-order hold) while the plant (with a payload, heat drift) is advanced by RK4
//! in `substeps` steps with the perturbation `N_k` held, and the end stops are applied. The
//! sink sees the state at `t_k` and what was applied over `[t_k, t_{k+1})`.
//!
//! [`run`] is the ideal loop ([`IdealRig`]: the controller measures the true state, the
//! muscles receive the set points), unchanged bit for bit by the rig; [`run_with`] takes any
//! [`RigModel`] (docs/rig.md).

use nalgebra::SVector;
use pm_model::heat::{HeatDrift, HeatState};
use pm_model::random::GaussianPerturbation;
use pm_model::{Inflation, JointReference, JointState, Plant, Real};

use pm_control::{ControlOutput, Controller};
use pm_model::reference::ReferenceSource;

use crate::rig::{IdealRig, RigModel};

/// Everything known about one control period; `O` is the controller's output type.
#[derive(Copy, Clone, Debug)]
pub struct StepRecord<'a, T: Real, const N: usize, const M: usize, O> {
    /// Period index `k`.
    pub k: usize,
    /// Time `t_k` (s).
    pub t: T,
    /// The true (simulated) state at `t_k`.
    pub state: JointState<T, N>,
    /// What the controller received at `t_k` (the true state with an ideal rig).
    pub measured: JointState<T, N>,
    /// Reference at `t_k` (the last good one if `reference_fault`).
    pub reference: JointReference<T, N>,
    /// The controller's output, applied over the period. Borrowed from where the step
    /// returned it: a record holding it by value made the loop copy it there (136 bytes in
    /// `f64`, a `memcpy` call each period).
    pub output: &'a O,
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
    /// The pressures the muscles received over the period (the controller's set points
    /// with ideal valves).
    pub delivered: [T; M],
    /// The rig's active faults, one bit per kind (`crate::scenario::FaultKind::bit`).
    pub rig_faults: u8,
}

/// RK4 steps between two calls of [`Sink::interrupted`] (~4 ms of a two-joint loop); at
/// least once per period.
pub const INTERRUPT_CHECK_STEPS: usize = 1 << 14;

/// Receives every period of a run.
pub trait Sink<T: Real, const N: usize, const M: usize, O> {
    /// Called once per period, in order.
    fn record(&mut self, r: &StepRecord<T, N, M, O>);

    /// Asked every [`INTERRUPT_CHECK_STEPS`] RK4 steps: `true` stops the run (a caller's
    /// Ctrl-C, a deadline). The default never stops.
    #[inline(always)]
    fn interrupted(&mut self) -> bool {
        false
    }
}

impl<T: Real, const N: usize, const M: usize, O, F: FnMut(&StepRecord<T, N, M, O>)> Sink<T, N, M, O> for F {
    #[inline(always)]
    fn record(&mut self, r: &StepRecord<T, N, M, O>) {
        self(r)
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
    /// The sink asked to stop ([`Sink::interrupted`]) before the last period.
    pub interrupted: bool,
}

/// Runs the closed loop from `x0` with the ideal rig. Allocation-free; the perturbation
/// generator is advanced in place so that a caller can continue a run.
#[inline]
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
    S: Sink<T, N, M, C::Output>,
{
    run_with(plant, controller, reference, x0, settings, perturbation, heat, &mut IdealRig, sink)
}

/// Runs the closed loop from `x0` through the rig `rig` (sensors, valves, faults).
/// Allocation-free.
pub fn run_with<T, P, C, R, G, S, const N: usize, const M: usize>(
    plant: &P,
    controller: &C,
    reference: &R,
    x0: JointState<T, N>,
    settings: LoopSettings,
    perturbation: &mut GaussianPerturbation<T, N>,
    heat: Option<&HeatDrift<T>>,
    rig: &mut G,
    sink: &mut S,
) -> RunSummary<T, N>
where
    T: Real,
    P: Plant<T, N, M> + Copy,
    C: Controller<T, N, M>,
    R: ReferenceSource<T, N>,
    G: RigModel<T, N, M>,
    S: Sink<T, N, M, C::Output>,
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
    let mut interrupted = false;
    let check_every = (INTERRUPT_CHECK_STEPS / settings.substeps.max(1) as usize).max(1);
    let mut until_check = check_every;
    // The plant with the rig's payload, rebuilt when the payload changes.
    let mut loaded = *plant;
    let mut loaded_mass = T::zero();
    let mut k = 0;
    // The references come two periods at a time (`reference_pair`: one evaluation for both
    // on two SIMD lanes where the source supports it); the second waits here.
    let mut pending = None;
    while k < settings.periods {
        until_check -= 1;
        if until_check == 0 {
            until_check = check_every;
            if sink.interrupted() {
                interrupted = true;
                break;
            }
        }
        let t = dt * T::lit(k as f64);
        let next = match pending.take() {
            Some(r) => r,
            None => {
                let [now, then] = reference.reference_pair(t, dt * T::lit((k + 1) as f64));
                pending = Some(then);
                now
            }
        };
        let (r, reference_fault) = match next {
            Ok(r) if r.is_finite() => (r, false),
            _ => (last_ref, true),
        };
        last_ref = r;
        let measured = if G::IDEAL {
            x
        } else {
            rig.begin(k);
            rig.measure(&x)
        };
        let output = controller.step(&mut cstate, &measured, &r);
        let mut rec = StepRecord {
            k,
            t,
            state: x,
            measured,
            reference: r,
            output: &output,
            perturbation: SVector::zeros(),
            at_stop,
            reference_fault,
            heat_scale: [T::one(); M],
            status,
            delivered: [T::zero(); M],
            rig_faults: 0,
        };
        let p =
            if G::IDEAL { rec.output.actuation().pressures } else { rig.actuate(&rec.output.actuation().pressures) };
        let prev = previous.unwrap_or(p);
        for i in 0..M {
            status[i] = status[i].after(prev[i], p[i]);
        }
        let base = if G::IDEAL {
            plant
        } else {
            let mass = rig.payload();
            if mass != loaded_mass {
                loaded = if mass > T::zero() { plant.with_payload(mass).unwrap_or(*plant) } else { *plant };
                loaded_mass = mass;
            }
            &loaded
        };
        let fault_scale = if G::IDEAL { T::one() } else { rig.heat_scale() };
        // Borrowed unless heat drift changes the muscles: the plant is not copied each period.
        let heated;
        let (stepped, heat_scale) = match heat {
            Some(h) => {
                let mut scale = h.update(&mut heat_state, &prev, &p);
                if !G::IDEAL {
                    for s in scale.iter_mut() {
                        *s *= fault_scale;
                    }
                }
                let mut m = base_muscles;
                for i in 0..M {
                    m[i] = m[i].scaled(scale[i]);
                }
                heated = base.with_muscles(m);
                (&heated, scale)
            }
            None if !G::IDEAL && fault_scale != T::one() => {
                let mut m = base_muscles;
                for mi in m.iter_mut() {
                    *mi = mi.scaled(fault_scale);
                }
                heated = base.with_muscles(m);
                (&heated, [fault_scale; M])
            }
            None => (base, [T::one(); M]),
        };
        previous = Some(p);
        let n = perturbation.sample();
        (rec.perturbation, rec.heat_scale, rec.status, rec.delivered) = (n, heat_scale, status, p);
        if !G::IDEAL {
            rec.rig_faults = rig.active();
        }
        sink.record(&rec);
        at_stop = stepped.advance(&mut x, &p, &status, &n, dt, settings.substeps);
        k += 1;
        if !x.is_finite() {
            diverged = true;
            break;
        }
    }
    RunSummary { periods: k, final_state: x, diverged, interrupted }
}
