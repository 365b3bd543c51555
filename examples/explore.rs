//! Scratch exploration (not committed).
use pmctl::control::scenario::{run_scenario, ControllerKind, ControllerSpec, Scenario, ScenarioName};
use pmctl::control::GainLaw;

fn main() {
    for name in [ScenarioName::Ch8Circle, ScenarioName::Ch8Spline] {
        for noise in [10.0, 30.0] {
            for tau in [0.01, 0.05, 0.2] {
                for k in [50.0, 10.0] {
                    let mut sc = Scenario::builtin(name).with_controller(ControllerKind::Ismc).unwrap();
                    sc.sim.noise_dbw = noise;
                    if let ControllerSpec::Ismc(p) = &mut sc.controller {
                        p.filter_time_constant = [tau; 2];
                        p.gain = GainLaw::Constant { k: [k; 2] };
                    }
                    let o = run_scenario::<f64, _>(&sc, |_| {}).unwrap();
                    println!(
                        "{:<12} {:>3} tau={:<5} k={:<4} max {:.4} {:.4} chatter {:.0} sat {:.2}s",
                        name.as_str(),
                        noise,
                        tau,
                        k,
                        o.metrics.max_error[0],
                        o.metrics.max_error[1],
                        o.metrics.chattering[0],
                        o.metrics.time_at_pressure_limit
                    );
                }
            }
        }
    }
}
