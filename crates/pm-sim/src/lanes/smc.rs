//! `SlidingMode2::step` (7.14)–(7.21) for `L` runs sharing one controller: constant
//! bandwidth Λ, boundary layer Φ and switching gain k (the chapter 7 SMC), the nominal
//! allocation (7.2)–(7.3), the same operations lane by lane. The fault paths of the scalar
//! step (a non-finite measurement, a singular gain, a non-finite command) are not taken
//! here: such a lane is reported (`ok` false) and its run is left to the scalar code.

use pm_control::{Allocation, BandwidthLaw, GainLaw, SlidingModeParams};
use pm_model::{Arm2, Inflation, JointReference, Real};

use super::arm::{Body, State};
use super::Lanes;

/// The SMC of [`SlidingModeParams`] in lanes, built against the controller's model.
#[derive(Copy, Clone, Debug)]
pub struct SmcLanes<V> {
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
#[derive(Copy, Clone, Debug)]
pub struct Memory<V> {
    command: [V; 2],
    pressures: [V; 4],
    deflating: [V; 4],
    started: bool,
}

/// What a step gives every lane.
#[derive(Copy, Clone, Debug)]
pub struct LaneActuation<V> {
    /// The four set points (kPa), clamped to the limits.
    pub pressures: [V; 4],
    /// The command `(ΔP_s, ΔP_e)` (kPa).
    pub command: [V; 2],
    /// Lanes in which any muscle's set point was clamped.
    pub saturated: V,
    /// Lanes that took the fault-free path of the scalar step (measurement finite, gain
    /// regular, command finite) with their angles in the direct `sin_cos` range.
    pub ok: V,
}

/// `pm_model::real::sat`.
#[inline(always)]
fn sat<V: Lanes>(y: V) -> V {
    let (one, zero) = (V::splat(V::S::lit(1.0)), V::splat(V::S::lit(0.0)));
    one.lt(y).select(one, y.lt(-one).select(-one, y.finite().select(y, zero)))
}

/// `Inflation::after` on deflation masks.
#[inline(always)]
pub fn after<V: Lanes>(deflating: V, previous: V, next: V) -> V {
    next.lt(previous).or(deflating.and_not(previous.lt(next)))
}

impl<V: Lanes> SmcLanes<V> {
    /// The lanes of the SMC `SlidingMode2::try_build(model, params, dt)` builds; `None` for
    /// a law the lanes do not have (fuzzy bandwidth, robust gain, saturation-aware
    /// allocation, different laws per joint).
    pub fn of(model: &Arm2<V::S>, params: &SlidingModeParams) -> Option<Self> {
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
        let m = pm_model::Plant::muscles(model);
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

    /// The memory before the first period.
    pub fn initial_state(&self) -> Memory<V> {
        Memory { command: [V::splat(V::S::lit(0.0)); 2], pressures: self.p0, deflating: [V::none(); 4], started: false }
    }

    /// One period of every lane: measured (true) states `x`, the reference `r` shared by all.
    #[inline(always)]
    pub fn step(&self, m: &mut Memory<V>, x: &State<V>, r: &JointReference<V::S, 2>) -> LaneActuation<V> {
        let b = &self.body;
        let rv = |v: V::S| V::splat(v);
        // input_faults: the reference is the same in every lane (and finite: checked when
        // recorded); a lane with a non-finite measurement would hold its command.
        let measured_ok = x.finite().and(x.in_direct_range());
        let e = [x.q[0] - rv(r.position[0]), x.q[1] - rv(r.position[1])];
        let ed = [x.w[0] - rv(r.velocity[0]), x.w[1] - rv(r.velocity[1])];
        let s = [ed[0] + self.lambda * e[0], ed[1] + self.lambda * e[1]];
        // Arm2::affine at the memory's statuses (what the SMC reads of it: D, D·a, τ1).
        let rigid = super::arm::rigid(b, x);
        let (d11, d12, d22, bias) = (rigid.d11, rigid.d12, b.d22, rigid.bias);
        let xs = super::arm::contractions(b, x);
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
        let mut saturated = V::none();
        for j in 0..2 {
            // AntagonisticPair::allocate: NaN allocates as zero (x ≤ x fails only for NaN).
            let dp = command[j].le(command[j]).select(command[j], zero);
            let (lo, hi) = self.limits[j];
            let clamp = |x: V| hi.lt(x).select(hi, lo.le(x).select(x, lo));
            let inside = |x: V| lo.le(x).and(x.le(hi));
            let (a, b) = (self.p0[2 * j] + dp, self.p0[2 * j + 1] - dp);
            p[2 * j] = clamp(a);
            p[2 * j + 1] = clamp(b);
            saturated = saturated.or(V::all().and_not(inside(a))).or(V::all().and_not(inside(b)));
        }
        if m.started {
            m.deflating = core::array::from_fn(|i| after(m.deflating[i], m.pressures[i], p[i]));
        }
        m.pressures = p;
        m.command = command;
        m.started = true;
        LaneActuation { pressures: p, command, saturated, ok }
    }
}
