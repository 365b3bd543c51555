//! Several runs of a coefficient sweep stepped at once in SIMD lanes (`wide`'s portable
//! vectors): the two-joint arm's control period ([`arm`]), the chapter 7 SMC ([`smc`]) and
//! the loop of several runs with their metrics ([`runs`]), which `crate::sweep` steps.
//!
//! The lanes do the same operations in the same order as the scalar code (`Arm2::advance`,
//! `SlidingMode2::step`, `closed_loop::run`), only several runs per instruction, so every
//! lane equals its scalar run bit for bit. They cover what a sweep of the chapter 7 SMC
//! needs and no more: the direct `sin_cos` path (`|θ| ≤ 3π/2`), constant bandwidth,
//! boundary layer and gain, the nominal allocation, the ideal rig. A lane that leaves that
//! ground (an angle outside the direct range, a controller fault) is run again by the
//! scalar code, whose result is then the lane's (docs/sweeps.md, "SIMD lanes").

pub mod arm;
pub mod runs;
pub mod smc;

use core::ops::{Add, Div, Mul, Neg, Sub};

use pm_model::Real;
use wide::{CmpGt, CmpLe, CmpLt};

/// A vector of `L` lanes of the scalar `S`; comparisons give lane masks of the same type
/// (every bit of a true lane set).
pub trait Lanes:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// The scalar of a lane.
    type S: Real;
    /// Lanes per vector.
    const L: usize;
    /// Every lane `x`.
    fn splat(x: Self::S) -> Self;
    /// Lane `i` is `f(i)`.
    fn from_fn(f: impl FnMut(usize) -> Self::S) -> Self;
    /// Lane `i`.
    fn lane(self, i: usize) -> Self::S;
    /// Lane by lane `|x|`.
    fn abs(self) -> Self;
    /// Lanes that are neither infinite nor NaN.
    fn finite(self) -> Self;
    /// Lanes with `|x|` inside the direct `sin_cos` range (`pm_model::trig`), NaN not.
    fn in_direct_range(self) -> Self;
    /// `self > o`.
    fn gt(self, o: Self) -> Self;
    /// `self < o`.
    fn lt(self, o: Self) -> Self;
    /// `self <= o`.
    fn le(self, o: Self) -> Self;
    /// Both masks.
    fn and(self, o: Self) -> Self;
    /// Either mask.
    fn or(self, o: Self) -> Self;
    /// `self` and not `o`.
    fn and_not(self, o: Self) -> Self;
    /// `mask ? t : f`, lane by lane.
    fn select(self, t: Self, f: Self) -> Self;
    /// Bit `i` set for a true lane `i` of a mask.
    fn mask_bits(self) -> u32;
    /// `pm_model::trig`'s direct path (`|x| ≤ 3π/2`), lane by lane.
    fn sin_cos_direct(self) -> (Self, Self);
    /// An all-false mask.
    #[inline(always)]
    fn none() -> Self {
        let z = Self::splat(Self::S::lit(0.0));
        z.lt(z)
    }
    /// An all-true mask.
    #[inline(always)]
    fn all() -> Self {
        let z = Self::splat(Self::S::lit(0.0));
        z.le(z)
    }
}

