//! Several runs of a coefficient sweep stepped at once in SIMD lanes (`wide`'s portable
//! vectors), beside the scalar code they must equal bit for bit: the two-joint arm's
//! control period (`Arm2::advance`) and the whole chapter 7 SMC loop (`closed_loop::run`).
//! Measured by `benches/lanes.rs`, checked by `tests/lanes.rs` (docs/realtime.md, "SIMD
//! lanes"). The lanes do the same operations in the same order as the scalar code, only
//! several runs per instruction; they cover the direct `sin_cos` range (`|θ| ≤ 3π/2`, which
//! the arm's stops keep) and the SMC with constant bandwidth, boundary layer and gain and the
//! nominal allocation. A measurement, not a path the sweep takes.

use std::cell::Cell;
use std::hint::black_box;
use std::ops::{Add, Div, Mul, Neg, Sub};

use pm_control::{Allocation, BandwidthLaw, Controller, GainLaw, SlidingModeParams};
use pm_model::nalgebra::{RealField, SVector, Vector2};
use pm_model::random::GaussianPerturbation;
use pm_model::reference::ReferenceSource;
use pm_model::{Arm2, Inflation, JointReference, JointState, ModelError, MuscleCoefficients, Plant, Real};
use pm_sim::closed_loop::{run, LoopSettings, StepRecord};
use wide::{CmpGt, CmpLe, CmpLt};

/// Periods of a run (5 s at 100 Hz).
pub const PERIODS: usize = 500;

/// A vector of `L` lanes of the scalar `S`; comparisons give lane masks of the same type.
pub trait Lanes:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    type S: Real;
    const L: usize;
    fn splat(x: Self::S) -> Self;
    fn from_fn(f: impl FnMut(usize) -> Self::S) -> Self;
    fn lane(self, i: usize) -> Self::S;
    fn abs(self) -> Self;
    /// Lanes that are neither infinite nor NaN.
    fn finite(self) -> Self;
    fn gt(self, o: Self) -> Self;
    fn lt(self, o: Self) -> Self;
    fn le(self, o: Self) -> Self;
    fn and(self, o: Self) -> Self;
    fn or(self, o: Self) -> Self;
    fn and_not(self, o: Self) -> Self;
    /// `mask ? t : f`, lane by lane.
    fn select(self, t: Self, f: Self) -> Self;
    /// `pm_model::trig`'s direct path (`|x| ≤ 3π/2`), lane by lane.
    fn sin_cos_direct(self) -> (Self, Self);
}

macro_rules! lanes {
    ($v:ty, $s:ty, $l:expr, $sin_cos:ident) => {
        impl Lanes for $v {
            type S = $s;
            const L: usize = $l;
            #[inline(always)]
            fn splat(x: $s) -> Self {
                <$v>::splat(x)
            }
            #[inline(always)]
            fn from_fn(f: impl FnMut(usize) -> $s) -> Self {
                <$v>::from(core::array::from_fn::<$s, $l, _>(f))
            }
            #[inline(always)]
            fn lane(self, i: usize) -> $s {
                self.to_array()[i]
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$v>::abs(self)
            }
            #[inline(always)]
            fn finite(self) -> Self {
                <$v>::abs(self).cmp_le(<$v>::splat(<$s>::MAX))
            }
            #[inline(always)]
            fn gt(self, o: Self) -> Self {
                self.cmp_gt(o)
            }
            #[inline(always)]
            fn lt(self, o: Self) -> Self {
                self.cmp_lt(o)
            }
            #[inline(always)]
            fn le(self, o: Self) -> Self {
                self.cmp_le(o)
            }
            #[inline(always)]
            fn and(self, o: Self) -> Self {
                self & o
            }
            #[inline(always)]
            fn or(self, o: Self) -> Self {
                self | o
            }
            #[inline(always)]
            fn and_not(self, o: Self) -> Self {
                self & !o
            }
            #[inline(always)]
            fn select(self, t: Self, f: Self) -> Self {
                self.blend(t, f)
            }
            #[inline(always)]
            fn sin_cos_direct(self) -> (Self, Self) {
                $sin_cos(self)
            }
        }
    };
}

