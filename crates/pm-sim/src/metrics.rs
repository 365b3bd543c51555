//! Closed-loop metrics, accumulated online by a [`Sink`] (no stored trajectory), and their
//! schema: every metric is declared once below, with its kind, unit and meaning; bindings and
//! reports read [`Metrics::KEYS`] and [`Metrics::get`] instead of naming fields again.
//!
//! Honest values (docs/conventions.md, Metrics): a run whose state became non-finite is
//! `diverged`, and its error metrics are `+∞`; a metrics window with no period in it (a run
//! no longer than its transient) gives `NaN` errors and `window_periods = 0`; never a 0 that
//! would read as perfect tracking.

use pm_control::ControlOutput;
use pm_model::muscle::{PRESSURE_MAX_KPA, PRESSURE_MIN_KPA};
use pm_model::Real;

use crate::closed_loop::{Sink, StepRecord};

/// What a metric holds.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum MetricKind {
    /// One `f64` per joint.
    PerJoint,
    /// One `f64`.
    Scalar,
    /// A count of periods.
    Count,
    /// A yes/no.
    Flag,
}

/// One metric's declaration.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct MetricKey {
    /// The key in every binding and file.
    pub name: &'static str,
    /// What it holds.
    pub kind: MetricKind,
    /// Unit (`{u}` is the joint unit: rad, or m for the hanging mass).
    pub unit: &'static str,
    /// One line of meaning.
    pub doc: &'static str,
}

/// A metric's value.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum MetricValue<'a> {
    /// Per joint.
    PerJoint(&'a [f64]),
    /// A scalar.
    Scalar(f64),
    /// A count.
    Count(usize),
    /// A flag.
    Flag(bool),
}

macro_rules! metric_type {
    (PerJoint) => {
        [f64; N]
    };
    (Scalar) => {
        f64
    };
    (Count) => {
        usize
    };
    (Flag) => {
        bool
    };
}

macro_rules! metric_value {
    (PerJoint, $v:expr) => {
        MetricValue::PerJoint(&$v[..])
    };
    (Scalar, $v:expr) => {
        MetricValue::Scalar($v)
    };
    (Count, $v:expr) => {
        MetricValue::Count($v)
    };
    (Flag, $v:expr) => {
        MetricValue::Flag($v)
    };
}

