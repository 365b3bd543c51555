//! The dissertation's simulations as named scenarios, a plain-data description of a
//! scenario (TOML under the `std` feature), and a runner that builds plant, controller
//! and reference from it and streams every period to a sink.

use core::f64::consts::{FRAC_PI_2, FRAC_PI_4};

use nalgebra::{SVector, Vector1, Vector2};
use pm_model::arm2::Arm2;
use pm_model::hanging_mass::HangingMass;
use pm_model::heat::{HeatDrift, HeatDriftParams};
use pm_model::kinematics::Planar2Link;
use pm_model::one_joint::{LimbUncertainty, OneJointLimb};
use pm_model::path::SinusoidalPath;
use pm_model::random::{rng_from_seed, CoefficientSampler, GaussianPerturbation};
use pm_model::{AntagonisticPair, JointState, ModelError, MuscleCoefficients, Plant, PressureLimits, Real};
use rand_distr_shim::uniform;

use crate::closed_loop::{run, LoopSettings, StepRecord};
use crate::controller::Controller;
use crate::ismc::{IntegralSmc, IsmcParams};
use crate::label::Label;
use crate::metrics::{Metrics, MetricsAccumulator};
use crate::pid::{Pid, PidJointParams, PidParams};
use crate::reference::{Hold, PathReference, PseudoSquare, ReferenceSource, SumOfSines};
use crate::sliding2::{SlidingMode2, SlidingModeParams};
use crate::smc1::{Smc1, Smc1Params};
use crate::state_feedback::{StateFeedback, StateFeedbackParams};

mod rand_distr_shim {
    /// A uniform number in `[−spread, spread)` from a seeded generator.
    pub fn uniform(rng: &mut pm_model::random::SimRng, spread: f64) -> f64 {
        let u = (rand_core::Rng::next_u64(rng) >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        (2.0 * u - 1.0) * spread
    }
}

/// The built-in scenarios; their names are a stable contract.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum ScenarioName {
    /// Chapter 5: one muscle lifting 91.6 kg under `P = y1 + 0.1·y2`.
    Ch5HangingMass,
    /// Chapter 6 (6.9) sines, 14.6 kg.
    Ch6Sines,
    /// Chapter 6 (6.9) sines, 29.2 kg.
    Ch6SinesHeavy,
    /// Chapter 6 (6.10) pseudo-square wave.
    Ch6Square,
    /// Chapter 7 (7.36) vertical line.
    Ch7VerticalLine,
    /// Chapter 7 (7.37) sinusoidal spline.
    Ch7Spline,
    /// Chapter 7 (7.38) circle.
    Ch7Circle,
    /// Chapter 8 (8.24) spline, 10 dBW.
    Ch8Spline,
    /// Chapter 8 (8.25) sloping line, 10 dBW.
    Ch8SlopingLine,
    /// Chapter 8 (8.26) circle, 10 dBW (30 and 50 dBW by `noise_dbw`).
    Ch8Circle,
}

impl ScenarioName {
    /// Every built-in, in the dissertation's order.
    pub const ALL: [Self; 10] = [
        Self::Ch5HangingMass,
        Self::Ch6Sines,
        Self::Ch6SinesHeavy,
        Self::Ch6Square,
        Self::Ch7VerticalLine,
        Self::Ch7Spline,
        Self::Ch7Circle,
        Self::Ch8Spline,
        Self::Ch8SlopingLine,
        Self::Ch8Circle,
    ];

    /// The stable name.
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::Ch5HangingMass => "ch5-hanging-mass",
            Self::Ch6Sines => "ch6-sines",
            Self::Ch6SinesHeavy => "ch6-sines-heavy",
            Self::Ch6Square => "ch6-square",
            Self::Ch7VerticalLine => "ch7-vertical-line",
            Self::Ch7Spline => "ch7-spline",
            Self::Ch7Circle => "ch7-circle",
            Self::Ch8Spline => "ch8-spline",
            Self::Ch8SlopingLine => "ch8-sloping-line",
            Self::Ch8Circle => "ch8-circle",
        }
    }

    /// Looks a name up.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.as_str() == name)
    }
}

/// Controller names; a stable contract.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum ControllerKind {
    /// Linear state feedback (chapter 5).
    StateFeedback,
    /// Sliding mode: single-joint (6.6) or MIMO (7.14)–(7.22) by plant.
    Smc,
    /// Fuzzy sliding mode (7.25)–(7.34).
    Fsmc,
    /// Integral sliding mode (8.5)–(8.18).
    Ismc,
    /// PID baseline.
    Pid,
}

impl ControllerKind {
    /// Every controller.
    pub const ALL: [Self; 5] = [Self::StateFeedback, Self::Smc, Self::Fsmc, Self::Ismc, Self::Pid];

    /// The stable name.
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::StateFeedback => "state-feedback",
            Self::Smc => "smc",
            Self::Fsmc => "fsmc",
            Self::Ismc => "ismc",
            Self::Pid => "pid",
        }
    }

    /// Looks a name up.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.as_str() == name)
    }
}