/// `trig::sin_cos_direct_f32`: its constants, its order of operations.
#[inline(always)]
fn sin_cos_f32<V: Lanes<S = f32>>(x: V) -> (V, V) {
    use pm_model::trig::{DIRECT_COS_Q_F32 as Q, DIRECT_SIN_P_F32 as P, PI_LO_F32};
    let c = V::splat;
    let folded = x.abs().gt(c(core::f32::consts::FRAC_PI_2));
    // The sign of x on (π − |x|) + π_lo: a negation where x < 0 flips the same bit.
    let v = (c(core::f32::consts::PI) - x.abs()) + c(PI_LO_F32);
    let r = folded.select(x.lt(c(0.0)).select(-v, v), x);
    let z = r * r;
    let z2 = z * z;
    let p = (c(P[0]) + c(P[1]) * z) + z2 * (c(P[2]) + c(P[3]) * z);
    let q = (c(Q[0]) + c(Q[1]) * z) + z2 * (c(Q[2]) + c(Q[3]) * z);
    let s = r + (r * z) * p;
    let hz = c(0.5) * z;
    let one_minus = c(1.0) - hz;
    let cos = one_minus + (((c(1.0) - one_minus) - hz) + z2 * q);
    (s, folded.select(-cos, cos))
}

/// `trig::sin_cos_direct_f64`: its constants, its order of operations.
#[inline(always)]
fn sin_cos_f64<V: Lanes<S = f64>>(x: V) -> (V, V) {
    use pm_model::trig::{DIRECT_COS_Q as Q, DIRECT_SIN_P as P, PI_LO};
    let c = V::splat;
    let folded = x.abs().gt(c(core::f64::consts::FRAC_PI_2));
    let v = (c(core::f64::consts::PI) - x.abs()) + c(PI_LO);
    let r = folded.select(x.lt(c(0.0)).select(-v, v), x);
    let z = r * r;
    let z2 = z * z;
    let z4 = z2 * z2;
    let p = (c(P[0]) + c(P[1]) * z)
        + z2 * (c(P[2]) + c(P[3]) * z)
        + z4 * ((c(P[4]) + c(P[5]) * z) + z2 * (c(P[6]) + c(P[7]) * z));
    let q = (c(Q[0]) + c(Q[1]) * z)
        + z2 * (c(Q[2]) + c(Q[3]) * z)
        + z4 * ((c(Q[4]) + c(Q[5]) * z) + z2 * (c(Q[6]) + c(Q[7]) * z));
    let s = r + (r * z) * p;
    let hz = c(0.5) * z;
    let one_minus = c(1.0) - hz;
    let cos = one_minus + (((c(1.0) - one_minus) - hz) + z2 * q);
    (s, folded.select(-cos, cos))
}

lanes!(wide::f64x2, f64, 2, sin_cos_f64);
lanes!(wide::f64x4, f64, 4, sin_cos_f64);
lanes!(wide::f32x4, f32, 4, sin_cos_f32);
lanes!(wide::f32x8, f32, 8, sin_cos_f32);

/// What every lane shares: the rigid body's terms as `Arm2` forms them (in `S`), the pulleys,
/// the stops.
#[derive(Copy, Clone)]
struct Body<V> {
    d22: V,
    proximal: V,
    beta: V,
    gravity: (V, V),
    radius: [V; 2],
    pairs_radius: [V; 2],
    lower: [V; 2],
    upper: [V; 2],
}

impl<V: Lanes> Body<V> {
    fn of(arm: &Arm2<V::S>) -> Self {
        let r = arm.rigid();
        let ([m1, m2], [l1, l2], [lc1, lc2], [i1, i2], mp) = (r.mass, r.length, r.com, r.inertia, r.payload);
        let g = arm.geometry();
        let lim = arm.joint_limits();
        let s = V::splat;
        Self {
            d22: s(m2 * lc2 * lc2 + i2 + mp * l2 * l2),
            proximal: s(m1 * lc1 * lc1 + m2 * l1 * l1 + i1 + mp * l1 * l1),
            beta: s(m2 * l1 * lc2 + mp * l1 * l2),
            gravity: (s((m1 * lc1 + m2 * l1 + mp * l1) * r.gravity), s((m2 * lc2 + mp * l2) * r.gravity)),
            radius: [s(g.shoulder_radius), s(g.elbow_radius)],
            pairs_radius: [s(g.shoulder_pairs * g.shoulder_radius), s(g.elbow_pairs * g.elbow_radius)],
            lower: [s(lim.lower[0]), s(lim.lower[1])],
            upper: [s(lim.upper[0]), s(lim.upper[1])],
        }
    }
}

