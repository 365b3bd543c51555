//! From a plain-data [`Scenario`] to the built parts of its loop: the one place that
//! matches plant, reference and controller. Every use of a scenario (running it for its
//! metrics, recording it, validating it, listing its columns) is a [`LoopVisitor`] handed
//! the built, typed parts; none repeats the dispatch.

use core::marker::PhantomData;

use nalgebra::{SVector, Vector1, Vector2};
use pm_control::{
    Controller, Handover, IntegralSmc, Pid, PidJointParams, PidParams, SlidingMode2, Smc1, StateFeedback,
    StateFeedback2, SuperTwisting, Supervisor, Switcher,
};
use pm_model::arm2::{Arm2, MuscleGeometry, RigidArm2};
use pm_model::hanging_mass::HangingMass;
use pm_model::heat::HeatDrift;
use pm_model::kinematics::Planar2Link;
use pm_model::one_joint::{LimbGeometry, LimbUncertainty, OneJointLimb};
use pm_model::path::SinusoidalPath;
use pm_model::random::{rng_from_seed, GaussianPerturbation};
use pm_model::reference::{Hold, PathReference, ReferenceSource};
use pm_model::{AntagonisticPair, Inflation, JointState, ModelError, MuscleCoefficients, Plant, PressureLimits, Real};

use super::spec::{ControllerSpec, PlantSpec, ReferenceSpec, Scenario, SimSpec, Uncertainty};
use crate::error::{ReferenceKind, ScenarioError};
use crate::record::Diagnostics;
use crate::rig::{ArmController, RigSetup};

/// The built parts of one scenario's loop, in precision `T`, for `N` joints and `M` muscles.
pub struct LoopParts<'a, T: Real, P, C, R, const N: usize, const M: usize> {
    /// The scenario they were built from.
    pub scenario: &'a Scenario,
    /// The simulated plant.
    pub plant: &'a P,
    /// The controller.
    pub controller: &'a C,
    /// The reference.
    pub reference: &'a R,
    /// The initial state.
    pub x0: JointState<T, N>,
    /// The perturbation generator, seeded from the scenario.
    pub noise: GaussianPerturbation<T, N>,
    /// Heat drift, if the scenario has it.
    pub heat: Option<HeatDrift<T>>,
    /// For the arm, the controller's model and the simulated arm (figures 22–23).
    pub arms: Option<ArmPair<'a, T>>,
    /// The rig (sensors, valves, faults), `None` for the ideal loop; with one, `controller`
    /// is supervised (`pm_control::Supervisor`).
    pub rig: Option<RigSetup<T, N, M>>,
    _muscles: PhantomData<[T; M]>,
}

impl<'a, T: Real, P, C, R, const N: usize, const M: usize> LoopParts<'a, T, P, C, R, N, M> {
    /// These parts with `reference` in place of theirs (a replay of it, for example).
    pub fn with_reference<'b, R2>(self, reference: &'b R2) -> LoopParts<'b, T, P, C, R2, N, M>
    where
        'a: 'b,
    {
        let LoopParts { scenario, plant, controller, x0, noise, heat, arms, rig, .. } = self;
        LoopParts { scenario, plant, controller, reference, x0, noise, heat, arms, rig, _muscles: PhantomData }
    }
}

/// The controller's arm model and the simulated arm.
#[derive(Copy, Clone, Debug)]
pub struct ArmPair<'a, T: Real> {
    /// What the controller believes (nominal muscles).
    pub model: &'a Arm2<T>,
    /// What is simulated.
    pub plant: &'a Arm2<T>,
}

/// Something done with a scenario's built loop.
pub trait LoopVisitor<T: Real> {
    /// What it gives back.
    type Output;

    /// Called once with the built parts.
    fn visit<P, C, R, const N: usize, const M: usize>(
        self,
        parts: LoopParts<'_, T, P, C, R, N, M>,
    ) -> Result<Self::Output, ScenarioError>
    where
        P: Plant<T, N, M> + Copy,
        C: Controller<T, N, M>,
        C::Output: Diagnostics<T, N, M>,
        R: ReferenceSource<T, N>;
}