/// A muscle coefficient set by name or by value.
#[derive(Copy, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case", deny_unknown_fields))]
pub enum CoefficientSet {
    /// (5.2).
    Nominal,
    /// Table 3, elbow.
    Table3Elbow,
    /// Table 3, shoulder.
    Table3Shoulder,
    /// Eight numbers `F0, F1, K0, K1, B0i, B1i, B0d, B1d`.
    Custom {
        /// The coefficients.
        coefficients: [f64; 8],
    },
}

impl CoefficientSet {
    /// The checked set.
    pub fn build<T: Real>(&self) -> Result<MuscleCoefficients<T>, ModelError> {
        match *self {
            Self::Nominal => Ok(MuscleCoefficients::nominal()),
            Self::Table3Elbow => Ok(MuscleCoefficients::table3_elbow()),
            Self::Table3Shoulder => Ok(MuscleCoefficients::table3_shoulder()),
            Self::Custom { coefficients } => MuscleCoefficients::try_new(coefficients.map(T::lit)),
        }
    }

    /// The eight numbers.
    pub fn values(&self) -> [f64; 8] {
        match *self {
            Self::Custom { coefficients } => coefficients,
            _ => self.build::<f64>().map(|c| c.as_array()).unwrap_or([0.0; 8]),
        }
    }
}

/// The chapter 6 uncertainty of the simulated limb.
#[derive(Copy, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case", deny_unknown_fields))]
pub enum Uncertainty {
    /// The simulated limb is the model.
    None,
    /// Given `δ_f`, `δ_b`.
    Fixed {
        /// `δ_f`.
        delta_f: f64,
        /// `δ_b`.
        delta_b: f64,
    },
    /// `δ_f`, `δ_b ~ U(−spread, spread)`, drawn from the scenario seed ("random arms").
    Random {
        /// Relative spread (0.3 in chapter 6).
        spread: f64,
    },
}

/// The simulated plant.
#[derive(Copy, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case", deny_unknown_fields))]
pub enum PlantSpec {
    /// Chapter 5 hanging mass.
    HangingMass {
        /// Load (kg).
        mass: f64,
        /// Gravity (9.8 in chapter 5).
        gravity: f64,
        /// The muscle.
        muscle: CoefficientSet,
        /// Initial offset `y(0)` from the equilibrium (m).
        initial_offset: f64,
    },
    /// Chapter 6 one-joint limb (model: nominal muscles, no uncertainty).
    OneJoint {
        /// Load (kg).
        mass: f64,
        /// Gravity.
        gravity: f64,
        /// Nominal pressure `P0` of both muscles (kPa).
        nominal_pressure: f64,
        /// Pressure limits `[min, max]` (kPa, `inf` allowed).
        pressure_limits: [f64; 2],
        /// The simulated muscles' set.
        muscle: CoefficientSet,
        /// The chapter 6 uncertainty.
        uncertainty: Uncertainty,
    },
    /// Chapters 7–8 two-joint arm (model: nominal muscles).
    Arm2 {
        /// Simulated shoulder muscles.
        shoulder: CoefficientSet,
        /// Simulated elbow muscles.
        elbow: CoefficientSet,
        /// Pressure limits (kPa).
        pressure_limits: [f64; 2],
        /// Nominal pressures `[P0bs, P0ts, P0be, P0te]` (kPa).
        nominal_pressures: [f64; 4],
    },
}

/// The reference.
#[derive(Copy, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case", deny_unknown_fields))]
pub enum ReferenceSpec {
    /// Hold the plant's equilibrium (hanging mass: `y = 0`; its positions are offsets
    /// `y = x − (F0 − M·g)/K0`).
    Equilibrium,
    /// Hold given joint positions.
    Hold {
        /// Positions.
        position: [f64; 2],
    },
    /// (6.9).
    Sines(SumOfSines),
    /// (6.10).
    PseudoSquare(PseudoSquare),
    /// An end-effector path through inverse kinematics.
    Path(SinusoidalPath<f64>),
}

/// The controller and its parameters.
#[derive(Copy, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case", deny_unknown_fields))]
pub enum ControllerSpec {
    /// Chapter 5.
    StateFeedback(StateFeedbackParams),
    /// Single-joint SMC (6.6).
    Smc1(Smc1Params),
    /// Two-joint SMC.
    Smc(SlidingModeParams),
    /// Two-joint FSMC.
    Fsmc(SlidingModeParams),
    /// Two-joint ISMC.
    Ismc(IsmcParams),
    /// PID per joint.
    Pid(PidSpec),
}

/// PID settings: tuned from a bandwidth against the nominal model, or given per joint.
#[derive(Copy, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct PidSpec {
    /// Closed-loop bandwidth `ω` (rad/s) for [`PidJointParams::from_bandwidth`].
    pub omega: f64,
    /// Explicit gains per joint (overrides `omega`); only the first is used for one joint.
    pub joints: Option<[PidJointParams; 2]>,
}

