use pm_control::scenario::{Scenario, ScenarioName};
fn main() {
    for n in ScenarioName::ALL {
        println!("##### {}\n{}", n.as_str(), Scenario::builtin(n).to_toml());
    }
}