fn positive(x: f64, name: &'static str) -> Result<f64, ModelError> {
    if !x.is_finite() {
        Err(ModelError::NonFinite(name))
    } else if x > 0.0 {
        Ok(x)
    } else {
        Err(ModelError::NotPositive(name))
    }
}

fn non_negative(x: f64, name: &'static str) -> Result<f64, ModelError> {
    if !x.is_finite() {
        Err(ModelError::NonFinite(name))
    } else if x >= 0.0 {
        Ok(x)
    } else {
        Err(ModelError::Negative(name))
    }
}

/// The limits in precision `T`, rounded inward: a pressure clamped to them is within the
/// `f64` limits the user set, in any precision.
fn pressure_limits<T: Real>(l: [f64; 2]) -> Result<PressureLimits<T>, ModelError> {
    PressureLimits::try_new(T::lit_up(l[0]), T::lit_down(l[1]))
}

fn initial<T: Real, const N: usize, R: ReferenceSource<T, N>>(
    sim: &SimSpec,
    reference: &R,
) -> Result<JointState<T, N>, ModelError> {
    // Finite in f64 is not enough: the start must be finite in `T` (1e39 overflows f32).
    match sim.initial_position {
        Some(p) => {
            let mut v = SVector::<T, N>::zeros();
            for i in 0..N {
                v[i] = T::lit(p[i]);
                if !v[i].is_finite() {
                    return Err(ModelError::NonFinite("initial_position"));
                }
            }
            Ok(JointState::at_rest(v))
        }
        None => {
            let r = reference.reference(T::zero())?;
            if !r.is_finite() {
                return Err(ModelError::NonFinite("reference at t = 0"));
            }
            Ok(JointState::at_rest(r.position))
        }
    }
}

