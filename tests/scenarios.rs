//! Every built-in scenario with every controller its plant accepts (and the chapter 8 arm
//! at 10, 30 and 50 dBW): the run completes, every recorded number is finite, every applied
//! pressure is inside its limits and follows the antagonistic allocation (6.3)/(7.2)–(7.3),
//! and the joints stay between their end stops (spec section 4a: a trajectory that spins
//! through many radians is a bug).

mod common;

use std::f64::consts::{FRAC_PI_2, PI};

use pmctl::control::scenario::{ControllerKind, PlantSpec, Record, Scenario, ScenarioName};

/// Applied-pressure limits `[min, max]` of each muscle for this scenario's controller.
fn pressure_limits(sc: &Scenario) -> [f64; 2] {
    match (&sc.plant, &sc.controller) {
        (PlantSpec::HangingMass { .. }, pmctl::control::scenario::ControllerSpec::StateFeedback(p)) => {
            [p.pressure_min, p.pressure_max]
        }
        // The hanging-mass PID allocates into [0, ∞).
        (PlantSpec::HangingMass { .. }, _) => [0.0, f64::INFINITY],
        (PlantSpec::OneJoint { pressure_limits, .. }, _) | (PlantSpec::Arm2 { pressure_limits, .. }, _) => {
            *pressure_limits
        }
    }
}

/// Nominal pressure of each muscle, and the joint and sign with which it receives that
/// joint's command.
type Allocation = (Vec<f64>, Vec<(usize, f64)>);

/// How the scenario's plant allocates commands to muscles, `None` for a lone muscle.
fn allocation(sc: &Scenario) -> Option<Allocation> {
    match sc.plant {
        PlantSpec::HangingMass { .. } => None,
        PlantSpec::OneJoint { nominal_pressure: p0, .. } => Some((vec![p0, p0], vec![(0, 1.0), (0, -1.0)])),
        PlantSpec::Arm2 { nominal_pressures: p0, .. } => {
            Some((p0.to_vec(), vec![(0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)]))
        }
    }
}

/// Joint stops `[(lower, upper)]` per joint, `None` for the stop-less hanging mass.
fn stops(sc: &Scenario) -> Option<Vec<(f64, f64)>> {
    match sc.plant {
        PlantSpec::HangingMass { .. } => None,
        PlantSpec::OneJoint { .. } => Some(vec![(0.0, PI)]),
        PlantSpec::Arm2 { .. } => Some(vec![(-FRAC_PI_2, FRAC_PI_2), (0.0, PI)]),
    }
}

fn all_finite(r: &Record<f64>) -> bool {
    let mut v = vec![r.t];
    for a in [r.theta, r.dtheta, r.theta_ref, r.dtheta_ref, r.ddtheta_ref, r.command] {
        v.extend(a);
    }
    for a in [r.surface, r.equivalent, r.switching, r.bandwidth, r.gain, r.integral, r.perturbation] {
        v.extend(a);
    }
    v.extend(r.pressure);
    v.extend(r.heat_scale);
    v.iter().all(|x| x.is_finite())
}

fn check(sc: &Scenario, label: &str) {
    let (out, recs) = common::run_recorded::<f64>(sc);
    assert!(!out.diverged, "{label}: diverged");
    assert_eq!(recs.len(), sc.periods(), "{label}: every period recorded");
    assert_eq!(out.metrics.periods, sc.periods(), "{label}");
    let [lo, hi] = pressure_limits(sc);
    let alloc = allocation(sc);
    let stops = stops(sc);
    let muscles = sc.muscles();
    for r in &recs {
        let at = format!("{label} at t = {:.2} s", r.t);
        assert!(all_finite(r), "{at}: non-finite value in {r:?}");
        for i in 0..muscles {
            let p = r.pressure[i];
            assert!(p >= lo && p <= hi, "{at}: pressure[{i}] = {p} outside [{lo}, {hi}]");
            if let Some((p0, map)) = &alloc {
                let (joint, sign) = map[i];
                let commanded = p0[i] + sign * r.command[joint];
                if r.saturated[i] {
                    assert!(p == lo || p == hi, "{at}: muscle {i} flagged clamped but at {p}");
                    assert!(commanded < lo || commanded > hi, "{at}: muscle {i} flagged clamped, command {commanded}");
                } else {
                    assert!(
                        (p - commanded).abs() <= 1e-9 * commanded.abs().max(1.0),
                        "{at}: muscle {i}: {p} vs {commanded}"
                    );
                }
            }
        }
        match &stops {
            Some(stops) => {
                for (j, &(l, u)) in stops.iter().enumerate() {
                    let th = r.theta[j];
                    assert!(th >= l && th <= u, "{at}: joint {j} at {th} rad, outside its stops [{l}, {u}]");
                }
            }
            None => {
                // Stable chapter 5 loops stay near the equilibrium (no stops on a hanging mass).
                let y = r.theta[0] - r.theta_ref[0];
                assert!(y.abs() <= 0.0101, "{at}: hanging mass {y} m from equilibrium");
            }
        }
    }
}

#[test]
fn every_builtin_with_every_accepted_controller_stays_physical() {
    let combos = common::builtin_combinations();
    assert_eq!(combos.len(), 32, "2 + 3·2 + 6·4 scenario × controller pairs");
    for (name, kind, sc) in &combos {
        check(sc, &format!("{} {}", name.as_str(), kind.as_str()));
    }
}

#[test]
fn arm_scenarios_stay_physical_under_every_noise_level() {
    for name in [ScenarioName::Ch8Spline, ScenarioName::Ch8SlopingLine, ScenarioName::Ch8Circle] {
        for kind in [ControllerKind::Smc, ControllerKind::Fsmc, ControllerKind::Ismc, ControllerKind::Pid] {
            for noise in [10.0, 30.0, 50.0] {
                let mut sc = common::scenario(name, kind);
                sc.sim.noise_dbw = noise;
                check(&sc, &format!("{} {} {noise} dBW", name.as_str(), kind.as_str()));
            }
        }
    }
}

#[test]
fn scenarios_refuse_controllers_their_plant_cannot_use() {
    let refused = [
        (ScenarioName::Ch5HangingMass, ControllerKind::Smc),
        (ScenarioName::Ch5HangingMass, ControllerKind::Ismc),
        (ScenarioName::Ch6Sines, ControllerKind::Fsmc),
        (ScenarioName::Ch6Square, ControllerKind::StateFeedback),
        (ScenarioName::Ch7Circle, ControllerKind::StateFeedback),
    ];
    for (name, kind) in refused {
        assert!(Scenario::builtin(name).with_controller(kind).is_err(), "{} {}", name.as_str(), kind.as_str());
    }
}