/// `L` arm states: `(θ1, θ2)` and `(θ̇1, θ̇2)`.
#[derive(Copy, Clone)]
struct State<V> {
    q: [V; 2],
    w: [V; 2],
}

impl<V: Lanes> State<V> {
    /// Lane `i` from `x(i)`.
    fn gather(x: impl Fn(usize) -> JointState<V::S, 2>) -> Self {
        Self {
            q: [V::from_fn(|i| x(i).position[0]), V::from_fn(|i| x(i).position[1])],
            w: [V::from_fn(|i| x(i).velocity[0]), V::from_fn(|i| x(i).velocity[1])],
        }
    }

    /// Each lane's state.
    fn scatter(&self) -> Vec<JointState<V::S, 2>> {
        (0..V::L)
            .map(|i| {
                let (q, w) = (&self.q, &self.w);
                JointState::new(Vector2::new(q[0].lane(i), q[1].lane(i)), Vector2::new(w[0].lane(i), w[1].lane(i)))
            })
            .collect()
    }

    /// The lanes whose state is finite.
    fn finite(&self) -> V {
        self.q[0].finite().and(self.q[1].finite()).and(self.w[0].finite()).and(self.w[1].finite())
    }
}

/// What a period holds for every lane: pressures, deflation masks, perturbation.
#[derive(Copy, Clone)]
struct Held<V> {
    pressures: [V; 4],
    deflating: [V; 4],
    perturbation: [V; 2],
}

/// `Arm2::muscle_torque_of` then `RigidArm2::forward_dynamics` plus the perturbation.
#[inline(always)]
fn acceleration<V: Lanes>(b: &Body<V>, laws: &[[V; 3]; 4], s: &State<V>, perturbation: &[V; 2]) -> [V; 2] {
    let (q, w) = (s.q, s.w);
    let [rs, re] = b.radius;
    let h = V::splat(V::S::frac_pi_2());
    let x = [
        (rs * (h - q[0]), -rs * w[0]),
        (rs * (q[0] + h), rs * w[0]),
        (re * q[1], re * w[1]),
        (re * (V::splat(V::S::pi()) - q[1]), -re * w[1]),
    ];
    let phi = |i: usize| laws[i][0] - laws[i][1] * x[i].0 - laws[i][2] * x[i].1;
    let torque = [b.pairs_radius[0] * (phi(1) - phi(0)), b.pairs_radius[1] * (phi(2) - phi(3))];
    let (s1, c1) = q[0].sin_cos_direct();
    let (s2, c2) = q[1].sin_cos_direct();
    let bc2 = b.beta * c2;
    let (d11, d12) = (b.proximal + b.d22 + V::splat(V::S::lit(2.0)) * bc2, b.d22 + bc2);
    let det = b.d22 * b.proximal - bc2 * bc2;
    let hh = -b.beta * s2;
    let (w1, w2) = (w[0], w[1]);
    let coriolis = [hh * w2 * w1 + hh * (w1 + w2) * w2, -hh * w1 * w1];
    let f2 = b.gravity.1 * (c1 * c2 - s1 * s2);
    let rhs = [torque[0] - (coriolis[0] + (b.gravity.0 * c1 + f2)), torque[1] - (coriolis[1] + f2)];
    let inv_det = V::splat(V::S::lit(1.0)) / det;
    [
        (b.d22 * rhs[0] - d12 * rhs[1]) * inv_det + perturbation[0],
        (d11 * rhs[1] - d12 * rhs[0]) * inv_det + perturbation[1],
    ]
}