macro_rules! metrics {
    ($($(#[$attr:meta])* $name:ident: $kind:ident, $unit:literal, $doc:literal;)*) => {
        /// Metrics of one run, per joint where it applies. Times in seconds, errors in rad
        /// (m for the hanging mass), pressures in kPa.
        #[derive(Copy, Clone, Debug, PartialEq)]
        #[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
        pub struct Metrics<const N: usize> {
            $(#[doc = $doc] $(#[$attr])* pub $name: metric_type!($kind),)*
        }

        impl<const N: usize> Metrics<N> {
            /// Every metric, in the order of the struct.
            pub const KEYS: [MetricKey; [$(stringify!($name)),*].len()] = [
                $(MetricKey { name: stringify!($name), kind: MetricKind::$kind, unit: $unit, doc: $doc },)*
            ];

            /// The value of metric `name`, or `None` for an unknown name.
            pub fn get(&self, name: &str) -> Option<MetricValue<'_>> {
                match name {
                    $(stringify!($name) => Some(metric_value!($kind, self.$name)),)*
                    _ => None,
                }
            }
        }
    };
}

metrics! {
    transient: Scalar, "s", "start of the window after the transient over which max_error and rms_error run";
    #[cfg_attr(feature = "serde", serde(with = "arr"))]
    max_error: PerJoint, "{u}", "max |e| after the transient";
    #[cfg_attr(feature = "serde", serde(with = "arr"))]
    rms_error: PerJoint, "{u}", "RMS e after the transient";
    #[cfg_attr(feature = "serde", serde(with = "arr"))]
    max_error_total: PerJoint, "{u}", "max |e| over the whole run";
    #[cfg_attr(feature = "serde", serde(with = "arr"))]
    iae: PerJoint, "{u}·s", "integral of |e| over the whole run";
    #[cfg_attr(feature = "serde", serde(with = "arr"))]
    effort_rms: PerJoint, "kPa", "RMS of the command over the run";
    #[cfg_attr(feature = "serde", serde(with = "arr"))]
    chattering: PerJoint, "kPa/s", "total variation of the command per second";
    #[cfg_attr(feature = "serde", serde(with = "arr"))]
    time_at_joint_stop: PerJoint, "s", "time on a joint end stop";
    time_at_pressure_limit: Scalar, "s", "time any muscle's command was clamped to its limits";
    time_outside_valid_pressure: Scalar, "s", "time any applied pressure was outside 206.8–620.5 kPa";
    fault_periods: Count, "", "periods in which the controller reported a fault";
    reference_fault_periods: Count, "", "periods in which the reference was unreachable";
    window_periods: Count, "", "periods inside the metrics window (0: the errors are NaN)";
    periods: Count, "", "periods simulated";
    duration: Scalar, "s", "simulated time";
    diverged: Flag, "", "the state became non-finite and the run stopped (errors are +inf)";
}

impl<const N: usize> Metrics<N> {
    /// The sum over joints of `max_error`, the worst-run ranking key: `+∞` for a diverged
    /// run, which ranks worst of all; `f64::MAX` for an empty window (NaN errors), above
    /// every finite error and below every diverged run (a sweep of runs no longer than their
    /// transient still picks a diverged one as its worst).
    pub fn ranking_error(&self) -> f64 {
        let s: f64 = self.max_error.iter().sum();
        if self.diverged {
            f64::INFINITY
        } else if s.is_nan() {
            f64::MAX
        } else {
            s.min(f64::MAX)
        }
    }

    /// The metrics of `M` joints in this `N`, padded with zeros.
    pub fn widen<const K: usize>(&self) -> Metrics<K> {
        let w = |a: &[f64; N]| {
            let mut out = [0.0; K];
            for (o, v) in out.iter_mut().zip(a) {
                *o = *v;
            }
            out
        };
        Metrics {
            transient: self.transient,
            max_error: w(&self.max_error),
            rms_error: w(&self.rms_error),
            max_error_total: w(&self.max_error_total),
            iae: w(&self.iae),
            effort_rms: w(&self.effort_rms),
            chattering: w(&self.chattering),
            time_at_joint_stop: w(&self.time_at_joint_stop),
            time_at_pressure_limit: self.time_at_pressure_limit,
            time_outside_valid_pressure: self.time_outside_valid_pressure,
            fault_periods: self.fault_periods,
            reference_fault_periods: self.reference_fault_periods,
            window_periods: self.window_periods,
            periods: self.periods,
            duration: self.duration,
            diverged: self.diverged,
        }
    }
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
                if seq.next_element::<f64>()?.is_some() {
                    return Err(serde::de::Error::invalid_length(N + 1, &self));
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
    dt: f64,
    m: Metrics<N>,
    sq_error: [f64; N],
    sq_command: [f64; N],
    variation: [f64; N],
    limit_count: usize,
    invalid_count: usize,
    stop_count: [usize; N],
    last_command: Option<[f64; N]>,
}

impl<const N: usize> MetricsAccumulator<N> {
    /// An accumulator for period `dt` whose error window starts at `transient` seconds.
    pub fn new(dt: f64, transient: f64) -> Self {
        Self {
            dt,
            m: Metrics {
                transient,
                max_error: [0.0; N],
                rms_error: [0.0; N],
                max_error_total: [0.0; N],
                iae: [0.0; N],
                effort_rms: [0.0; N],
                chattering: [0.0; N],
                time_at_joint_stop: [0.0; N],
                time_at_pressure_limit: 0.0,
                time_outside_valid_pressure: 0.0,
                fault_periods: 0,
                reference_fault_periods: 0,
                window_periods: 0,
                periods: 0,
                duration: 0.0,
                diverged: false,
            },
            sq_error: [0.0; N],
            sq_command: [0.0; N],
            variation: [0.0; N],
            limit_count: 0,
            invalid_count: 0,
            stop_count: [0; N],
            last_command: None,
        }
    }

    /// The metrics so far; `diverged` marks a run whose state became non-finite.
    pub fn finish(&self, diverged: bool) -> Metrics<N> {
        let mut m = self.m;
        // Times from counts (exact multiples of dt, no accumulated rounding).
        let t = |count: usize| count as f64 * self.dt;
        m.time_at_pressure_limit = t(self.limit_count);
        m.time_outside_valid_pressure = t(self.invalid_count);
        let n = m.periods.max(1) as f64;
        let duration = t(m.periods);
        m.duration = duration;
        for i in 0..N {
            m.time_at_joint_stop[i] = t(self.stop_count[i]);
            m.effort_rms[i] = sqrt(self.sq_command[i] / n);
            m.chattering[i] = if duration > 0.0 { self.variation[i] / duration } else { 0.0 };
            if m.window_periods == 0 {
                m.max_error[i] = f64::NAN;
                m.rms_error[i] = f64::NAN;
            } else {
                m.rms_error[i] = sqrt(self.sq_error[i] / m.window_periods as f64);
            }
            if m.periods == 0 {
                m.max_error_total[i] = f64::NAN;
            }
        }
        m.diverged = diverged;
        if diverged {
            m.max_error = [f64::INFINITY; N];
            m.rms_error = [f64::INFINITY; N];
            m.max_error_total = [f64::INFINITY; N];
        }
        m
    }
}

fn sqrt(x: f64) -> f64 {
    <f64 as nalgebra::ComplexField>::sqrt(x)
}

/// What the metrics read of one period, reduced to `f64` and flags: what
/// [`MetricsAccumulator::record_period`] takes from a [`StepRecord`] or from a lane of
/// several runs stepped at once (`crate::lanes`), so that both accumulate the same way.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PeriodMetrics<const N: usize> {
    /// `t_k` (s).
    pub t: f64,
    /// Tracking error `θ − θ*` per joint, formed in the run's precision.
    pub error: [f64; N],
    /// The applied command per joint.
    pub command: [f64; N],
    /// Joints on an end stop at `t_k`.
    pub at_stop: [bool; N],
    /// Any muscle's set point was clamped to its limits.
    pub saturated: bool,
    /// Any applied pressure was outside the valid 206.8–620.5 kPa (compared in the run's
    /// precision, [`outside_valid_pressure`]).
    pub outside_valid_pressure: bool,
    /// The controller reported a fault.
    pub fault: bool,
    /// The reference was unreachable.
    pub reference_fault: bool,
}

/// Whether `p` is outside the valid pressures (with 1e-9 kPa of slack), in precision `T`.
#[inline(always)]
pub fn outside_valid_pressure<T: Real>(p: T) -> bool {
    let (lo, hi) = (T::lit(PRESSURE_MIN_KPA - 1e-9), T::lit(PRESSURE_MAX_KPA + 1e-9));
    (p < lo) | (p > hi)
}

impl<const N: usize> MetricsAccumulator<N> {
    /// Accumulates one period.
    #[inline(always)]
    pub fn record_period(&mut self, r: &PeriodMetrics<N>) {
        let in_window = r.t >= self.m.transient - 1e-9;
        if in_window {
            self.m.window_periods += 1;
        }
        for i in 0..N {
            let e = r.error[i];
            let ae = if e.is_finite() { e.abs() } else { f64::INFINITY };
            self.m.max_error_total[i] = self.m.max_error_total[i].max(ae);
            self.m.iae[i] += ae * self.dt;
            if in_window {
                self.m.max_error[i] = self.m.max_error[i].max(ae);
                self.sq_error[i] += e * e;
            }
            let c = r.command[i];
            self.sq_command[i] += c * c;
            if let Some(last) = self.last_command {
                self.variation[i] += (c - last[i]).abs();
            }
            if r.at_stop[i] {
                self.stop_count[i] += 1;
            }
        }
        self.last_command = Some(r.command);
        // Counted without branches: saturation comes and goes from one period to the next.
        self.limit_count += usize::from(r.saturated);
        self.invalid_count += usize::from(r.outside_valid_pressure);
        if r.fault {
            self.m.fault_periods += 1;
        }
        if r.reference_fault {
            self.m.reference_fault_periods += 1;
        }
        self.m.periods += 1;
    }
}

impl<T: Real, const N: usize, const M: usize, O: ControlOutput<T, N, M>> Sink<T, N, M, O> for MetricsAccumulator<N> {
    #[inline(always)]
    fn record(&mut self, r: &StepRecord<T, N, M, O>) {
        let a = r.output.actuation();
        self.record_period(&PeriodMetrics {
            t: r.t.to_f64(),
            error: core::array::from_fn(|i| (r.state.position[i] - r.reference.position[i]).to_f64()),
            command: core::array::from_fn(|i| a.command[i].to_f64()),
            at_stop: r.at_stop,
            saturated: a.saturated.iter().fold(false, |any, s| any | *s),
            outside_valid_pressure: a.pressures.iter().fold(false, |any, p| any | outside_valid_pressure(*p)),
            fault: !a.faults.is_empty(),
            reference_fault: r.reference_fault,
        });
    }
}