impl Default for PidSpec {
    fn default() -> Self {
        Self { omega: 8.0, joints: None }
    }
}

impl ControllerSpec {
    /// The controller's kind.
    pub fn kind(&self) -> ControllerKind {
        match self {
            Self::StateFeedback(_) => ControllerKind::StateFeedback,
            Self::Smc1(_) | Self::Smc(_) => ControllerKind::Smc,
            Self::Fsmc(_) => ControllerKind::Fsmc,
            Self::Ismc(_) => ControllerKind::Ismc,
            Self::Pid(_) => ControllerKind::Pid,
        }
    }
}

/// Timing, noise, heat and initial state.
#[derive(Copy, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SimSpec {
    /// Control period (s).
    pub dt: f64,
    /// Duration (s).
    pub duration: f64,
    /// RK4 steps per period.
    pub substeps: u32,
    /// Start of the metrics window after the transient (s).
    pub transient: f64,
    /// Seed of every random draw of the run.
    pub seed: u64,
    /// Perturbation intensity (dBW); `-inf` for none.
    pub noise_dbw: f64,
    /// Heat drift, off when absent.
    pub heat: Option<HeatDriftParams>,
    /// Initial joint positions; absent: start on the reference, at rest.
    pub initial_position: Option<[f64; 2]>,
}

impl Default for SimSpec {
    fn default() -> Self {
        Self {
            dt: 0.01,
            duration: 5.0,
            substeps: 1,
            transient: 1.0,
            seed: 0,
            noise_dbw: f64::NEG_INFINITY,
            heat: None,
            initial_position: None,
        }
    }
}

/// A complete, plain-data scenario.
#[derive(Copy, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Scenario {
    /// Name (the built-in's, or the user's).
    pub name: Label,
    /// Simulated plant.
    pub plant: PlantSpec,
    /// Reference.
    pub reference: ReferenceSpec,
    /// Controller.
    pub controller: ControllerSpec,
    /// Timing, noise, heat, initial state.
    pub sim: SimSpec,
}

const TABLE3_ARM: PlantSpec = PlantSpec::Arm2 {
    shoulder: CoefficientSet::Table3Shoulder,
    elbow: CoefficientSet::Table3Elbow,
    pressure_limits: [pm_model::muscle::PRESSURE_MIN_KPA, pm_model::muscle::PRESSURE_MAX_KPA],
    nominal_pressures: [310.3, 449.6, 310.5, 310.3],
};

fn one_joint(mass: f64, limits: [f64; 2]) -> PlantSpec {
    PlantSpec::OneJoint {
        mass,
        gravity: pm_model::real::G_STANDARD,
        nominal_pressure: 344.7,
        pressure_limits: limits,
        muscle: CoefficientSet::Nominal,
        uncertainty: Uncertainty::Random { spread: 0.3 },
    }
}

impl Scenario {
    /// The built-in scenario with its default controller.
    pub fn builtin(name: ScenarioName) -> Self {
        let label = Label::new(name.as_str()).unwrap_or_default();
        let arm_sim = |noise: f64, init: [f64; 2]| SimSpec {
            duration: 5.0,
            transient: 1.0,
            noise_dbw: noise,
            initial_position: Some(init),
            ..SimSpec::default()
        };
        let home = [-FRAC_PI_4, FRAC_PI_2];
        let (plant, reference, controller, sim) = match name {
            ScenarioName::Ch5HangingMass => (
                PlantSpec::HangingMass {
                    mass: 91.6,
                    gravity: pm_model::real::G_CHAPTER5,
                    muscle: CoefficientSet::Nominal,
                    initial_offset: 0.01,
                },
                ReferenceSpec::Equilibrium,
                ControllerSpec::StateFeedback(StateFeedbackParams::default()),
                SimSpec { duration: 600.0, transient: 0.0, ..SimSpec::default() },
            ),
            ScenarioName::Ch6Sines | ScenarioName::Ch6SinesHeavy => (
                one_joint(if name == ScenarioName::Ch6Sines { 14.6 } else { 29.2 }, [0.0, f64::INFINITY]),
                ReferenceSpec::Sines(SumOfSines::default()),
                ControllerSpec::Smc1(Smc1Params::default()),
                SimSpec { duration: 60.0, transient: 1.0, ..SimSpec::default() },
            ),
            ScenarioName::Ch6Square => (
                one_joint(14.6, [pm_model::muscle::PRESSURE_MIN_KPA, pm_model::muscle::PRESSURE_MAX_KPA]),
                ReferenceSpec::PseudoSquare(PseudoSquare::default()),
                ControllerSpec::Smc1(Smc1Params { boundary_layer: 0.3, ..Smc1Params::default() }),
                SimSpec { duration: 30.0, transient: 1.0, ..SimSpec::default() },
            ),
            ScenarioName::Ch7VerticalLine => (
                TABLE3_ARM,
                ReferenceSpec::Path(SinusoidalPath::vertical_line_7_36()),
                ControllerSpec::Fsmc(SlidingModeParams::fsmc()),
                arm_sim(f64::NEG_INFINITY, home),
            ),
            ScenarioName::Ch7Spline => (
                TABLE3_ARM,
                ReferenceSpec::Path(SinusoidalPath::spline_7_37()),
                ControllerSpec::Fsmc(SlidingModeParams::fsmc()),
                arm_sim(f64::NEG_INFINITY, home),
            ),
            ScenarioName::Ch7Circle => (
                TABLE3_ARM,
                ReferenceSpec::Path(SinusoidalPath::circle_7_38()),
                ControllerSpec::Fsmc(SlidingModeParams::fsmc()),
                arm_sim(f64::NEG_INFINITY, home),
            ),
            ScenarioName::Ch8Spline => (
                TABLE3_ARM,
                ReferenceSpec::Path(SinusoidalPath::spline_7_37()),
                ControllerSpec::Ismc(IsmcParams::default()),
                arm_sim(10.0, home),
            ),
            ScenarioName::Ch8SlopingLine => (
                TABLE3_ARM,
                ReferenceSpec::Path(SinusoidalPath::sloping_line_8_25()),
                ControllerSpec::Ismc(IsmcParams::default()),
                arm_sim(10.0, [25f64.to_radians(), 100f64.to_radians()]),
            ),
            ScenarioName::Ch8Circle => (
                TABLE3_ARM,
                ReferenceSpec::Path(SinusoidalPath::circle_8_26()),
                ControllerSpec::Ismc(IsmcParams::default()),
                arm_sim(10.0, home),
            ),
        };
        Self { name: label, plant, reference, controller, sim }
    }

