//! Two-joint integral sliding-mode control (8.5)–(8.18) with the low-pass filtered
//! switching term, in the seed's form and with an anti-windup option.
//!
//! `s_i = ė_i + λ1_i·e_i + λ2_i·∫e_i − λ1_i·e_i(0) − ė_i(0)` (so `s(0) = 0`),
//! `U_EQ = Ĝ⁻¹(θ̈* − Λ1·ė − Λ2·e − â)` (8.13), `U_SW = −Ĝ⁻¹·K·sgn(S)` (the printed (8.14)
//! omits `Ĝ⁻¹`; the analysis (8.19) assumes it), and `U′_SW` is `U_SW` through
//! `τ·u̇′ + u′ = u` (the printed (8.17) is not a filter), discretised exactly for a held
//! input: `u′_k = u′_{k−1} + (1 − e^(−dt/τ))·(u_k − u′_{k−1})`.

use nalgebra::Vector2;
use pm_model::arm2::Arm2;
use pm_model::real::sgn;
use pm_model::{JointReference, JointState, ModelError, Real};

use crate::arm_model::{check_positive2, errors, ArmModel, GainLaw, Gains};
use crate::controller::{input_faults, CommandMemory, Controller};
use crate::output::{ControlOutput, Faults};
use crate::params::positive;

/// What to do with the error integral when pressures saturate.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum AntiWindup {
    /// The seed's form: always integrate (the integral winds up under saturation).
    #[default]
    None,
    /// Conditional integration: joint `i`'s integral is frozen while a muscle of its pair
    /// was clamped in the previous period and the error would drive it further.
    Conditional,
}

/// Parameters of the ISMC.
#[derive(Copy, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct IsmcParams {
    /// `λ1_i` (1/s), (8.6).
    pub lambda1: [f64; 2],
    /// `λ2_i` (1/s²), (8.7).
    pub lambda2: [f64; 2],
    /// Time constants `τ_i` of the switching-term filter (s), (8.15)–(8.16).
    pub filter_time_constant: [f64; 2],
    /// Switching-gain law (`k_i > B_i`, the perturbation bound of (8.4)).
    pub gain: GainLaw,
    /// Anti-windup option.
    pub anti_windup: AntiWindup,
}

impl Default for IsmcParams {
    /// Chapter 8: `λ1 = 40`, `λ2 = 400`, `τ = 0.01` s, `k = 50`, no anti-windup.
    fn default() -> Self {
        Self {
            lambda1: [40.0; 2],
            lambda2: [400.0; 2],
            filter_time_constant: [0.01; 2],
            gain: GainLaw::Constant { k: [50.0; 2] },
            anti_windup: AntiWindup::None,
        }
    }
}

/// The built ISMC.
#[derive(Copy, Clone, Debug)]
pub struct IntegralSmc<T: Real> {
    model: ArmModel<T>,
    lambda1: Vector2<T>,
    lambda2: Vector2<T>,
    filter_alpha: Vector2<T>,
    gains: Gains<T>,
    anti_windup: AntiWindup,
    dt: T,
}

/// State of [`IntegralSmc`].
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct IsmcState<T: Real> {
    /// Command memory (last command, pressures, statuses).
    pub memory: CommandMemory<T, 2, 4>,
    /// `∫e` (rad·s), trapezoidal.
    pub integral: Vector2<T>,
    /// The surface offset `λ1·e(0) + ė(0)`, fixed at the first step.
    pub offset: Vector2<T>,
    /// The previous error (for the trapezoid).
    pub last_error: Vector2<T>,
    /// The filtered switching term `U′_SW` (kPa).
    pub switching: Vector2<T>,
    /// Which muscles were clamped in the previous period.
    pub saturated: [bool; 4],
    /// Whether `offset` holds `λ1·e(0) + ė(0)` of the first usable measurement.
    pub anchored: bool,
}

