//! Scenarios as TOML files, and overrides of scenario parameters by name (`std` only).
//!
//! A scenario file is the [`Scenario`] structure in TOML; `pmctl` writes each built-in
//! with `to_toml` so users can copy and edit one. Unknown keys and bad values are errors
//! that name the key.
//!
//! Overrides: `duration`, `dt`, `substeps`, `transient`, `seed`, `noise_dbw` address the
//! `[sim]` table; any other bare name is looked up as a leaf of the controller's table,
//! then the plant's, then the reference's, and must be unique there (`k`, `lambda`,
//! `boundary_layer`, `lambda1`, `mass`, …); a dotted path (`controller.ismc.lambda1`)
//! addresses any value. A number given for an array sets every element.

extern crate std;

use std::format;
use std::string::{String, ToString};
use std::vec::Vec;

use toml::{Table, Value};

use crate::scenario::{Scenario, ScenarioName};
use pm_model::ModelError;

/// Why a scenario could not be loaded or changed.
#[derive(Clone, Debug, PartialEq)]
pub enum ScenarioError {
    /// A parameter failed validation.
    Model(ModelError),
    /// The TOML (or value) could not be read; the message names the key.
    Parse(String),
    /// No such scenario or parameter.
    Unknown(String),
}

impl core::fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Model(e) => write!(f, "{e}"),
            Self::Parse(m) => f.write_str(m),
            Self::Unknown(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for ScenarioError {}

impl From<ModelError> for ScenarioError {
    fn from(e: ModelError) -> Self {
        Self::Model(e)
    }
}

const SIM_KEYS: [&str; 6] = ["duration", "dt", "substeps", "transient", "seed", "noise_dbw"];

impl Scenario {
    /// Parses a TOML scenario and validates it.
    pub fn from_toml(text: &str) -> Result<Self, ScenarioError> {
        let sc: Scenario = toml::from_str(text).map_err(|e| ScenarioError::Parse(e.to_string()))?;
        sc.validate()?;
        Ok(sc)
    }

    /// The scenario as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// A built-in by name, or an error listing the names.
    pub fn by_name(name: &str) -> Result<Self, ScenarioError> {
        ScenarioName::parse(name).map(Scenario::builtin).ok_or_else(|| {
            let names: Vec<&str> = ScenarioName::ALL.iter().map(|n| n.as_str()).collect();
            ScenarioError::Unknown(format!("unknown scenario `{name}`; built-ins: {}", names.join(", ")))
        })
    }

    /// Sets one parameter by name (see the module docs) and validates the result.
    pub fn set(&mut self, key: &str, value: Value) -> Result<(), ScenarioError> {
        let mut root = Value::try_from(*self).map_err(|e| ScenarioError::Parse(e.to_string()))?;
        let path = resolve(&root, key)?;
        let slot = lookup_mut(&mut root, &path).ok_or_else(|| unknown(key))?;
        *slot = coerce(slot, value, key)?;
        let sc: Scenario = root
            .try_into()
            .map_err(|e: toml::de::Error| ScenarioError::Parse(format!("bad value for `{key}`: {}", e.message())))?;
        sc.validate()?;
        *self = sc;
        Ok(())
    }

    /// Every parameter path of this scenario, for `--help` and error messages.
    pub fn parameter_paths(&self) -> Vec<String> {
        let root = Value::try_from(*self).unwrap_or(Value::Table(Table::new()));
        let mut out = Vec::new();
        leaves(&root, String::new(), &mut out);
        out
    }
}

fn unknown(key: &str) -> ScenarioError {
    ScenarioError::Unknown(format!("unknown parameter `{key}`"))
}

fn resolve(root: &Value, key: &str) -> Result<Vec<String>, ScenarioError> {
    if key.contains('.') {
        return Ok(key.split('.').map(str::to_string).collect());
    }
    if SIM_KEYS.contains(&key) {
        return Ok(["sim", key].map(str::to_string).to_vec());
    }
    for section in ["controller", "plant", "reference"] {
        let Some(sub) = root.get(section) else { continue };
        let mut hits = Vec::new();
        leaves(sub, section.to_string(), &mut hits);
        let matching: Vec<&String> = hits.iter().filter(|p| p.rsplit('.').next() == Some(key)).collect();
        match matching.len() {
            0 => continue,
            1 => return Ok(matching[0].split('.').map(str::to_string).collect()),
            _ => {
                let list: Vec<&str> = matching.iter().map(|s| s.as_str()).collect();
                return Err(ScenarioError::Unknown(format!(
                    "parameter `{key}` is ambiguous; use one of: {}",
                    list.join(", ")
                )));
            }
        }
    }
    Err(unknown(key))
}

fn leaves(v: &Value, prefix: String, out: &mut Vec<String>) {
    match v {
        Value::Table(t) => {
            for (k, sub) in t {
                let p = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                leaves(sub, p, out);
            }
        }
        _ => out.push(prefix),
    }
}

fn lookup_mut<'a>(root: &'a mut Value, path: &[String]) -> Option<&'a mut Value> {
    let mut cur = root;
    for p in path {
        cur = cur.as_table_mut()?.get_mut(p.as_str())?;
    }
    Some(cur)
}