    /// The number of joints of the plant.
    pub fn joints(&self) -> usize {
        match self.plant {
            PlantSpec::Arm2 { .. } => 2,
            _ => 1,
        }
    }

    /// The number of muscles (groups) of the plant.
    pub fn muscles(&self) -> usize {
        match self.plant {
            PlantSpec::HangingMass { .. } => 1,
            PlantSpec::OneJoint { .. } => 2,
            PlantSpec::Arm2 { .. } => 4,
        }
    }

    /// The controller kinds this scenario's plant accepts.
    pub fn accepts(&self, kind: ControllerKind) -> bool {
        matches!(
            (&self.plant, kind),
            (PlantSpec::HangingMass { .. }, ControllerKind::StateFeedback | ControllerKind::Pid)
                | (PlantSpec::OneJoint { .. }, ControllerKind::Smc | ControllerKind::Pid)
                | (
                    PlantSpec::Arm2 { .. },
                    ControllerKind::Smc | ControllerKind::Fsmc | ControllerKind::Ismc | ControllerKind::Pid
                )
        )
    }

    /// This scenario with another controller at that controller's default parameters for
    /// this plant (chapter 6 SMC keeps the scenario's boundary layer).
    pub fn with_controller(mut self, kind: ControllerKind) -> Result<Self, ModelError> {
        if !self.accepts(kind) {
            return Err(ModelError::OutOfRange("controller: not applicable to this scenario's plant"));
        }
        if self.controller.kind() == kind {
            return Ok(self);
        }
        self.controller = match (kind, &self.plant) {
            (ControllerKind::StateFeedback, _) => ControllerSpec::StateFeedback(StateFeedbackParams::default()),
            (ControllerKind::Smc, PlantSpec::OneJoint { .. }) => ControllerSpec::Smc1(Smc1Params::default()),
            (ControllerKind::Smc, _) => ControllerSpec::Smc(SlidingModeParams::smc()),
            (ControllerKind::Fsmc, _) => ControllerSpec::Fsmc(SlidingModeParams::fsmc()),
            (ControllerKind::Ismc, _) => ControllerSpec::Ismc(IsmcParams::default()),
            (ControllerKind::Pid, PlantSpec::HangingMass { .. }) => {
                ControllerSpec::Pid(PidSpec { omega: 0.5, joints: None })
            }
            (ControllerKind::Pid, _) => ControllerSpec::Pid(PidSpec::default()),
        };
        Ok(self)
    }

    /// The tracking bound `Φ_i/λ_i` of Theorems 1 and 3 and (7.24) where the controller
    /// has one (SMC; FSMC with its smallest bandwidth), `None` otherwise.
    pub fn theorem_bound(&self) -> Option<[f64; 2]> {
        match &self.controller {
            ControllerSpec::Smc1(p) => Some([p.boundary_layer / p.lambda, 0.0]),
            ControllerSpec::Smc(p) | ControllerSpec::Fsmc(p) => {
                let lambda = match &p.bandwidth {
                    crate::sliding2::BandwidthLaw::Constant { lambda } => *lambda,
                    crate::sliding2::BandwidthLaw::Fuzzy { joints } => {
                        joints.map(|j| j.bandwidths.iter().fold(f64::INFINITY, |a, b| a.min(*b)))
                    }
                };
                Some([p.boundary_layer[0] / lambda[0], p.boundary_layer[1] / lambda[1]])
            }
            _ => None,
        }
    }

