//! Regression tests of bad input at the library level, one or more per class of
//! docs/conventions.md, Bad input (the Python and command-line side is in
//! `crates/pm-py/tests/test_bad_input.py`): refused up front with an error that names the
//! parameter and its bound, or run with an honest result.

mod common;

use std::sync::atomic::AtomicBool;

use toml::Value;

use pmctl::control::{StateFeedback, StateFeedbackParams};
use pmctl::model::{AntagonisticPair, HangingMass, ModelError, PressureLimits};
use pmctl::sim::config::ConfigError;
use pmctl::sim::metrics::Metrics;
use pmctl::sim::record::{ColumnId, Recording};
use pmctl::sim::run::run_scenario_until;
use pmctl::sim::scenario::{ControllerKind, Scenario, ScenarioName};
use pmctl::sim::sweep::{worst_index, CoefficientSweep};
use pmctl::sim::{run_scenario, ScenarioError};

fn builtin(name: ScenarioName) -> Scenario {
    Scenario::builtin(name)
}

/// `sc` changed by `key = value` through `Scenario::set`; the error's text if refused.
fn set(mut sc: Scenario, key: &str, value: Value) -> Result<Scenario, String> {
    sc.set(key, value).map(|()| sc).map_err(|e| e.to_string())
}

fn refused(result: Result<Scenario, String>, fragment: &str) {
    match result {
        Ok(sc) => panic!("accepted, expected an error with `{fragment}`: {sc:?}"),
        Err(e) => {
            assert!(e.contains(fragment), "`{e}` does not say `{fragment}`");
            assert!(!e.contains('\n'), "one line: {e:?}");
        }
    }
}

fn array(v: &[f64]) -> Value {
    Value::Array(v.iter().map(|x| Value::Float(*x)).collect())
}

// ------------------------------------------------------------------------------------------
// 1. Runs that cannot finish or fit: refused up front; a long run stops when asked.

#[test]
fn what_cannot_finish_is_refused_up_front() {
    let ch7 = builtin(ScenarioName::Ch7Circle);
    refused(set(ch7, "duration", Value::Float(1e300)), "control periods; at most 1e9 are accepted");
    refused(set(ch7, "dt", Value::Float(1e-300)), "control periods; at most 1e9 are accepted");
    refused(set(ch7, "substeps", Value::Integer(4_294_967_295)), "`substeps` = 4294967295 is outside [1, 10000]");
    let long = set(ch7, "duration", Value::Float(1e6)).unwrap();
    refused(
        set(long, "substeps", Value::Integer(10_000)),
        "asks for 1.000e12 RK4 steps (1.000e8 periods × 10000); at most 2e9 are accepted",
    );
    refused(set(ch7, "duration", Value::Float(f64::INFINITY)), "`duration` must be finite");
    refused(set(ch7, "duration", Value::Float(f64::NAN)), "`duration` must be finite");
    let mut sc = ch7;
    sc.sim.duration = 1e300;
    assert!(matches!(sc.checked_periods(), Err(ScenarioError::TooLong { limit, .. }) if limit == 1e9));
}

#[test]
fn a_long_run_stops_when_asked() {
    let long = set(builtin(ScenarioName::Ch7Circle), "duration", Value::Float(1e6)).unwrap();
    let mut asked = 0;
    let out = run_scenario_until::<f64>(&long, || {
        asked += 1;
        true
    });
    assert_eq!(out, Err(ScenarioError::Interrupted));
    assert_eq!(asked, 1, "stopped at the first check (after 16384 of its 1e8 periods)");
    let sweep = CoefficientSweep::try_new(&long, 0.5, 0).unwrap();
    assert_eq!(sweep.run_until::<f64>(&long, 0, &AtomicBool::new(true)), Err(ScenarioError::Interrupted));
}

// ------------------------------------------------------------------------------------------
// 2. Metrics that lie: an empty window is NaN with its reason, a diverged run is +inf and
// ranks worst.

