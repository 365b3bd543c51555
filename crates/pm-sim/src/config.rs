//! Scenarios as TOML files, and overrides of scenario parameters by name (`toml` feature).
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

use std::borrow::Cow;
use std::format;
use std::string::{String, ToString};
use std::vec::Vec;

use toml::{Table, Value};

use crate::error::ScenarioError;
use crate::scenario::{Scenario, ScenarioName};
use pm_model::ModelError;

/// Why a scenario could not be loaded or changed.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ConfigError {
    /// The scenario was read but refused (a parameter, or parts that do not fit).
    Scenario(ScenarioError),
    /// The TOML (or value) could not be read; the message names the key.
    Parse(String),
    /// No such scenario or parameter.
    Unknown(String),
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Scenario(e) => write!(f, "{e}"),
            Self::Parse(m) | Self::Unknown(m) => f.write_str(&one_line(m)),
        }
    }
}

/// `message` on one line: its control characters written as escapes (`\n`). A message
/// quotes what the user wrote (a name, a TOML value) and must stay one line all the same:
/// the CLI prints it after `pmctl: error: `.
pub fn one_line(message: &str) -> Cow<'_, str> {
    if !message.chars().any(char::is_control) {
        return Cow::Borrowed(message);
    }
    let mut out = String::with_capacity(message.len() + 8);
    for c in message.chars() {
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

impl std::error::Error for ConfigError {}

impl From<ScenarioError> for ConfigError {
    fn from(e: ScenarioError) -> Self {
        Self::Scenario(e)
    }
}

impl From<ModelError> for ConfigError {
    fn from(e: ModelError) -> Self {
        Self::Scenario(ScenarioError::Param(e))
    }
}

pub(crate) const SIM_KEYS: [&str; 6] = ["duration", "dt", "substeps", "transient", "seed", "noise_dbw"];

/// The rig's tables ([`Scenario::set_table`] replaces one whole).
pub const RIG_TABLES: [&str; 5] = ["sensor", "valve", "faults", "supervisor", "switch"];

impl Scenario {
    /// Parses a TOML scenario and validates it. Errors name the key; every array must have
    /// exactly the length of its field (a longer one is an error, never silently cut).
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let sc: Scenario = toml::from_str(text).map_err(|e| parse_error(text, &e))?;
        let given: Value = toml::from_str(text).map_err(|e| parse_error(text, &e))?;
        let canonical = Value::try_from(sc).map_err(|e| ConfigError::Parse(e.to_string()))?;
        same_shape(&given, &canonical, "")?;
        sc.validate()?;
        Ok(sc)
    }

    /// A scenario from a TOML value tree (a Python dict), as strictly as [`Self::from_toml`].
    pub fn from_value(value: Value) -> Result<Self, ConfigError> {
        let text = toml::to_string(&value).map_err(|e| ConfigError::Parse(format!("bad scenario: {e}")))?;
        // Line numbers of the generated text mean nothing to the caller: keep the key's line.
        Self::from_toml(&text).map_err(|e| match e {
            ConfigError::Parse(m) => {
                let m = match m.split_once(": ") {
                    Some((head, rest)) if head.starts_with("line ") => rest.to_string(),
                    _ => m,
                };
                ConfigError::Parse(format!("bad scenario: {m}"))
            }
            other => other,
        })
    }

    /// The scenario as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// A built-in by name, or an error listing the names.
    pub fn by_name(name: &str) -> Result<Self, ConfigError> {
        ScenarioName::parse(name).map(Scenario::builtin).ok_or_else(|| {
            let names: Vec<&str> = ScenarioName::ALL.iter().map(|n| n.as_str()).collect();
            ConfigError::Unknown(format!("unknown scenario `{name}`; built-ins: {}", names.join(", ")))
        })
    }

    /// Sets one parameter by name (see the module docs) and validates the result.
    pub fn set(&mut self, key: &str, value: Value) -> Result<(), ConfigError> {
        let mut root = Value::try_from(*self).map_err(|e| ConfigError::Parse(e.to_string()))?;
        let path = resolve(&root, key)?;
        let slot = lookup_mut(&mut root, &path).ok_or_else(|| unknown(key))?;
        *slot = coerce(slot, value, key)?;
        let sc: Scenario = root
            .try_into()
            .map_err(|e: toml::de::Error| ConfigError::Parse(format!("bad value for `{key}`: {}", e.message())))?;
        sc.validate_parts()?;
        *self = sc;
        Ok(())
    }

    /// Replaces one of the rig's tables ([`RIG_TABLES`]): `sensor`, `valve`, `supervisor`
    /// and `switch` take a table (an empty one for the defaults), `faults` a list of fault
    /// tables (empty: none). The result is validated.
    pub fn set_table(&mut self, key: &str, value: Value) -> Result<(), ConfigError> {
        if !RIG_TABLES.contains(&key) {
            return Err(ConfigError::Unknown(format!(
                "unknown table `{key}`; the rig's tables: {}",
                RIG_TABLES.join(", ")
            )));
        }
        match (&value, key) {
            (Value::Array(_), "faults") => {}
            (Value::Table(_), k) if k != "faults" => {}
            (_, "faults") => return Err(ConfigError::Parse("`faults` must be a list of fault tables".into())),
            _ => return Err(ConfigError::Parse(format!("`{key}` must be a table"))),
        }
        let mut root = Value::try_from(*self).map_err(|e| ConfigError::Parse(e.to_string()))?;
        let table = root.as_table_mut().ok_or_else(|| ConfigError::Parse("the scenario is not a table".into()))?;
        table.insert(key.to_string(), value);
        let sc: Scenario = root
            .try_into()
            .map_err(|e: toml::de::Error| ConfigError::Parse(format!("bad `{key}`: {}", e.message().trim())))?;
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

/// A TOML error on one line: the line number and text it points at, and the message.
fn parse_error(text: &str, e: &toml::de::Error) -> ConfigError {
    let message = e.message().trim();
    match e.span() {
        Some(span) => {
            let start = span.start.min(text.len());
            let line_no = text[..start].matches('\n').count() + 1;
            let line = text.lines().nth(line_no - 1).unwrap_or("").trim();
            ConfigError::Parse(format!("line {line_no}: `{line}`: {message}"))
        }
        None => ConfigError::Parse(message.to_string()),
    }
}

/// Every array of `given` has the length of the same array in `canonical` (what the scenario
/// read from it writes back).
fn same_shape(given: &Value, canonical: &Value, path: &str) -> Result<(), ConfigError> {
    match (given, canonical) {
        (Value::Table(g), Value::Table(c)) => {
            for (k, v) in g {
                if let Some(cv) = c.get(k) {
                    let sub = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
                    same_shape(v, cv, &sub)?;
                }
            }
            Ok(())
        }
        (Value::Array(g), Value::Array(c)) => {
            if g.len() != c.len() {
                return Err(ConfigError::Parse(format!("`{path}` needs {} values, got {}", c.len(), g.len())));
            }
            for (i, (gv, cv)) in g.iter().zip(c).enumerate() {
                same_shape(gv, cv, &format!("{path}[{i}]"))?;
            }
            Ok(())
        }
        _ => Ok(()),
    }
}

fn unknown(key: &str) -> ConfigError {
    ConfigError::Unknown(format!("unknown parameter `{key}`"))
}

fn resolve(root: &Value, key: &str) -> Result<Vec<String>, ConfigError> {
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
                return Err(ConfigError::Unknown(format!(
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
fn coerce(old: &Value, value: Value, key: &str) -> Result<Value, ConfigError> {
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
                return Err(ConfigError::Parse(format!("`{key}` needs {} values, got {}", items.len(), new.len())));
            }
            let mut out = Vec::with_capacity(new.len());
            for (i, (o, n)) in items.iter().zip(new).enumerate() {
                // A nested array (a matrix such as `gain`) names the row whose length is wrong.
                out.push(coerce(o, n, &format!("{key}[{i}]"))?);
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
        assert_eq!(Scenario::from_toml(&bad).unwrap_err(), ConfigError::from(ModelError::NotPositive("dt")));
    }

    #[test]
    fn arrays_longer_than_their_field_are_refused() {
        let text = Scenario::builtin(ScenarioName::Ch8Circle).to_toml();
        let bad = text.replacen("k = [50.0, 50.0]", "k = [50.0, 50.0, 50.0]", 1);
        assert_ne!(bad, text);
        let err = Scenario::from_toml(&bad).unwrap_err().to_string();
        assert!(err.contains("controller.ismc.gain.constant.k") && err.contains("needs 2 values, got 3"), "{err}");
        let typo = text.replacen("phase = [", "phase = [-0,7754, ", 1);
        assert_ne!(typo, text);
        let err = Scenario::from_toml(&typo).unwrap_err().to_string();
        assert!(err.contains("reference.path.phase") && err.contains("got 4"), "{err}");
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
        assert_eq!(p.gain, pm_control::GainLaw::Constant { k: [40.0, 40.0] });
        sc.set("controller.ismc.lambda2", Value::Array(vec![Value::Float(100.0), Value::Float(200.0)])).unwrap();
        let ControllerSpec::Ismc(p) = sc.controller else { panic!() };
        assert_eq!(p.lambda2, [100.0, 200.0]);
        assert!(matches!(sc.set("nonsense", Value::Float(1.0)), Err(ConfigError::Unknown(_))));
        assert_eq!(sc.set("k", Value::Float(-1.0)), Err(ConfigError::from(ModelError::Negative("k[0]"))));
        assert!(matches!(Scenario::by_name("ch9"), Err(ConfigError::Unknown(_))));
    }
}