    /// The pressure limits the controller applies (kPa): the plant's, or for the hanging
    /// mass those of its state feedback (`[0, ∞)` under PID).
    pub fn pressure_limits(&self) -> [f64; 2] {
        match (&self.plant, &self.controller) {
            (PlantSpec::HangingMass { .. }, ControllerSpec::StateFeedback(p)) => [p.pressure_min, p.pressure_max],
            (PlantSpec::HangingMass { .. }, _) => [0.0, f64::INFINITY],
            (PlantSpec::OneJoint { pressure_limits, .. } | PlantSpec::Arm2 { pressure_limits, .. }, _) => {
                *pressure_limits
            }
        }
    }

    /// The simulated muscle sets: one (hanging mass, limb) or two (arm: shoulder, elbow),
    /// as `(count, sets)`.
    pub fn coefficient_sets(&self) -> (usize, [[f64; 8]; 2]) {
        match self.plant {
            PlantSpec::HangingMass { muscle, .. } | PlantSpec::OneJoint { muscle, .. } => {
                (1, [muscle.values(), [0.0; 8]])
            }
            PlantSpec::Arm2 { shoulder, elbow, .. } => (2, [shoulder.values(), elbow.values()]),
        }
    }

    /// Number of control periods.
    pub fn periods(&self) -> usize {
        let n = self.sim.duration / self.sim.dt;
        if n.is_finite() && n > 0.0 {
            (n + 1e-9) as usize
        } else {
            0
        }
    }

    /// This scenario with its simulated muscle sets drawn uniformly within `±spread` of
    /// nominal, draw `index` of the stream seeded by `seed` (the chapter 7 worst-case search).
    pub fn with_drawn_coefficients(mut self, spread: f64, seed: u64, index: u64) -> Result<Self, ModelError> {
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

    /// Checks every parameter by building the plant, controller and reference once.
    pub fn validate(&self) -> Result<(), ModelError> {
        run_scenario::<f64, _>(&Scenario { sim: SimSpec { duration: 0.0, ..self.sim }, ..*self }, |_| {}).map(|_| ())
    }
}

/// One period of a scenario run, with joints and muscles padded to 2 and 4.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Record<T: Real> {
    /// Period index.
    pub k: usize,
    /// Time (s).
    pub t: T,
    /// Joint positions.
    pub theta: [T; 2],
    /// Joint velocities.
    pub dtheta: [T; 2],
    /// Reference positions.
    pub theta_ref: [T; 2],
    /// Reference velocities.
    pub dtheta_ref: [T; 2],
    /// Reference accelerations.
    pub ddtheta_ref: [T; 2],
    /// Commanded `Δp` (kPa), or pressure for the hanging mass.
    pub command: [T; 2],
    /// Applied pressures (kPa).
    pub pressure: [T; 4],
    /// Clamped muscles.
    pub saturated: [bool; 4],
    /// Sliding surface.
    pub surface: [T; 2],
    /// Equivalent part (kPa).
    pub equivalent: [T; 2],
    /// Switching part (kPa).
    pub switching: [T; 2],
    /// Bandwidth `λ`.
    pub bandwidth: [T; 2],
    /// Gain `k`.
    pub gain: [T; 2],
    /// Integral state.
    pub integral: [T; 2],
    /// Perturbation `N`.
    pub perturbation: [T; 2],
    /// Fault bits ([`crate::Faults`]).
    pub faults: u8,
    /// Joints on a stop.
    pub at_stop: [bool; 2],
    /// Reference unreachable.
    pub reference_fault: bool,
    /// Heat scale per muscle.
    pub heat_scale: [T; 4],
    /// Controller model `â` vs true `a` and `Ĝ` vs true `G` (row-major), arm only.
    pub model_error: Option<ArmModelComparison<T>>,
}

/// The controller's model against the simulated arm at one state (figures 22–23).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ArmModelComparison<T: Real> {
    /// `â`.
    pub a_hat: [T; 2],
    /// `a`.
    pub a: [T; 2],
    /// `Ĝ` row-major.
    pub g_hat: [T; 4],
    /// `G` row-major.
    pub g: [T; 4],
}

fn pad<T: Real, const N: usize, const K: usize>(v: &SVector<T, N>) -> [T; K] {
    let mut out = [T::zero(); K];
    for i in 0..N.min(K) {
        out[i] = v[i];
    }
    out
}

fn pad_arr<X: Copy, const M: usize, const K: usize>(v: &[X; M], fill: X) -> [X; K] {
    let mut out = [fill; K];
    let n = M.min(K);
    out[..n].copy_from_slice(&v[..n]);
    out
}

