//! The pneumatic muscle (McKibben actuator): three-element model (5.1)–(5.2),
//! inflation status, valid pressure range and antagonistic pairs (6.3), (7.2)–(7.3).

use crate::error::check;
use crate::real::clamp;
use crate::{ModelError, Real};

/// Lower end of the pressure range where the coefficients of (5.2) are valid (30 psi).
pub const PRESSURE_MIN_KPA: f64 = 206.8;
/// Upper end of the pressure range where the coefficients of (5.2) are valid (90 psi).
pub const PRESSURE_MAX_KPA: f64 = 620.5;
/// Largest nominal pressure of an antagonistic pair (kPa, 10 GPa): far above any muscle's,
/// and far below where `P0 ± Δp` overflows for a finite `Δp` (about 1e31 in `f32`), so that
/// the allocation stays finite even under an infinite upper limit.
pub const NOMINAL_PRESSURE_MAX_KPA: f64 = 1e9;

/// Whether a muscle is being inflated or deflated: picks the damping coefficients.
///
/// Spec section 1: inflating while its pressure rises, deflating while it falls, kept
/// when the pressure does not change; initially inflating.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Inflation {
    /// Pressure rising (or initial state): `B = B0i + B1i·P`.
    #[default]
    Inflating,
    /// Pressure falling: `B = B0d + B1d·P`.
    Deflating,
}

impl Inflation {
    /// The status after the pressure moved from `previous` to `next`.
    #[inline]
    pub fn after<T: Real>(self, previous: T, next: T) -> Self {
        if next > previous {
            Self::Inflating
        } else if next < previous {
            Self::Deflating
        } else {
            self
        }
    }
}

/// The eight coefficients of the three-element muscle model (5.2), with `P` in kPa:
/// `F = F0 + F1·P` (N), `K = K0 + K1·P` (N/m), `B = B0 + B1·P` (N·s/m), with separate
/// damping for inflation and deflation.
#[derive(Copy, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct MuscleCoefficients<T> {
    /// Contractile force at zero pressure `F0` (N).
    pub f0: T,
    /// Contractile force per kPa `F1` (N/kPa).
    pub f1: T,
    /// Spring coefficient at zero pressure `K0` (N/m).
    pub k0: T,
    /// Spring coefficient per kPa `K1`.
    pub k1: T,
    /// Damping at zero pressure while inflating `B0i` (N·s/m).
    pub b0_inflate: T,
    /// Damping per kPa while inflating `B1i`.
    pub b1_inflate: T,
    /// Damping at zero pressure while deflating `B0d` (N·s/m).
    pub b0_deflate: T,
    /// Damping per kPa while deflating `B1d`.
    pub b1_deflate: T,
}