#[test]
fn an_empty_metrics_window_is_nan_not_zero() {
    let sc = set(builtin(ScenarioName::Ch7Circle), "duration", Value::Float(1.0)).unwrap();
    let m = run_scenario::<f64>(&sc).unwrap().metrics;
    assert_eq!(m.window_periods, 0);
    assert!(m.max_error.iter().chain(&m.rms_error).all(|e| e.is_nan()), "{m:?}");
    assert!(m.max_error_total.iter().all(|e| *e > 0.0));
    assert_eq!(m.ranking_error(), f64::MAX, "ranks above every finite error");
    refused(
        set(builtin(ScenarioName::Ch7Circle), "duration", Value::Float(0.0)),
        "`duration` must be strictly positive",
    );
}

#[test]
fn diverged_runs_are_infinite_and_rank_worst() {
    let sc = set(builtin(ScenarioName::Ch8Circle), "duration", Value::Float(2.0)).unwrap();
    let sc = set(sc, "noise_dbw", Value::Float(82.0)).unwrap();
    let sweep = CoefficientSweep::try_new(&sc, 0.5, 0).unwrap();
    let runs: Vec<Metrics<2>> = (0..8).map(|i| sweep.run::<f64>(&sc, i).unwrap().metrics).collect();
    let diverged = runs.iter().filter(|m| m.diverged).count();
    assert!(diverged >= 4, "82 dBW diverges most draws: {diverged} of 8");
    for m in runs.iter().filter(|m| m.diverged) {
        assert!(m.max_error.iter().chain(&m.rms_error).chain(&m.max_error_total).all(|e| *e == f64::INFINITY));
        assert_eq!(m.ranking_error(), f64::INFINITY);
        assert!(m.periods < sc.periods());
    }
    assert!(runs[worst_index(&runs).unwrap()].diverged);
}

/// Found by the property test `sweeps_rank_diverged_runs_worst`: in a sweep of runs no longer
/// than their transient, an empty window ranked as high as a diverged run (both +inf) and
/// the first run, which did not diverge, was reported as the worst.
#[test]
fn a_diverged_run_outranks_an_empty_window() {
    let sc = common::scenario(ScenarioName::Ch7VerticalLine, ControllerKind::Smc);
    let sc = set(sc, "noise_dbw", Value::Float(80.0540199916031)).unwrap();
    let sc = set(sc, "duration", Value::Float(0.3)).unwrap();
    let sweep = CoefficientSweep::try_new(&sc, 0.08926001402339048, 90).unwrap();
    let runs: Vec<Metrics<2>> = (0..6).map(|i| sweep.run::<f64>(&sc, i).unwrap().metrics).collect();
    assert!(!runs[0].diverged && runs[0].window_periods == 0, "{:?}", runs[0]);
    assert!(runs.iter().any(|m| m.diverged));
    assert!(runs[worst_index(&runs).unwrap()].diverged);
}

// ------------------------------------------------------------------------------------------
// 3. Values that make no sense: refused when the scenario is built, naming the bound.

#[test]
fn nonsense_values_are_refused_naming_the_parameter_and_bound() {
    let ch8 = builtin(ScenarioName::Ch8Circle);
    refused(set(ch8, "omega", Value::Float(f64::NAN)), "`reference.path.omega` must be finite");
    // The path is checked over the whole run by `validate` (and `from_toml`).
    let far = set(ch8, "center", array(&[10.0, 10.0])).unwrap();
    assert_eq!(far.validate(), Err(ScenarioError::Param(ModelError::Unreachable("path"))));
    refused(
        set(ch8, "nominal_pressures", array(&[700.0, 449.6, 310.5, 310.3])),
        "`nominal_pressures[0]` = 700 is outside [206.8, 620.5]",
    );
    refused(set(ch8, "sim.initial_position", array(&[2.0, 1.0])), "`initial_position[0]` = 2 is outside");
    refused(set(ch8, "sim.initial_position", array(&[0.0, -0.5])), "`initial_position[1]` = -0.5 is outside");
    refused(set(ch8, "noise_dbw", Value::Float(1e6)), "`noise_dbw` = 1000000 is outside (−∞, 120]");
    refused(set(ch8, "filter_time_constant", Value::Float(1e-300)), "`filter_time_constant[0]` = 1e-300 is outside");
    let ch5 = builtin(ScenarioName::Ch5HangingMass);
    refused(set(ch5, "pressure_min", Value::Float(-5e7)), "`pressure_min` = -50000000 is outside [-101.325, ∞)");
    let mut sc = ch8;
    sc.sim.seed = i64::MAX as u64 + 1;
    assert_eq!(sc.validate(), Err(ScenarioError::Seed { seed: 1 << 63 }));
    let e = sc.validate().unwrap_err().to_string();
    assert!(e.starts_with("`seed` = 9223372036854775808 is outside [0, 9223372036854775807]"), "{e}");
    assert!(HangingMass::<f64>::chapter5(91.6).unwrap().max_stable_mass(0.1, 0.0).is_err(), "b0 = 0");
}