fn record<T: Real, const N: usize, const M: usize>(r: &StepRecord<T, N, M>) -> Record<T> {
    let o = &r.output;
    Record {
        k: r.k,
        t: r.t,
        theta: pad(&r.state.position),
        dtheta: pad(&r.state.velocity),
        theta_ref: pad(&r.reference.position),
        dtheta_ref: pad(&r.reference.velocity),
        ddtheta_ref: pad(&r.reference.acceleration),
        command: pad(&o.command),
        pressure: pad_arr(&o.pressures, T::zero()),
        saturated: pad_arr(&o.saturated, false),
        surface: pad(&o.surface),
        equivalent: pad(&o.equivalent),
        switching: pad(&o.switching),
        bandwidth: pad(&o.bandwidth),
        gain: pad(&o.gain),
        integral: pad(&o.integral),
        perturbation: pad(&r.perturbation),
        faults: o.faults.0,
        at_stop: pad_arr(&r.at_stop, false),
        reference_fault: r.reference_fault,
        heat_scale: pad_arr(&r.heat_scale, T::one()),
        model_error: None,
    }
}

/// What a scenario run measured.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Joints of the plant (1 or 2); entries past it in `metrics` are zero.
    pub joints: usize,
    /// Muscles of the plant.
    pub muscles: usize,
    /// Closed-loop metrics.
    pub metrics: Metrics<2>,
    /// The state became non-finite and the run stopped.
    pub diverged: bool,
    /// The chapter 6 uncertainty actually drawn (one-joint plants).
    pub uncertainty: Option<(f64, f64)>,
}

fn widen(m: Metrics<1>) -> Metrics<2> {
    let w = |a: [f64; 1]| [a[0], 0.0];
    Metrics {
        transient: m.transient,
        max_error: w(m.max_error),
        rms_error: w(m.rms_error),
        max_error_total: w(m.max_error_total),
        iae: w(m.iae),
        effort_rms: w(m.effort_rms),
        chattering: w(m.chattering),
        time_at_pressure_limit: m.time_at_pressure_limit,
        time_outside_valid_pressure: m.time_outside_valid_pressure,
        time_at_joint_stop: w(m.time_at_joint_stop),
        fault_periods: m.fault_periods,
        reference_fault_periods: m.reference_fault_periods,
        periods: m.periods,
        duration: m.duration,
    }
}

fn pressure_limits<T: Real>(l: [f64; 2]) -> Result<PressureLimits<T>, ModelError> {
    PressureLimits::try_new(T::lit(l[0]), T::lit(l[1]))
}

fn initial<T: Real, const N: usize, R: ReferenceSource<T, N>>(
    sim: &SimSpec,
    reference: &R,
) -> Result<JointState<T, N>, ModelError> {
    match sim.initial_position {
        Some(p) => {
            for x in p {
                if !x.is_finite() {
                    return Err(ModelError::NonFinite("initial_position"));
                }
            }
            let mut v = SVector::<T, N>::zeros();
            for i in 0..N {
                v[i] = T::lit(p[i]);
            }
            Ok(JointState::at_rest(v))
        }
        None => Ok(JointState::at_rest(reference.reference(T::zero())?.position)),
    }
}

fn drive<T, P, C, R, S, const N: usize, const M: usize>(
    sc: &Scenario,
    plant: &P,
    controller: &C,
    reference: &R,
    x0: JointState<T, N>,
    sink: &mut S,
    mut decorate: impl FnMut(&StepRecord<T, N, M>, &mut Record<T>),
) -> Result<(Metrics<N>, bool), ModelError>
where
    T: Real,
    P: Plant<T, N, M> + Copy,
    C: Controller<T, N, M>,
    R: ReferenceSource<T, N>,
    S: FnMut(&Record<T>),
{
    let sim = &sc.sim;
    if sim.substeps == 0 {
        return Err(ModelError::NotPositive("substeps"));
    }
    crate::params::nonneg(sim.duration, "duration")?;
    crate::params::nonneg(sim.transient, "transient")?;
    let mut noise = GaussianPerturbation::<T, N>::from_dbw(sim.noise_dbw, sim.seed)?;
    let heat = match &sim.heat {
        Some(h) => Some(HeatDrift::<T>::try_build(h, sim.dt)?),
        None => None,
    };
    let mut acc = MetricsAccumulator::<N>::new(sim.dt, sim.transient);
    let mut both = |r: &StepRecord<T, N, M>| {
        crate::closed_loop::Sink::record(&mut acc, r);
        let mut rec = record(r);
        decorate(r, &mut rec);
        sink(&rec);
    };
    let summary = run(
        plant,
        controller,
        reference,
        x0,
        LoopSettings { periods: sc.periods(), substeps: sim.substeps },
        &mut noise,
        heat.as_ref(),
        &mut both,
    );
    Ok((acc.finish(), summary.diverged))
}

/// Runs `sc` in precision `T`, streaming every period to `sink`. Allocation-free.
pub fn run_scenario<T: Real, S: FnMut(&Record<T>)>(sc: &Scenario, sink: S) -> Result<Outcome, ModelError> {
    run_scenario_with(sc, false, sink)
}