/// `Arm2::advance` with one substep for `L` arms: the force laws once, RK4, the end stops.
#[inline(always)]
fn advance<V: Lanes>(b: &Body<V>, coefficients: &[[V; 8]; 4], x: &mut State<V>, held: &Held<V>, dt: V) {
    let laws: [[V; 3]; 4] = core::array::from_fn(|i| {
        let (c, p, d) = (&coefficients[i], held.pressures[i], held.deflating[i]);
        [c[0] + c[1] * p, c[2] + c[3] * p, d.select(c[6], c[4]) + d.select(c[7], c[5]) * p]
    });
    let deriv = |s: &State<V>| State { q: s.w, w: acceleration(b, &laws, s, &held.perturbation) };
    let step = |s: &State<V>, k: &State<V>, h: V| State {
        q: [s.q[0] + k.q[0] * h, s.q[1] + k.q[1] * h],
        w: [s.w[0] + k.w[0] * h, s.w[1] + k.w[1] * h],
    };
    let half = dt * V::splat(V::S::lit(0.5));
    let k1 = deriv(x);
    let k2 = deriv(&step(x, &k1, half));
    let k3 = deriv(&step(x, &k2, half));
    let k4 = deriv(&step(x, &k3, dt));
    let (two, sixth) = (V::splat(V::S::lit(2.0)), dt / V::splat(V::S::lit(6.0)));
    let rk = |a: V, k1: V, k2: V, k3: V, k4: V| a + (k1 + (k2 + k3) * two + k4) * sixth;
    let mut n = State {
        q: [rk(x.q[0], k1.q[0], k2.q[0], k3.q[0], k4.q[0]), rk(x.q[1], k1.q[1], k2.q[1], k3.q[1], k4.q[1])],
        w: [rk(x.w[0], k1.w[0], k2.w[0], k3.w[0], k4.w[0]), rk(x.w[1], k1.w[1], k2.w[1], k3.w[1], k4.w[1])],
    };
    let zero = V::splat(V::S::lit(0.0));
    for i in 0..2 {
        // JointLimits::apply: the lower stop first; a stop holds the joint and stops its
        // motion into the stop.
        let low = n.q[i].le(b.lower[i]);
        let high = b.upper[i].le(n.q[i]).and_not(low);
        n.q[i] = low.select(b.lower[i], high.select(b.upper[i], n.q[i]));
        let into_stop = low.and(n.w[i].lt(zero)).or(high.and(zero.lt(n.w[i])));
        n.w[i] = into_stop.select(zero, n.w[i]);
    }
    *x = n;
}

// ---------------------------------------------------------------------------------------
// The whole closed loop in lanes: the chapter 7 SMC on the controller's nominal model, the
// recorded references of the (7.38) circle, no perturbation (the chapter 7 sweep), the plant
// above.

/// The reference of every period, as the loop asks for it (two at a time), recorded once
/// and replayed: what a sweep's runs share.
struct Table<'a, T: Real> {
    rows: &'a [JointReference<T, 2>],
    next: Cell<usize>,
}

impl<T: Real> ReferenceSource<T, 2> for Table<'_, T> {
    fn reference(&self, _t: T) -> Result<JointReference<T, 2>, ModelError> {
        unreachable!("the loop asks in pairs")
    }

    #[inline(always)]
    fn reference_pair(&self, _t0: T, _t1: T) -> [Result<JointReference<T, 2>, ModelError>; 2] {
        let k = self.next.get();
        self.next.set(k + 2);
        [Ok(self.rows[k]), Ok(self.rows[k + 1])]
    }
}

/// `SlidingMode2::step` (constant Λ, Φ, k; nominal allocation) for `L` runs sharing the
/// controller's model: the same operations, lane by lane, with the fault paths as masks.
struct SmcLanes<V> {
    body: Body<V>,
    /// The model's force laws at the nominal pressures, `[inflating, deflating]` per group.
    nominal: [[[V; 3]; 2]; 4],
    /// The model's `(F1, K1, B1 inflating, B1 deflating)` per group (`force_per_kpa`).
    per_kpa: [[V; 4]; 4],
    p0: [V; 4],
    limits: [(V, V); 2],
    lambda: V,
    inv_phi: V,
    k: V,
}

/// `CommandMemory` in lanes.
#[derive(Copy, Clone)]
struct Memory<V> {
    command: [V; 2],
    pressures: [V; 4],
    deflating: [V; 4],
    started: bool,
}

