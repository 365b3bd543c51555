//! The trajectory recorder: a [`Sink`] that writes every period's row into buffers the
//! caller owns (numpy arrays in the binding, `Vec`s in tests), heap-free.

use nalgebra::Vector2;
use pm_model::{Inflation, Real};

use super::diagnostics::Diagnostics;
use super::layout::Layout;
use super::schema::ColumnId;
use crate::closed_loop::{Sink, StepRecord};
use crate::error::ScenarioError;
use crate::scenario::ArmPair;

/// Floats of the trajectory and loop columns at the start of every row: `t`, then `theta`,
/// `dtheta`, `theta_measured`, `dtheta_estimated`, `theta_ref`, `dtheta_ref`,
/// `ddtheta_ref`, `error`, `command`, `perturbation` (one per joint each), `pressure`,
/// `valve_pressure`, `heat_scale` (one per muscle each): the schema's order, in which
/// [`Layout::new`] places them.
const fn trajectory_floats(joints: usize, muscles: usize) -> usize {
    1 + 10 * joints + 3 * muscles
}

/// Bytes of a row: `saturated` (one per muscle), `faults`, `at_stop` (one per joint),
/// `reference_fault`, then with a rig `fault_active` and `switched`.
const fn flag_bytes(joints: usize, muscles: usize, rig: bool) -> usize {
    muscles + 1 + joints + 1 + if rig { 2 } else { 0 }
}

/// Floats of the model comparison after the controller's columns: `a_hat`, `a` (one per
/// joint each), `g_hat`, `g` (joints × joints each).
const fn comparison_floats(joints: usize) -> usize {
    2 * joints + 2 * joints * joints
}

/// Writes the rows of a run into `floats` (`rows × layout.floats`) and `flags`
/// (`rows × layout.flags`), row `k` for period `k`.
///
/// A row is written front to back in the schema's order with straight-line code: one
/// length check per row and buffer, the columns at offsets the compiler knows.
pub struct Recorder<'a, T: Real> {
    layout: Layout,
    floats: &'a mut [f64],
    flags: &'a mut [u8],
    rows: usize,
    /// The layout has the model comparison columns.
    comparison: bool,
    /// The layout has the rig's columns.
    rig: bool,
    arms: Option<ArmPair<'a, T>>,
    written: usize,
    stop: Option<&'a mut dyn FnMut() -> bool>,
}

impl<'a, T: Real> Recorder<'a, T> {
    /// A recorder of `rows` periods in the given buffers; `arms` enables the model
    /// comparison columns if the layout has them.
    pub fn new(
        layout: Layout,
        rows: usize,
        floats: &'a mut [f64],
        flags: &'a mut [u8],
        arms: Option<ArmPair<'a, T>>,
    ) -> Result<Self, ScenarioError> {
        let need = |w: usize| rows.checked_mul(w);
        if need(layout.floats) != Some(floats.len()) || need(layout.flags) != Some(flags.len()) {
            return Err(ScenarioError::TooLong {
                periods: rows as f64,
                limit: (floats.len() / layout.floats.max(1)) as f64,
            });
        }
        let comparison = layout.slot(ColumnId::AHat).is_some();
        let rig = layout.slot(ColumnId::FaultActive).is_some();
        Ok(Self { layout, floats, flags, rows, comparison, rig, arms, written: 0, stop: None })
    }

    /// Asks `stop` every few thousand periods whether to end the run early.
    pub fn with_stop(mut self, stop: &'a mut dyn FnMut() -> bool) -> Self {
        self.stop = Some(stop);
        self
    }

    /// Rows written so far (the periods simulated).
    pub fn rows_written(&self) -> usize {
        self.written
    }

    /// The layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }
}

/// The unwritten rest of a row; each `put` fills the next `K` values. On a row too short
/// for them (which the row's length check rules out) it writes nothing.
struct Cursor<'r, V>(&'r mut [V]);

impl<V> Cursor<'_, V> {
    #[inline(always)]
    fn put<X: Copy, const K: usize>(&mut self, values: &[X], convert: impl Fn(X) -> V) {
        if let Some((head, tail)) = core::mem::take(&mut self.0).split_first_chunk_mut::<K>() {
            for (d, x) in head.iter_mut().zip(values) {
                *d = convert(*x);
            }
            self.0 = tail;
        }
    }
}

