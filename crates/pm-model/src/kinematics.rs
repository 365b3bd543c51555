//! Planar two-link kinematics (3.6), (7.13): forward, inverse (elbow branch
//! `θ2 ∈ [0, π]`), Jacobian and its derivative, and joint references with analytic
//! derivatives `θ̇* = J⁻¹·ṗ`, `θ̈* = J⁻¹(p̈ − J̇·θ̇*)` from an end-effector path.

use nalgebra::{Matrix2, Vector2};

use crate::error::check;
use crate::path::{EndEffectorPath, PathSample};
use crate::state::JointReference;
use crate::{ModelError, Real};

/// Link lengths of a planar two-link arm.
#[derive(Copy, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Planar2Link<T> {
    l1: T,
    l2: T,
}

impl<T: Real> Default for Planar2Link<T> {
    /// Table 2: `l1 = l2 = 0.46` m.
    fn default() -> Self {
        Self { l1: T::lit(0.46), l2: T::lit(0.46) }
    }
}

/// What the inverse kinematics computes on the way to the angles.
#[derive(Copy, Clone)]
struct InverseSolution<T> {
    theta: Vector2<T>,
    /// `|p|²`.
    r2: T,
    c2: T,
    s2: T,
    /// `r²·sin θ1`, `r²·cos θ1`.
    r2_s1: T,
    r2_c1: T,
}

/// Relative determinant below which the Jacobian counts as singular (arm stretched
/// or folded: `|sin θ2| < 1e-6`).
const SINGULAR: f64 = 1e-6;

impl<T: Real> Planar2Link<T> {
    /// Checked link lengths (positive, finite).
    pub fn try_new(l1: T, l2: T) -> Result<Self, ModelError> {
        Ok(Self { l1: check::positive(l1, "l1")?, l2: check::positive(l2, "l2")? })
    }

    /// Link lengths `(l1, l2)`.
    pub fn lengths(&self) -> (T, T) {
        (self.l1, self.l2)
    }

    /// End-effector position `(x, y)`.
    #[inline]
    pub fn forward(&self, theta: &Vector2<T>) -> Vector2<T> {
        let (sa, ca) = theta[0].sin_cos_fast();
        let (sb, cb) = (theta[0] + theta[1]).sin_cos_fast();
        Vector2::new(self.l1 * ca + self.l2 * cb, self.l1 * sa + self.l2 * sb)
    }

    /// Elbow position `(x, y)`.
    #[inline]
    pub fn elbow(&self, theta: &Vector2<T>) -> Vector2<T> {
        let (s, c) = theta[0].sin_cos_fast();
        Vector2::new(self.l1 * c, self.l1 * s)
    }

    /// Joint angles reaching `p` (7.13) on the branch `θ2 ∈ [0, π]`, `θ1 ∈ (−π, π]`.
    /// Points outside the annulus `|l1 − l2| ≤ |p| ≤ l1 + l2` are an error.
    #[inline]
    pub fn inverse(&self, p: &Vector2<T>) -> Result<Vector2<T>, ModelError> {
        Ok(self.solve(p)?.theta)
    }

    /// The inverse kinematics with the by-products that the Jacobian needs.
    #[inline]
    fn solve(&self, p: &Vector2<T>) -> Result<InverseSolution<T>, ModelError> {
        let (l1, l2) = (self.l1, self.l2);
        let r2 = p.norm_squared();
        // The reciprocal does not depend on p: off the dependency chain.
        let c2 = (r2 - l1 * l1 - l2 * l2) * (T::one() / (T::lit(2.0) * l1 * l2));
        if !c2.is_finite() {
            return Err(ModelError::NonFinite("end-effector point"));
        }
        if c2 > T::one() || c2 < -T::one() {
            return Err(ModelError::Unreachable("end-effector point"));
        }
        // sin θ2 ≥ 0 on this branch; (1 − c2)(1 + c2) keeps its relative accuracy near
        // c2 = ±1, where 1 − c2² would cancel.
        let s2 = ((T::one() - c2) * (T::one() + c2)).sqrt();
        // θ1 = atan2(p) − atan2(k), k = (l1 + l2·c2, l2·s2), as one atan2 of the angle
        // difference: (r²·sin θ1, r²·cos θ1) = (p × k, p · k), since |k| = |p| = r.
        let (k1, k2) = (l1 + l2 * c2, l2 * s2);
        let (r2_s1, r2_c1) = (p[1] * k1 - p[0] * k2, p[0] * k1 + p[1] * k2);
        let theta = Vector2::new(r2_s1.atan2_fast(r2_c1), s2.atan2_fast(c2));
        Ok(InverseSolution { theta, r2, c2, s2, r2_s1, r2_c1 })
    }