/// `pm_model::real::sat`.
#[inline(always)]
fn sat<V: Lanes>(y: V) -> V {
    let (one, zero) = (V::splat(V::S::lit(1.0)), V::splat(V::S::lit(0.0)));
    one.lt(y).select(one, y.lt(-one).select(-one, y.finite().select(y, zero)))
}

/// `Inflation::after` on deflation masks.
#[inline(always)]
fn after<V: Lanes>(deflating: V, previous: V, next: V) -> V {
    next.lt(previous).or(deflating.and_not(previous.lt(next)))
}

impl<V: Lanes> SmcLanes<V> {
    /// The lanes of the SMC `SlidingMode2::try_build(model, params, dt)` builds; `None` for
    /// a law the lanes do not have (fuzzy bandwidth, robust gain, saturation-aware allocation).
    fn of(model: &Arm2<V::S>, params: &SlidingModeParams) -> Option<Self> {
        let (BandwidthLaw::Constant { lambda }, GainLaw::Constant { k }, Allocation::Nominal) =
            (params.bandwidth, params.gain, params.allocation)
        else {
            return None;
        };
        // One value per law in the lanes: both joints alike, as in the chapter 7 SMC.
        if lambda[0] != lambda[1] || k[0] != k[1] || params.boundary_layer[0] != params.boundary_layer[1] {
            return None;
        }
        let p0 = model.nominal_pressures();
        let laws = |st: Inflation| model.force_laws(&p0, &[st; 4]);
        let (inflating, deflating) = (laws(Inflation::Inflating), laws(Inflation::Deflating));
        let m = model.muscles();
        let (s, e) = model.pairs();
        let v = V::splat;
        Some(Self {
            body: Body::of(model),
            nominal: core::array::from_fn(|i| {
                [inflating[i], deflating[i]].map(|l| [v(l.force), v(l.stiffness), v(l.damping)])
            }),
            per_kpa: core::array::from_fn(|i| [v(m[i].f1), v(m[i].k1), v(m[i].b1_inflate), v(m[i].b1_deflate)]),
            p0: p0.map(v),
            limits: [(v(s.limits.min), v(s.limits.max)), (v(e.limits.min), v(e.limits.max))],
            lambda: v(V::S::lit(lambda[0])),
            inv_phi: v(V::S::lit(1.0 / params.boundary_layer[0])),
            k: v(V::S::lit(k[0])),
        })
    }

