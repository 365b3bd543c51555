//! What a scenario must satisfy beyond its parts' constructors: values that each part would
//! accept but that make no sense together or cannot finish (docs/conventions.md, Bad input).
//! The cheap checks run every time a scenario is built; the path's reachability, which
//! samples the whole path, runs in [`Scenario::validate`].

use core::f64::consts::{FRAC_PI_2, PI};

use pm_model::error::check::within;
use pm_model::kinematics::Planar2Link;
use pm_model::path::SinusoidalPath;
use pm_model::ModelError;

use super::spec::{ControllerSpec, PlantSpec, ReferenceSpec, Scenario};
use crate::error::ScenarioError;

/// Most control periods one run may have (~4 minutes of computing at ~0.25 µs a period).
pub const MAX_PERIODS: f64 = 1e9;
/// Most RK4 steps per control period.
pub const MAX_SUBSTEPS: u32 = 10_000;
/// Most RK4 steps one run may take (periods × substeps).
pub const MAX_STEPS: f64 = 2e9;
/// Largest perturbation intensity (dBW): σ = 10⁶ rad/s², past anything a muscle produces and
/// short of overflowing `f32` in the loop.
pub const MAX_NOISE_DBW: f64 = 120.0;
/// Largest seed: every seed must be writable to a TOML file (a signed 64-bit integer).
pub const MAX_SEED: u64 = i64::MAX as u64;
/// Lowest gauge pressure a limit may have (kPa): vacuum.
pub const VACUUM_KPA: f64 = -101.325;
/// Most samples of the path checked for reachability (one per control period up to this).
const PATH_SAMPLES: usize = 1000;

fn finite(x: f64, name: &'static str) -> Result<(), ModelError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(ModelError::NonFinite(name))
    }
}

fn all_finite<const K: usize>(v: &[f64; K], name: &'static str) -> Result<(), ModelError> {
    v.iter().try_for_each(|x| finite(*x, name))
}

impl Scenario {
    /// The number of control periods `duration / dt` as asked, checked against the limits.
    pub fn checked_periods(&self) -> Result<usize, ScenarioError> {
        let sim = &self.sim;
        let periods = sim.duration / sim.dt;
        if !periods.is_finite() || periods > MAX_PERIODS {
            return Err(ScenarioError::TooLong { periods, limit: MAX_PERIODS });
        }
        if sim.substeps > MAX_SUBSTEPS {
            return Err(ModelError::OutOfBounds {
                parameter: "substeps",
                value: f64::from(sim.substeps),
                min: 1.0,
                max: f64::from(MAX_SUBSTEPS),
            }
            .into());
        }
        let steps = periods * f64::from(sim.substeps);
        if steps > MAX_STEPS {
            return Err(ScenarioError::TooManySteps { steps, periods, substeps: sim.substeps, limit: MAX_STEPS });
        }
        Ok(self.periods())
    }

    /// The checks every build runs (cheap: no loop over the run).
    pub(crate) fn check_cheap(&self) -> Result<(), ScenarioError> {
        let sim = &self.sim;
        if self.sim.seed > MAX_SEED {
            // In integers: as an f64, MAX_SEED + 1 reads as MAX_SEED.
            return Err(ScenarioError::Seed { seed: sim.seed });
        }
        if !sim.noise_dbw.is_nan() && sim.noise_dbw > MAX_NOISE_DBW {
            within(sim.noise_dbw, f64::NEG_INFINITY, MAX_NOISE_DBW, "noise_dbw")?;
        }
        self.checked_periods()?;
        if let Some(p) = sim.initial_position {
            all_finite(&p, "initial_position")?;
        }
        self.check_reference()?;
        self.check_plant()?;
        Ok(())
    }

    fn check_reference(&self) -> Result<(), ModelError> {
        match &self.reference {
            ReferenceSpec::Equilibrium => Ok(()),
            ReferenceSpec::Hold { position } => all_finite(position, "reference.hold.position"),
            ReferenceSpec::Sines(s) => {
                finite(s.center, "reference.sines.center")?;
                finite(s.amplitude, "reference.sines.amplitude")?;
                all_finite(&s.frequencies, "reference.sines.frequencies")
            }
            ReferenceSpec::PseudoSquare(s) => {
                within(s.frequency, 1e-6, 1e3, "reference.pseudo-square.frequency")?;
                finite(s.delay, "reference.pseudo-square.delay")
            }
            ReferenceSpec::Path(p) => {
                all_finite(&p.center, "reference.path.center")?;
                all_finite(&p.amplitude, "reference.path.amplitude")?;
                all_finite(&p.phase, "reference.path.phase")?;
                all_finite(&p.drift, "reference.path.drift")?;
                finite(p.omega, "reference.path.omega")
            }
        }
    }