impl<T: Real> MuscleCoefficients<T> {
    /// The order of [`as_array`](Self::as_array) and [`from_array`](Self::from_array).
    pub const NAMES: [&'static str; 8] =
        ["f0", "f1", "k0", "k1", "b0_inflate", "b1_inflate", "b0_deflate", "b1_deflate"];

    /// The dissertation's symbols of the coefficients of (5.2), in the order of
    /// [`NAMES`](Self::NAMES).
    pub const SYMBOLS: [&'static str; 8] = ["F0", "F1", "K0", "K1", "B0i", "B1i", "B0d", "B1d"];

    /// The nominal set (5.2), identified at Wright-Patterson AFB \[41\].
    pub fn nominal() -> Self {
        Self::from_f64([179.2, 1.39, 5.71, 0.0307, 1.01, 0.00691, 0.6, -0.000803])
    }

    /// Table 3 "actual" elbow set (chapter 8), used by the simulated arm's elbow muscles.
    pub fn table3_elbow() -> Self {
        Self::from_f64([258.0, 1.67, 7.70, 0.0218, 0.965, 0.00402, 0.811, -0.000853])
    }

    /// Table 3 "actual" shoulder set. The printed `B1d = −5.07` lost its exponent;
    /// `−5.07e−4` is the value within ±50 % of nominal (docs/conventions.md, Muscle).
    pub fn table3_shoulder() -> Self {
        Self::from_f64([153.0, 0.763, 7.17, 0.0428, 0.794, 0.00519, 0.860, -0.000507])
    }

    fn from_f64(c: [f64; 8]) -> Self {
        Self::from_array(c.map(T::lit))
    }

    /// Builds a set from the eight numbers in the order of [`NAMES`](Self::NAMES),
    /// unchecked (use [`try_new`](Self::try_new) for user input).
    pub fn from_array(c: [T; 8]) -> Self {
        Self {
            f0: c[0],
            f1: c[1],
            k0: c[2],
            k1: c[3],
            b0_inflate: c[4],
            b1_inflate: c[5],
            b0_deflate: c[6],
            b1_deflate: c[7],
        }
    }

    /// The eight numbers in the order of [`NAMES`](Self::NAMES).
    pub fn as_array(&self) -> [T; 8] {
        [self.f0, self.f1, self.k0, self.k1, self.b0_inflate, self.b1_inflate, self.b0_deflate, self.b1_deflate]
    }

    /// A checked set: every coefficient finite; `F1 > 0` (pressure must add force, or
    /// the muscle is not an actuator). Any sign is accepted for the others, since users
    /// identify their own muscles.
    pub fn try_new(c: [T; 8]) -> Result<Self, ModelError> {
        for (x, name) in c.iter().zip(Self::NAMES) {
            check::finite(*x, name)?;
        }
        check::positive(c[1], "f1")?;
        Ok(Self::from_array(c))
    }

    /// Validates an existing set (see [`try_new`](Self::try_new)).
    pub fn validated(self) -> Result<Self, ModelError> {
        Self::try_new(self.as_array())
    }

    /// Every coefficient multiplied by `factor` (the heat drift of section 5.2).
    pub fn scaled(&self, factor: T) -> Self {
        Self::from_array(self.as_array().map(|c| c * factor))
    }

    /// Each coefficient multiplied by its own factor (`c_i·(1 + u_i)` draws).
    pub fn perturbed(&self, factors: [T; 8]) -> Self {
        let mut c = self.as_array();
        for (ci, fi) in c.iter_mut().zip(factors) {
            *ci *= fi;
        }
        Self::from_array(c)
    }

    /// Damping coefficients `(B0, B1)` for the given status.
    #[inline]
    pub fn damping(&self, status: Inflation) -> (T, T) {
        match status {
            Inflation::Inflating => (self.b0_inflate, self.b1_inflate),
            Inflation::Deflating => (self.b0_deflate, self.b1_deflate),
        }
    }

    /// The force on the load (5.1): `φ = F(P) − K(P)·x − B(P)·ẋ`, with contraction `x`
    /// (m, positive as the muscle shortens) and contraction rate `ẋ` (m/s).
    #[inline]
    pub fn force(&self, pressure: T, x: T, x_dot: T, status: Inflation) -> T {
        self.at_pressure(pressure, status).force(x, x_dot)
    }

    /// `F(P)`, `K(P)`, `B(P)` at one pressure and status: what stays fixed while the
    /// pressure is held (every RK4 stage of a control period).
    #[inline]
    pub fn at_pressure(&self, pressure: T, status: Inflation) -> ForceLaw<T> {
        let (b0, b1) = self.damping(status);
        ForceLaw {
            force: self.f0 + self.f1 * pressure,
            stiffness: self.k0 + self.k1 * pressure,
            damping: b0 + b1 * pressure,
        }
    }

    /// `∂φ/∂P = F1 − K1·x − B1·ẋ`: the force gained per kPa (exact, φ is affine in P).
    #[inline]
    pub fn force_per_kpa(&self, x: T, x_dot: T, status: Inflation) -> T {
        let (_, b1) = self.damping(status);
        self.f1 - self.k1 * x - b1 * x_dot
    }
}

/// A muscle at a held pressure: `φ(x, ẋ) = F − K·x − B·ẋ` (5.1).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ForceLaw<T> {
    /// `F(P) = F0 + F1·P` (N).
    pub force: T,
    /// `K(P) = K0 + K1·P` (N/m).
    pub stiffness: T,
    /// `B(P) = B0 + B1·P` of the status (N·s/m).
    pub damping: T,
}

impl<T: Real> ForceLaw<T> {
    /// The force at contraction `x` (m) and rate `ẋ` (m/s).
    #[inline(always)]
    pub fn force(&self, x: T, x_dot: T) -> T {
        self.force - self.stiffness * x - self.damping * x_dot
    }
}

/// A valid pressure interval `[min, max]` (kPa); commanded pressures are clamped into it.
#[derive(Copy, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct PressureLimits<T> {
    /// Lowest pressure applied (kPa).
    pub min: T,
    /// Highest pressure applied (kPa); may be `+∞` for unbounded studies.
    pub max: T,
}