    #[inline(always)]
    fn step(&self, m: &mut Memory<V>, x: &State<V>, r: &JointReference<V::S, 2>) -> [V; 4] {
        let b = &self.body;
        let rv = |v: V::S| V::splat(v);
        // input_faults: the reference is the same in every lane (and finite: checked when
        // recorded); a lane with a non-finite measurement holds its command.
        let measured_ok = x.finite();
        let e = [x.q[0] - rv(r.position[0]), x.q[1] - rv(r.position[1])];
        let ed = [x.w[0] - rv(r.velocity[0]), x.w[1] - rv(r.velocity[1])];
        let s = [ed[0] + self.lambda * e[0], ed[1] + self.lambda * e[1]];
        // Arm2::affine at the memory's statuses (what the SMC reads of it: D, D·a, τ1).
        let (q, w) = (x.q, x.w);
        let (s1, c1) = q[0].sin_cos_direct();
        let (s2, c2) = q[1].sin_cos_direct();
        let bc2 = b.beta * c2;
        let (d11, d12, d22) = (b.proximal + b.d22 + V::splat(V::S::lit(2.0)) * bc2, b.d22 + bc2, b.d22);
        let hh = -b.beta * s2;
        let (w1, w2) = (w[0], w[1]);
        let coriolis = [hh * w2 * w1 + hh * (w1 + w2) * w2, -hh * w1 * w1];
        let f2 = b.gravity.1 * (c1 * c2 - s1 * s2);
        let bias = [coriolis[0] + (b.gravity.0 * c1 + f2), coriolis[1] + f2];
        let [rs, re] = b.radius;
        let h = V::splat(V::S::frac_pi_2());
        let xs = [
            (rs * (h - q[0]), -rs * w[0]),
            (rs * (q[0] + h), rs * w[0]),
            (re * q[1], re * w[1]),
            (re * (V::splat(V::S::pi()) - q[1]), -re * w[1]),
        ];
        let law = |i: usize, j: usize| m.deflating[i].select(self.nominal[i][1][j], self.nominal[i][0][j]);
        let phi = |i: usize| law(i, 0) - law(i, 1) * xs[i].0 - law(i, 2) * xs[i].1;
        let tau0 = [b.pairs_radius[0] * (phi(1) - phi(0)), b.pairs_radius[1] * (phi(2) - phi(3))];
        let drift = [tau0[0] - bias[0], tau0[1] - bias[1]];
        let per_kpa = |i: usize| {
            let c = &self.per_kpa[i];
            c[0] - c[1] * xs[i].0 - m.deflating[i].select(c[3], c[2]) * xs[i].1
        };
        let t1 = [-b.pairs_radius[0] * (per_kpa(1) + per_kpa(0)), b.pairs_radius[1] * (per_kpa(2) + per_kpa(3))];
        // ArmAffine::inverse: G⁻¹ = diag(τ1)⁻¹·D, G⁻¹·a = diag(τ1)⁻¹·D·a.
        let one = V::splat(V::S::lit(1.0));
        let (inv_s, inv_e) = (one / t1[0], one / t1[1]);
        let g_inv = [[d11 * inv_s, d12 * inv_s], [d12 * inv_e, d22 * inv_e]];
        let offset = [drift[0] * inv_s, drift[1] * inv_e];
        let zero = V::splat(V::S::lit(0.0));
        let gain_ok = g_inv[0][0]
            .finite()
            .and(g_inv[0][1].finite())
            .and(g_inv[1][0].finite())
            .and(g_inv[1][1].finite())
            .and(offset[0].finite())
            .and(offset[1].finite())
            .and_not(t1[0].le(zero).and(zero.le(t1[0])))
            .and_not(t1[1].le(zero).and(zero.le(t1[1])));
        let wv = [rv(r.acceleration[0]) - self.lambda * ed[0], rv(r.acceleration[1]) - self.lambda * ed[1]];
        let sw = [-(self.k * sat(s[0] * self.inv_phi)), -(self.k * sat(s[1] * self.inv_phi))];
        let mv = |g: &[[V; 2]; 2], v: &[V; 2]| [g[0][0] * v[0] + g[0][1] * v[1], g[1][0] * v[0] + g[1][1] * v[1]];
        let (geq, gsw) = (mv(&g_inv, &wv), mv(&g_inv, &sw));
        let u = [(geq[0] - offset[0]) + gsw[0], (geq[1] - offset[1]) + gsw[1]];
        // CommandMemory::commit: a faulted lane, or a non-finite command, holds the last one.
        let ok = measured_ok.and(gain_ok).and(u[0].finite()).and(u[1].finite());
        let command = [ok.select(u[0], m.command[0]), ok.select(u[1], m.command[1])];
        let mut p = [zero; 4];
        for j in 0..2 {
            // AntagonisticPair::allocate: NaN allocates as zero (x ≤ x fails only for NaN).
            let dp = command[j].le(command[j]).select(command[j], zero);
            let (lo, hi) = self.limits[j];
            let clamp = |x: V| hi.lt(x).select(hi, lo.le(x).select(x, lo));
            p[2 * j] = clamp(self.p0[2 * j] + dp);
            p[2 * j + 1] = clamp(self.p0[2 * j + 1] - dp);
        }
        if m.started {
            m.deflating = core::array::from_fn(|i| after(m.deflating[i], m.pressures[i], p[i]));
        }
        m.pressures = p;
        m.command = command;
        m.started = true;
        p
    }
}

/// One period's held inputs of one run: pressures, statuses, perturbation.
type HeldScalar<S> = ([S; 4], [Inflation; 4], SVector<S, 2>);

/// `L` runs of a coefficient sweep: their arms (own muscles), start states and held inputs.
pub struct Runs<V: Lanes> {
    arms: Vec<Arm2<V::S>>,
    starts: Vec<JointState<V::S, 2>>,
    held: Vec<Vec<HeldScalar<V::S>>>,
    body: Body<V>,
    coefficients: [[V; 8]; 4],
    held_lanes: Vec<Held<V>>,
    dt: V::S,
}

