//! The two-joint arm's control period and the whole SMC loop, several runs of a coefficient
//! sweep at once in SIMD lanes, beside the scalar code (issue #12, item 6; docs/realtime.md,
//! "SIMD lanes"). The lanes are in `common/lanes.rs`; before anything is timed, every lane
//! is checked equal to its scalar run bit for bit (the bench panics otherwise).
//!
//! `cargo bench --bench lanes`; throughput per run-period (`L` runs × 500 periods, 5 s at
//! 100 Hz). Groups: `advance/arm2-L-runs-5s/{f64x2,f64x4,f32x4,f32x8}` (the plant alone:
//! force laws, one RK4 step, end stops) and `loop/arm2-smc-L-runs-5s/...` (the chapter 7
//! SMC on the nominal model, replayed references, each run's own drawn muscles, no record).
#![allow(missing_docs)]

#[path = "common/mod.rs"]
mod common;
#[path = "common/lanes.rs"]
mod lanes_code;

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use lanes_code::{checked, Lanes, PERIODS};

fn lanes<V: Lanes>(c: &mut Criterion, name: &str) {
    let (runs, loops) = checked::<V>(name);
    let mut g = c.benchmark_group(format!("advance/arm2-{}-runs-5s/{name}", V::L));
    g.throughput(Throughput::Elements((V::L * PERIODS) as u64));
    g.bench_function("scalar", |b| b.iter(|| black_box(runs.scalar())));
    g.bench_function("lanes", |b| b.iter(|| black_box(runs.lanes())));
    g.finish();
    let mut g = c.benchmark_group(format!("loop/arm2-smc-{}-runs-5s/{name}", V::L));
    g.throughput(Throughput::Elements((V::L * PERIODS) as u64));
    g.bench_function("scalar", |b| b.iter(|| black_box(loops.scalar())));
    g.bench_function("lanes", |b| b.iter(|| black_box(loops.lanes())));
    g.finish();
}

fn all(c: &mut Criterion) {
    lanes::<wide::f64x2>(c, "f64x2");
    lanes::<wide::f64x4>(c, "f64x4");
    lanes::<wide::f32x4>(c, "f32x4");
    lanes::<wide::f32x8>(c, "f32x8");
}

criterion_group! {
    name = benches;
    config = common::config(30, 3);
    targets = all
}
criterion_main!(benches);
