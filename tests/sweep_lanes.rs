//! The sweep's SIMD lanes (`pm_sim::lanes`) give every run the metrics of the scalar sweep,
//! bit for bit: in `f64` and `f32`, on one thread and on the pool, with noise seeds and the
//! base plant, across diverging runs and runs the lanes hand back to the scalar code.

mod common;

use std::sync::atomic::AtomicBool;

use pm_sim::lanes::runs::LaneLoop;
use pm_sim::replay::ReferenceTable;
use pm_sim::sweep::{CoefficientSweep, LanesF32, LanesF64, Precision, SweepRun};
use pm_sim::{ControllerKind, MetricValue, Metrics, Scenario, ScenarioName};

/// Every metric's bits, in the order of `Metrics::KEYS`.
fn bits(m: &Metrics<2>) -> Vec<u64> {
    Metrics::<2>::KEYS
        .iter()
        .flat_map(|k| match m.get(k.name).unwrap() {
            MetricValue::PerJoint(v) => v.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            MetricValue::Scalar(x) => vec![x.to_bits()],
            MetricValue::Count(c) => vec![c as u64],
            MetricValue::Flag(f) => vec![u64::from(f)],
        })
        .collect()
}

fn runs(sw: &CoefficientSweep, sc: &Scenario, n: usize, parallel: bool) -> Vec<SweepRun> {
    let cancel = AtomicBool::new(false);
    let mut out = vec![sw.run::<f64>(sc, 0).unwrap(); n];
    if parallel {
        sw.par_run_into(sc, 0, &mut out, &cancel).unwrap();
    } else {
        sw.run_into(sc, 0, &mut out, &cancel).unwrap();
    }
    out
}

/// Asserts that the lanes' runs equal the scalar ones in everything; returns how many diverged.
fn assert_lanes_are_scalar(sw: CoefficientSweep, sc: &Scenario, n: usize) -> usize {
    let scalar = runs(&sw.with_lanes(false), sc, n, false);
    for parallel in [false, true] {
        let lanes = runs(&sw, sc, n, parallel);
        for (i, (a, b)) in scalar.iter().zip(&lanes).enumerate() {
            assert_eq!(
                bits(&a.metrics),
                bits(&b.metrics),
                "{} {:?} run {i} (parallel {parallel})",
                sc.name,
                sw.precision
            );
            assert_eq!((a.coefficients, a.draw, a.noise_seed), (b.coefficients, b.draw, b.noise_seed));
        }
    }
    scalar.iter().filter(|r| r.metrics.diverged).count()
}

fn smc(name: ScenarioName) -> Scenario {
    common::scenario(name, ControllerKind::Smc)
}

#[test]
fn the_chapter_7_smc_sweep_has_lanes_and_the_fuzzy_one_not() {
    assert!(LaneLoop::<LanesF64>::for_scenario(&smc(ScenarioName::Ch7Circle)).is_some());
    assert!(LaneLoop::<LanesF32>::for_scenario(&smc(ScenarioName::Ch7Circle)).is_some());
    let fsmc = Scenario::builtin(ScenarioName::Ch7Circle);
    assert!(LaneLoop::<LanesF64>::for_scenario(&fsmc).is_none(), "a fuzzy bandwidth has no lanes");
    let ismc = Scenario::builtin(ScenarioName::Ch8Circle);
    assert!(LaneLoop::<LanesF64>::for_scenario(&ismc).is_none());
    // Runs longer than the reference table go one at a time (with the loop's interrupt checks).
    let mut long = smc(ScenarioName::Ch7Circle);
    long.sim.duration = ReferenceTable::MAX_PERIODS as f64 * long.sim.dt;
    assert!(LaneLoop::<LanesF64>::for_scenario(&long).is_some());
    long.sim.duration += 2.0 * long.sim.dt;
    assert!(LaneLoop::<LanesF64>::for_scenario(&long).is_none());
    let lanes = LaneLoop::<LanesF32>::for_scenario(&smc(ScenarioName::Ch7Circle)).unwrap();
    assert!(lanes.metrics(&[]).is_empty());
    // More runs than lanes: one entry a run, those past the first L left to the caller.
    let sc = smc(ScenarioName::Ch7Circle);
    let sw = CoefficientSweep::try_new(&sc, 0.5, 0).unwrap();
    let drawn: Vec<Option<Scenario>> = (0..6).map(|i| sw.scenario(&sc, i).ok()).collect();
    let got = lanes.metrics(&drawn);
    assert_eq!(got.len(), 6);
    assert!(got[..4].iter().all(Option::is_some) && got[4..].iter().all(Option::is_none));
}