/// Adapts `value` to the shape of `old`: integers for floats, a scalar broadcast to arrays.
fn coerce(old: &Value, value: Value, key: &str) -> Result<Value, ScenarioError> {
    Ok(match (old, value) {
        (Value::Float(_), Value::Integer(i)) => Value::Float(i as f64),
        (Value::Integer(_), Value::Float(f)) if f.fract() == 0.0 && f.abs() < 9.0e15 => Value::Integer(f as i64),
        (Value::Array(items), v @ (Value::Integer(_) | Value::Float(_))) => {
            let mut out = Vec::with_capacity(items.len());
            for item in items {
                out.push(coerce(item, v.clone(), key)?);
            }
            Value::Array(out)
        }
        (Value::Array(items), Value::Array(new)) => {
            if items.len() != new.len() {
                return Err(ScenarioError::Parse(format!("`{key}` needs {} values, got {}", items.len(), new.len())));
            }
            let mut out = Vec::with_capacity(new.len());
            for (o, n) in items.iter().zip(new) {
                out.push(coerce(o, n, key)?);
            }
            Value::Array(out)
        }
        (_, v) => v,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::ControllerSpec;
    use std::vec;

    #[test]
    fn every_builtin_round_trips_through_toml() {
        for name in ScenarioName::ALL {
            let sc = Scenario::builtin(name);
            let text = sc.to_toml();
            let back = Scenario::from_toml(&text).unwrap_or_else(|e| panic!("{}: {e}\n{text}", name.as_str()));
            assert_eq!(back, sc, "{}", name.as_str());
        }
    }

    #[test]
    fn unknown_keys_and_bad_values_name_the_key() {
        let text = Scenario::builtin(ScenarioName::Ch7Circle).to_toml();
        let bad = text.replacen("[sim]", "[sim]\nbogus_key = 3", 1);
        let err = Scenario::from_toml(&bad).unwrap_err().to_string();
        assert!(err.contains("bogus_key"), "{err}");
        let bad = text.replacen("duration = 5.0", "duration = \"long\"", 1);
        let err = Scenario::from_toml(&bad).unwrap_err().to_string();
        assert!(err.contains("duration"), "{err}");
        let bad = text.replacen("dt = 0.01", "dt = -0.01", 1);
        assert_eq!(Scenario::from_toml(&bad).unwrap_err(), ScenarioError::Model(ModelError::NotPositive("dt")));
    }

    #[test]
    fn overrides_by_name_and_path() {
        let mut sc = Scenario::builtin(ScenarioName::Ch8Circle);
        sc.set("duration", Value::Integer(2)).unwrap();
        assert_eq!(sc.sim.duration, 2.0);
        sc.set("lambda1", Value::Float(30.0)).unwrap();
        sc.set("k", Value::Float(40.0)).unwrap();
        let ControllerSpec::Ismc(p) = sc.controller else { panic!() };
        assert_eq!(p.lambda1, [30.0, 30.0]);
        assert_eq!(p.gain, crate::GainLaw::Constant { k: [40.0, 40.0] });
        sc.set("controller.ismc.lambda2", Value::Array(vec![Value::Float(100.0), Value::Float(200.0)])).unwrap();
        let ControllerSpec::Ismc(p) = sc.controller else { panic!() };
        assert_eq!(p.lambda2, [100.0, 200.0]);
        assert!(matches!(sc.set("nonsense", Value::Float(1.0)), Err(ScenarioError::Unknown(_))));
        assert_eq!(sc.set("k", Value::Float(-1.0)), Err(ScenarioError::Model(ModelError::Negative("k[0]"))));
        assert!(matches!(Scenario::by_name("ch9"), Err(ScenarioError::Unknown(_))));
    }
}