    /// Jacobian `∂p/∂θ`.
    #[inline]
    pub fn jacobian(&self, theta: &Vector2<T>) -> Matrix2<T> {
        let (s1, c1) = theta[0].sin_cos_fast();
        let (s12, c12) = (theta[0] + theta[1]).sin_cos_fast();
        Matrix2::new(-self.l1 * s1 - self.l2 * s12, -self.l2 * s12, self.l1 * c1 + self.l2 * c12, self.l2 * c12)
    }

    /// Time derivative of the Jacobian along `θ̇`.
    #[inline]
    pub fn jacobian_dot(&self, theta: &Vector2<T>, dtheta: &Vector2<T>) -> Matrix2<T> {
        self.jacobian_dot_at(theta[0].sin_cos_fast(), (theta[0] + theta[1]).sin_cos_fast(), dtheta)
    }

    /// `J̇` from `(sin θ1, cos θ1)` and `(sin(θ1 + θ2), cos(θ1 + θ2))`.
    #[inline(always)]
    fn jacobian_dot_at(&self, (s1, c1): (T, T), (s12, c12): (T, T), dtheta: &Vector2<T>) -> Matrix2<T> {
        let (w1, w12) = (dtheta[0], dtheta[0] + dtheta[1]);
        Matrix2::new(
            -self.l1 * c1 * w1 - self.l2 * c12 * w12,
            -self.l2 * c12 * w12,
            -self.l1 * s1 * w1 - self.l2 * s12 * w12,
            -self.l2 * s12 * w12,
        )
    }

    /// Joint reference `(θ*, θ̇*, θ̈*)` for one path sample. Errors for an unreachable
    /// point or a singular Jacobian (arm fully stretched or folded).
    ///
    /// `J`, `J⁻¹` and `J̇` come from the inverse solution without further trigonometry:
    /// `(l1·c1 + l2·c12, l1·s1 + l2·s12) = p`, `det J = l1·l2·sin θ2`.
    #[inline]
    pub fn joint_reference(&self, s: &PathSample<T>) -> Result<JointReference<T, 2>, ModelError> {
        let (l1, l2) = (self.l1, self.l2);
        let p = s.position;
        let ik = self.solve(&p)?;
        // The test of linalg::inverse2, |det J| ≤ tol·|J₀|·|J₁| with |J₀| = r, |J₁| = l2,
        // squared: l1²·s2² ≤ tol²·r².
        let tol = T::lit(SINGULAR);
        if !(l1 * l1 * ik.s2 * ik.s2 > tol * tol * ik.r2) {
            return Err(ModelError::Singular("jacobian"));
        }
        let inv_r2 = T::one() / ik.r2;
        let (s1, c1) = (ik.r2_s1 * inv_r2, ik.r2_c1 * inv_r2);
        let (s12, c12) = (s1 * ik.c2 + c1 * ik.s2, c1 * ik.c2 - s1 * ik.s2);
        let inv_det = T::one() / (l1 * l2 * ik.s2);
        let jinv = Matrix2::new(l2 * c12, l2 * s12, -p[0], -p[1]) * inv_det;
        let dtheta = jinv * s.velocity;
        let jd = self.jacobian_dot_at((s1, c1), (s12, c12), &dtheta);
        let ddtheta = jinv * (s.acceleration - jd * dtheta);
        let r = JointReference { position: ik.theta, velocity: dtheta, acceleration: ddtheta };
        if r.is_finite() {
            Ok(r)
        } else {
            Err(ModelError::NonFinite("path sample"))
        }
    }

