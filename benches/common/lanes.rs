//! Several runs stepped at once in SIMD lanes (`pm_sim::lanes`, the sweep's), beside the
//! scalar code they must equal bit for bit, without the sweep around them: the two-joint
//! arm's control period (`Arm2::advance`) and the whole chapter 7 SMC loop
//! (`closed_loop::run`) on fixed inputs. Measured by `benches/lanes.rs`, checked by
//! `tests/lanes.rs` (docs/realtime.md, "SIMD lanes").

use std::cell::Cell;
use std::hint::black_box;

use pm_control::{Controller, SlidingModeParams};
use pm_model::nalgebra::SVector;
use pm_model::random::GaussianPerturbation;
use pm_model::reference::ReferenceSource;
use pm_model::{Arm2, Inflation, JointReference, JointState, ModelError, MuscleCoefficients, Plant, Real};
use pm_sim::closed_loop::{run, LoopSettings, StepRecord};
use pm_sim::lanes::arm::{advance, Body, Coefficients, Held, State};
use pm_sim::lanes::smc::{after, SmcLanes};
pub use pm_sim::lanes::Lanes;

/// Periods of a run (5 s at 100 Hz).
pub const PERIODS: usize = 500;

/// The reference of every period, as the loop asks for it (two at a time), recorded once
/// and replayed: what a sweep's runs share.
struct Table<'a, T: Real> {
    rows: &'a [JointReference<T, 2>],
    next: Cell<usize>,
}

impl<T: Real> ReferenceSource<T, 2> for Table<'_, T> {
    fn reference(&self, _t: T) -> Result<JointReference<T, 2>, ModelError> {
        unreachable!("the loop asks in pairs")
    }

    #[inline(always)]
    fn reference_pair(&self, _t0: T, _t1: T) -> [Result<JointReference<T, 2>, ModelError>; 2] {
        let k = self.next.get();
        self.next.set(k + 2);
        [Ok(self.rows[k]), Ok(self.rows[k + 1])]
    }
}

/// One period's held inputs of one run: pressures, statuses, perturbation.
type HeldScalar<S> = ([S; 4], [Inflation; 4], SVector<S, 2>);

/// `L` runs of a coefficient sweep: their arms (own muscles), start states and held inputs.
pub struct Runs<V: Lanes> {
    arms: Vec<Arm2<V::S>>,
    starts: Vec<JointState<V::S, 2>>,
    held: Vec<Vec<HeldScalar<V::S>>>,
    body: Body<V>,
    coefficients: Coefficients<V>,
    held_lanes: Vec<Held<V>>,
    dt: V::S,
}

impl<V: Lanes> Runs<V> {
    pub fn new() -> Self {
        let l = V::L;
        let dt = V::S::lit(crate::common::DT);
        let mut u =
            GaussianPerturbation::<V::S, 8>::from_sigma(SVector::repeat(V::S::lit(0.2)), crate::common::SEED).unwrap();
        let nominal = MuscleCoefficients::<V::S>::nominal().as_array();
        // Each run's four muscle sets: nominal × (1 + u), u ~ N(0, 0.2²) per coefficient.
        let sets: Vec<[[V::S; 8]; 4]> = (0..l)
            .map(|_| {
                core::array::from_fn(|_| {
                    let d = u.sample();
                    core::array::from_fn(|k| nominal[k] * (V::S::lit(1.0) + d[k]))
                })
            })
            .collect();
        let arms: Vec<Arm2<V::S>> =
            sets.iter().map(|s| Arm2::nominal().with_muscles(s.map(MuscleCoefficients::from_array))).collect();
        let inputs = crate::common::arm_inputs::<V::S>();
        let pressures = crate::common::arm_pressures::<V::S>();
        let mut noise =
            GaussianPerturbation::<V::S, 2>::from_sigma(SVector::repeat(V::S::lit(0.3)), crate::common::SEED ^ 9)
                .unwrap();
        let starts: Vec<JointState<V::S, 2>> = (0..l).map(|i| inputs.x[i * 131]).collect();
        let held: Vec<Vec<_>> = (0..l)
            .map(|i| {
                (0..PERIODS)
                    .map(|k| {
                        let (p, st) = pressures[(k + i * 257) % crate::common::RING];
                        (p, st, noise.sample())
                    })
                    .collect()
            })
            .collect();
        let held_lanes = (0..PERIODS)
            .map(|k| Held {
                pressures: core::array::from_fn(|j| V::from_fn(|i| held[i][k].0[j])),
                deflating: core::array::from_fn(|j| {
                    V::from_fn(
                        |i| if held[i][k].1[j] == Inflation::Deflating { V::S::lit(1.0) } else { V::S::lit(0.0) },
                    )
                    .gt(V::splat(V::S::lit(0.0)))
                }),
                perturbation: [V::from_fn(|i| held[i][k].2[0]), V::from_fn(|i| held[i][k].2[1])],
            })
            .collect();
        let coefficients = core::array::from_fn(|j| core::array::from_fn(|c| V::from_fn(|i| sets[i][j][c])));
        Self { body: Body::of(&arms[0]), arms, starts, held, coefficients, held_lanes, dt }
    }

    /// The `L` runs one after the other through `Arm2::advance`.
    pub fn scalar(&self) -> Vec<JointState<V::S, 2>> {
        (0..V::L)
            .map(|i| {
                let arm = black_box(&self.arms[i]);
                let mut x = self.starts[i];
                for (p, st, n) in black_box(&self.held[i]) {
                    arm.advance(&mut x, p, st, n, self.dt, 1);
                }
                x
            })
            .collect()
    }

