//! Sweeps: what a parameter sweep adds to each run. Setting two keys of the chapter 8
//! circle the general way (`Scenario::set`, a TOML round trip per call) against the
//! precompiled tape of `ParamSweep::scenario`, beside one 5 s run for scale; and 64 runs of
//! a coefficient sweep one thread, each run computing its own references (`live`, the
//! baseline) against the sweep's references recorded once and replayed (`replayed`,
//! `pm_sim::replay`), and, where the SIMD lanes cover the scenario (the chapter 7 SMC),
//! several runs stepped at once (`lanes-f64`; `scalar-f32` against `lanes-f32` in single
//! precision; `pm_sim::lanes`). The same metrics to the bit, asserted before timing.
//!
//! `cargo bench --bench sweeps`.
#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use std::sync::atomic::AtomicBool;

use pm_sim::param_sweep::ParamSweep;
use pm_sim::sweep::{CoefficientSweep, Precision, SweepRun};
use pm_sim::{run_scenario, ControllerKind, Scenario, ScenarioName};
use toml::Value;

fn overrides(c: &mut Criterion) {
    let base = Scenario::builtin(ScenarioName::Ch8Circle);
    c.bench_function("sweep/set-2-keys/scenario-set", |b| {
        b.iter(|| {
            let mut sc = black_box(base);
            sc.set("k", Value::Float(black_box(42.0))).unwrap();
            sc.set("noise_dbw", Value::Float(black_box(12.0))).unwrap();
            black_box(sc)
        })
    });
    let ps = ParamSweep::try_new(&base, &["k", "noise_dbw"], None).unwrap();
    c.bench_function("sweep/set-2-keys/compiled", |b| {
        b.iter(|| black_box(ps.scenario(black_box(&[42.0, 12.0]), 0).unwrap()))
    });
    let moved = ParamSweep::try_new(&base, &["amplitude", "noise_dbw"], None).unwrap();
    c.bench_function("sweep/set-2-keys/compiled-with-path-check", |b| {
        b.iter(|| black_box(moved.scenario(black_box(&[0.08, 12.0]), 0).unwrap()))
    });
    c.bench_function("sweep/run/ch8-circle-ismc-5s", |b| {
        b.iter(|| black_box(run_scenario::<f64>(black_box(&base)).unwrap()))
    });
}

fn replayed_references(c: &mut Criterion) {
    const RUNS: usize = 64;
    let cases = [
        (ScenarioName::Ch7Circle, ControllerKind::Smc, "ch7-circle-smc"),
        (ScenarioName::Ch8Circle, ControllerKind::Ismc, "ch8-circle-ismc"),
    ];
    for (name, controller, label) in cases {
        let base = Scenario::builtin(name).with_controller(controller).unwrap();
        let sw = CoefficientSweep::try_new(&base, 0.5, 0).unwrap();
        let scalar = sw.with_lanes(false);
        let cancel = AtomicBool::new(false);
        let live =
            || -> Vec<SweepRun> { (0..RUNS as u64).map(|i| sw.run_until::<f64>(&base, i, &cancel).unwrap()).collect() };
        let metrics = |out: &[SweepRun]| -> Vec<String> { out.iter().map(|r| format!("{:?}", r.metrics)).collect() };
        let mut out = live();
        let want = metrics(&out);
        let mut g = c.benchmark_group(format!("sweep/{RUNS}-runs-5s/{label}"));
        g.sample_size(20);
        g.bench_function("live", |b| b.iter(|| black_box(live())));
        let mut timed = |g: &mut criterion::BenchmarkGroup<_>, id: &str, sw: CoefficientSweep, want: &[String]| {
            sw.run_into(&base, 0, &mut out, &cancel).unwrap();
            assert_eq!(want, metrics(&out), "{label} {id}");
            g.bench_function(id, |b| b.iter(|| sw.run_into(black_box(&base), 0, &mut out, &cancel).unwrap()));
        };
        timed(&mut g, "replayed", scalar, &want);
        if pm_sim::lanes::runs::LaneLoop::<pm_sim::sweep::LanesF64>::for_scenario(&base).is_some() {
            timed(&mut g, "lanes-f64", sw, &want);
            let single = scalar.with_precision(Precision::F32);
            let mut want32 = live();
            single.run_into(&base, 0, &mut want32, &cancel).unwrap();
            let want32 = metrics(&want32);
            timed(&mut g, "scalar-f32", single, &want32);
            timed(&mut g, "lanes-f32", single.with_lanes(true), &want32);
        }
        g.finish();
    }
}

criterion_group!(benches, overrides, replayed_references);
criterion_main!(benches);