/// Found by the `scenario_set` fuzz target: the hanging mass's upper limit could lie far
/// below vacuum (every pressure −1.9e299 kPa), and in f32 (where it is −∞) every pressure
/// was −∞.
#[test]
fn the_hanging_mass_upper_limit_is_a_pressure() {
    let ch5 = builtin(ScenarioName::Ch5HangingMass);
    refused(set(ch5, "pressure_max", Value::Float(-1.9e299)), "`pressure_max` = -1.9e299 is outside [-101.325, ∞)");
    refused(set(ch5, "pressure_max", Value::Float(-200.0)), "`pressure_max` = -200 is outside");
    assert!(set(ch5, "pressure_max", Value::Float(700.0)).is_ok());
}

/// Found by the `scenario_set` fuzz target: a value finite in f64 but not in f32 (a sines
/// amplitude of −3.1e231) started the f32 run from a NaN state; it is now refused when the
/// f32 loop is built (`validate` builds both).
#[test]
fn a_start_that_overflows_f32_is_refused() {
    let heavy = builtin(ScenarioName::Ch6SinesHeavy);
    refused(set(heavy, "amplitude", Value::Float(-3.1e231)), "`reference at t = 0` must be finite");
    let ch5 = builtin(ScenarioName::Ch5HangingMass);
    refused(set(ch5, "initial_offset", Value::Float(1e39)), "`initial_offset` must be finite");
    let mut sc = ch5;
    sc.sim.initial_position = Some([1e39, 0.0]);
    assert_eq!(sc.validate(), Err(ScenarioError::Param(ModelError::NonFinite("initial_position"))));
    assert!(run_scenario::<f64>(&sc).is_ok(), "f64 holds it");
}

// ------------------------------------------------------------------------------------------
// 4. Files as strict as dicts.

#[test]
fn files_are_strict_and_keep_their_seed() {
    let text = builtin(ScenarioName::Ch8Circle).to_toml();
    let long = text.replacen("k = [50.0, 50.0]", "k = [50.0, 50.0, 50.0]", 1);
    assert_ne!(long, text);
    assert!(Scenario::from_toml(&long).unwrap_err().to_string().contains("needs 2 values, got 3"));
    let seeded = text.replacen("seed = 0", "seed = 9223372036854775807", 1);
    assert_eq!(Scenario::from_toml(&seeded).unwrap().sim.seed, i64::MAX as u64, "the largest seed reads back");
    let too_big = text.replacen("seed = 0", "seed = 9223372036854775808", 1);
    let e = Scenario::from_toml(&too_big).unwrap_err();
    assert!(matches!(e, ConfigError::Parse(_)) && e.to_string().starts_with("line "), "{e}");
}

// ------------------------------------------------------------------------------------------
// 5. Types and messages: one line naming the key.

#[test]
fn wrong_types_are_one_line_errors_naming_the_key() {
    let ch7 = builtin(ScenarioName::Ch7Circle);
    refused(set(ch7, "seed", Value::Integer(-1)), "seed");
    refused(set(ch7, "noise_dbw", Value::String("abc".into())), "`noise_dbw`");
    refused(set(ch7, "noise_dbw", Value::Array(vec![Value::Integer(1)])), "`noise_dbw`");
    refused(set(ch7, "controller", Value::Integer(5)), "controller");
    refused(set(ch7, "substeps", Value::Float(1.5)), "`substeps`");
    refused(set(ch7, "nonsense", Value::Float(1.0)), "unknown parameter `nonsense`");
}