    fn check_plant(&self) -> Result<(), ModelError> {
        match self.plant {
            PlantSpec::HangingMass { .. } => {
                // The chapter 5 study is of the unconstrained model (−∞ allowed); a finite limit
                // below vacuum is not a pressure, nor is an upper limit below vacuum.
                if let ControllerSpec::StateFeedback(p) = &self.controller {
                    if p.pressure_min.is_finite() {
                        within(p.pressure_min, VACUUM_KPA, f64::INFINITY, "pressure_min")?;
                    }
                    if !p.pressure_max.is_nan() {
                        within(p.pressure_max, VACUUM_KPA, f64::INFINITY, "pressure_max")?;
                    }
                }
                if let Some(p) = self.sim.initial_position {
                    finite(p[0], "initial_position")?;
                }
                Ok(())
            }
            // A limb's or arm's lower limit may lie far below vacuum: that is how a theorem study
            // says "never binds" (Theorem 1 is about the unclamped plant).
            PlantSpec::OneJoint { nominal_pressure, pressure_limits: [lo, hi], .. } => {
                within(nominal_pressure, lo, hi, "nominal_pressure")?;
                if let Some(p) = self.sim.initial_position {
                    within(p[0], 0.0, PI, "initial_position[0]")?;
                }
                Ok(())
            }
            PlantSpec::Arm2 { nominal_pressures: p0, pressure_limits: [lo, hi], .. } => {
                let names =
                    ["nominal_pressures[0]", "nominal_pressures[1]", "nominal_pressures[2]", "nominal_pressures[3]"];
                for (p, name) in p0.iter().zip(names) {
                    within(*p, lo, hi, name)?;
                }
                if let Some(p) = self.sim.initial_position {
                    within(p[0], -FRAC_PI_2, FRAC_PI_2, "initial_position[0]")?;
                    within(p[1], 0.0, PI, "initial_position[1]")?;
                }
                Ok(())
            }
        }
    }

    /// The path stays in the arm's workspace (and away from its singularity) over the run.
    pub(crate) fn check_path(&self) -> Result<(), ModelError> {
        let ReferenceSpec::Path(p) = &self.reference else { return Ok(()) };
        let path =
            SinusoidalPath { center: p.center, amplitude: p.amplitude, phase: p.phase, drift: p.drift, omega: p.omega };
        let periods = self.periods().max(1);
        let samples = periods.min(PATH_SAMPLES);
        // Sampled at the control instants t_k the loop evaluates (every period for runs of up
        // to PATH_SAMPLES periods).
        let horizon = self.sim.dt * (samples as f64) * (periods as f64 / samples as f64);
        Planar2Link::<f64>::default().check_path(&path, horizon, samples as u32)
    }

    /// [`Self::check_path`], remembering the last paths found reachable: loading the same
    /// scenario again (a script calling `simulate` in a loop, a tuner) does not sample its
    /// path again. Without `std` (no lock to share a memo) it is `check_path`.
    pub(crate) fn check_path_memoized(&self) -> Result<(), ModelError> {
        #[cfg(feature = "std")]
        if let ReferenceSpec::Path(p) = &self.reference {
            let key = reachable::key(p, self.sim.dt, self.periods());
            if reachable::contains(&key) {
                return Ok(());
            }
            self.check_path()?;
            reachable::insert(key);
            return Ok(());
        }
        self.check_path()
    }
}

/// The memo of [`Scenario::check_path_memoized`]: the exact inputs of the check (every bit of
/// the path, the period and the number of periods; the arm's links are the fixed
/// `Planar2Link::default()`) of the last paths that passed it. A failed check is not kept:
/// its error is found again, at the first unreachable sample.
#[cfg(feature = "std")]
mod reachable {
    extern crate std;
    use std::sync::Mutex;

    use pm_model::path::SinusoidalPath;

    /// Paths kept; the oldest is forgotten first.
    pub(super) const ENTRIES: usize = 16;

