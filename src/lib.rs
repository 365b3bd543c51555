#![doc = include_str!("../README.md")]
//!
//! This root crate re-exports the two core crates and hosts the workspace's integration
//! tests and benchmarks.

/// The controllers, closed loop and scenarios (`pm-control`, with `std`).
pub use pm_control as control;
/// The plant models (`pm-model`).
pub use pm_model as model;