impl<V: Lanes> Runs<V> {
    pub fn new() -> Self {
        let l = V::L;
        let dt = V::S::lit(crate::common::DT);
        let mut u =
            GaussianPerturbation::<V::S, 8>::from_sigma(SVector::repeat(V::S::lit(0.2)), crate::common::SEED).unwrap();
        let nominal = MuscleCoefficients::<V::S>::nominal().as_array();
        // Each run's four muscle sets: nominal × (1 + u), u ~ N(0, 0.2²) per coefficient.
        let sets: Vec<[[V::S; 8]; 4]> = (0..l)
            .map(|_| {
                core::array::from_fn(|_| {
                    let d = u.sample();
                    core::array::from_fn(|k| nominal[k] * (V::S::lit(1.0) + d[k]))
                })
            })
            .collect();
        let arms: Vec<Arm2<V::S>> =
            sets.iter().map(|s| Arm2::nominal().with_muscles(s.map(MuscleCoefficients::from_array))).collect();
        let inputs = crate::common::arm_inputs::<V::S>();
        let pressures = crate::common::arm_pressures::<V::S>();
        let mut noise =
            GaussianPerturbation::<V::S, 2>::from_sigma(SVector::repeat(V::S::lit(0.3)), crate::common::SEED ^ 9)
                .unwrap();
        let starts: Vec<JointState<V::S, 2>> = (0..l).map(|i| inputs.x[i * 131]).collect();
        let held: Vec<Vec<_>> = (0..l)
            .map(|i| {
                (0..PERIODS)
                    .map(|k| {
                        let (p, st) = pressures[(k + i * 257) % crate::common::RING];
                        (p, st, noise.sample())
                    })
                    .collect()
            })
            .collect();
        let held_lanes = (0..PERIODS)
            .map(|k| Held {
                pressures: core::array::from_fn(|j| V::from_fn(|i| held[i][k].0[j])),
                deflating: core::array::from_fn(|j| {
                    V::from_fn(
                        |i| if held[i][k].1[j] == Inflation::Deflating { V::S::lit(1.0) } else { V::S::lit(0.0) },
                    )
                    .gt(V::splat(V::S::lit(0.0)))
                }),
                perturbation: [V::from_fn(|i| held[i][k].2[0]), V::from_fn(|i| held[i][k].2[1])],
            })
            .collect();
        let coefficients = core::array::from_fn(|j| core::array::from_fn(|c| V::from_fn(|i| sets[i][j][c])));
        Self { body: Body::of(&arms[0]), arms, starts, held, coefficients, held_lanes, dt }
    }

    /// The `L` runs one after the other through `Arm2::advance`.
    pub fn scalar(&self) -> Vec<JointState<V::S, 2>> {
        (0..V::L)
            .map(|i| {
                let arm = black_box(&self.arms[i]);
                let mut x = self.starts[i];
                for (p, st, n) in black_box(&self.held[i]) {
                    arm.advance(&mut x, p, st, n, self.dt, 1);
                }
                x
            })
            .collect()
    }

    /// The `L` runs together in lanes.
    pub fn lanes(&self) -> Vec<JointState<V::S, 2>> {
        let mut x = State::gather(|i| self.starts[i]);
        let (b, dt) = (black_box(&self.body), V::splat(self.dt));
        for held in black_box(&self.held_lanes) {
            advance(b, &self.coefficients, &mut x, held, dt);
        }
        x.scatter()
    }
}

/// `L` runs of the chapter 7 SMC sweep: each its own drawn plant, the same controller,
/// references and start.
pub struct LoopRuns<V: Lanes> {
    plants: Vec<Arm2<V::S>>,
    controller: pm_control::SlidingMode2<V::S>,
    rows: Vec<JointReference<V::S, 2>>,
    x0: JointState<V::S, 2>,
    body: Body<V>,
    coefficients: [[V; 8]; 4],
    smc: SmcLanes<V>,
    dt: V::S,
}

