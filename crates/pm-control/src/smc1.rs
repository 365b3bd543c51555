//! Single-joint sliding-mode control with a boundary layer, (4.1)–(4.8) and (6.6),
//! for the bicep/tricep limb of chapter 6.

use nalgebra::Vector1;
use pm_model::one_joint::OneJointLimb;
use pm_model::real::sat;
use pm_model::{AntagonisticPair, JointReference, JointState, ModelError, Real};

use crate::controller::{input_faults, CommandMemory, Controller};
use crate::output::{ControlOutput, Faults};
use crate::params::{nonneg, positive};

/// Physical parameters of the single-joint SMC.
#[derive(Copy, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct Smc1Params {
    /// Surface bandwidth `λ` of `s = ė + λe` (4.4), 1/s.
    pub lambda: f64,
    /// Reaching margin `η` of the sliding condition (4.5), rad/s².
    pub eta: f64,
    /// Boundary-layer thickness `Φ` (4.6), rad/s.
    pub boundary_layer: f64,
    /// Relative bound of the drift error: `F = f_uncertainty·|f̂|` (chapter 6: 0.3).
    pub f_uncertainty: f64,
    /// Lower bound of the input gain relative to the model: `b_min = b_low·b_model` (0.7).
    pub b_low: f64,
    /// Upper bound: `b_max = b_high·b_model` (1.3).
    pub b_high: f64,
    /// Gain margin `β`; `None` computes `√(b_max/b_min)` (4.3b) = 1.363 for ±30 %.
    /// The text's "β = 1.86" equals `b_max/b_min`; set it here to reproduce that reading.
    pub beta: Option<f64>,
    /// Smallest `b̂` used (rad/s² per kPa): the bicep loses authority at θ = 0, π.
    pub b_floor: f64,
}

impl Default for Smc1Params {
    /// Chapter 6 (6.9) settings: λ = 10, η = 10, Φ = 1, ±30 %.
    fn default() -> Self {
        Self {
            lambda: 10.0,
            eta: 10.0,
            boundary_layer: 1.0,
            f_uncertainty: 0.3,
            b_low: 0.7,
            b_high: 1.3,
            beta: None,
            b_floor: 1e-4,
        }
    }
}

/// The built controller: `Δp = (û − k·sat(s/Φ))/b̂` (6.6) with `û = −f̂ + θ̈_d − λ·ė`,
/// `k = β(F + η) + (β − 1)|û|` (4.5), `b̂ = √(b_min·b_max)` (4.3a).
#[derive(Copy, Clone, Debug)]
pub struct Smc1<T: Real> {
    model: OneJointLimb<T>,
    lambda: T,
    eta: T,
    inv_phi: T,
    f_unc: T,
    b_hat_ratio: T,
    beta: T,
    b_floor: T,
    dt: T,
}

/// State of [`Smc1`].
pub type Smc1State<T> = CommandMemory<T, 1, 2>;

impl<T: Real> Smc1<T> {
    /// Builds the controller for the nominal `model` (its pressures and limits are used
    /// for allocation) and period `dt`.
    pub fn try_build(model: OneJointLimb<T>, params: &Smc1Params, dt: f64) -> Result<Self, ModelError> {
        positive(dt, "dt")?;
        positive(params.lambda, "lambda")?;
        nonneg(params.eta, "eta")?;
        positive(params.boundary_layer, "boundary_layer")?;
        nonneg(params.f_uncertainty, "f_uncertainty")?;
        positive(params.b_low, "b_low")?;
        positive(params.b_high, "b_high")?;
        positive(params.b_floor, "b_floor")?;
        if params.b_low > params.b_high {
            return Err(ModelError::InvertedLimits("b_low, b_high"));
        }
        let beta = match params.beta {
            Some(b) => {
                if positive(b, "beta")? < 1.0 {
                    return Err(ModelError::OutOfRange("beta"));
                }
                b
            }
            None => <f64 as nalgebra::ComplexField>::sqrt(params.b_high / params.b_low),
        };
        Ok(Self {
            model,
            lambda: T::lit(params.lambda),
            eta: T::lit(params.eta),
            inv_phi: T::lit(1.0 / params.boundary_layer),
            f_unc: T::lit(params.f_uncertainty),
            b_hat_ratio: T::lit(<f64 as nalgebra::ComplexField>::sqrt(params.b_low * params.b_high)),
            beta: T::lit(beta),
            b_floor: T::lit(params.b_floor),
            dt: T::lit(dt),
        })
    }

    /// The gain margin `β` in use.
    pub fn beta(&self) -> T {
        self.beta
    }

    /// The controller's model.
    pub fn model(&self) -> &OneJointLimb<T> {
        &self.model
    }

    fn pair(&self) -> &AntagonisticPair<T> {
        self.model.pair()
    }
}

impl<T: Real> Controller<T, 1, 2> for Smc1<T> {
    type State = Smc1State<T>;

    fn initial_state(&self) -> Self::State {
        let p = self.pair();
        CommandMemory::new([p.nominal_agonist, p.nominal_antagonist])
    }

    fn period(&self) -> T {
        self.dt
    }

    #[inline]
    fn step(&self, st: &mut Self::State, x: &JointState<T, 1>, r: &JointReference<T, 1>) -> ControlOutput<T, 1, 2> {
        let faults = input_faults(x, r);
        if !faults.is_empty() {
            return st.hold(self.pair(), faults);
        }
        let (th, thd) = (x.position[0], x.velocity[0]);
        let e = th - r.position[0];
        let ed = thd - r.velocity[0];
        let s = ed + self.lambda * e;
        let model = self.model.affine(th, thd, &st.status);
        let mut b_hat = self.b_hat_ratio * model.b;
        let mut out_faults = Faults::NONE;
        if !(b_hat >= self.b_floor) {
            b_hat = self.b_floor;
            out_faults.insert(Faults::GAIN_FLOOR);
        }
        let u_hat = -model.f + r.acceleration[0] - self.lambda * ed;
        let big_f = self.f_unc * model.f.abs();
        let k = self.beta * (big_f + self.eta) + (self.beta - T::one()) * u_hat.abs();
        let sw = -k * sat(s * self.inv_phi);
        let mut out = ControlOutput::new(Vector1::new((u_hat + sw) / b_hat), st.pressures, [false; 2]);
        out.surface[0] = s;
        out.equivalent[0] = u_hat / b_hat;
        out.switching[0] = sw / b_hat;
        out.bandwidth[0] = self.lambda;
        out.gain[0] = k;
        out.faults = out_faults;
        st.commit(self.pair(), out)
    }
}