impl<T: Real> Default for PressureLimits<T> {
    /// The model's valid range 206.8–620.5 kPa (30–90 psi).
    fn default() -> Self {
        Self { min: T::lit(PRESSURE_MIN_KPA), max: T::lit(PRESSURE_MAX_KPA) }
    }
}

impl<T: Real> PressureLimits<T> {
    /// Checked limits: `min` finite, `max` finite or `+∞`, `min ≤ max`.
    pub fn try_new(min: T, max: T) -> Result<Self, ModelError> {
        check::finite(min, "pressure_limits.min")?;
        if max.is_nan() || max == -T::infinity() {
            return Err(ModelError::NonFinite("pressure_limits.max"));
        }
        if min > max {
            return Err(ModelError::InvertedLimits("pressure_limits"));
        }
        Ok(Self { min, max })
    }

    /// Limits `[0, +∞)`, used by the chapter 6 (6.9) scenarios (docs/conventions.md, Chapter 6).
    pub fn non_negative() -> Self {
        Self { min: T::zero(), max: T::infinity() }
    }

    /// `p` clamped into the limits (NaN goes to `min`).
    #[inline]
    pub fn clamp(&self, p: T) -> T {
        clamp(p, self.min, self.max)
    }

    /// `true` if `p` is strictly inside neither bound, i.e. clamping changes it.
    #[inline]
    pub fn saturates(&self, p: T) -> bool {
        !(p >= self.min && p <= self.max)
    }
}

/// A shifted set point of [`AntagonisticPair::allocate_holding_torque`], and whether it
/// overflowed: the gain ratio times a huge command can pass the largest finite pressure,
/// and under `max = +∞` the clamp would let the `+∞` through. An overflow is the largest
/// finite pressure of `T`, flagged as saturated. Only this path can overflow (`P0 ± Δp`
/// cannot: nominal pressures are at most 10⁹ kPa), so the clamp itself stays as cheap as
/// it was on every pressure of every step.
#[inline]
fn finite_shift<T: Real>(p: T) -> (T, bool) {
    if p < T::infinity() {
        (p, false)
    } else {
        (T::lit_down(f64::MAX), true)
    }
}

/// Pressures of an antagonistic pair after allocation and clamping.
#[derive(Copy, Clone, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PairPressures<T> {
    /// Pressure applied to the agonist ("bicep"), `P0b + Δp`, clamped (kPa).
    pub agonist: T,
    /// Pressure applied to the antagonist ("tricep"), `P0t − Δp`, clamped (kPa).
    pub antagonist: T,
    /// The agonist's command was outside the limits.
    pub agonist_saturated: bool,
    /// The antagonist's command was outside the limits.
    pub antagonist_saturated: bool,
}

/// An antagonistic pair driven by one differential pressure `Δp` (6.3), (7.2)–(7.3):
/// agonist `P0b + Δp`, antagonist `P0t − Δp`, each clamped. This is the one place where
/// a command becomes muscle pressures.
#[derive(Copy, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct AntagonisticPair<T> {
    /// Nominal agonist pressure `P0b` (kPa).
    pub nominal_agonist: T,
    /// Nominal antagonist pressure `P0t` (kPa).
    pub nominal_antagonist: T,
    /// Limits applied to both muscles.
    pub limits: PressureLimits<T>,
}

