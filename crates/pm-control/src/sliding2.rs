//! Two-joint MIMO sliding-mode control (7.14)–(7.22) and its fuzzy-bandwidth variant,
//! the fuzzy sliding-mode controller (7.25)–(7.34).
//!
//! `s = ė + Λe`, `ΔP = Ĝ⁻¹(θ̈* − â − Λė − K·sat(S/Φ))`. The printed (7.18) has `θ̇*` for
//! `θ̈*`, `e` for `ė` and a sign slip on the switching term (spec section 6).

use nalgebra::Vector2;
use pm_model::arm2::Arm2;
use pm_model::real::sat;
use pm_model::{JointReference, JointState, ModelError, Real};

use crate::arm_model::{check_positive2, errors, ArmModel, GainLaw, Gains};
use crate::controller::{input_faults, CommandMemory, Controller};
use crate::fuzzy::{Mamdani, Membership};
use crate::output::{ControlOutput, Faults};
use crate::params::finite;

/// The fuzzy rule base of one joint in the dissertation's shape (figure 15):
/// R1 a left shoulder, R2 a trapezoid, R3 a right shoulder on the error.
#[derive(Copy, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct FuzzyBandwidthParams {
    /// Breakpoints `d1 < d2 ≤ d3 < d4` (rad), (7.31).
    pub breakpoints: [f64; 4],
    /// Consequent bandwidths `λ¹, λ², λ³` (1/s), (7.32).
    pub bandwidths: [f64; 3],
}

impl Default for FuzzyBandwidthParams {
    /// `d = (−0.01, −0.005, 0.005, 0.01)`, `λ = (25, 5, 25)`.
    fn default() -> Self {
        Self { breakpoints: crate::fuzzy::DISSERTATION_BREAKPOINTS, bandwidths: crate::fuzzy::DISSERTATION_BANDWIDTHS }
    }
}

impl FuzzyBandwidthParams {
    /// The Mamdani system (center-average defuzzification, (7.26)).
    pub fn try_build<T: Real>(&self) -> Result<Mamdani<T, 3>, ModelError> {
        let d = self.breakpoints.map(T::lit);
        for (b, name) in self.bandwidths.iter().zip(["bandwidths[0]", "bandwidths[1]", "bandwidths[2]"]) {
            crate::params::positive(*b, name)?;
        }
        let l = self.bandwidths.map(T::lit);
        let fallback = l[0].max(l[2]);
        Mamdani::try_new(
            [
                Membership::left_shoulder(d[0], d[1])?,
                Membership::trapezoid(d[0], d[1], d[2], d[3])?,
                Membership::right_shoulder(d[2], d[3])?,
            ],
            l,
            fallback,
        )
    }
}

/// How the surface bandwidth `Λ` is chosen.
#[derive(Copy, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case", deny_unknown_fields))]
pub enum BandwidthLaw {
    /// Constant `λ_i` (traditional SMC).
    Constant {
        /// `λ_i` per joint (1/s).
        lambda: [f64; 2],
    },
    /// `λ_i = λ_f(e_i)` from a Mamdani system per joint (FSMC), replacing `Λ` in both
    /// the surface (7.34) and the equivalent control.
    Fuzzy {
        /// Rule base of each joint.
        joints: [FuzzyBandwidthParams; 2],
    },
}

/// Parameters of the two-joint SMC / FSMC.
#[derive(Copy, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SlidingModeParams {
    /// Surface bandwidth law.
    pub bandwidth: BandwidthLaw,
    /// Boundary-layer thickness `Φ_i` (rad/s).
    pub boundary_layer: [f64; 2],
    /// Switching-gain law.
    pub gain: GainLaw,
}

impl SlidingModeParams {
    /// The "traditional SMC" baseline of chapters 7–8 (the text does not state it):
    /// `Λ = 5`, `Φ = 1`, `k = 50` [LQ04].
    pub fn smc() -> Self {
        Self {
            bandwidth: BandwidthLaw::Constant { lambda: [5.0; 2] },
            boundary_layer: [1.0; 2],
            gain: GainLaw::Constant { k: [50.0; 2] },
        }
    }