/// A uniform number in `[−spread, spread)` from a seeded generator.
fn uniform(rng: &mut pm_model::random::SimRng, spread: f64) -> f64 {
    let u = (rand_core::Rng::next_u64(rng) >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    (2.0 * u - 1.0) * spread
}

impl Scenario {
    /// Builds the loop's parts in precision `T` and hands them to `visitor`. Every
    /// parameter is checked here; an error names the parameter or the parts that do not fit.
    pub fn visit<T: Real, V: LoopVisitor<T>>(&self, visitor: V) -> Result<V::Output, ScenarioError> {
        let sim = &self.sim;
        positive(sim.dt, "dt")?;
        positive(sim.duration, "duration")?;
        non_negative(sim.transient, "transient")?;
        if sim.substeps == 0 {
            return Err(ModelError::NotPositive("substeps").into());
        }
        self.check_cheap()?;
        match self.plant {
            PlantSpec::HangingMass { mass, gravity, muscle, initial_offset } => {
                let plant = HangingMass::<T>::try_new(muscle.build()?, T::lit(mass), T::lit(gravity))?;
                if !T::lit(initial_offset).is_finite() {
                    return Err(ModelError::NonFinite("initial_offset").into());
                }
                // Positions are offsets y from the equilibrium contraction (see HangingMass's Plant).
                let reference = match self.reference {
                    ReferenceSpec::Equilibrium => Hold(Vector1::new(T::zero())),
                    ReferenceSpec::Hold { position } => Hold(Vector1::new(T::lit(position[0]))),
                    other => return Err(self.reference_error(other)),
                };
                let x0 = match sim.initial_position {
                    Some(_) => initial(sim, &reference)?,
                    None => JointState::at_rest(Vector1::new(T::lit(initial_offset))),
                };
                match &self.controller {
                    ControllerSpec::StateFeedback(p) => {
                        let c = StateFeedback::<T>::try_build(p, sim.dt)?;
                        self.drive::<T, _, _, _, _, 1, 1>(visitor, &plant, c, &reference, x0, None, [T::zero()])
                    }
                    ControllerSpec::Pid(spec) => {
                        let b = plant.linearize().b[1].to_f64();
                        let j = match spec.joints {
                            Some(j) => j[0],
                            None => PidJointParams::from_bandwidth(b, spec.omega, 0.0, f64::INFINITY),
                        };
                        let limits = PressureLimits::<T>::non_negative();
                        let c = Pid::<T, _, 1>::try_build(&PidParams { joints: [j] }, limits, &[T::zero()], sim.dt)?;
                        self.drive::<T, _, _, _, _, 1, 1>(visitor, &plant, c, &reference, x0, None, [T::zero()])
                    }
                    other => Err(self.controller_error(other)),
                }
            }
            PlantSpec::OneJoint { mass, gravity, nominal_pressure, pressure_limits: lim, muscle, uncertainty } => {
                let limits = pressure_limits::<T>(lim)?;
                let p0 = T::lit(nominal_pressure);
                let pair = AntagonisticPair::try_new(p0, p0, limits)?;
                let geometry = LimbGeometry { mass: T::lit(mass), gravity: T::lit(gravity), ..Default::default() };
                let nominal = MuscleCoefficients::nominal();
                let model = OneJointLimb::try_new(geometry, nominal, nominal, pair)?;
                let actual = muscle.build::<T>()?;
                let (df, db) = self.limb_uncertainty(uncertainty)?;
                let plant = OneJointLimb::try_new(geometry, actual, actual, pair)?
                    .with_uncertainty(LimbUncertainty { delta_f: T::lit(df), delta_b: T::lit(db) })?;
                match self.reference {
                    ReferenceSpec::Sines(r) => self.one_joint(visitor, &plant, &model, &r),
                    ReferenceSpec::PseudoSquare(r) => self.one_joint(visitor, &plant, &model, &r),
                    ReferenceSpec::Hold { position } => {
                        self.one_joint(visitor, &plant, &model, &Hold(Vector1::new(T::lit(position[0]))))
                    }
                    other => Err(self.reference_error(other)),
                }
            }
            PlantSpec::Arm2 { shoulder, elbow, pressure_limits: lim, nominal_pressures: p0 } => {
                let limits = pressure_limits::<T>(lim)?;
                let s = AntagonisticPair::try_new(T::lit(p0[0]), T::lit(p0[1]), limits)?;
                let e = AntagonisticPair::try_new(T::lit(p0[2]), T::lit(p0[3]), limits)?;
                let (rigid, geom) = (RigidArm2::default(), MuscleGeometry::default());
                let nominal = MuscleCoefficients::nominal();
                let model = Arm2::try_new(rigid, geom, [nominal; 4], s, e)?;
                let (sh, el) = (shoulder.build::<T>()?, elbow.build::<T>()?);
                let plant = Arm2::try_new(rigid, geom, [sh, sh, el, el], s, e)?;
                match self.reference {
                    ReferenceSpec::Path(p) => {
                        let path = SinusoidalPath {
                            center: p.center.map(T::lit),
                            amplitude: p.amplitude.map(T::lit),
                            phase: p.phase.map(T::lit),
                            drift: p.drift.map(T::lit),
                            omega: T::lit(p.omega),
                        };
                        let r = PathReference { kinematics: Planar2Link::<T>::default(), path };
                        self.arm(visitor, &plant, &model, &r)
                    }
                    ReferenceSpec::Hold { position } => {
                        let r = Hold(Vector2::new(T::lit(position[0]), T::lit(position[1])));
                        self.arm(visitor, &plant, &model, &r)
                    }
                    other => Err(self.reference_error(other)),
                }
            }
        }
    }

    /// The chapter 6 uncertainty `(δ_f, δ_b)` of the simulated limb (drawn from the seed
    /// for random arms).
    pub fn limb_uncertainty(&self, uncertainty: Uncertainty) -> Result<(f64, f64), ModelError> {
        Ok(match uncertainty {
            Uncertainty::None => (0.0, 0.0),
            Uncertainty::Fixed { delta_f, delta_b } => (delta_f, delta_b),
            Uncertainty::Random { spread } => {
                non_negative(spread, "spread")?;
                let mut rng = rng_from_seed(self.sim.seed ^ 0x6368_3675_6e63_6572);
                (uniform(&mut rng, spread), uniform(&mut rng, spread))
            }
        })
    }

    fn controller_error(&self, spec: &ControllerSpec) -> ScenarioError {
        ScenarioError::NotApplicable { controller: spec.kind(), plant: self.plant_kind() }
    }

    fn reference_error(&self, spec: ReferenceSpec) -> ScenarioError {
        let reference = match spec {
            ReferenceSpec::Equilibrium => ReferenceKind::Equilibrium,
            ReferenceSpec::Hold { .. } => ReferenceKind::Hold,
            ReferenceSpec::Sines(_) => ReferenceKind::Sines,
            ReferenceSpec::PseudoSquare(_) => ReferenceKind::PseudoSquare,
            ReferenceSpec::Path(_) => ReferenceKind::Path,
        };
        ScenarioError::ReferenceNotApplicable { reference, plant: self.plant_kind() }
    }

    fn parts<'a, T: Real, P, C, R, const N: usize, const M: usize>(
        &'a self,
        plant: &'a P,
        controller: &'a C,
        reference: &'a R,
        x0: JointState<T, N>,
        arms: Option<ArmPair<'a, T>>,
        rig: Option<RigSetup<T, N, M>>,
    ) -> Result<LoopParts<'a, T, P, C, R, N, M>, ScenarioError> {
        let sim = &self.sim;
        let noise = GaussianPerturbation::<T, N>::from_dbw(sim.noise_dbw, sim.seed)?;
        let heat = match &sim.heat {
            Some(h) => Some(HeatDrift::<T>::try_build(h, sim.dt)?),
            None => None,
        };
        Ok(LoopParts {
            scenario: self,
            plant,
            controller,
            reference,
            x0,
            noise,
            heat,
            arms,
            rig,
            _muscles: PhantomData,
        })
    }

    /// Hands the loop of `controller` to `visitor`: as built for the ideal loop, or
    /// supervised with the scenario's rig. `nominal` is the plant's nominal pressures (the
    /// default safe co-contraction).
    fn drive<T: Real, V: LoopVisitor<T>, P, C, R, const N: usize, const M: usize>(
        &self,
        visitor: V,
        plant: &P,
        controller: C,
        reference: &R,
        x0: JointState<T, N>,
        arms: Option<ArmPair<'_, T>>,
        nominal: [T; M],
    ) -> Result<V::Output, ScenarioError>
    where
        P: Plant<T, N, M> + Copy,
        C: Handover<T, N, M>,
        C::Output: Diagnostics<T, N, M>,
        R: ReferenceSource<T, N>,
    {
        match self.rig_setup::<T, N, M>(nominal, self.pressure_limits())? {
            None => visitor.visit(self.parts(plant, &controller, reference, x0, arms, None)?),
            Some(rig) => {
                let supervised = Supervisor::try_build(controller, rig.safe, &rig.supervisor)?;
                visitor.visit(self.parts(plant, &supervised, reference, x0, arms, Some(rig))?)
            }
        }
    }

    fn one_joint<T: Real, V: LoopVisitor<T>, R: ReferenceSource<T, 1>>(
        &self,
        visitor: V,
        plant: &OneJointLimb<T>,
        model: &OneJointLimb<T>,
        reference: &R,
    ) -> Result<V::Output, ScenarioError> {
        let x0 = initial(&self.sim, reference)?;
        let dt = self.sim.dt;
        let nominal = [model.pair().nominal_agonist, model.pair().nominal_antagonist];
        match &self.controller {
            ControllerSpec::Smc1(p) => {
                let c = Smc1::try_build(*model, p, dt)?;
                self.drive::<T, _, _, _, _, 1, 2>(visitor, plant, c, reference, x0, None, nominal)
            }
            ControllerSpec::Pid(spec) => {
                let b = model.affine(x0.position[0], T::zero(), &[Inflation::Inflating; 2]).b.to_f64();
                let (lo, hi) = model.pair().dp_range();
                let j = match spec.joints {
                    Some(j) => j[0],
                    None => PidJointParams::from_bandwidth(b, spec.omega, lo.to_f64(), hi.to_f64()),
                };
                let pair = *model.pair();
                let c = Pid::<T, _, 1>::try_build(&PidParams { joints: [j] }, pair, &nominal, dt)?;
                self.drive::<T, _, _, _, _, 1, 2>(visitor, plant, c, reference, x0, None, nominal)
            }
            other => Err(self.controller_error(other)),
        }
    }

    fn arm<T: Real, V: LoopVisitor<T>, R: ReferenceSource<T, 2>>(
        &self,
        visitor: V,
        plant: &Arm2<T>,
        model: &Arm2<T>,
        reference: &R,
    ) -> Result<V::Output, ScenarioError> {
        let x0 = initial(&self.sim, reference)?;
        let dt = self.sim.dt;
        let arms = Some(ArmPair { model, plant });
        let nominal = model.nominal_pressures();
        if let Some(sw) = &self.switch {
            // The rig's tables first, so that a bad `switch.slew_rate` is named as such.
            self.rig_setup::<T, 2, 4>(nominal, self.pressure_limits())?;
            let first = self.arm_controller(&self.controller, model, &x0)?;
            let second = self.arm_controller(&self.with_controller(sw.to)?.controller, model, &x0)?;
            let at = sw.at / dt - 1e-9;
            let at = if at > 0.0 && at < f64::from(u32::MAX) {
                <f64 as nalgebra::ComplexField>::ceil(at) as u32
            } else if at > 0.0 {
                u32::MAX
            } else {
                0
            };
            let c = Switcher::try_build(first, second, at, self.switch_max_step())?;
            return self.drive::<T, _, _, _, _, 2, 4>(visitor, plant, c, reference, x0, arms, nominal);
        }
        match &self.controller {
            ControllerSpec::Smc(p) | ControllerSpec::Fsmc(p) => {
                let c = SlidingMode2::try_build(*model, p, dt)?;
                self.drive::<T, _, _, _, _, 2, 4>(visitor, plant, c, reference, x0, arms, nominal)
            }
            ControllerSpec::Ismc(p) => {
                let c = IntegralSmc::try_build(*model, p, dt)?;
                self.drive::<T, _, _, _, _, 2, 4>(visitor, plant, c, reference, x0, arms, nominal)
            }
            ControllerSpec::Sta(p) => {
                let c = SuperTwisting::try_build(*model, p, dt)?;
                self.drive::<T, _, _, _, _, 2, 4>(visitor, plant, c, reference, x0, arms, nominal)
            }
            ControllerSpec::StateFeedback2(p) => {
                let c = StateFeedback2::try_build(*model, p, dt)?;
                self.drive::<T, _, _, _, _, 2, 4>(visitor, plant, c, reference, x0, arms, nominal)
            }
            ControllerSpec::Pid(spec) => {
                let params = match spec.joints {
                    Some(joints) => PidParams { joints },
                    None => PidParams::tuned_for_arm(model, &x0, spec.omega),
                };
                let (s, e) = model.pairs();
                let c = Pid::<T, _, 2>::try_build(&params, [*s, *e], &model.nominal_pressures(), dt)?;
                self.drive::<T, _, _, _, _, 2, 4>(visitor, plant, c, reference, x0, arms, nominal)
            }
            other => Err(self.controller_error(other)),
        }
    }
}

