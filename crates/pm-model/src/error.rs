//! The typed error of every constructor, `Copy` and `Display` without `std`.

use core::fmt;

/// Why a parameter set was refused. Each variant names the offending parameter.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum ModelError {
    /// A parameter is NaN or infinite.
    NonFinite(&'static str),
    /// A parameter that must be strictly positive is zero or negative.
    NotPositive(&'static str),
    /// A parameter that must be non-negative is negative.
    Negative(&'static str),
    /// A `[min, max]` range has `min > max` (or an empty interior where one is needed).
    InvertedLimits(&'static str),
    /// A parameter lies outside the range in which the model is defined.
    OutOfRange(&'static str),
    /// An end-effector point (or path) lies outside the reachable workspace.
    Unreachable(&'static str),
    /// A matrix that must be invertible (control gain `G`, Jacobian) is singular.
    Singular(&'static str),
}

impl ModelError {
    /// The name of the parameter (or quantity) the error is about.
    pub const fn parameter(&self) -> &'static str {
        match *self {
            Self::NonFinite(p)
            | Self::NotPositive(p)
            | Self::Negative(p)
            | Self::InvertedLimits(p)
            | Self::OutOfRange(p)
            | Self::Unreachable(p)
            | Self::Singular(p) => p,
        }
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NonFinite(p) => write!(f, "`{p}` must be finite"),
            Self::NotPositive(p) => write!(f, "`{p}` must be strictly positive"),
            Self::Negative(p) => write!(f, "`{p}` must not be negative"),
            Self::InvertedLimits(p) => write!(f, "`{p}`: lower limit is above the upper limit"),
            Self::OutOfRange(p) => write!(f, "`{p}` is outside the range where the model is valid"),
            Self::Unreachable(p) => write!(f, "`{p}` is outside the reachable workspace"),
            Self::Singular(p) => write!(f, "`{p}` is singular: control authority is lost"),
        }
    }
}

#[cfg(feature = "std")]
extern crate std;

#[cfg(feature = "std")]
impl std::error::Error for ModelError {}

/// Checks shared by the constructors.
pub(crate) mod check {
    use super::ModelError;
    use crate::Real;

    pub fn finite<T: Real>(x: T, name: &'static str) -> Result<T, ModelError> {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(ModelError::NonFinite(name))
        }
    }

    pub fn positive<T: Real>(x: T, name: &'static str) -> Result<T, ModelError> {
        if finite(x, name)? > T::zero() {
            Ok(x)
        } else {
            Err(ModelError::NotPositive(name))
        }
    }

    pub fn non_negative<T: Real>(x: T, name: &'static str) -> Result<T, ModelError> {
        if finite(x, name)? >= T::zero() {
            Ok(x)
        } else {
            Err(ModelError::Negative(name))
        }
    }
}