    /// The `L` runs together in lanes.
    pub fn lanes(&self) -> Vec<JointState<V::S, 2>> {
        let mut x = State::gather(|i| self.starts[i]);
        let (b, dt) = (black_box(&self.body), V::splat(self.dt));
        for held in black_box(&self.held_lanes) {
            advance(b, &self.coefficients, &mut x, held, dt);
        }
        (0..V::L).map(|i| x.lane(i)).collect()
    }
}

/// `L` runs of the chapter 7 SMC sweep: each its own drawn plant, the same controller,
/// references and start.
pub struct LoopRuns<V: Lanes> {
    plants: Vec<Arm2<V::S>>,
    controller: pm_control::SlidingMode2<V::S>,
    rows: Vec<JointReference<V::S, 2>>,
    x0: JointState<V::S, 2>,
    body: Body<V>,
    coefficients: Coefficients<V>,
    smc: SmcLanes<V>,
    dt: V::S,
}

impl<V: Lanes> LoopRuns<V> {
    pub fn new() -> Self {
        let runs = Runs::<V>::new();
        let model = Arm2::<V::S>::nominal();
        let params = SlidingModeParams::smc();
        let controller = pm_control::SlidingMode2::try_build(model, &params, crate::common::DT).unwrap();
        let live = crate::common::circle::<V::S>();
        let dt = controller.period();
        let rows: Vec<JointReference<V::S, 2>> = (0..PERIODS / 2)
            .flat_map(|k| {
                let [a, b] = live.reference_pair(dt * V::S::lit((2 * k) as f64), dt * V::S::lit((2 * k + 1) as f64));
                [a.unwrap(), b.unwrap()]
            })
            .collect();
        assert!(rows.iter().all(|r| r.is_finite()));
        let x0 = JointState::at_rest(rows[0].position);
        Self {
            smc: SmcLanes::of(&model, &params).expect("the chapter 7 SMC has lanes"),
            plants: runs.arms,
            controller,
            rows,
            x0,
            body: runs.body,
            coefficients: runs.coefficients,
            dt,
        }
    }

    /// Each run through `closed_loop::run` (ideal rig, no perturbation, one RK4 step per
    /// period), one after the other; the sink records nothing.
    pub fn scalar(&self) -> Vec<JointState<V::S, 2>> {
        (0..V::L)
            .map(|i| {
                let table = Table { rows: black_box(&self.rows), next: Cell::new(0) };
                let mut noise = pm_model::random::GaussianPerturbation::<V::S, 2>::none();
                let mut sink = |_: &StepRecord<V::S, 2, 4, _>| {};
                let settings = LoopSettings { periods: PERIODS, substeps: 1 };
                let s = run(
                    black_box(&self.plants[i]),
                    &self.controller,
                    &table,
                    self.x0,
                    settings,
                    &mut noise,
                    None,
                    &mut sink,
                );
                assert!(!s.diverged && s.periods == PERIODS);
                s.final_state
            })
            .collect()
    }

    /// The `L` runs together: controller, statuses and plant in lanes.
    pub fn lanes(&self) -> Vec<JointState<V::S, 2>> {
        let v = V::splat;
        let (zero, dt) = (v(V::S::lit(0.0)), v(self.dt));
        let mut x = State::gather(|_| self.x0);
        let mut memory = self.smc.initial_state();
        let mut deflating = [V::none(); 4];
        let mut previous = None;
        let mut diverged = V::none();
        for r in black_box(&self.rows) {
            let p = self.smc.step(&mut memory, &x, r).pressures;
            let prev = previous.unwrap_or(p);
            deflating = core::array::from_fn(|i| after(deflating[i], prev[i], p[i]));
            previous = Some(p);
            let held = Held { pressures: p, deflating, perturbation: [zero; 2] };
            advance(black_box(&self.body), &self.coefficients, &mut x, &held, dt);
            // closed_loop::run stops a run whose state is not finite; a lane loop keeps the
            // others going and remembers which stopped.
            diverged = diverged.or(V::all().and_not(x.finite()));
        }
        black_box(diverged);
        (0..V::L).map(|i| x.lane(i)).collect()
    }
}

/// The bits of a state, NaN included.
fn bits<S: Real>(x: &JointState<S, 2>) -> [u64; 4] {
    [x.position[0], x.position[1], x.velocity[0], x.velocity[1]].map(|v| v.to_f64().to_bits())
}

/// Builds both measurements for `V` and panics unless every lane ends where its scalar run
/// does, bit for bit (and inside the direct `sin_cos` range the lanes cover).
pub fn checked<V: Lanes>(name: &str) -> (Runs<V>, LoopRuns<V>) {
    let (runs, loops) = (Runs::<V>::new(), LoopRuns::<V>::new());
    for (i, (a, b)) in runs.scalar().iter().zip(&runs.lanes()).enumerate() {
        assert!(bits(a) == bits(b), "{name}: lane {i} differs from Arm2::advance: {a:?} vs {b:?}");
        assert!(
            a.position.iter().all(|q| q.to_f64().abs() <= pm_model::trig::SIN_COS_DIRECT_RANGE),
            "{name}: run {i} left the direct sin_cos range"
        );
    }
    for (i, (a, b)) in loops.scalar().iter().zip(&loops.lanes()).enumerate() {
        assert!(bits(a) == bits(b), "{name}: loop lane {i} differs from closed_loop::run: {a:?} vs {b:?}");
    }
    (runs, loops)
}