macro_rules! lanes {
    ($v:ty, $s:ty, $l:expr, $sin_cos:ident) => {
        impl Lanes for $v {
            type S = $s;
            const L: usize = $l;
            #[inline(always)]
            fn splat(x: $s) -> Self {
                <$v>::splat(x)
            }
            #[inline(always)]
            fn from_fn(f: impl FnMut(usize) -> $s) -> Self {
                <$v>::from(core::array::from_fn::<$s, $l, _>(f))
            }
            #[inline(always)]
            fn lane(self, i: usize) -> $s {
                self.to_array()[i]
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$v>::abs(self)
            }
            #[inline(always)]
            fn finite(self) -> Self {
                <$v>::abs(self).cmp_le(<$v>::splat(<$s>::MAX))
            }
            #[inline(always)]
            fn in_direct_range(self) -> Self {
                // The scalar test `x.abs() <= SIN_COS_DIRECT_RANGE as S`.
                <$v>::abs(self).cmp_le(<$v>::splat(pm_model::trig::SIN_COS_DIRECT_RANGE as $s))
            }
            #[inline(always)]
            fn gt(self, o: Self) -> Self {
                self.cmp_gt(o)
            }
            #[inline(always)]
            fn lt(self, o: Self) -> Self {
                self.cmp_lt(o)
            }
            #[inline(always)]
            fn le(self, o: Self) -> Self {
                self.cmp_le(o)
            }
            #[inline(always)]
            fn and(self, o: Self) -> Self {
                self & o
            }
            #[inline(always)]
            fn or(self, o: Self) -> Self {
                self | o
            }
            #[inline(always)]
            fn and_not(self, o: Self) -> Self {
                self & !o
            }
            #[inline(always)]
            fn select(self, t: Self, f: Self) -> Self {
                self.blend(t, f)
            }
            #[inline(always)]
            fn mask_bits(self) -> u32 {
                self.move_mask() as u32
            }
            #[inline(always)]
            fn sin_cos_direct(self) -> (Self, Self) {
                $sin_cos(self)
            }
        }
    };
}

/// `trig::sin_cos_direct_f32`: its constants, its order of operations.
#[inline(always)]
fn sin_cos_f32<V: Lanes<S = f32>>(x: V) -> (V, V) {
    use pm_model::trig::{DIRECT_COS_Q_F32 as Q, DIRECT_SIN_P_F32 as P, PI_LO_F32};
    let c = V::splat;
    let folded = x.abs().gt(c(core::f32::consts::FRAC_PI_2));
    // The sign of x on (π − |x|) + π_lo: a negation where x < 0 flips the same bit.
    let v = (c(core::f32::consts::PI) - x.abs()) + c(PI_LO_F32);
    let r = folded.select(x.lt(c(0.0)).select(-v, v), x);
    let z = r * r;
    let z2 = z * z;
    let p = (c(P[0]) + c(P[1]) * z) + z2 * (c(P[2]) + c(P[3]) * z);
    let q = (c(Q[0]) + c(Q[1]) * z) + z2 * (c(Q[2]) + c(Q[3]) * z);
    let s = r + (r * z) * p;
    let hz = c(0.5) * z;
    let one_minus = c(1.0) - hz;
    let cos = one_minus + (((c(1.0) - one_minus) - hz) + z2 * q);
    (s, folded.select(-cos, cos))
}

/// `trig::sin_cos_direct_f64`: its constants, its order of operations.
#[inline(always)]
fn sin_cos_f64<V: Lanes<S = f64>>(x: V) -> (V, V) {
    use pm_model::trig::{DIRECT_COS_Q as Q, DIRECT_SIN_P as P, PI_LO};
    let c = V::splat;
    let folded = x.abs().gt(c(core::f64::consts::FRAC_PI_2));
    let v = (c(core::f64::consts::PI) - x.abs()) + c(PI_LO);
    let r = folded.select(x.lt(c(0.0)).select(-v, v), x);
    let z = r * r;
    let z2 = z * z;
    let z4 = z2 * z2;
    let p = (c(P[0]) + c(P[1]) * z)
        + z2 * (c(P[2]) + c(P[3]) * z)
        + z4 * ((c(P[4]) + c(P[5]) * z) + z2 * (c(P[6]) + c(P[7]) * z));
    let q = (c(Q[0]) + c(Q[1]) * z)
        + z2 * (c(Q[2]) + c(Q[3]) * z)
        + z4 * ((c(Q[4]) + c(Q[5]) * z) + z2 * (c(Q[6]) + c(Q[7]) * z));
    let s = r + (r * z) * p;
    let hz = c(0.5) * z;
    let one_minus = c(1.0) - hz;
    let cos = one_minus + (((c(1.0) - one_minus) - hz) + z2 * q);
    (s, folded.select(-cos, cos))
}

lanes!(wide::f64x2, f64, 2, sin_cos_f64);
lanes!(wide::f64x4, f64, 4, sin_cos_f64);
lanes!(wide::f32x4, f32, 4, sin_cos_f32);
lanes!(wide::f32x8, f32, 8, sin_cos_f32);