    /// The chapter 7 FSMC: figure 15 memberships, `λ = (25, 5, 25)`, `Φ = 1`, `k = 50`.
    pub fn fsmc() -> Self {
        Self {
            bandwidth: BandwidthLaw::Fuzzy { joints: [FuzzyBandwidthParams::default(); 2] },
            boundary_layer: [1.0; 2],
            gain: GainLaw::Constant { k: [50.0; 2] },
        }
    }
}

#[derive(Copy, Clone, Debug)]
enum Bandwidth<T: Real> {
    Constant(Vector2<T>),
    Fuzzy([Mamdani<T, 3>; 2]),
}

/// The built SMC / FSMC.
#[derive(Copy, Clone, Debug)]
pub struct SlidingMode2<T: Real> {
    model: ArmModel<T>,
    bandwidth: Bandwidth<T>,
    inv_phi: Vector2<T>,
    gains: Gains<T>,
    dt: T,
}

/// State of [`SlidingMode2`].
pub type SlidingMode2State<T> = CommandMemory<T, 2, 4>;

impl<T: Real> SlidingMode2<T> {
    /// Builds against the controller's arm model (usually [`Arm2::nominal`]) and period.
    pub fn try_build(model: Arm2<T>, params: &SlidingModeParams, dt: f64) -> Result<Self, ModelError> {
        crate::params::positive(finite(dt, "dt")?, "dt")?;
        let phi = check_positive2(params.boundary_layer, ["boundary_layer[0]", "boundary_layer[1]"])?;
        let bandwidth = match &params.bandwidth {
            BandwidthLaw::Constant { lambda } => {
                let l = check_positive2(*lambda, ["lambda[0]", "lambda[1]"])?;
                Bandwidth::Constant(l.map(T::lit))
            }
            BandwidthLaw::Fuzzy { joints } => Bandwidth::Fuzzy([joints[0].try_build()?, joints[1].try_build()?]),
        };
        Ok(Self {
            model: ArmModel::new(model),
            bandwidth,
            inv_phi: phi.map(|p| T::lit(1.0 / p)),
            gains: Gains::try_build(&params.gain)?,
            dt: T::lit(dt),
        })
    }

    /// The bandwidth `λ` for tracking errors `e` (fuzzy inference for FSMC).
    #[inline]
    pub fn bandwidth(&self, e: &Vector2<T>) -> Vector2<T> {
        match &self.bandwidth {
            Bandwidth::Constant(l) => *l,
            Bandwidth::Fuzzy(f) => Vector2::new(f[0].bandwidth(e[0]), f[1].bandwidth(e[1])),
        }
    }
}

impl<T: Real> Controller<T, 2, 4> for SlidingMode2<T> {
    type State = SlidingMode2State<T>;

    fn initial_state(&self) -> Self::State {
        CommandMemory::new(self.model.nominal_pressures())
    }

    fn period(&self) -> T {
        self.dt
    }

    #[inline]
    fn step(&self, st: &mut Self::State, x: &JointState<T, 2>, r: &JointReference<T, 2>) -> ControlOutput<T, 2, 4> {
        let faults = input_faults(x, r);
        if !faults.is_empty() {
            return st.hold(&self.model.pairs, faults);
        }
        let (e, ed) = errors(x, r);
        let lambda = self.bandwidth(&e);
        let s = ed + lambda.component_mul(&e);
        let (est, inv) = self.model.estimate(x, &st.status);
        let Some(inv) = inv else {
            return st.hold(&self.model.pairs, Faults::GAIN_FLOOR);
        };
        // U_EQ = Ĝ⁻¹·(θ̈* − Λė − â) = Ĝ⁻¹·(θ̈* − Λė) − Ĝ⁻¹·â.
        let w = r.acceleration - lambda.component_mul(&ed);
        let k = self.gains.gains(|| w - est.a);
        let sw = -Vector2::new(k[0] * sat(s[0] * self.inv_phi[0]), k[1] * sat(s[1] * self.inv_phi[1]));
        let u_eq = inv.g_inv * w - inv.offset;
        let u_sw = inv.g_inv * sw;
        let mut out = ControlOutput::new(u_eq + u_sw, st.pressures, [false; 4]);
        out.surface = s;
        out.equivalent = u_eq;
        out.switching = u_sw;
        out.bandwidth = lambda;
        out.gain = k;
        st.commit(&self.model.pairs, out)
    }
}