/// As [`run_scenario`]; with `compare_model`, arm records carry the controller model's
/// `â`, `Ĝ` against the simulated arm's `a`, `G` (figures 22–23).
pub fn run_scenario_with<T: Real, S: FnMut(&Record<T>)>(
    sc: &Scenario,
    compare_model: bool,
    mut sink: S,
) -> Result<Outcome, ModelError> {
    crate::params::positive(sc.sim.dt, "dt")?;
    let dt = sc.sim.dt;
    match sc.plant {
        PlantSpec::HangingMass { mass, gravity, muscle, initial_offset } => {
            let plant = HangingMass::<T>::try_new(muscle.build()?, T::lit(mass), T::lit(gravity))?;
            crate::params::finite(initial_offset, "initial_offset")?;
            // Positions are offsets y from the equilibrium contraction (see HangingMass's Plant).
            let reference = match sc.reference {
                ReferenceSpec::Equilibrium => Hold(Vector1::new(T::zero())),
                ReferenceSpec::Hold { position } => Hold(Vector1::new(T::lit(position[0]))),
                _ => return Err(ModelError::OutOfRange("reference: the hanging mass holds a position")),
            };
            let x0 = match sc.sim.initial_position {
                Some(_) => initial(&sc.sim, &reference)?,
                None => JointState::at_rest(Vector1::new(T::lit(initial_offset))),
            };
            let (m, diverged) = match &sc.controller {
                ControllerSpec::StateFeedback(p) => {
                    let c = StateFeedback::<T>::try_build(p, dt)?;
                    drive(sc, &plant, &c, &reference, x0, &mut sink, |_, _| {})?
                }
                ControllerSpec::Pid(spec) => {
                    let b = plant.linearize().b[1].to_f64();
                    let limits = PressureLimits::<T>::non_negative();
                    let j = match spec.joints {
                        Some(j) => j[0],
                        None => PidJointParams::from_bandwidth(b, spec.omega, 0.0, f64::INFINITY),
                    };
                    let c = Pid::<T, _, 1>::try_build(&PidParams { joints: [j] }, limits, &[T::zero()], dt)?;
                    drive(sc, &plant, &c, &reference, x0, &mut sink, |_, _| {})?
                }
                _ => return Err(ModelError::OutOfRange("controller: not applicable to the hanging mass")),
            };
            Ok(Outcome { joints: 1, muscles: 1, metrics: widen(m), diverged, uncertainty: None })
        }
        PlantSpec::OneJoint { mass, gravity, nominal_pressure, pressure_limits: lim, muscle, uncertainty } => {
            let limits = pressure_limits::<T>(lim)?;
            let p0 = T::lit(nominal_pressure);
            let pair = AntagonisticPair::try_new(p0, p0, limits)?;
            let geometry = pm_model::one_joint::LimbGeometry {
                mass: T::lit(mass),
                gravity: T::lit(gravity),
                ..Default::default()
            };
            let nominal = MuscleCoefficients::nominal();
            let model = OneJointLimb::try_new(geometry, nominal, nominal, pair)?;
            let actual = muscle.build::<T>()?;
            let delta = match uncertainty {
                Uncertainty::None => (0.0, 0.0),
                Uncertainty::Fixed { delta_f, delta_b } => (delta_f, delta_b),
                Uncertainty::Random { spread } => {
                    crate::params::nonneg(spread, "spread")?;
                    let mut rng = rng_from_seed(sc.sim.seed ^ 0x6368_3675_6e63_6572);
                    (uniform(&mut rng, spread), uniform(&mut rng, spread))
                }
            };
            let plant = OneJointLimb::try_new(geometry, actual, actual, pair)?
                .with_uncertainty(LimbUncertainty { delta_f: T::lit(delta.0), delta_b: T::lit(delta.1) })?;
            let (m, diverged) = match sc.reference {
                ReferenceSpec::Sines(r) => one_joint_controller(sc, &plant, &model, &r, &mut sink)?,
                ReferenceSpec::PseudoSquare(r) => one_joint_controller(sc, &plant, &model, &r, &mut sink)?,
                ReferenceSpec::Hold { position } => {
                    one_joint_controller(sc, &plant, &model, &Hold(Vector1::new(T::lit(position[0]))), &mut sink)?
                }
                _ => return Err(ModelError::OutOfRange("reference: not applicable to the one-joint limb")),
            };
            Ok(Outcome { joints: 1, muscles: 2, metrics: widen(m), diverged, uncertainty: Some(delta) })
        }
        PlantSpec::Arm2 { shoulder, elbow, pressure_limits: lim, nominal_pressures: p0 } => {
            let limits = pressure_limits::<T>(lim)?;
            let s = AntagonisticPair::try_new(T::lit(p0[0]), T::lit(p0[1]), limits)?;
            let e = AntagonisticPair::try_new(T::lit(p0[2]), T::lit(p0[3]), limits)?;
            let rigid = pm_model::arm2::RigidArm2::default();
            let geom = pm_model::arm2::MuscleGeometry::default();
            let nominal = MuscleCoefficients::nominal();
            let model = Arm2::try_new(rigid, geom, [nominal; 4], s, e)?;
            let (sh, el) = (shoulder.build::<T>()?, elbow.build::<T>()?);
            let plant = Arm2::try_new(rigid, geom, [sh, sh, el, el], s, e)?;
            let kin = Planar2Link::<T>::default();
            let (m, diverged) = match sc.reference {
                ReferenceSpec::Path(p) => {
                    let path = SinusoidalPath {
                        center: p.center.map(T::lit),
                        amplitude: p.amplitude.map(T::lit),
                        phase: p.phase.map(T::lit),
                        drift: p.drift.map(T::lit),
                        omega: T::lit(p.omega),
                    };
                    let r = PathReference { kinematics: kin, path };
                    arm_controller(sc, &plant, &model, &r, compare_model, &mut sink)?
                }
                ReferenceSpec::Hold { position } => {
                    let r = Hold(Vector2::new(T::lit(position[0]), T::lit(position[1])));
                    arm_controller(sc, &plant, &model, &r, compare_model, &mut sink)?
                }
                _ => return Err(ModelError::OutOfRange("reference: not applicable to the two-joint arm")),
            };
            Ok(Outcome { joints: 2, muscles: 4, metrics: m, diverged, uncertainty: None })
        }
    }
}