#[inline(always)]
fn f<T: Real>(x: T) -> f64 {
    x.to_f64()
}

impl<T: Real, const N: usize, const M: usize, O: Diagnostics<T, N, M>> Sink<T, N, M, O> for Recorder<'_, T> {
    // Always inlined into the loop: the row is stored from the registers the step left its
    // values in; called out of line, the period's record is first built in memory.
    #[inline(always)]
    fn record(&mut self, r: &StepRecord<T, N, M, O>) {
        let k = r.k;
        let (fw, bw) = (self.layout.floats, self.layout.flags);
        // Constants of this plant and controller: the row's parts.
        let own = trajectory_floats(N, M);
        let controller = O::COLUMNS.len() * N;
        let tail = if self.comparison { comparison_floats(N) } else { 0 };
        if k >= self.rows || fw != own + controller + tail || bw != flag_bytes(N, M, self.rig) {
            return;
        }
        let a = r.output.actuation();
        let Some(row) = self.floats.get_mut(k * fw..(k + 1) * fw) else { return };
        let Some((head, rest)) = row.split_at_mut_checked(own) else { return };
        let Some((ctrl, cmp)) = rest.split_at_mut_checked(controller) else { return };
        let mut w = Cursor(head);
        w.put::<T, 1>(&[r.t], f);
        w.put::<T, N>(r.state.position.as_slice(), f);
        w.put::<T, N>(r.state.velocity.as_slice(), f);
        w.put::<T, N>(r.measured.position.as_slice(), f);
        w.put::<T, N>(r.measured.velocity.as_slice(), f);
        w.put::<T, N>(r.reference.position.as_slice(), f);
        w.put::<T, N>(r.reference.velocity.as_slice(), f);
        w.put::<T, N>(r.reference.acceleration.as_slice(), f);
        w.put::<T, N>((r.state.position - r.reference.position).as_slice(), f);
        w.put::<T, N>(a.command.as_slice(), f);
        w.put::<T, N>(r.perturbation.as_slice(), f);
        w.put::<T, M>(&a.pressures, f);
        w.put::<T, M>(&r.delivered, f);
        w.put::<T, M>(&r.heat_scale, f);
        r.output.write(ctrl);
        if let (true, Some(arms), true) = (self.comparison, &self.arms, N == 2 && M == 4) {
            compare(cmp, arms, r);
        }
        let Some(row) = self.flags.get_mut(k * bw..(k + 1) * bw) else { return };
        let mut b = Cursor(row);
        b.put::<bool, M>(&a.saturated, u8::from);
        b.put::<u8, 1>(&[a.faults.0], |x| x);
        b.put::<bool, N>(&r.at_stop, u8::from);
        b.put::<bool, 1>(&[r.reference_fault], u8::from);
        if self.rig {
            b.put::<u8, 1>(&[r.rig_faults], |x| x);
            b.put::<bool, 1>(&[r.output.switched()], u8::from);
        }
        self.written = self.written.max(k + 1);
    }

    #[inline]
    fn interrupted(&mut self) -> bool {
        self.stop.as_mut().is_some_and(|f| f())
    }
}