    /// Checks that `path` is reachable (and the Jacobian regular) at `samples + 1`
    /// evenly spaced times over `[0, horizon]`. Offline check for construction time.
    pub fn check_path<P: EndEffectorPath<T>>(&self, path: &P, horizon: T, samples: u32) -> Result<(), ModelError> {
        let n = samples.max(1);
        for k in 0..=n {
            let t = horizon * T::lit(f64::from(k)) / T::lit(f64::from(n));
            self.joint_reference(&path.sample(t)).map_err(|e| match e {
                ModelError::Unreachable(_) => ModelError::Unreachable("path"),
                ModelError::Singular(_) => ModelError::Singular("path: jacobian"),
                other => other,
            })?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::SinusoidalPath;

    #[test]
    fn inverse_inverts_forward() {
        let k = Planar2Link::<f64>::default();
        for &(a, b) in &[(-0.7, 1.5), (0.2, 0.3), (1.2, 2.8), (-1.5, 0.05)] {
            let q = Vector2::new(a, b);
            let back = k.inverse(&k.forward(&q)).unwrap();
            assert!((back - q).norm() < 1e-9, "{q} -> {back}");
        }
        assert_eq!(k.inverse(&Vector2::new(1.0, 0.0)), Err(ModelError::Unreachable("end-effector point")));
        assert!(k.inverse(&Vector2::new(f64::NAN, 0.0)).is_err());
    }

    #[test]
    fn jacobian_and_derivative_match_finite_differences() {
        let k = Planar2Link::<f64>::default();
        let q = Vector2::new(0.3, 1.1);
        let qd = Vector2::new(-0.4, 0.9);
        let e = 1e-6;
        let j = k.jacobian(&q);
        for c in 0..2 {
            let mut d = Vector2::zeros();
            d[c] = e;
            let col = (k.forward(&(q + d)) - k.forward(&(q - d))) / (2.0 * e);
            assert!((col - j.column(c)).norm() < 1e-8);
        }
        let jd = (k.jacobian(&(q + qd * e)) - k.jacobian(&(q - qd * e))) / (2.0 * e);
        assert!((jd - k.jacobian_dot(&q, &qd)).norm() < 1e-7);
    }

    #[test]
    fn reference_derivatives_match_finite_differences() {
        let k = Planar2Link::<f64>::default();
        for path in [SinusoidalPath::circle_7_38(), SinusoidalPath::spline_7_37(), SinusoidalPath::sloping_line_8_25()]
        {
            let t = 1.3;
            let h = 1e-5;
            let r = k.joint_reference(&path.sample(t)).unwrap();
            let rp = k.joint_reference(&path.sample(t + h)).unwrap();
            let rm = k.joint_reference(&path.sample(t - h)).unwrap();
            assert!(((rp.position - rm.position) / (2.0 * h) - r.velocity).norm() < 1e-6);
            assert!(((rp.velocity - rm.velocity) / (2.0 * h) - r.acceleration).norm() < 1e-5);
            assert!(r.position[1] >= 0.0 && r.position[1] <= core::f64::consts::PI);
        }
    }

    #[test]
    fn built_in_paths_are_reachable_over_5_s() {
        let k = Planar2Link::<f64>::default();
        for p in SinusoidalPath::<f64>::dissertation_paths() {
            k.check_path(&p.1, 5.0, 500).unwrap_or_else(|e| panic!("{}: {e}", p.0));
        }
        // The spline leaves the workspace after about 5.6 s [LQ04].
        assert!(k.check_path(&SinusoidalPath::spline_7_37(), 6.0, 600).is_err());
        assert!(k.check_path(&SinusoidalPath::spline_7_37(), 5.5, 550).is_ok());
    }
}