/// A message that quotes what the user wrote stays one line when that holds a newline (a
/// TOML `"\n"` escape in an unknown fault kind: a fuzz finding of `scenario_toml`).
#[test]
fn quoted_control_characters_stay_one_line() {
    let text = format!(
        "{}\n[[faults]]\nkind = \"s\\nsor-dropout\"\nstart = 0.5\nend = 0.8\n",
        builtin(ScenarioName::Ch7Circle).to_toml()
    );
    let e = Scenario::from_toml(&text).unwrap_err().to_string();
    assert!(!e.contains('\n'), "one line: {e:?}");
    assert!(e.contains("unknown variant `s\\nsor-dropout`"), "the escape is shown: {e}");
    let e = set(builtin(ScenarioName::Ch7Circle), "tab\tkey", Value::Float(1.0)).unwrap_err();
    assert!(!e.contains('\t') && e.contains("tab\\tkey"), "{e:?}");
}

// ------------------------------------------------------------------------------------------
// 6. Limits in the output's precision.

#[test]
fn f32_pressures_stay_within_limits_that_f32_cannot_hold() {
    let (lo, hi) = (233.3333333, 555.5555555);
    let mut clamped = 0;
    for seed in 0..3 {
        let sc = set(builtin(ScenarioName::Ch8Circle), "pressure_limits", array(&[lo, hi])).unwrap();
        let sc = set(sc, "duration", Value::Float(2.0)).unwrap();
        let sc = set(sc, "seed", Value::Integer(seed)).unwrap();
        let rec = Recording::run::<f32>(&sc, false).unwrap();
        for row in rec.rows() {
            assert!(
                row.get(ColumnId::Pressure).iter().all(|p| *p >= lo && *p <= hi),
                "{:?}",
                row.get(ColumnId::Pressure)
            );
            clamped += row.flags(ColumnId::Saturated).iter().filter(|s| **s != 0).count();
        }
    }
    assert!(clamped > 0, "the limits were reached");
}

/// The supervisor's safe co-contraction in the loop's precision: clamped to limits that f32
/// cannot hold (a co-contraction of 0 kPa or 10⁴ kPa clamps to them), it must stay within
/// them when the supervisor ramps to it during a dropout, in f32 as in f64.
#[test]
fn the_safe_co_contraction_stays_within_limits_that_f32_cannot_hold() {
    use pmctl::sim::scenario::{FaultList, FaultSpec, SupervisorSpec};
    let (lo, hi) = (233.3333333, 555.5555555);
    for co_contraction in [0.0, 1e4] {
        let mut sc = set(builtin(ScenarioName::Ch7Circle), "pressure_limits", array(&[lo, hi])).unwrap();
        sc.sim.duration = 1.5;
        sc.faults = FaultList::from_slice(&[FaultSpec::SensorDropout { start: 0.5, end: 1.2 }]).unwrap();
        sc.supervisor = Some(SupervisorSpec { timeout: 0.05, ramp_time: 0.1, co_contraction: Some(co_contraction) });
        sc.validate().unwrap();
        let safe = if co_contraction < lo { lo } else { hi };
        for rec in [Recording::run::<f32>(&sc, false).unwrap(), Recording::run::<f64>(&sc, false).unwrap()] {
            for (k, row) in rec.rows().enumerate() {
                let p = row.get(ColumnId::Pressure);
                assert!(p.iter().all(|p| *p >= lo && *p <= hi), "co-contraction {co_contraction}, period {k}: {p:?}");
            }
            // 50 periods into the dropout: past the 5 of timeout and the 10 of ramp.
            let p = rec.row(100).get(ColumnId::Pressure).to_vec();
            assert!(p.iter().all(|p| (p - safe).abs() < 1e-4), "at the safe co-contraction {safe}: {p:?}");
        }
    }
}