impl<T: Real> AntagonisticPair<T> {
    /// A checked pair: nominal pressures finite, non-negative and at most
    /// [`NOMINAL_PRESSURE_MAX_KPA`], limits valid.
    pub fn try_new(nominal_agonist: T, nominal_antagonist: T, limits: PressureLimits<T>) -> Result<Self, ModelError> {
        for (p, name) in [(nominal_agonist, "nominal_agonist"), (nominal_antagonist, "nominal_antagonist")] {
            check::non_negative(p, name)?;
            check::within(p.to_f64(), 0.0, NOMINAL_PRESSURE_MAX_KPA, name)?;
        }
        let limits = PressureLimits::try_new(limits.min, limits.max)?;
        Ok(Self { nominal_agonist, nominal_antagonist, limits })
    }

    /// Allocates `Δp` to the two muscles and clamps each. A NaN `Δp` gives the nominal
    /// pressures (clamped), so the plant never sees NaN.
    #[inline]
    pub fn allocate(&self, dp: T) -> PairPressures<T> {
        let dp = if dp.is_nan() { T::zero() } else { dp };
        let a = self.nominal_agonist + dp;
        let b = self.nominal_antagonist - dp;
        PairPressures {
            agonist: self.limits.clamp(a),
            antagonist: self.limits.clamp(b),
            agonist_saturated: self.limits.saturates(a),
            antagonist_saturated: self.limits.saturates(b),
        }
    }

    /// Saturation-aware allocation: as [`allocate`](Self::allocate), except that when one
    /// muscle's set point reaches a limit the other takes up the difference, so that the pair
    /// keeps the torque the command `Δp` produces unclamped, as far as the limits allow.
    ///
    /// The pair's torque is affine in its two pressures (5.1)–(5.2), (7.1):
    /// `τ = τ0 + c·[g_a·(P_a − P0a) − g_b·(P_b − P0b)]`, with `g = ∂φ/∂P = F1 − K1·x − B1·ẋ` of
    /// each muscle at the current state ([`MuscleCoefficients::force_per_kpa`]) and `c = ±n·r`.
    /// The command asks for `g_a·(P_a − P0a) − g_b·(P_b − P0b) = (g_a + g_b)·Δp`, which
    /// `P_a = P0a + Δp`, `P_b = P0b − Δp` give. If the antagonist's set point clamps to
    /// `P̄_b`, the agonist is shifted to `P0a + Δp + (g_b/g_a)·(P̄_b − (P0b − Δp))`; if the
    /// agonist's clamps to `P̄_a`, the antagonist goes to `P0b − Δp − (g_a/g_b)·((P0a + Δp) − P̄_a)`.
    /// The shifted set point is clamped in turn (both at a limit: the most torque the pair
    /// has in that direction). A flag is set for each muscle whose set point was clamped.
    ///
    /// `agonist_gain` and `antagonist_gain` are the two `g`; if either is not finite and
    /// positive the result is [`allocate`](Self::allocate)'s. Without any clamping the
    /// result is exactly [`allocate`](Self::allocate)'s.
    #[inline]
    pub fn allocate_holding_torque(&self, dp: T, agonist_gain: T, antagonist_gain: T) -> PairPressures<T> {
        let usable = |g: T| g.is_finite() && g > T::zero();
        if !(usable(agonist_gain) && usable(antagonist_gain)) {
            return self.allocate(dp);
        }
        let dp = if dp.is_nan() { T::zero() } else { dp };
        let a = self.nominal_agonist + dp;
        let b = self.nominal_antagonist - dp;
        let (a_sat, b_sat) = (self.limits.saturates(a), self.limits.saturates(b));
        let (a, b, a_sat, b_sat) = match (a_sat, b_sat) {
            (false, true) => {
                let (shifted, over) = finite_shift(a + antagonist_gain / agonist_gain * (self.limits.clamp(b) - b));
                (shifted, b, over || self.limits.saturates(shifted), true)
            }
            (true, false) => {
                let (shifted, over) = finite_shift(b + agonist_gain / antagonist_gain * (self.limits.clamp(a) - a));
                (a, shifted, true, over || self.limits.saturates(shifted))
            }
            _ => (a, b, a_sat, b_sat),
        };
        PairPressures {
            agonist: self.limits.clamp(a),
            antagonist: self.limits.clamp(b),
            agonist_saturated: a_sat,
            antagonist_saturated: b_sat,
        }
    }

