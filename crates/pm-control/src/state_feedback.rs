//! Linear state feedback for the hanging mass, chapter 5: `P = y1 + c·y2` (5.9), i.e. the
//! gain row `[1, c]` (the printed (5.10) "[c 1]" contradicts (5.9) and (5.12)), about the
//! equilibrium `y = x − (F0 − M·g)/K0`.

use nalgebra::Vector1;
use pm_model::{JointReference, JointState, ModelError, PressureLimits, Real};

use crate::controller::{input_faults, CommandMemory, Controller};
use crate::output::ControlOutput;
use crate::params::{finite, positive};

/// Parameters of the state feedback.
#[derive(Copy, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct StateFeedbackParams {
    /// Gain on the position error `y1` (kPa/m); the dissertation's 1.
    pub k_position: f64,
    /// Gain `c` on the velocity `y2` (kPa·s/m); the dissertation's 0.1.
    pub c: f64,
    /// Lowest pressure (kPa); Theorem 2 is about the unconstrained model, so `−∞` by default.
    pub pressure_min: f64,
    /// Highest pressure (kPa), `+∞` by default.
    pub pressure_max: f64,
}

impl Default for StateFeedbackParams {
    fn default() -> Self {
        Self { k_position: 1.0, c: 0.1, pressure_min: f64::NEG_INFINITY, pressure_max: f64::INFINITY }
    }
}

/// The built state feedback: `P = k·(x − x_ref) + c·(ẋ − ẋ_ref)`.
#[derive(Copy, Clone, Debug)]
pub struct StateFeedback<T: Real> {
    k: T,
    c: T,
    limits: PressureLimits<T>,
    dt: T,
}

impl<T: Real> StateFeedback<T> {
    /// Builds the feedback for period `dt`.
    pub fn try_build(params: &StateFeedbackParams, dt: f64) -> Result<Self, ModelError> {
        positive(dt, "dt")?;
        finite(params.k_position, "k_position")?;
        finite(params.c, "c")?;
        if params.pressure_min.is_nan() || params.pressure_max.is_nan() {
            return Err(ModelError::NonFinite("pressure limits"));
        }
        if params.pressure_min > params.pressure_max {
            return Err(ModelError::InvertedLimits("pressure_min, pressure_max"));
        }
        Ok(Self {
            k: T::lit(params.k_position),
            c: T::lit(params.c),
            // Unchecked on purpose: −∞ is a valid lower bound for this theorem-level study.
            limits: PressureLimits { min: T::lit(params.pressure_min), max: T::lit(params.pressure_max) },
            dt: T::lit(dt),
        })
    }
}

impl<T: Real> Controller<T, 1, 1> for StateFeedback<T> {
    type State = CommandMemory<T, 1, 1>;

    fn initial_state(&self) -> Self::State {
        CommandMemory::new([T::zero()])
    }

    fn period(&self) -> T {
        self.dt
    }

    #[inline]
    fn step(&self, st: &mut Self::State, x: &JointState<T, 1>, r: &JointReference<T, 1>) -> ControlOutput<T, 1, 1> {
        let faults = input_faults(x, r);
        if !faults.is_empty() {
            return st.hold(&self.limits, faults);
        }
        let y1 = x.position[0] - r.position[0];
        let y2 = x.velocity[0] - r.velocity[0];
        let mut out = ControlOutput::new(Vector1::new(self.k * y1 + self.c * y2), st.pressures, [false]);
        out.equivalent[0] = self.k * y1;
        out.switching[0] = self.c * y2;
        st.commit(&self.limits, out)
    }
}
