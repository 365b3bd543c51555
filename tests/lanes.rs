//! The SIMD-lane measurement of `benches/lanes.rs` stays a measurement of the same work:
//! every lane of the arm's period and of the SMC loop equals its scalar run
//! (`Arm2::advance`, `closed_loop::run`) bit for bit, in each lane width and precision. A
//! change to the scalar arithmetic that the lanes do not follow fails here, not silently in
//! the benchmark's figures.

#[path = "../benches/common/mod.rs"]
mod common;
#[path = "../benches/common/lanes.rs"]
mod lanes;

#[test]
fn two_f64_lanes_equal_the_scalar_runs() {
    lanes::checked::<wide::f64x2>("f64x2");
}

#[test]
fn four_f64_lanes_equal_the_scalar_runs() {
    lanes::checked::<wide::f64x4>("f64x4");
}

#[test]
fn four_f32_lanes_equal_the_scalar_runs() {
    lanes::checked::<wide::f32x4>("f32x4");
}

#[test]
fn eight_f32_lanes_equal_the_scalar_runs() {
    lanes::checked::<wide::f32x8>("f32x8");
}
