//! The sweep's replayed reference (`pm_sim::replay`): every run's metrics equal the live
//! run's bit for bit, whatever the table holds.

mod common;

use std::sync::atomic::AtomicBool;

use pm_model::SinusoidalPath;
use pm_sim::replay::ReferenceTable;
use pm_sim::scenario::{ReferenceSpec, SensorSpec, VelocitySource};
use pm_sim::sweep::CoefficientSweep;
use pm_sim::{ControllerKind, Metrics, Scenario, ScenarioName};

/// Every metric as bits (NaN compares equal to itself).
fn bits(m: &Metrics<2>) -> String {
    format!("{m:?}")
}

/// Runs `0..runs` of a ±50 % sweep of `sc`, live and with `table`, and asserts equal metrics.
fn assert_replay_is_live(sc: &Scenario, table: Option<&ReferenceTable>, runs: u64) {
    let sw = CoefficientSweep::try_new(sc, 0.5, 3).unwrap();
    let cancel = AtomicBool::new(false);
    for i in 0..runs {
        let live = sw.run_until::<f64>(sc, i, &cancel);
        let replayed = sw.run_replayed(sc, i, table, &cancel);
        match (live, replayed) {
            (Ok(a), Ok(b)) => assert_eq!(bits(&a.metrics), bits(&b.metrics), "{} run {i}", sc.name),
            (a, b) => assert_eq!(a.map(|r| bits(&r.metrics)), b.map(|r| bits(&r.metrics)), "{} run {i}", sc.name),
        }
    }
}

fn with_path(mut sc: Scenario, f: impl FnOnce(&mut SinusoidalPath<f64>)) -> Scenario {
    match &mut sc.reference {
        ReferenceSpec::Path(p) => f(p),
        other => panic!("not a path: {other:?}"),
    }
    sc
}

#[test]
fn every_path_scenario_and_controller_replays_bit_for_bit() {
    let mut tried = 0;
    for (_, _, mut sc) in common::builtin_combinations() {
        if !matches!(sc.reference, ReferenceSpec::Path(_)) {
            continue;
        }
        sc.sim.duration = sc.sim.duration.min(2.0);
        let table = ReferenceTable::record(&sc).unwrap();
        assert!(table.is_for(&sc));
        assert_eq!(table.len(), sc.periods().next_multiple_of(2));
        assert_replay_is_live(&sc, Some(&table), 3);
        tried += 1;
    }
    assert!(tried >= 10, "only {tried} path scenarios");
}

#[test]
fn a_rig_and_an_odd_number_of_periods_replay_bit_for_bit() {
    let mut sc = common::scenario(ScenarioName::Ch7Circle, ControllerKind::Fsmc);
    sc.sim.duration = 1.01;
    sc.sensor = Some(SensorSpec {
        counts_per_rev: Some(4096),
        delay_periods: 2,
        velocity: VelocitySource::Difference,
        ..SensorSpec::default()
    });
    assert_eq!(sc.periods() % 2, 1);
    let table = ReferenceTable::record(&sc).unwrap();
    assert_replay_is_live(&sc, Some(&table), 3);
}

#[test]
fn unreachable_points_replay_as_the_same_faults() {
    // A circle pushed out of the workspace: the inverse kinematics fails on part of it.
    let sc = with_path(common::scenario(ScenarioName::Ch8Circle, ControllerKind::Ismc), |p| {
        p.center[0] += 0.3;
    });
    let sc = Scenario { sim: pm_sim::scenario::SimSpec { duration: 3.0, ..sc.sim }, ..sc };
    let table = ReferenceTable::record(&sc).unwrap();
    let live = common::run_metrics(&sc);
    assert!(live.metrics.reference_fault_periods > 0, "the path stays reachable: {:?}", live.metrics);
    assert_replay_is_live(&sc, Some(&table), 2);
}

#[test]
fn times_past_the_table_and_other_paths_are_asked_of_the_live_source() {
    let sc = common::scenario(ScenarioName::Ch8Circle, ControllerKind::Smc);
    let short = Scenario { sim: pm_sim::scenario::SimSpec { duration: 0.5, ..sc.sim }, ..sc };
    let table = ReferenceTable::record(&short).unwrap();
    assert!(table.len() < sc.periods());
    assert_replay_is_live(&sc, Some(&table), 2);
    let moved = with_path(sc, |p| p.amplitude[0] *= 0.9);
    assert!(!table.is_for(&moved));
    assert_replay_is_live(&moved, Some(&table), 2);
}

