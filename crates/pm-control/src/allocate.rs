//! From a controller's command to muscle pressures: the single place where
//! antagonistic allocation and clamping happen (delegating to `pm-model`).

use nalgebra::SVector;
use pm_model::{AntagonisticPair, PressureLimits, Real};

/// Turns a command of `N` joints into `M` clamped muscle pressures.
pub trait Allocator<T: Real, const N: usize, const M: usize> {
    /// Pressures and which of them were clamped. Never non-finite, never outside the limits.
    fn allocate(&self, command: &SVector<T, N>) -> ([T; M], [bool; M]);
}

/// One muscle commanded directly in pressure (the hanging mass).
impl<T: Real> Allocator<T, 1, 1> for PressureLimits<T> {
    #[inline]
    fn allocate(&self, command: &SVector<T, 1>) -> ([T; 1], [bool; 1]) {
        ([self.clamp(command[0])], [self.clips(command[0])])
    }
}

/// A bicep/tricep pair commanded by `Δp` (6.3).
impl<T: Real> Allocator<T, 1, 2> for AntagonisticPair<T> {
    #[inline]
    fn allocate(&self, command: &SVector<T, 1>) -> ([T; 2], [bool; 2]) {
        let p = AntagonisticPair::allocate(self, command[0]);
        ([p.agonist, p.antagonist], [p.agonist_clipped, p.antagonist_clipped])
    }
}

/// Shoulder and elbow pairs commanded by `(ΔP_s, ΔP_e)` (7.2)–(7.3).
impl<T: Real> Allocator<T, 2, 4> for [AntagonisticPair<T>; 2] {
    #[inline]
    fn allocate(&self, command: &SVector<T, 2>) -> ([T; 4], [bool; 4]) {
        let s = self[0].allocate(command[0]);
        let e = self[1].allocate(command[1]);
        (
            [s.agonist, s.antagonist, e.agonist, e.antagonist],
            [s.agonist_clipped, s.antagonist_clipped, e.agonist_clipped, e.antagonist_clipped],
        )
    }
}
