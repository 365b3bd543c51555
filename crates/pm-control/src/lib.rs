#![no_std]
#![doc = include_str!("../README.md")]

pub mod allocate;
mod arm_model;
pub mod closed_loop;
#[cfg(feature = "std")]
pub mod config;
pub mod controller;
pub mod fuzzy;
pub mod ismc;
pub mod label;
pub mod metrics;
pub mod output;
mod params;
pub mod pid;
pub mod scenario;
pub mod sliding2;
pub mod smc1;
pub mod state_feedback;

pub use arm_model::GainLaw;
pub use controller::{CommandMemory, Controller};
pub use ismc::{AntiWindup, IntegralSmc, IsmcParams};
pub use output::{ControlOutput, Faults};
pub use pid::{Pid, PidJointParams, PidParams};
pub use pm_model;
/// Joint references (moved to `pm-model`; re-exported for convenience).
pub use pm_model::reference;
pub use pm_model::{ModelError, Real};
pub use sliding2::{BandwidthLaw, FuzzyBandwidthParams, SlidingMode2, SlidingModeParams};
pub use smc1::{Smc1, Smc1Params};
pub use state_feedback::{StateFeedback, StateFeedbackParams};
