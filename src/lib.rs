//! pmctl
pub use pm_control as control;
pub use pm_model as model;
