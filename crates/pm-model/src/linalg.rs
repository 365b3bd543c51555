//! Closed-form 2×2 linear algebra: no pivoting loops, no data-dependent iteration.

use nalgebra::{Matrix2, Vector2};

use crate::Real;

/// Determinant of a 2×2 matrix.
#[inline]
pub fn det2<T: Real>(m: &Matrix2<T>) -> T {
    m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)]
}

/// The inverse by the adjugate formula, `None` if the determinant is zero or not finite,
/// or smaller than `tolerance` times the product of the column norms (ill-conditioned).
#[inline]
pub fn inverse2<T: Real>(m: &Matrix2<T>, tolerance: T) -> Option<Matrix2<T>> {
    let det = det2(m);
    let scale = m.column(0).norm() * m.column(1).norm();
    if !(det.is_finite() && scale.is_finite()) || det.abs() <= tolerance * scale || det == T::zero() {
        return None;
    }
    let inv = T::one() / det;
    Some(Matrix2::new(m[(1, 1)] * inv, -m[(0, 1)] * inv, -m[(1, 0)] * inv, m[(0, 0)] * inv))
}

/// Solves `m·x = b` by Cramer's rule given `1/det m` (computed by the caller, who may know
/// a better formula for it than `m00·m11 − m01·m10`).
#[inline(always)]
pub fn solve2_inv_det<T: Real>(m: &Matrix2<T>, inv_det: T, b: &Vector2<T>) -> Vector2<T> {
    Vector2::new((m[(1, 1)] * b[0] - m[(0, 1)] * b[1]) * inv_det, (m[(0, 0)] * b[1] - m[(1, 0)] * b[0]) * inv_det)
}

/// Solves `m·x = b` by Cramer's rule; no check (the caller knows `m` is well posed,
/// e.g. a positive-definite inertia matrix).
#[inline]
pub fn solve2<T: Real>(m: &Matrix2<T>, b: &Vector2<T>) -> Vector2<T> {
    solve2_inv_det(m, T::one() / det2(m), b)
}