/// `â, a, Ĝ, G` of both arms at the measured state and the simulated muscles' statuses of
/// this period (figures 22–23), into the row's comparison columns. Out of line: runs
/// without the comparison do not carry its code in the loop.
#[inline(never)]
fn compare<T: Real, const N: usize, const M: usize, O>(
    row: &mut [f64],
    arms: &ArmPair<'_, T>,
    r: &StepRecord<T, N, M, O>,
) {
    let (q, qd) = (&r.state.position, &r.state.velocity);
    let (q, qd) = (Vector2::new(q[0], q[1]), Vector2::new(qd[0], qd[1]));
    let mut st = [Inflation::Inflating; 4];
    for (s, v) in st.iter_mut().zip(r.status.iter()) {
        *s = *v;
    }
    let est = arms.model.affine(&q, &qd, &st);
    let tru = arms.plant.affine(&q, &qd, &st);
    let row_major = |g: &nalgebra::Matrix2<T>| [g[(0, 0)], g[(0, 1)], g[(1, 0)], g[(1, 1)]];
    let mut w = Cursor(row);
    w.put::<T, 2>(est.a.as_slice(), f);
    w.put::<T, 2>(tru.a.as_slice(), f);
    w.put::<T, 4>(&row_major(&est.g), f);
    w.put::<T, 4>(&row_major(&tru.g), f);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::layout::{Buffer, Slot};
    use crate::record::schema::{Group, COLUMNS};

    /// Where the writer puts each column (buffer, offset, width), in the order it writes them.
    fn written_order(
        joints: usize,
        muscles: usize,
        controller: &[ColumnId],
        compare: bool,
        rig: bool,
    ) -> [Option<Slot>; COLUMNS.len()] {
        let mut out = [None; COLUMNS.len()];
        let (mut fo, mut bo) = (0, 0);
        let mut put = |id: ColumnId, buffer: Buffer, width: usize| {
            let at = match buffer {
                Buffer::Floats => &mut fo,
                Buffer::Flags => &mut bo,
            };
            out[id as usize] = Some(Slot { buffer, offset: *at, width });
            *at += width;
        };
        use ColumnId as C;
        put(C::T, Buffer::Floats, 1);
        for id in [
            C::Theta,
            C::Dtheta,
            C::ThetaMeasured,
            C::DthetaEstimated,
            C::ThetaRef,
            C::DthetaRef,
            C::DdthetaRef,
            C::Error,
            C::Command,
            C::Perturbation,
        ] {
            put(id, Buffer::Floats, joints);
        }
        put(C::Pressure, Buffer::Floats, muscles);
        put(C::ValvePressure, Buffer::Floats, muscles);
        put(C::HeatScale, Buffer::Floats, muscles);
        for id in controller {
            put(*id, Buffer::Floats, joints);
        }
        if compare {
            put(C::AHat, Buffer::Floats, joints);
            put(C::A, Buffer::Floats, joints);
            put(C::GHat, Buffer::Floats, joints * joints);
            put(C::G, Buffer::Floats, joints * joints);
        }
        put(C::Saturated, Buffer::Flags, muscles);
        put(C::Faults, Buffer::Flags, 1);
        put(C::AtStop, Buffer::Flags, joints);
        put(C::ReferenceFault, Buffer::Flags, 1);
        if rig {
            put(C::FaultActive, Buffer::Flags, 1);
            put(C::Switched, Buffer::Flags, 1);
        }
        out
    }

    #[test]
    fn the_layout_is_the_order_the_recorder_writes() {
        let controllers: [&[ColumnId]; 8] = [
            &[],
            <pm_control::IsmcOutput<f64> as Diagnostics<f64, 2, 4>>::COLUMNS,
            <pm_control::StaOutput<f64> as Diagnostics<f64, 2, 4>>::COLUMNS,
            <pm_control::StateFeedback2Output<f64> as Diagnostics<f64, 2, 4>>::COLUMNS,
            <pm_control::SlidingModeOutput<f64> as Diagnostics<f64, 2, 4>>::COLUMNS,
            <pm_control::Smc1Output<f64> as Diagnostics<f64, 1, 2>>::COLUMNS,
            <pm_control::StateFeedbackOutput<f64> as Diagnostics<f64, 1, 1>>::COLUMNS,
            <pm_control::PidOutput<f64, 2, 4> as Diagnostics<f64, 2, 4>>::COLUMNS,
        ];
        for (joints, muscles) in [(1, 1), (1, 2), (2, 4)] {
            for controller in controllers {
                for (compare, rig) in [(false, false), (true, false), (false, true), (true, true)] {
                    let layout = Layout::new(joints, muscles, controller, compare);
                    let layout = if rig { layout.with_rig() } else { layout };
                    let want = written_order(joints, muscles, controller, compare, rig);
                    for c in COLUMNS.iter() {
                        assert_eq!(
                            layout.slot(c.id),
                            want[c.id as usize],
                            "{} ({joints}, {muscles}, {controller:?})",
                            c.name
                        );
                    }
                    let own = trajectory_floats(joints, muscles) + controller.len() * joints;
                    let tail = if compare { comparison_floats(joints) } else { 0 };
                    assert_eq!(layout.floats, own + tail);
                    assert_eq!(layout.flags, flag_bytes(joints, muscles, rig));
                    for c in COLUMNS.iter().filter(|c| matches!(c.group, Group::Trajectory | Group::Loop)) {
                        assert!(layout.slot(c.id).is_some(), "{} is written in every row", c.name);
                    }
                }
            }
        }
    }
}
