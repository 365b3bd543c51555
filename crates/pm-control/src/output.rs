//! What every controller step returns: the command, the pressures after allocation,
//! and the diagnostics that plots need (the `pid` crate's `ControlOutput` idea).

use nalgebra::SVector;
use pm_model::Real;

/// Conditions a step detected and handled. Several may be set at once.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Default, Hash)]
pub struct Faults(pub u8);

impl Faults {
    /// No fault.
    pub const NONE: Self = Self(0);
    /// The measurement was not finite: the previous command was held.
    pub const NON_FINITE_MEASUREMENT: Self = Self(1);
    /// The reference was not finite: the previous command was held.
    pub const NON_FINITE_REFERENCE: Self = Self(1 << 1);
    /// The model's input gain (`b̂` or `Ĝ`) was (near) singular: floored or held.
    pub const GAIN_FLOOR: Self = Self(1 << 2);
    /// The computed command was not finite (overflow): the previous command was held.
    pub const NON_FINITE_COMMAND: Self = Self(1 << 3);
    /// An integrator was frozen by anti-windup this step.
    pub const INTEGRATOR_FROZEN: Self = Self(1 << 4);

    /// `true` if no flag is set.
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// `true` if every flag of `other` is set.
    pub const fn contains(self, other: Self) -> bool {
        self.0 & other.0 == other.0
    }

    /// `true` if the step fell back to a held command.
    pub const fn held_command(self) -> bool {
        self.0 & (Self::NON_FINITE_MEASUREMENT.0 | Self::NON_FINITE_REFERENCE.0 | Self::NON_FINITE_COMMAND.0) != 0
    }

    /// Adds the flags of `other`.
    pub fn insert(&mut self, other: Self) {
        self.0 |= other.0;
    }
}

impl core::ops::BitOr for Faults {
    type Output = Self;
    fn bitor(self, rhs: Self) -> Self {
        Self(self.0 | rhs.0)
    }
}

/// One controller step for `N` joints driving `M` muscles.
///
/// The parts that a controller does not have are zero (for example `integral` for the
/// plain sliding mode, `surface` for PID).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ControlOutput<T: Real, const N: usize, const M: usize> {
    /// Commanded differential pressure `Δp` per joint (or pressure for a lone muscle), kPa.
    pub command: SVector<T, N>,
    /// Pressures to apply, after antagonistic allocation and clamping, kPa.
    pub pressures: [T; M],
    /// Which muscles' commands were outside the pressure limits.
    pub saturated: [bool; M],
    /// Sliding surface `s` (SMC, FSMC: `ė + λe`; ISMC: (8.5)).
    pub surface: SVector<T, N>,
    /// Equivalent-control part `U_EQ` (kPa); PID: proportional part.
    pub equivalent: SVector<T, N>,
    /// Switching part `U_SW` (kPa), after the low-pass filter for ISMC; PID: derivative part.
    pub switching: SVector<T, N>,
    /// Surface bandwidth `λ` in use (the fuzzy `λ_f` for FSMC).
    pub bandwidth: SVector<T, N>,
    /// Robustness gain `k` in use.
    pub gain: SVector<T, N>,
    /// Integral state (`λ2·∫e` for ISMC; the integral part for PID), same units as the surface or command.
    pub integral: SVector<T, N>,
    /// What the step detected.
    pub faults: Faults,
}

impl<T: Real, const N: usize, const M: usize> ControlOutput<T, N, M> {
    /// All-zero diagnostics for the given command and pressures.
    pub fn new(command: SVector<T, N>, pressures: [T; M], saturated: [bool; M]) -> Self {
        Self {
            command,
            pressures,
            saturated,
            surface: SVector::zeros(),
            equivalent: SVector::zeros(),
            switching: SVector::zeros(),
            bandwidth: SVector::zeros(),
            gain: SVector::zeros(),
            integral: SVector::zeros(),
            faults: Faults::NONE,
        }
    }
}