#[test]
fn lanes_in_f64_give_the_scalar_metrics_bit_for_bit() {
    let sc = smc(ScenarioName::Ch7Circle);
    // An odd count: the last vector is partly empty.
    assert_lanes_are_scalar(CoefficientSweep::try_new(&sc, 0.5, 0).unwrap(), &sc, 37);
}

#[test]
fn lanes_in_f32_give_the_scalar_f32_metrics_bit_for_bit() {
    let sc = smc(ScenarioName::Ch7Circle);
    let sw = CoefficientSweep::try_new(&sc, 0.5, 0).unwrap().with_precision(Precision::F32);
    assert_lanes_are_scalar(sw, &sc, 37);
}

#[test]
fn lanes_follow_noise_seeds_and_the_base_plant() {
    let mut sc = smc(ScenarioName::Ch7Spline);
    sc.sim.noise_dbw = -20.0;
    for precision in [Precision::F64, Precision::F32] {
        let sw = CoefficientSweep::try_new(&sc, 0.3, 5)
            .unwrap()
            .with_noise_seeds(3)
            .unwrap()
            .with_base(true)
            .with_precision(precision);
        assert_lanes_are_scalar(sw, &sc, 21);
    }
}

#[test]
fn diverging_and_handed_back_runs_are_the_scalar_ones() {
    // ±95 % muscles, no pressure limit and a huge switching gain (1e200 kPa in f64, 1e30 in
    // f32): such pressures drive some runs to non-finite states and others out of the
    // direct sin_cos range (which the lanes hand back to the scalar code).
    for (precision, k) in [(Precision::F64, 1e200), (Precision::F32, 1e30)] {
        let mut sc = smc(ScenarioName::Ch7Circle);
        if let pm_sim::scenario::ControllerSpec::Smc(p) = &mut sc.controller {
            p.gain = pm_control::GainLaw::Constant { k: [k; 2] };
            p.boundary_layer = [0.01; 2];
        }
        if let pm_sim::scenario::PlantSpec::Arm2 { pressure_limits, .. } = &mut sc.plant {
            *pressure_limits = [0.0, f64::INFINITY];
        }
        let sw = CoefficientSweep::try_new(&sc, 0.95, 2).unwrap().with_precision(precision);
        let diverged = assert_lanes_are_scalar(sw, &sc, 48);
        assert!(diverged > 0, "{precision:?}: the sweep should have diverging runs");
    }
}

#[test]
fn runs_on_the_end_stops_are_the_scalar_ones() {
    // ±95 % muscles: some arms are driven onto their joint stops.
    let sc = smc(ScenarioName::Ch7Circle);
    for precision in [Precision::F64, Precision::F32] {
        let sw = CoefficientSweep::try_new(&sc, 0.95, 2).unwrap().with_precision(precision);
        assert_lanes_are_scalar(sw, &sc, 32);
        let out = runs(&sw, &sc, 32, false);
        let on_stop: f64 = out.iter().map(|r| r.metrics.time_at_joint_stop.iter().sum::<f64>()).sum();
        assert!(on_stop > 1.0, "{precision:?}: {on_stop} s on the stops");
    }
}
