//! Plant evaluations: the muscle force, the derivatives (joint accelerations) of the
//! hanging mass, the one-joint limb and the two-joint arm, one RK4 step of each plant and
//! of the rigid two-link arm alone, and the joint reference by inverse kinematics.
//!
//! `cargo bench --bench plants`. Inputs are seeded states around the dissertation's
//! trajectories and seeded pressures (benches/common).
#![allow(missing_docs)]

#[path = "common/mod.rs"]
mod common;

use std::hint::black_box;

use common::RING;
use criterion::{criterion_group, criterion_main, Criterion};
use pm_model::arm2::RigidArm2;
use pm_model::nalgebra::{Vector1, Vector2};
use pm_model::rk4::rk4_step;
use pm_model::{
    Arm2, EndEffectorPath, HangingMass, Inflation, MuscleCoefficients, Planar2Link, Plant, Real, SinusoidalPath,
};

/// `k` cycling over the ring.
fn next(k: &mut usize) -> usize {
    *k = (*k + 1) & (RING - 1);
    *k
}

fn muscle(c: &mut Criterion) {
    let m = MuscleCoefficients::<f64>::nominal();
    let x = common::limb_inputs::<f64>().x;
    let p = common::arm_pressures::<f64>();
    let mut k = 0;
    c.bench_function("muscle/force/f64", |b| {
        b.iter(|| {
            let i = next(&mut k);
            black_box(m.force(black_box(p[i].0[0]), x[i].position[0] * 0.05, x[i].velocity[0] * 0.05, p[i].1[0]))
        })
    });
}

fn derivatives<T: Real>(c: &mut Criterion, s: &str) {
    let arm = Arm2::<T>::table3();
    let ax = common::arm_inputs::<T>().x;
    let ap = common::arm_pressures::<T>();
    let n2 = Vector2::zeros();
    let mut k = 0;
    c.bench_function(&format!("derivative/arm2/{s}"), |b| {
        b.iter(|| {
            let i = next(&mut k);
            black_box(arm.acceleration(black_box(&ax[i]), &ap[i].0, &ap[i].1, &n2))
        })
    });
    let limb = common::limb::<T>();
    let lx = common::limb_inputs::<T>().x;
    let n1 = Vector1::zeros();
    let lp: Vec<[T; 2]> = ap.iter().map(|p| [p.0[0] + T::lit(34.4), p.0[3] + T::lit(34.4)]).collect();
    let st2 = [Inflation::Inflating, Inflation::Deflating];
    c.bench_function(&format!("derivative/one-joint/{s}"), |b| {
        b.iter(|| {
            let i = next(&mut k);
            black_box(limb.acceleration(black_box(&lx[i]), &lp[i], &st2, &n1))
        })
    });
    let mass = HangingMass::<T>::chapter5(T::lit(91.6)).unwrap();
    let mx = common::mass_inputs::<T>().x;
    c.bench_function(&format!("derivative/hanging-mass/{s}"), |b| {
        b.iter(|| {
            let i = next(&mut k);
            black_box(mass.acceleration(black_box(&mx[i]), &[ap[i].0[0]], &[ap[i].1[0]], &n1))
        })
    });
}

fn rk4<T: Real>(c: &mut Criterion, s: &str) {
    let h = T::lit(common::DT);
    let arm = Arm2::<T>::table3();
    let ax = common::arm_inputs::<T>().x;
    let ap = common::arm_pressures::<T>();
    let n2 = Vector2::zeros();
    let mut k = 0;
    c.bench_function(&format!("rk4/arm2/{s}"), |b| {
        b.iter(|| {
            let i = next(&mut k);
            let (p, st) = &ap[i];
            black_box(rk4_step(black_box(&ax[i]), h, |x| arm.acceleration(x, p, st, &n2)))
        })
    });
    // The rigid two-link arm alone (3.1)–(3.5) under a held joint torque.
    let rigid = RigidArm2::<T>::default();
    let tau: Vec<Vector2<T>> = ax.iter().map(|x| rigid.gravity_torque(&x.position)).collect();
    c.bench_function(&format!("rk4/rigid-arm2/{s}"), |b| {
        b.iter(|| {
            let i = next(&mut k);
            let t = &tau[i];
            black_box(rk4_step(black_box(&ax[i]), h, |x| rigid.forward_dynamics(&x.position, &x.velocity, t)))
        })
    });
    let limb = common::limb::<T>();
    let lx = common::limb_inputs::<T>().x;
    let n1 = Vector1::zeros();
    let lp: Vec<[T; 2]> = ap.iter().map(|p| [p.0[0] + T::lit(34.4), p.0[3] + T::lit(34.4)]).collect();
    let st2 = [Inflation::Inflating, Inflation::Deflating];
    c.bench_function(&format!("rk4/one-joint/{s}"), |b| {
        b.iter(|| {
            let i = next(&mut k);
            let p = &lp[i];
            black_box(rk4_step(black_box(&lx[i]), h, |x| limb.acceleration(x, p, &st2, &n1)))
        })
    });
    let mass = HangingMass::<T>::chapter5(T::lit(91.6)).unwrap();
    let mx = common::mass_inputs::<T>().x;
    c.bench_function(&format!("rk4/hanging-mass/{s}"), |b| {
        b.iter(|| {
            let i = next(&mut k);
            let (p, st) = ([ap[i].0[0]], [ap[i].1[0]]);
            black_box(rk4_step(black_box(&mx[i]), h, |x| mass.acceleration(x, &p, &st, &n1)))
        })
    });
}

fn kinematics(c: &mut Criterion) {
    let kin = Planar2Link::<f64>::default();
    let path = SinusoidalPath::<f64>::circle_7_38();
    let samples: Vec<_> = (0..RING).map(|k| path.sample(5.0 * k as f64 / RING as f64)).collect();
    let mut k = 0;
    c.bench_function("kinematics/joint-reference/f64", |b| {
        b.iter(|| {
            let i = next(&mut k);
            black_box(kin.joint_reference(black_box(&samples[i])))
        })
    });
    c.bench_function("kinematics/path-sample+joint-reference/f64", |b| {
        b.iter(|| {
            let i = next(&mut k);
            black_box(kin.joint_reference(&path.sample(black_box(5.0 * i as f64 / RING as f64))))
        })
    });
}

fn all(c: &mut Criterion) {
    muscle(c);
    derivatives::<f64>(c, "f64");
    derivatives::<f32>(c, "f32");
    rk4::<f64>(c, "f64");
    rk4::<f32>(c, "f32");
    kinematics(c);
}

criterion_group! {
    name = benches;
    config = common::config(50, 2);
    targets = all
}
criterion_main!(benches);
