//! Classical fourth-order Runge–Kutta over fixed-size joint states.
//!
//! The dissertation integrates with one RK4 step of 0.01 s per control period; the input
//! (pressures, inflation statuses, perturbation) is held over the step (zero-order hold).

use nalgebra::SVector;

use crate::state::JointState;
use crate::Real;

/// One RK4 step of length `h` for `θ̈ = accel(θ, θ̇)`, allocation-free.
#[inline]
pub fn rk4_step<T: Real, const N: usize>(
    x: &JointState<T, N>,
    h: T,
    mut accel: impl FnMut(&JointState<T, N>) -> SVector<T, N>,
) -> JointState<T, N> {
    let two = T::lit(2.0);
    // h·½ is h/2 exactly, without a division.
    let half = h * T::lit(0.5);
    let mut deriv = |s: &JointState<T, N>| JointState { position: s.velocity, velocity: accel(s) };
    let k1 = deriv(x);
    let k2 = deriv(&x.add_scaled(&k1, half));
    let k3 = deriv(&x.add_scaled(&k2, half));
    let k4 = deriv(&x.add_scaled(&k3, h));
    let sixth = h / T::lit(6.0);
    JointState {
        position: x.position + (k1.position + (k2.position + k3.position) * two + k4.position) * sixth,
        velocity: x.velocity + (k1.velocity + (k2.velocity + k3.velocity) * two + k4.velocity) * sixth,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector1;

    #[test]
    fn harmonic_oscillator_is_fourth_order() {
        // θ̈ = −θ from θ = 1: exact θ(1) = cos 1. Halving h cuts the error ~16×.
        let err = |n: usize| {
            let h = 1.0 / n as f64;
            let mut x = JointState::new(Vector1::new(1.0_f64), Vector1::new(0.0));
            for _ in 0..n {
                x = rk4_step(&x, h, |s| -s.position);
            }
            (x.position[0] - 1.0_f64.cos()).abs()
        };
        let ratio = err(10) / err(20);
        assert!((14.0..18.0).contains(&ratio), "ratio {ratio}");
    }
}
