//! The two-joint arm's control period for `L` arms at once: `Arm2::advance` with one RK4
//! step (the muscles' force laws once, RK4, the end stops), each arm its own muscles.

use nalgebra::{RealField, Vector2};
use pm_model::{Arm2, JointState, Plant, Real};

use super::Lanes;

/// What every lane shares: the rigid body's terms as `Arm2` forms them (in `S`), the pulleys,
/// the stops. Arms that differ only in their muscles have the same body.
#[derive(Copy, Clone, Debug)]
pub struct Body<V> {
    pub(crate) d22: V,
    pub(crate) proximal: V,
    pub(crate) beta: V,
    pub(crate) gravity: (V, V),
    pub(crate) radius: [V; 2],
    pub(crate) pairs_radius: [V; 2],
    pub(crate) lower: [V; 2],
    pub(crate) upper: [V; 2],
}

impl<V: Lanes> Body<V> {
    /// The body of `arm`, in every lane.
    pub fn of(arm: &Arm2<V::S>) -> Self {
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
#[derive(Copy, Clone, Debug)]
pub struct State<V> {
    /// Joint angles (rad).
    pub q: [V; 2],
    /// Joint velocities (rad/s).
    pub w: [V; 2],
}

impl<V: Lanes> State<V> {
    /// Lane `i` from `x(i)`.
    pub fn gather(x: impl Fn(usize) -> JointState<V::S, 2>) -> Self {
        Self {
            q: [V::from_fn(|i| x(i).position[0]), V::from_fn(|i| x(i).position[1])],
            w: [V::from_fn(|i| x(i).velocity[0]), V::from_fn(|i| x(i).velocity[1])],
        }
    }

    /// Lane `i`'s state.
    pub fn lane(&self, i: usize) -> JointState<V::S, 2> {
        let (q, w) = (&self.q, &self.w);
        JointState::new(Vector2::new(q[0].lane(i), q[1].lane(i)), Vector2::new(w[0].lane(i), w[1].lane(i)))
    }

    /// The lanes whose state is finite.
    #[inline(always)]
    pub fn finite(&self) -> V {
        self.q[0].finite().and(self.q[1].finite()).and(self.w[0].finite()).and(self.w[1].finite())
    }

    /// The lanes whose angles are both in the direct `sin_cos` range.
    #[inline(always)]
    pub fn in_direct_range(&self) -> V {
        self.q[0].in_direct_range().and(self.q[1].in_direct_range())
    }
}

/// What a period holds for every lane: pressures, deflation masks, perturbation.
#[derive(Copy, Clone, Debug)]
pub struct Held<V> {
    /// The four muscles' pressures (kPa).
    pub pressures: [V; 4],
    /// Masks of the muscles deflating over the period.
    pub deflating: [V; 4],
    /// The perturbation added to `θ̈`.
    pub perturbation: [V; 2],
}

/// Each lane's four muscle sets `F0, F1, K0, K1, B0i, B1i, B0d, B1d`.
pub type Coefficients<V> = [[V; 8]; 4];

/// The coefficients of `arms` (one to `L`; lanes past them repeat the last arm).
pub fn coefficients<V: Lanes>(arms: &[Arm2<V::S>]) -> Coefficients<V> {
    let sets: [[[V::S; 8]; 4]; super::runs::MAX_LANES] =
        core::array::from_fn(|i| arms[i.min(arms.len() - 1)].muscles().map(|m| m.as_array()));
    core::array::from_fn(|j| core::array::from_fn(|c| V::from_fn(|i| sets[i][j][c])))
}

/// The four muscles' contractions and their rates `(x, ẋ)` at `s`, as `Arm2` forms them
/// (shoulder biceps and triceps, elbow biceps and triceps).
#[inline(always)]
pub(crate) fn contractions<V: Lanes>(b: &Body<V>, s: &State<V>) -> [(V, V); 4] {
    let (q, w) = (s.q, s.w);
    let [rs, re] = b.radius;
    let h = V::splat(V::S::frac_pi_2());
    [
        (rs * (h - q[0]), -rs * w[0]),
        (rs * (q[0] + h), rs * w[0]),
        (re * q[1], re * w[1]),
        (re * (V::splat(V::S::pi()) - q[1]), -re * w[1]),
    ]
}

/// What `RigidArm2` forms at a state: the inertia matrix's `D11`, `D12` (with `β·cos θ2`)
/// and the bias `C(θ, θ̇)·θ̇ + g(θ)`.
#[derive(Copy, Clone, Debug)]
pub(crate) struct Rigid<V> {
    pub(crate) d11: V,
    pub(crate) d12: V,
    pub(crate) bc2: V,
    pub(crate) bias: [V; 2],
}

/// [`Rigid`] at `s` (the direct-path `sin_cos` of both angles).
#[inline(always)]
pub(crate) fn rigid<V: Lanes>(b: &Body<V>, s: &State<V>) -> Rigid<V> {
    let (q, w) = (s.q, s.w);
    let (s1, c1) = q[0].sin_cos_direct();
    let (s2, c2) = q[1].sin_cos_direct();
    let bc2 = b.beta * c2;
    let (d11, d12) = (b.proximal + b.d22 + V::splat(V::S::lit(2.0)) * bc2, b.d22 + bc2);
    let hh = -b.beta * s2;
    let (w1, w2) = (w[0], w[1]);
    let coriolis = [hh * w2 * w1 + hh * (w1 + w2) * w2, -hh * w1 * w1];
    let f2 = b.gravity.1 * (c1 * c2 - s1 * s2);
    Rigid { d11, d12, bc2, bias: [coriolis[0] + (b.gravity.0 * c1 + f2), coriolis[1] + f2] }
}

/// `Arm2::muscle_torque_of` then `RigidArm2::forward_dynamics` plus the perturbation.
#[inline(always)]
fn acceleration<V: Lanes>(b: &Body<V>, laws: &[[V; 3]; 4], s: &State<V>, perturbation: &[V; 2]) -> [V; 2] {
    let x = contractions(b, s);
    let phi = |i: usize| laws[i][0] - laws[i][1] * x[i].0 - laws[i][2] * x[i].1;
    let torque = [b.pairs_radius[0] * (phi(1) - phi(0)), b.pairs_radius[1] * (phi(2) - phi(3))];
    let r = rigid(b, s);
    let det = b.d22 * b.proximal - r.bc2 * r.bc2;
    let rhs = [torque[0] - r.bias[0], torque[1] - r.bias[1]];
    let inv_det = V::splat(V::S::lit(1.0)) / det;
    [
        (b.d22 * rhs[0] - r.d12 * rhs[1]) * inv_det + perturbation[0],
        (r.d11 * rhs[1] - r.d12 * rhs[0]) * inv_det + perturbation[1],
    ]
}

/// What [`advance`] reports per lane.
#[derive(Copy, Clone, Debug)]
pub struct Advanced<V> {
    /// Masks of the lanes on each joint's end stop after the period (`JointLimits::apply`).
    pub at_stop: [V; 2],
    /// Lanes whose every RK4 stage had its angles in the direct `sin_cos` range (the other
    /// lanes took a path the scalar code does not: their state is not the scalar one).
    pub in_direct_range: V,
}

/// `Arm2::advance` with one substep for `L` arms: the force laws once, RK4, the end stops.
#[inline(always)]
pub fn advance<V: Lanes>(
    b: &Body<V>,
    coefficients: &Coefficients<V>,
    x: &mut State<V>,
    held: &Held<V>,
    dt: V,
) -> Advanced<V> {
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
    let s2 = step(x, &k1, half);
    let k2 = deriv(&s2);
    let s3 = step(x, &k2, half);
    let k3 = deriv(&s3);
    let s4 = step(x, &k3, dt);
    let k4 = deriv(&s4);
    let in_range = x.in_direct_range().and(s2.in_direct_range()).and(s3.in_direct_range()).and(s4.in_direct_range());
    let (two, sixth) = (V::splat(V::S::lit(2.0)), dt / V::splat(V::S::lit(6.0)));
    let rk = |a: V, k1: V, k2: V, k3: V, k4: V| a + (k1 + (k2 + k3) * two + k4) * sixth;
    let mut n = State {
        q: [rk(x.q[0], k1.q[0], k2.q[0], k3.q[0], k4.q[0]), rk(x.q[1], k1.q[1], k2.q[1], k3.q[1], k4.q[1])],
        w: [rk(x.w[0], k1.w[0], k2.w[0], k3.w[0], k4.w[0]), rk(x.w[1], k1.w[1], k2.w[1], k3.w[1], k4.w[1])],
    };
    let zero = V::splat(V::S::lit(0.0));
    let mut at_stop = [V::none(); 2];
    for i in 0..2 {
        // JointLimits::apply: the lower stop first; a stop holds the joint and stops its
        // motion into the stop.
        let low = n.q[i].le(b.lower[i]);
        let high = b.upper[i].le(n.q[i]).and_not(low);
        n.q[i] = low.select(b.lower[i], high.select(b.upper[i], n.q[i]));
        let into_stop = low.and(n.w[i].lt(zero)).or(high.and(zero.lt(n.w[i])));
        n.w[i] = into_stop.select(zero, n.w[i]);
        at_stop[i] = low.or(high);
    }
    *x = n;
    Advanced { at_stop, in_direct_range: in_range }
}