    /// The range of `Δp` for which neither muscle saturates: `[max(min−P0b, P0t−max),
    /// min(max−P0b, P0t−min)]` (may be empty when the nominal pressures are extreme).
    pub fn dp_range(&self) -> (T, T) {
        let lo = (self.limits.min - self.nominal_agonist).max(self.nominal_antagonist - self.limits.max);
        let hi = (self.limits.max - self.nominal_agonist).min(self.nominal_antagonist - self.limits.min);
        (lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_law_matches_5_2() {
        let c = MuscleCoefficients::<f64>::nominal();
        // F(300) = 179.2 + 417 = 596.2; K(300)·0.01 = (5.71 + 9.21)·0.01; B_i(300)·0.1.
        let phi = c.force(300.0, 0.01, 0.1, Inflation::Inflating);
        let expect = 596.2 - 14.92 * 0.01 - (1.01 + 2.073) * 0.1;
        assert!((phi - expect).abs() < 1e-12);
        let phid = c.force(300.0, 0.0, 0.1, Inflation::Deflating);
        assert!((phid - (596.2 - (0.6 - 0.2409) * 0.1)).abs() < 1e-12);
        // ∂φ/∂P by finite difference.
        let h = 1e-3;
        let fd = (c.force(300.0 + h, 0.02, -0.3, Inflation::Deflating)
            - c.force(300.0 - h, 0.02, -0.3, Inflation::Deflating))
            / (2.0 * h);
        assert!((fd - c.force_per_kpa(0.02, -0.3, Inflation::Deflating)).abs() < 1e-9);
    }

    #[test]
    fn status_follows_pressure_direction() {
        let s = Inflation::Inflating;
        assert_eq!(s.after(300.0, 299.0), Inflation::Deflating);
        assert_eq!(Inflation::Deflating.after(300.0, 300.0), Inflation::Deflating);
        assert_eq!(Inflation::Deflating.after(300.0_f32, 301.0), Inflation::Inflating);
        // Every case, NaN included (an unordered pair keeps the status), against the rule.
        let p = [f64::NEG_INFINITY, -1.0, 0.0, 300.0, 300.5, f64::INFINITY, f64::NAN];
        for s in [Inflation::Inflating, Inflation::Deflating] {
            for a in p {
                for b in p {
                    let want = if b > a {
                        Inflation::Inflating
                    } else if b < a {
                        Inflation::Deflating
                    } else {
                        s
                    };
                    assert_eq!(s.after(a, b), want, "{s:?}.after({a}, {b})");
                }
            }
        }
    }

    #[test]
    fn constructors_name_bad_parameters() {
        let mut c = MuscleCoefficients::<f64>::nominal().as_array();
        c[3] = f64::NAN;
        assert_eq!(MuscleCoefficients::try_new(c), Err(ModelError::NonFinite("k1")));
        c[3] = 0.0307;
        c[1] = -1.0;
        assert_eq!(MuscleCoefficients::try_new(c), Err(ModelError::NotPositive("f1")));
        assert_eq!(PressureLimits::try_new(600.0, 200.0), Err(ModelError::InvertedLimits("pressure_limits")));
        assert_eq!(PressureLimits::try_new(f64::NAN, 200.0), Err(ModelError::NonFinite("pressure_limits.min")));
        assert!(PressureLimits::try_new(0.0, f64::INFINITY).is_ok());
        assert!(AntagonisticPair::try_new(-1.0, 300.0, PressureLimits::default()).is_err());
    }

    #[test]
    fn allocation_clamps_and_flags() {
        let pair = AntagonisticPair::try_new(310.3, 449.6, PressureLimits::default()).unwrap();
        let p = pair.allocate(400.0);
        assert_eq!(p.agonist, PRESSURE_MAX_KPA);
        assert_eq!(p.antagonist, PRESSURE_MIN_KPA);
        assert!(p.agonist_saturated && p.antagonist_saturated);
        let q = pair.allocate(f64::NAN);
        assert_eq!((q.agonist, q.antagonist), (310.3, 449.6));
        let (lo, hi) = pair.dp_range();
        assert!((lo - (-103.5)).abs() < 1e-9 && (hi - 242.8).abs() < 1e-9);
        assert!(!pair.allocate(hi).agonist_saturated);
    }

    #[test]
    fn torque_holding_allocation_keeps_the_commanded_torque() {
        let pair = AntagonisticPair::try_new(310.5, 310.3, PressureLimits::default()).unwrap();
        let (ga, gb) = (1.3, 1.1);
        // The torque measure g_a·(P_a − P0a) − g_b·(P_b − P0b) the command asks for.
        let torque = |p: &PairPressures<f64>| ga * (p.agonist - 310.5) - gb * (p.antagonist - 310.3);
        // Inside the unclamped range: exactly the nominal allocation.
        for dp in [-103.0, -20.0, 0.0, 55.5, 103.4] {
            assert_eq!(pair.allocate_holding_torque(dp, ga, gb), pair.allocate(dp));
        }
        // The antagonist clamps at 206.8; the agonist takes up its share: same torque.
        for dp in [120.0, 150.0, 200.0] {
            let p = pair.allocate_holding_torque(dp, ga, gb);
            assert_eq!(p.antagonist, PRESSURE_MIN_KPA);
            assert!(p.antagonist_saturated && !p.agonist_saturated, "{dp}: {p:?}");
            assert!((torque(&p) - (ga + gb) * dp).abs() < 1e-9, "{dp}: {p:?}");
            assert!(torque(&p) > torque(&pair.allocate(dp)), "more torque than the clamped allocation");
        }
        // The agonist clamps low; the antagonist rises instead.
        let p = pair.allocate_holding_torque(-150.0, ga, gb);
        assert_eq!(p.agonist, PRESSURE_MIN_KPA);
        assert!((torque(&p) + (ga + gb) * 150.0).abs() < 1e-9, "{p:?}");
        // Beyond what the pair has: both at their limits, the most torque available.
        let p = pair.allocate_holding_torque(400.0, ga, gb);
        assert_eq!((p.agonist, p.antagonist), (PRESSURE_MAX_KPA, PRESSURE_MIN_KPA));
        assert!(p.agonist_saturated && p.antagonist_saturated);
        // Unusable gains or a NaN command: the nominal allocation.
        for (a, b) in [(0.0, 1.0), (1.0, -1.0), (f64::NAN, 1.0), (1.0, f64::INFINITY)] {
            assert_eq!(pair.allocate_holding_torque(150.0, a, b), pair.allocate(150.0));
        }
        let q = pair.allocate_holding_torque(f64::NAN, ga, gb);
        assert_eq!((q.agonist, q.antagonist), (310.5, 310.3));
    }

    #[test]
    fn table3_sets_within_50_percent_of_nominal() {
        let n = MuscleCoefficients::<f64>::nominal().as_array();
        for set in [MuscleCoefficients::<f64>::table3_elbow(), MuscleCoefficients::table3_shoulder()] {
            for (a, b) in set.as_array().iter().zip(n) {
                let r = a / b;
                assert!((0.5..=1.5).contains(&r), "{a} vs {b}");
            }
        }
    }
}
