//! Helpers shared by the integration tests (each test file includes this module).
#![allow(dead_code)]

use pmctl::control::scenario::{run_scenario, ControllerKind, Outcome, Record, Scenario, ScenarioName};
use pmctl::model::Real;

/// Every built-in scenario with every controller its plant accepts, in a stable order.
pub fn builtin_combinations() -> Vec<(ScenarioName, ControllerKind, Scenario)> {
    let mut out = Vec::new();
    for name in ScenarioName::ALL {
        let base = Scenario::builtin(name);
        for kind in ControllerKind::ALL {
            if let Ok(sc) = base.with_controller(kind) {
                out.push((name, kind, sc));
            }
        }
    }
    out
}

/// A built-in with a given controller (panics if the plant does not accept it).
pub fn scenario(name: ScenarioName, kind: ControllerKind) -> Scenario {
    Scenario::builtin(name).with_controller(kind).unwrap_or_else(|e| panic!("{} {}: {e}", name.as_str(), kind.as_str()))
}

/// Runs a scenario, keeping every record.
pub fn run_recorded<T: Real>(sc: &Scenario) -> (Outcome, Vec<Record<T>>) {
    let mut records = Vec::with_capacity(sc.periods());
    let out = run_scenario::<T, _>(sc, |r| records.push(*r)).unwrap_or_else(|e| panic!("{}: {e}", sc.name.as_str()));
    (out, records)
}

/// Runs a scenario for its metrics only.
pub fn run_metrics(sc: &Scenario) -> Outcome {
    run_scenario::<f64, _>(sc, |_| {}).unwrap_or_else(|e| panic!("{}: {e}", sc.name.as_str()))
}

/// Tracking error `θ − θ*` of joint `j` in a record, as `f64`.
pub fn error<T: Real>(r: &Record<T>, j: usize) -> f64 {
    (r.theta[j] - r.theta_ref[j]).to_f64()
}