#[test]
fn long_runs_record_the_first_periods_only() {
    let mut sc = common::scenario(ScenarioName::Ch7Circle, ControllerKind::Ismc);
    sc.sim.duration = (ReferenceTable::MAX_PERIODS + 1000) as f64 * sc.sim.dt;
    let table = ReferenceTable::record(&sc).unwrap();
    assert_eq!(table.len(), ReferenceTable::MAX_PERIODS);
    assert_replay_is_live(&sc, Some(&table), 1);
}

#[test]
fn sweeps_use_the_table_and_give_the_live_metrics() {
    let sc = common::scenario(ScenarioName::Ch7Circle, ControllerKind::Smc);
    let sw = CoefficientSweep::try_new(&sc, 0.5, 11).unwrap();
    let cancel = AtomicBool::new(false);
    let live: Vec<_> = (0..6).map(|i| bits(&sw.run_until::<f64>(&sc, i, &cancel).unwrap().metrics)).collect();
    let mut out = vec![sw.run::<f64>(&sc, 0).unwrap(); 6];
    sw.run_into(&sc, 0, &mut out, &cancel).unwrap();
    assert_eq!(live, out.iter().map(|r| bits(&r.metrics)).collect::<Vec<_>>());
    sw.par_run_into(&sc, 0, &mut out, &cancel).unwrap();
    assert_eq!(live, out.iter().map(|r| bits(&r.metrics)).collect::<Vec<_>>());
}

/// The replay serves the table's values at the recorded times (not the live source's) and
/// the live source's anywhere else.
#[test]
fn the_replay_serves_the_table_at_recorded_times_only() {
    use pm_model::kinematics::Planar2Link;
    use pm_model::reference::{PathReference, ReferenceSource};
    use pm_sim::replay::Replayed;
    let sc = common::scenario(ScenarioName::Ch8Circle, ControllerKind::Smc);
    let ReferenceSpec::Path(path) = sc.reference else { panic!("ch8-circle follows a path") };
    let table = ReferenceTable::record(&sc).unwrap();
    let live = |path| PathReference { kinematics: Planar2Link::<f64>::default(), path };
    let (recorded, other) = (live(path), live(SinusoidalPath { amplitude: [0.05, 0.05], ..path }));
    let replay = Replayed::new(&other, &table);
    let dt = table.dt();
    for k in [0, 1, 2, 37, 100, 101] {
        let t = dt * k as f64;
        assert_eq!(replay.reference(t).unwrap(), recorded.reference(t).unwrap(), "period {k}");
        assert_ne!(replay.reference(t).unwrap(), other.reference(t).unwrap(), "period {k}");
    }
    let [a, b] = replay.reference_pair(dt * 10.0, dt * 11.0);
    assert_eq!([a.unwrap(), b.unwrap()], [10.0, 11.0].map(|k| recorded.reference(dt * k).unwrap()));
    for t in [0.5 * dt, dt * table.len() as f64, -dt, f64::NAN] {
        assert_eq!(
            format!("{:?}", replay.reference(t)),
            format!("{:?}", other.reference(t)),
            "t = {t}: asked of the live source"
        );
    }
}

/// Parameter sweeps replay the base's references in every run that keeps its path and
/// period, and run the others live: the same metrics either way.
#[test]
fn parameter_sweeps_replay_bit_for_bit() {
    use pm_sim::param_sweep::ParamSweep;
    let base = Scenario {
        sim: pm_sim::scenario::SimSpec { duration: 1.5, ..Scenario::builtin(ScenarioName::Ch8Circle).sim },
        ..Scenario::builtin(ScenarioName::Ch8Circle)
    };
    let cancel = AtomicBool::new(false);
    for (keys, rows) in [
        (vec!["k", "noise_dbw"], vec![[40.0, 10.0], [60.0, f64::NEG_INFINITY], [50.0, 30.0]]),
        (vec!["amplitude", "duration"], vec![[0.05, 1.5], [0.08, 2.0], [0.06, 0.7]]),
    ] {
        let ps = ParamSweep::try_new(&base, &keys, None).unwrap();
        let flat: Vec<f64> = rows.iter().flatten().copied().collect();
        let live: Vec<_> =
            rows.iter().enumerate().map(|(i, r)| bits(&ps.run_until(r, i as u64, &cancel).unwrap().metrics)).collect();
        let mut out = vec![ps.run_until(&rows[0], 0, &cancel).unwrap(); rows.len()];
        ps.run_into(0, &flat, &mut out, &cancel).unwrap();
        assert_eq!(live, out.iter().map(|r| bits(&r.metrics)).collect::<Vec<_>>(), "{keys:?}");
        ps.par_run_into(0, &flat, &mut out, &cancel).unwrap();
        assert_eq!(live, out.iter().map(|r| bits(&r.metrics)).collect::<Vec<_>>(), "{keys:?}");
    }
}