    /// `center, amplitude, phase, drift` (2 each), `omega`, `dt` (bits), periods.
    pub(super) type Key = [u64; 11];

    /// The keys in a ring, and the slot the next one goes to.
    static MEMO: Mutex<([Option<Key>; ENTRIES], usize)> = Mutex::new(([None; ENTRIES], 0));

    pub(super) fn key(p: &SinusoidalPath<f64>, dt: f64, periods: usize) -> Key {
        let [c, a, ph, d] = [p.center, p.amplitude, p.phase, p.drift].map(|v| v.map(f64::to_bits));
        [c[0], c[1], a[0], a[1], ph[0], ph[1], d[0], d[1], p.omega.to_bits(), dt.to_bits(), periods as u64]
    }

    // A lock poisoned by a panic elsewhere still holds whole keys (each is written in one
    // assignment): its contents are used as they are.
    pub(super) fn contains(key: &Key) -> bool {
        let memo = MEMO.lock().unwrap_or_else(|e| e.into_inner());
        memo.0.contains(&Some(*key))
    }

    pub(super) fn insert(key: Key) {
        let mut memo = MEMO.lock().unwrap_or_else(|e| e.into_inner());
        if memo.0.contains(&Some(key)) {
            return;
        }
        let at = memo.1;
        memo.0[at] = Some(key);
        memo.1 = (at + 1) % ENTRIES;
    }
}

#[cfg(all(test, feature = "std"))]
mod tests {
    extern crate std;

    use super::*;
    use crate::scenario::ScenarioName;

    /// The spline of figure 7.37 leaves the workspace between 5.5 s and 6 s.
    fn spline(duration: f64) -> Scenario {
        let mut sc = Scenario::builtin(ScenarioName::Ch7Spline);
        sc.sim.duration = duration;
        sc
    }

    #[test]
    fn the_memo_keeps_reachable_paths_and_answers_as_the_check_does() {
        let _one = serial();
        for _ in 0..3 {
            let ok = spline(5.5);
            assert_eq!(ok.check_path_memoized(), ok.check_path());
            assert!(reachable::contains(&reachable::key(
                &SinusoidalPath::<f64>::spline_7_37(),
                ok.sim.dt,
                ok.periods()
            )));
            // The same path over a longer run is another key: it is checked, and fails.
            let far = spline(6.0);
            assert_eq!(far.check_path(), Err(ModelError::Unreachable("path")));
            assert_eq!(far.check_path_memoized(), far.check_path());
            assert!(!reachable::contains(&reachable::key(
                &SinusoidalPath::<f64>::spline_7_37(),
                far.sim.dt,
                far.periods()
            )));
        }
    }

    #[test]
    fn one_bit_of_the_path_is_another_key() {
        let _one = serial();
        let mut sc = spline(5.5);
        assert!(sc.check_path_memoized().is_ok());
        // Moved out of reach by a centre far away: unreachable despite the memo of the spline.
        let ReferenceSpec::Path(p) = &mut sc.reference else { unreachable!("the spline is a path") };
        p.center[0] = 5.0;
        assert_eq!(sc.check_path_memoized(), Err(ModelError::Unreachable("path")));
        // And one bit changed gives another key.
        let base = SinusoidalPath::<f64>::spline_7_37();
        let mut nudged = base;
        nudged.omega = f64::from_bits(base.omega.to_bits() + 1);
        assert_ne!(reachable::key(&base, 0.01, 550), reachable::key(&nudged, 0.01, 550));
        assert_ne!(reachable::key(&base, 0.01, 550), reachable::key(&base, 0.01, 551));
    }

    #[test]
    fn the_memo_forgets_the_oldest_path_first() {
        let _one = serial();
        let base = SinusoidalPath::<f64>::spline_7_37();
        let keys: std::vec::Vec<_> =
            (0..=reachable::ENTRIES as u64).map(|i| reachable::key(&base, 0.01, 1_000_000 + i as usize)).collect();
        for k in &keys {
            reachable::insert(*k);
        }
        assert!(reachable::contains(keys.last().expect("keys")));
        assert!(!reachable::contains(&keys[0]), "{} newer keys pushed the first out", reachable::ENTRIES);
    }

    /// The memo is one per process and these tests read what they wrote: one at a time.
    static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

    fn serial() -> std::sync::MutexGuard<'static, ()> {
        SERIAL.lock().unwrap_or_else(|e| e.into_inner())
    }
}