impl<T: Real> IntegralSmc<T> {
    /// Builds against the controller's arm model and period.
    pub fn try_build(model: Arm2<T>, params: &IsmcParams, dt: f64) -> Result<Self, ModelError> {
        positive(dt, "dt")?;
        let l1 = check_positive2(params.lambda1, ["lambda1[0]", "lambda1[1]"])?;
        let l2 = check_positive2(params.lambda2, ["lambda2[0]", "lambda2[1]"])?;
        let tau = check_positive2(params.filter_time_constant, ["filter_time_constant[0]", "filter_time_constant[1]"])?;
        let alpha = tau.map(|t| T::lit(1.0 - <f64 as nalgebra::ComplexField>::exp(-dt / t)));
        Ok(Self {
            model: ArmModel::new(model),
            lambda1: l1.map(T::lit),
            lambda2: l2.map(T::lit),
            filter_alpha: alpha,
            gains: Gains::try_build(&params.gain)?,
            anti_windup: params.anti_windup,
            dt: T::lit(dt),
        })
    }
}

impl<T: Real> Controller<T, 2, 4> for IntegralSmc<T> {
    type State = IsmcState<T>;

    fn initial_state(&self) -> Self::State {
        IsmcState {
            memory: CommandMemory::new(self.model.nominal_pressures()),
            integral: Vector2::zeros(),
            offset: Vector2::zeros(),
            last_error: Vector2::zeros(),
            switching: Vector2::zeros(),
            saturated: [false; 4],
            anchored: false,
        }
    }

    fn period(&self) -> T {
        self.dt
    }

    #[inline]
    fn step(&self, st: &mut Self::State, x: &JointState<T, 2>, r: &JointReference<T, 2>) -> ControlOutput<T, 2, 4> {
        let faults = input_faults(x, r);
        if !faults.is_empty() {
            return st.memory.hold(&self.model.pairs, faults);
        }
        let (e, ed) = errors(x, r);
        let mut out_faults = Faults::NONE;
        if st.anchored {
            let half = self.dt * T::lit(0.5);
            for i in 0..2 {
                let inc = (e[i] + st.last_error[i]) * half;
                let frozen = self.anti_windup == AntiWindup::Conditional
                    && (st.saturated[2 * i] || st.saturated[2 * i + 1])
                    && inc * st.integral[i] >= T::zero();
                if frozen {
                    out_faults.insert(Faults::INTEGRATOR_FROZEN);
                } else {
                    st.integral[i] += inc;
                }
            }
        } else {
            st.offset = self.lambda1.component_mul(&e) + ed;
            st.anchored = true;
        }
        st.last_error = e;
        let s = ed + self.lambda1.component_mul(&e) + self.lambda2.component_mul(&st.integral) - st.offset;
        let (est, inv) = self.model.estimate(x, &st.memory.status);
        let Some(inv) = inv else {
            return st.memory.hold(&self.model.pairs, Faults::GAIN_FLOOR);
        };
        // U_EQ = Ĝ⁻¹·(θ̈* − λ1·ė − λ2·e − â) = Ĝ⁻¹·(θ̈* − λ1·ė − λ2·e) − Ĝ⁻¹·â.
        let w = r.acceleration - self.lambda1.component_mul(&ed) - self.lambda2.component_mul(&e);
        let k = self.gains.gains(|| w - est.a);
        let u_eq = inv.g_inv * w - inv.offset;
        let u_sw = -(inv.g_inv * Vector2::new(k[0] * sgn(s[0]), k[1] * sgn(s[1])));
        st.switching += self.filter_alpha.component_mul(&(u_sw - st.switching));
        if !st.switching.iter().all(|u| u.is_finite()) {
            st.switching = Vector2::zeros();
        }
        let mut out = ControlOutput::new(u_eq + st.switching, st.memory.pressures, [false; 4]);
        out.surface = s;
        out.equivalent = u_eq;
        out.switching = st.switching;
        out.bandwidth = self.lambda1;
        out.gain = k;
        out.integral = self.lambda2.component_mul(&st.integral);
        out.faults = out_faults;
        let out = st.memory.commit(&self.model.pairs, out);
        st.saturated = out.saturated;
        out
    }
}