/// Found by the `controller_step` fuzz target: with an infinite upper limit, a pair whose
/// nominal pressure was f64::MAX allocated `P0 + Δp` = +∞ for a finite command.
#[test]
fn a_pair_allocates_finite_pressures_under_an_infinite_limit() {
    let open = PressureLimits::<f64>::non_negative();
    assert!(AntagonisticPair::try_new(f64::MAX, 344.7, open).is_err());
    let e = AntagonisticPair::try_new(344.7, 1.1e9, open).unwrap_err().to_string();
    assert_eq!(e, "`nominal_antagonist` = 1100000000 is outside [0, 1000000000]");
    let pair = AntagonisticPair::try_new(1e9, 1e9, open).unwrap();
    let pair32 = AntagonisticPair::<f32>::try_new(1e9, 1e9, PressureLimits::non_negative()).unwrap();
    for (dp, dp32) in [(f64::MAX, f32::MAX), (f64::MIN, f32::MIN)] {
        let p = pair.allocate(dp);
        assert!(p.agonist.is_finite() && p.antagonist.is_finite(), "{p:?}");
        let p = pair32.allocate(dp32);
        assert!(p.agonist.is_finite() && p.antagonist.is_finite(), "{p:?}");
    }
}

/// Found by the `controller_step` fuzz target: under an infinite upper limit, the
/// saturation-aware allocation of a huge finite command (the ISMC on a reference velocity
/// of 1.3e306) shifted the unsaturated muscle's set point by the gain ratio past f64::MAX,
/// and the clamp let the +∞ through. An overflowed shift is now the largest finite pressure
/// of the precision, flagged as saturated.
#[test]
fn a_saturation_aware_shift_stays_finite_under_an_infinite_limit() {
    let open = PressureLimits::<f64>::non_negative();
    let open32 = PressureLimits::<f32>::non_negative();
    let pair = AntagonisticPair::try_new(344.7, 344.7, open).unwrap();
    let pair32 = AntagonisticPair::<f32>::try_new(344.7, 344.7, open32).unwrap();
    // The antagonist clamps at 0; the agonist is shifted by 2× what it lost: past f64::MAX.
    for (dp, dp32) in [(1.3e308, 3.0e38_f32), (-1.3e308, -3.0e38)] {
        let p = pair.allocate_holding_torque(dp, 1.0, 2.0);
        assert!(p.agonist.is_finite() && p.antagonist.is_finite(), "{p:?}");
        assert!(p.agonist_saturated && p.antagonist_saturated, "{p:?}");
        assert!(p.agonist == f64::MAX || p.antagonist == f64::MAX, "{p:?}");
        let p = pair32.allocate_holding_torque(dp32, 1.0, 2.0);
        assert!(p.agonist.is_finite() && p.antagonist.is_finite(), "{p:?}");
        assert!(p.agonist_saturated && p.antagonist_saturated, "{p:?}");
        assert!(p.agonist == f32::MAX || p.antagonist == f32::MAX, "{p:?}");
    }
}

/// Found by the `controller_step` fuzz target: state-feedback limits closer together than
/// f32's spacing (here equal, and not representable) were rounded inward past each other,
/// and the f32 clamp returned a pressure outside them; limits beyond f32's range made every
/// pressure infinite.
#[test]
fn state_feedback_limits_must_hold_a_pressure_in_its_precision() {
    let p = |lo: f64, hi: f64| StateFeedbackParams { pressure_min: lo, pressure_max: hi, ..Default::default() };
    let x = -20046.305892944336;
    assert!(StateFeedback::<f64>::try_build(&p(x, x), 0.01).is_ok());
    assert_eq!(
        StateFeedback::<f32>::try_build(&p(x, x), 0.01).err(),
        Some(ModelError::InvertedLimits("pressure_min, pressure_max"))
    );
    assert!(matches!(
        StateFeedback::<f32>::try_build(&p(1e39, f64::INFINITY), 0.01),
        Err(ModelError::OutOfBounds { parameter: "pressure_min", .. })
    ));
    assert!(matches!(
        StateFeedback::<f32>::try_build(&p(f64::NEG_INFINITY, -1e39), 0.01),
        Err(ModelError::OutOfBounds { parameter: "pressure_max", .. })
    ));
    assert!(StateFeedback::<f32>::try_build(&p(f64::NEG_INFINITY, f64::INFINITY), 0.01).is_ok());
}
