//! The scalar type: every model and controller is generic over `f32` and `f64`.

use nalgebra::RealField;

/// A real scalar usable by the models and controllers (`f32` or `f64`).
///
/// This is nalgebra's [`RealField`] (which, with nalgebra's `libm` feature, works
/// without `std`) plus `Copy`, so hot code can pass values instead of references.
pub trait Real: RealField + Copy {
    /// Converts an `f64` literal or parameter into this scalar (rounding for `f32`).
    #[inline(always)]
    fn lit(x: f64) -> Self {
        nalgebra::convert(x)
    }

    /// This value as `f64` (exact for both `f32` and `f64`).
    #[inline(always)]
    fn to_f64(self) -> f64 {
        nalgebra::try_convert(self).unwrap_or(f64::NAN)
    }

    /// `true` if the value is NaN.
    #[inline(always)]
    #[allow(clippy::eq_op)]
    fn is_nan(self) -> bool {
        self != self
    }

    /// Positive infinity.
    #[inline(always)]
    fn infinity() -> Self {
        Self::one() / Self::zero()
    }

    /// `(sin x, cos x)`, short and low-latency for joint angles and path phases
    /// ([`crate::trig`]); correct, but slower, for any other argument.
    fn sin_cos_fast(self) -> (Self, Self);

    /// `atan2(self, x)`, short and low-latency for moderate magnitudes ([`crate::trig`]);
    /// correct, but slower, for any other argument.
    fn atan2_fast(self, x: Self) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn sin_cos_fast(self) -> (Self, Self) {
        crate::trig::sin_cos_f64(self)
    }

    #[inline(always)]
    fn atan2_fast(self, x: Self) -> Self {
        crate::trig::atan2_f64(self, x)
    }
}

impl Real for f32 {
    #[inline(always)]
    fn sin_cos_fast(self) -> (Self, Self) {
        crate::trig::sin_cos_f32(self)
    }

    #[inline(always)]
    fn atan2_fast(self, x: Self) -> Self {
        crate::trig::atan2_f32(self, x)
    }
}

/// Standard gravity used throughout (m/s²), spec section 0.
pub const G_STANDARD: f64 = 9.81;

/// Gravity used by the chapter 5 reproduction to match (5.14)–(5.16).
pub const G_CHAPTER5: f64 = 9.8;

/// `sat(y)` of (4.7): `y` inside `[-1, 1]`, its sign outside. NaN maps to 0.
#[inline]
pub fn sat<T: Real>(y: T) -> T {
    if y > T::one() {
        T::one()
    } else if y < -T::one() {
        -T::one()
    } else if y.is_finite() {
        y
    } else {
        T::zero()
    }
}

/// `sgn(y)` with `sgn(0) = 0`; NaN maps to 0.
#[inline]
pub fn sgn<T: Real>(y: T) -> T {
    if y > T::zero() {
        T::one()
    } else if y < T::zero() {
        -T::one()
    } else {
        T::zero()
    }
}

/// Clamps `x` into `[lo, hi]`; NaN maps to `lo` so a result is always inside.
#[inline]
pub fn clamp<T: Real>(x: T, lo: T, hi: T) -> T {
    if x > hi {
        hi
    } else if x >= lo {
        x
    } else {
        lo
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sat_and_clamp_handle_nan() {
        assert_eq!(sat(f64::NAN), 0.0);
        assert_eq!(sat(3.0_f64), 1.0);
        assert_eq!(sat(-0.25_f32), -0.25);
        assert_eq!(clamp(f64::NAN, 1.0, 2.0), 1.0);
        assert_eq!(clamp(5.0_f64, 1.0, 2.0), 2.0);
        assert_eq!(sgn(0.0_f64), 0.0);
        assert_eq!(f32::lit(0.5).to_f64(), 0.5);
    }
}
