#![no_std]
#![doc = include_str!("../README.md")]

pub mod bench;
pub mod claims;
pub mod closed_loop;
#[cfg(feature = "toml")]
pub mod config;
pub mod error;
pub mod label;
#[cfg(feature = "lanes")]
pub mod lanes;
pub mod metrics;
#[cfg(feature = "toml")]
pub mod param_sweep;
pub mod record;
#[cfg(feature = "std")]
pub mod replay;
pub mod rig;
pub mod run;
pub mod scenario;
pub mod sweep;
#[cfg(feature = "toml")]
mod tape;

pub use error::ScenarioError;
pub use metrics::{MetricKey, MetricKind, MetricValue, Metrics};
pub use pm_control;
pub use pm_model;
pub use run::{run_scenario, Outcome};
pub use scenario::{ControllerKind, PlantKind, Scenario, ScenarioName};