impl<V: Lanes> LoopRuns<V> {
    pub fn new() -> Self {
        let runs = Runs::<V>::new();
        let model = Arm2::<V::S>::nominal();
        let params = SlidingModeParams::smc();
        let controller = pm_control::SlidingMode2::try_build(model, &params, crate::common::DT).unwrap();
        let live = crate::common::circle::<V::S>();
        let dt = controller.period();
        let rows: Vec<JointReference<V::S, 2>> = (0..PERIODS / 2)
            .flat_map(|k| {
                let [a, b] = live.reference_pair(dt * V::S::lit((2 * k) as f64), dt * V::S::lit((2 * k + 1) as f64));
                [a.unwrap(), b.unwrap()]
            })
            .collect();
        assert!(rows.iter().all(|r| r.is_finite()));
        let x0 = JointState::at_rest(rows[0].position);
        Self {
            smc: SmcLanes::of(&model, &params).expect("the chapter 7 SMC has lanes"),
            plants: runs.arms,
            controller,
            rows,
            x0,
            body: runs.body,
            coefficients: runs.coefficients,
            dt,
        }
    }

    /// Each run through `closed_loop::run` (ideal rig, no perturbation, one RK4 step per
    /// period), one after the other; the sink records nothing.
    pub fn scalar(&self) -> Vec<JointState<V::S, 2>> {
        (0..V::L)
            .map(|i| {
                let table = Table { rows: black_box(&self.rows), next: Cell::new(0) };
                let mut noise = pm_model::random::GaussianPerturbation::<V::S, 2>::none();
                let mut sink = |_: &StepRecord<V::S, 2, 4, _>| {};
                let settings = LoopSettings { periods: PERIODS, substeps: 1 };
                let s = run(
                    black_box(&self.plants[i]),
                    &self.controller,
                    &table,
                    self.x0,
                    settings,
                    &mut noise,
                    None,
                    &mut sink,
                );
                assert!(!s.diverged && s.periods == PERIODS);
                s.final_state
            })
            .collect()
    }

    /// The `L` runs together: controller, statuses and plant in lanes.
    pub fn lanes(&self) -> Vec<JointState<V::S, 2>> {
        let v = V::splat;
        let (zero, dt) = (v(V::S::lit(0.0)), v(self.dt));
        let mut x = State::gather(|_| self.x0);
        let p0 = self.smc.p0;
        let mut memory = Memory { command: [zero; 2], pressures: p0, deflating: [zero.lt(zero); 4], started: false };
        let mut deflating = [zero.lt(zero); 4];
        let mut previous = None;
        let mut diverged = zero.lt(zero);
        for r in black_box(&self.rows) {
            let p = self.smc.step(&mut memory, &x, r);
            let prev = previous.unwrap_or(p);
            deflating = core::array::from_fn(|i| after(deflating[i], prev[i], p[i]));
            previous = Some(p);
            let held = Held { pressures: p, deflating, perturbation: [zero; 2] };
            advance(black_box(&self.body), &self.coefficients, &mut x, &held, dt);
            // closed_loop::run stops a run whose state is not finite; a lane loop keeps the
            // others going and remembers which stopped.
            diverged = diverged.or(zero.le(zero).and_not(x.finite()));
        }
        black_box(diverged);
        x.scatter()
    }
}

/// The bits of a state, NaN included.
fn bits<S: Real>(x: &JointState<S, 2>) -> [u64; 4] {
    [x.position[0], x.position[1], x.velocity[0], x.velocity[1]].map(|v| v.to_f64().to_bits())
}

/// Builds both measurements for `V` and panics unless every lane ends where its scalar run
/// does, bit for bit (and inside the direct `sin_cos` range the lanes cover).
pub fn checked<V: Lanes>(name: &str) -> (Runs<V>, LoopRuns<V>) {
    let (runs, loops) = (Runs::<V>::new(), LoopRuns::<V>::new());
    for (i, (a, b)) in runs.scalar().iter().zip(&runs.lanes()).enumerate() {
        assert!(bits(a) == bits(b), "{name}: lane {i} differs from Arm2::advance: {a:?} vs {b:?}");
        assert!(
            a.position.iter().all(|q| q.to_f64().abs() <= pm_model::trig::SIN_COS_DIRECT_RANGE),
            "{name}: run {i} left the direct sin_cos range"
        );
    }
    for (i, (a, b)) in loops.scalar().iter().zip(&loops.lanes()).enumerate() {
        assert!(bits(a) == bits(b), "{name}: loop lane {i} differs from closed_loop::run: {a:?} vs {b:?}");
    }
    (runs, loops)
}