fn one_joint_controller<T: Real, R: ReferenceSource<T, 1>, S: FnMut(&Record<T>)>(
    sc: &Scenario,
    plant: &OneJointLimb<T>,
    model: &OneJointLimb<T>,
    reference: &R,
    sink: &mut S,
) -> Result<(Metrics<1>, bool), ModelError> {
    let x0 = initial(&sc.sim, reference)?;
    let dt = sc.sim.dt;
    match &sc.controller {
        ControllerSpec::Smc1(p) => {
            let c = Smc1::try_build(*model, p, dt)?;
            drive(sc, plant, &c, reference, x0, sink, |_, _| {})
        }
        ControllerSpec::Pid(spec) => {
            let b = model.affine(x0.position[0], T::zero(), &[pm_model::Inflation::Inflating; 2]).b.to_f64();
            let (lo, hi) = model.pair().dp_range();
            let j = match spec.joints {
                Some(j) => j[0],
                None => PidJointParams::from_bandwidth(b, spec.omega, lo.to_f64(), hi.to_f64()),
            };
            let pair = *model.pair();
            let c = Pid::<T, _, 1>::try_build(
                &PidParams { joints: [j] },
                pair,
                &[pair.nominal_agonist, pair.nominal_antagonist],
                dt,
            )?;
            drive(sc, plant, &c, reference, x0, sink, |_, _| {})
        }
        _ => Err(ModelError::OutOfRange("controller: not applicable to the one-joint limb")),
    }
}

fn arm_controller<T: Real, R: ReferenceSource<T, 2>, S: FnMut(&Record<T>)>(
    sc: &Scenario,
    plant: &Arm2<T>,
    model: &Arm2<T>,
    reference: &R,
    compare_model: bool,
    sink: &mut S,
) -> Result<(Metrics<2>, bool), ModelError> {
    let x0 = initial(&sc.sim, reference)?;
    let dt = sc.sim.dt;
    let compare = |r: &StepRecord<T, 2, 4>, rec: &mut Record<T>| {
        if compare_model {
            // Both models at the simulated muscles' statuses of this period (figures 22–23).
            let st = r.status;
            let est = model.affine(&r.state.position, &r.state.velocity, &st);
            let tru = plant.affine(&r.state.position, &r.state.velocity, &st);
            let row = |g: &nalgebra::Matrix2<T>| [g[(0, 0)], g[(0, 1)], g[(1, 0)], g[(1, 1)]];
            rec.model_error = Some(ArmModelComparison {
                a_hat: [est.a[0], est.a[1]],
                a: [tru.a[0], tru.a[1]],
                g_hat: row(&est.g),
                g: row(&tru.g),
            });
        }
    };
    match &sc.controller {
        ControllerSpec::Smc(p) | ControllerSpec::Fsmc(p) => {
            let c = SlidingMode2::try_build(*model, p, dt)?;
            drive(sc, plant, &c, reference, x0, sink, compare)
        }
        ControllerSpec::Ismc(p) => {
            let c = IntegralSmc::try_build(*model, p, dt)?;
            drive(sc, plant, &c, reference, x0, sink, compare)
        }
        ControllerSpec::Pid(spec) => {
            let params = match spec.joints {
                Some(joints) => PidParams { joints },
                None => PidParams::tuned_for_arm(model, &x0, spec.omega),
            };
            let (s, e) = model.pairs();
            let c = Pid::<T, _, 2>::try_build(&params, [*s, *e], &model.nominal_pressures(), dt)?;
            drive(sc, plant, &c, reference, x0, sink, compare)
        }
        _ => Err(ModelError::OutOfRange("controller: not applicable to the two-joint arm")),
    }
}
