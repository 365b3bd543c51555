//! Closed-loop metrics, accumulated online by a [`Sink`] (no stored trajectory).

use pm_model::muscle::{PRESSURE_MAX_KPA, PRESSURE_MIN_KPA};
use pm_model::Real;

use crate::closed_loop::{Sink, StepRecord};

/// Metrics of one run, per joint where it applies. Times in seconds, errors in rad
/// (m for the hanging mass), pressures in kPa.
#[derive(Copy, Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Metrics<const N: usize> {
    /// Start of the window after the transient over which `max_error` and `rms_error` run.
    pub transient: f64,
    /// `max |e|` for `t ≥ transient`.
    #[cfg_attr(feature = "serde", serde(with = "arr"))]
    pub max_error: [f64; N],
    /// RMS of `e` for `t ≥ transient`.
    #[cfg_attr(feature = "serde", serde(with = "arr"))]
    pub rms_error: [f64; N],
    /// `max |e|` over the whole run.
    #[cfg_attr(feature = "serde", serde(with = "arr"))]
    pub max_error_total: [f64; N],
    /// Integral of `|e|` over the whole run (IAE).
    #[cfg_attr(feature = "serde", serde(with = "arr"))]
    pub iae: [f64; N],
    /// Control effort: RMS of the command `Δp` over the run.
    #[cfg_attr(feature = "serde", serde(with = "arr"))]
    pub effort_rms: [f64; N],
    /// Chattering: total variation of `Δp` per second, `Σ|Δp_k − Δp_{k−1}| / T`.
    #[cfg_attr(feature = "serde", serde(with = "arr"))]
    pub chattering: [f64; N],
    /// Time any muscle's command was clamped to its limits.
    pub time_at_pressure_limit: f64,
    /// Time any applied pressure was outside the model's valid 206.8–620.5 kPa.
    pub time_outside_valid_pressure: f64,
    /// Time each joint spent on an end stop (outside the valid joint range).
    #[cfg_attr(feature = "serde", serde(with = "arr"))]
    pub time_at_joint_stop: [f64; N],
    /// Periods in which the controller reported any fault.
    pub fault_periods: usize,
    /// Periods in which the reference was unreachable.
    pub reference_fault_periods: usize,
    /// Periods simulated.
    pub periods: usize,
    /// Simulated time.
    pub duration: f64,
}

#[cfg(feature = "serde")]
mod arr {
    use serde::{Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer, const N: usize>(v: &[f64; N], s: S) -> Result<S::Ok, S::Error> {
        v.as_slice().serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
        struct V<const N: usize>;
        impl<'de, const N: usize> serde::de::Visitor<'de> for V<N> {
            type Value = [f64; N];
            fn expecting(&self, f: &mut core::fmt::Formatter) -> core::fmt::Result {
                write!(f, "an array of {N} numbers")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut out = [0.0; N];
                for (i, o) in out.iter_mut().enumerate() {
                    *o = seq.next_element()?.ok_or_else(|| serde::de::Error::invalid_length(i, &self))?;
                }
                Ok(out)
            }
        }
        d.deserialize_seq(V::<N>)
    }
}

/// Accumulates [`Metrics`] from the records of a run (in `f64` whatever `T`).
#[derive(Copy, Clone, Debug)]
pub struct MetricsAccumulator<const N: usize> {
    transient: f64,
    dt: f64,
    m: Metrics<N>,
    sq_error: [f64; N],
    sq_command: [f64; N],
    window_count: usize,
    limit_count: usize,
    invalid_count: usize,
    stop_count: [usize; N],
    last_command: Option<[f64; N]>,
}

impl<const N: usize> MetricsAccumulator<N> {
    /// An accumulator for period `dt` whose error window starts at `transient` seconds.
    pub fn new(dt: f64, transient: f64) -> Self {
        Self {
            transient,
            dt,
            m: Metrics {
                transient,
                max_error: [0.0; N],
                rms_error: [0.0; N],
                max_error_total: [0.0; N],
                iae: [0.0; N],
                effort_rms: [0.0; N],
                chattering: [0.0; N],
                time_at_pressure_limit: 0.0,
                time_outside_valid_pressure: 0.0,
                time_at_joint_stop: [0.0; N],
                fault_periods: 0,
                reference_fault_periods: 0,
                periods: 0,
                duration: 0.0,
            },
            sq_error: [0.0; N],
            sq_command: [0.0; N],
            window_count: 0,
            limit_count: 0,
            invalid_count: 0,
            stop_count: [0; N],
            last_command: None,
        }
    }

    /// The metrics so far.
    pub fn finish(&self) -> Metrics<N> {
        let mut m = self.m;
        // Times from counts (exact multiples of dt, no accumulated rounding).
        let t = |count: usize| count as f64 * self.dt;
        m.time_at_pressure_limit = t(self.limit_count);
        m.time_outside_valid_pressure = t(self.invalid_count);
        for i in 0..N {
            m.time_at_joint_stop[i] = t(self.stop_count[i]);
        }
        let n = m.periods.max(1) as f64;
        let w = self.window_count.max(1) as f64;
        let duration = m.periods as f64 * self.dt;
        m.duration = duration;
        for i in 0..N {
            m.rms_error[i] = libm_sqrt(self.sq_error[i] / w);
            m.effort_rms[i] = libm_sqrt(self.sq_command[i] / n);
            m.chattering[i] = if duration > 0.0 { self.m.chattering[i] / duration } else { 0.0 };
        }
        m
    }
}

fn libm_sqrt(x: f64) -> f64 {
    <f64 as nalgebra::ComplexField>::sqrt(x)
}

impl<T: Real, const N: usize, const M: usize> Sink<T, N, M> for MetricsAccumulator<N> {
    fn record(&mut self, r: &StepRecord<T, N, M>) {
        let t = r.t.to_f64();
        let in_window = t >= self.transient - 1e-9;
        if in_window {
            self.window_count += 1;
        }
        let mut command = [0.0; N];
        for i in 0..N {
            let e = (r.state.position[i] - r.reference.position[i]).to_f64();
            let ae = if e.is_finite() { e.abs() } else { f64::INFINITY };
            self.m.max_error_total[i] = self.m.max_error_total[i].max(ae);
            self.m.iae[i] += ae * self.dt;
            if in_window {
                self.m.max_error[i] = self.m.max_error[i].max(ae);
                self.sq_error[i] += e * e;
            }
            let c = r.output.command[i].to_f64();
            command[i] = c;
            self.sq_command[i] += c * c;
            if let Some(last) = self.last_command {
                self.m.chattering[i] += (c - last[i]).abs();
            }
            if r.at_stop[i] {
                self.stop_count[i] += 1;
            }
        }
        self.last_command = Some(command);
        if r.output.saturated.iter().any(|s| *s) {
            self.limit_count += 1;
        }
        let (lo, hi) = (T::lit(PRESSURE_MIN_KPA - 1e-9), T::lit(PRESSURE_MAX_KPA + 1e-9));
        if r.output.pressures.iter().any(|p| *p < lo || *p > hi) {
            self.invalid_count += 1;
        }
        if !r.output.faults.is_empty() {
            self.m.fault_periods += 1;
        }
        if r.reference_fault {
            self.m.reference_fault_periods += 1;
        }
        self.m.periods += 1;
    }
}
