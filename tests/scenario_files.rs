//! The TOML files under `scenarios/` are the built-ins, and parse as such.

use pmctl::control::scenario::{Scenario, ScenarioName};

#[test]
fn scenario_files_are_the_builtins() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios");
    for name in ScenarioName::ALL {
        let path = format!("{dir}/{}.toml", name.as_str());
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        let parsed = Scenario::from_toml(&text).unwrap_or_else(|e| panic!("{path}: {e}"));
        assert_eq!(
            parsed,
            Scenario::builtin(name),
            "{path} is stale: cargo run --example export_scenarios -- scenarios/"
        );
    }
}