impl Scenario {
    /// A two-joint controller of `spec` as one type (for a scheduled switch).
    fn arm_controller<T: Real>(
        &self,
        spec: &ControllerSpec,
        model: &Arm2<T>,
        x0: &JointState<T, 2>,
    ) -> Result<ArmController<T>, ScenarioError> {
        let dt = self.sim.dt;
        Ok(match spec {
            ControllerSpec::Smc(p) | ControllerSpec::Fsmc(p) => {
                ArmController::Sliding(SlidingMode2::try_build(*model, p, dt)?)
            }
            ControllerSpec::Ismc(p) => ArmController::Ismc(IntegralSmc::try_build(*model, p, dt)?),
            ControllerSpec::Sta(p) => ArmController::Sta(SuperTwisting::try_build(*model, p, dt)?),
            ControllerSpec::StateFeedback2(p) => {
                ArmController::StateFeedback(StateFeedback2::try_build(*model, p, dt)?)
            }
            ControllerSpec::Pid(spec) => {
                let params = match spec.joints {
                    Some(joints) => PidParams { joints },
                    None => PidParams::tuned_for_arm(model, x0, spec.omega),
                };
                let (s, e) = model.pairs();
                ArmController::Pid(Pid::try_build(&params, [*s, *e], &model.nominal_pressures(), dt)?)
            }
            other => return Err(self.controller_error(other)),
        })
    }
}
