//! Bounded-range trigonometry for the real-time path: `sin_cos` and `atan2` with short,
//! branch-light kernels, in `f32` and `f64`.
//!
//! Why not `libm` (or glibc): both accept any argument, so `sin`/`cos` carry a Payne–Hanek
//! reduction path and a table-driven kernel, and `atan2` a cascade of special cases. Here the
//! arguments are joint angles (held inside the end stops) and path phases, so one Cody–Waite
//! reduction by π/2 and a polynomial suffice; the result is 2–3× shorter and, what matters
//! inside the loop's dependency chain, has about half the latency. Arguments outside the
//! fast range, and non-finite ones, go to the full-range functions, so every input gets the
//! correct answer; only the speed depends on the range.
//!
//! Three paths for `sin_cos`, by `|x|`: up to 3π/2 (joint angles) one fold by ±π and
//! polynomials on `[−π/2, π/2]` fitted for this module (no rounding to a quadrant: the
//! shortest chain); up to `SIN_COS_RANGE_*` (path phases) a Cody–Waite reduction by π/2 and
//! the fdlibm (Sun, 1993) / Cephes (Moshier) kernels on `[−π/4, π/4]`; beyond, and for
//! non-finite input, the full-range function. `atan2` uses the fdlibm `atan` polynomial on
//! `[−7/16, 7/16]` (`f64`) and the Cephes `atanf` one (`f32`).
//!
//! Measured accuracy (tests below, dense sweeps against the full-range functions): `f64`
//! `≤ 3.4e-16` absolute for `sin`/`cos` (`|x| ≤ 2·10⁴`), relative `≤ 4ε` near the zeros `kπ`,
//! `≤ 4.5e-16` for `atan2`; `f32` `≤ 1.4e-7` for `sin`/`cos` (`|x| ≤ 4096`), `≤ 2.6e-7` for
//! `atan2` (about one ulp of π).

use nalgebra::{ComplexField, RealField};

/// Largest `|x|` of the `f64` fast path: `n = round(2x/π) < 2¹⁹`, so that `n·PIO2_1`
/// (33 significant bits) is exact.
pub const SIN_COS_RANGE_F64: f64 = 823_549.0;
/// Largest `|x|` of the `f32` fast path (`n < 2¹²`): beyond it the three-part reduction
/// loses accuracy in single precision (measured: 7.4e-8 up to 4000, 2.6e-7 at 13 000).
pub const SIN_COS_RANGE_F32: f32 = 4_096.0;

// π/2 in three parts (fdlibm `pio2_1`, `pio2_2`, `pio2_2t`): 33 + 33 + 53 bits.
const PIO2_1: f64 = 1.570_796_326_734_125_614_17e+00;
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
const PIO2_2T: f64 = 2.022_266_248_795_950_631_54e-21;
const FRAC_2_PI_F64: f64 = core::f64::consts::FRAC_2_PI;
/// `1.5·2⁵²`: adding and subtracting it rounds to the nearest integer (|v| < 2⁵¹), and the
/// sum's low mantissa bits hold that integer.
const ROUND_F64: f64 = 6_755_399_441_055_744.0;

#[inline(always)]
fn kernel_sin_f64(x: f64, z: f64) -> f64 {
    const S1: f64 = -1.666_666_666_666_663_243_48e-01;
    const S2: f64 = 8.333_333_333_322_489_461_24e-03;
    const S3: f64 = -1.984_126_982_985_794_931_34e-04;
    const S4: f64 = 2.755_731_370_707_006_767_89e-06;
    const S5: f64 = -2.505_076_025_340_686_341_95e-08;
    const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    // Estrin-style split: two short chains instead of one long one.
    let w = z * z;
    let r = S2 + z * S3 + w * (S4 + z * S5 + w * S6);
    x + x * z * (S1 + z * r)
}

#[inline(always)]
fn kernel_cos_f64(z: f64) -> f64 {
    const C1: f64 = 4.166_666_666_666_660_190_37e-02;
    const C2: f64 = -1.388_888_888_887_410_957_49e-03;
    const C3: f64 = 2.480_158_728_947_672_941_78e-05;
    const C4: f64 = -2.755_731_435_139_066_330_35e-07;
    const C5: f64 = 2.087_572_321_298_174_827_90e-09;
    const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    let w = z * z;
    let r = z * (C1 + z * C2 + w * (C3 + z * C4 + w * (C5 + z * C6)));
    // 1 − z/2 + z·r, with the rounding error of 1 − z/2 recovered (fdlibm).
    let hz = 0.5 * z;
    let one_minus = 1.0 - hz;
    one_minus + (((1.0 - one_minus) - hz) + z * r)
}

/// Largest `|x|` of the direct path: one fold `x ↦ ±π − x` brings it into `[−π/2, π/2]`.
pub const SIN_COS_DIRECT_RANGE: f64 = 3.0 * core::f64::consts::FRAC_PI_2;

/// The direct path's sine polynomial: `sin r = r + r·z·P(z)`, `z = r²`, on `[−π/2, π/2]`
/// (minimax, fitted for this module with mpmath, degree 17, fit error 1.3e-18). Public, with
/// the others of the direct path, for implementations of the same path in other forms (the
/// SIMD lanes of `benches/common/lanes.rs`), so that they cannot drift from this one.
pub const DIRECT_SIN_P: [f64; 8] = [
    -0.166_666_666_666_666_66,
    0.008_333_333_333_333_316,
    -0.000_198_412_698_412_549_74,
    2.755_731_921_916_323_4e-6,
    -2.505_210_761_699_618_2e-8,
    1.605_897_731_246_408_7e-10,
    -7.643_970_296_798_572e-13,
    2.731_444_766_986_399_5e-15,
];

/// The direct path's cosine polynomial: `cos r = 1 − z/2 + z²·Q(z)` (degree 18, fit error 1e-19).
pub const DIRECT_COS_Q: [f64; 8] = [
    0.041_666_666_666_666_664,
    -0.001_388_888_888_888_888,
    2.480_158_730_157_985e-5,
    -2.755_731_922_156_956_3e-7,
    2.087_675_660_287_546_3e-9,
    -1.147_071_227_274_946_6e-11,
    4.777_877_925_245_845_3e-14,
    -1.521_863_836_924_357_3e-16,
];

/// `(sin x, cos x)` for `|x| ≤ 3π/2` (joint angles): no rounding to a quadrant, one fold by
/// `±π` and minimax polynomials on `[−π/2, π/2]` (fitted for this module with mpmath,
/// degree 17 and 18, fit error 1.3e-18 and 1e-19), evaluated in Estrin form: the shortest
/// dependency chain of the paths here. The error is absolute (≤ 3.4e-16, 1.5 ulp of 1):
/// near the zeros of `cos` at ±π/2 it is not relative to the value.
#[inline(always)]
fn sin_cos_direct_f64(x: f64) -> (f64, f64) {
    let folded = x.abs() > core::f64::consts::FRAC_PI_2;
    // π − |x| is exact for |x| ∈ [π/2, 2π] (Sterbenz); PI_LO restores the rest of π.
    let r = if folded {
        // The sign of x applied to π − |x| (which may be negative).
        f64::from_bits(((PI_HI - x.abs()) + PI_LO).to_bits() ^ (x.to_bits() & (1 << 63)))
    } else {
        x
    };
    let z = r * r;
    let z2 = z * z;
    let z4 = z2 * z2;
    const P: [f64; 8] = DIRECT_SIN_P;
    let p = (P[0] + P[1] * z) + z2 * (P[2] + P[3] * z) + z4 * ((P[4] + P[5] * z) + z2 * (P[6] + P[7] * z));
    const Q: [f64; 8] = DIRECT_COS_Q;
    let q = (Q[0] + Q[1] * z) + z2 * (Q[2] + Q[3] * z) + z4 * ((Q[4] + Q[5] * z) + z2 * (Q[6] + Q[7] * z));
    let s = r + (r * z) * p;
    // 1 − z/2 + z²·q with the rounding error of 1 − z/2 recovered (as fdlibm's cos).
    let hz = 0.5 * z;
    let one_minus = 1.0 - hz;
    let c = one_minus + (((1.0 - one_minus) - hz) + z2 * q);
    (s, if folded { -c } else { c })
}

/// `(sin x, cos x)` in `f64`: the direct path for `|x| ≤ 3π/2`, one Cody–Waite reduction
/// for `|x| ≤ SIN_COS_RANGE_F64`, the full-range function beyond. The direct path is
/// inlined at every call; the others are one call away.
#[inline(always)]
pub fn sin_cos_f64(x: f64) -> (f64, f64) {
    if x.abs() <= SIN_COS_DIRECT_RANGE {
        sin_cos_direct_f64(x)
    } else {
        sin_cos_reduced_f64(x)
    }
}

/// `(sin, cos)` of two angles at once, each bit for bit [`sin_cos_f64`]: when both are in
/// the direct range the two evaluations of the direct path run lane by lane, written
/// branch-free so that the compiler packs them into two-lane SIMD operations (IEEE
/// arithmetic is the same per lane); otherwise each angle takes its own path.
#[inline(always)]
pub fn sin_cos_pair_f64(a: f64, b: f64) -> ((f64, f64), (f64, f64)) {
    let (aa, ab) = (a.abs(), b.abs());
    let [(sa, ca), (sb, cb)] = if aa <= SIN_COS_DIRECT_RANGE && ab <= SIN_COS_DIRECT_RANGE {
        sin_cos_direct_lanes_f64([a, b])
    } else if aa > SIN_COS_DIRECT_RANGE
        && ab > SIN_COS_DIRECT_RANGE
        && aa <= SIN_COS_RANGE_F64
        && ab <= SIN_COS_RANGE_F64
    {
        sin_cos_reduced_lanes_f64([a, b])
    } else {
        [sin_cos_f64(a), sin_cos_f64(b)]
    };
    ((sa, ca), (sb, cb))
}

/// [`sin_cos_reduced_f64`] on two lanes (both in its Cody–Waite range): the same
/// operations, the quadrant's swap as a select.
#[inline(never)]
fn sin_cos_reduced_lanes_f64(x: [f64; 2]) -> [(f64, f64); 2] {
    let shifted = [x[0] * FRAC_2_PI_F64 + ROUND_F64, x[1] * FRAC_2_PI_F64 + ROUND_F64];
    let n = [shifted[0] - ROUND_F64, shifted[1] - ROUND_F64];
    let r = [
        (x[0] - n[0] * PIO2_1) - n[0] * PIO2_2 - n[0] * PIO2_2T,
        (x[1] - n[1] * PIO2_1) - n[1] * PIO2_2 - n[1] * PIO2_2T,
    ];
    let z = [r[0] * r[0], r[1] * r[1]];
    let s = [kernel_sin_f64(r[0], z[0]), kernel_sin_f64(r[1], z[1])];
    let c = [kernel_cos_f64(z[0]), kernel_cos_f64(z[1])];
    let lane = |i: usize| {
        let q = shifted[i].to_bits();
        let swap = q & 1 != 0;
        let (sin, cos) = (if swap { c[i] } else { s[i] }, if swap { s[i] } else { c[i] });
        let sin_sign = (q & 2) << 62;
        let cos_sign = ((q + 1) & 2) << 62;
        (f64::from_bits(sin.to_bits() ^ sin_sign), f64::from_bits(cos.to_bits() ^ cos_sign))
    };
    [lane(0), lane(1)]
}

/// [`sin_cos_direct_f64`] on two lanes: the same operations in the same order, the fold by
/// `±π` and the sign of the cosine as selects instead of branches.
#[inline(always)]
fn sin_cos_direct_lanes_f64(x: [f64; 2]) -> [(f64, f64); 2] {
    const SIGN: u64 = 1 << 63;
    let ax = [x[0].abs(), x[1].abs()];
    let folded = [ax[0] > core::f64::consts::FRAC_PI_2, ax[1] > core::f64::consts::FRAC_PI_2];
    let away = [(PI_HI - ax[0]) + PI_LO, (PI_HI - ax[1]) + PI_LO];
    let away = [
        f64::from_bits(away[0].to_bits() ^ (x[0].to_bits() & SIGN)),
        f64::from_bits(away[1].to_bits() ^ (x[1].to_bits() & SIGN)),
    ];
    let r = [if folded[0] { away[0] } else { x[0] }, if folded[1] { away[1] } else { x[1] }];
    let z = [r[0] * r[0], r[1] * r[1]];
    let z2 = [z[0] * z[0], z[1] * z[1]];
    let z4 = [z2[0] * z2[0], z2[1] * z2[1]];
    let poly = |c: &[f64; 8], i: usize| {
        (c[0] + c[1] * z[i])
            + z2[i] * (c[2] + c[3] * z[i])
            + z4[i] * ((c[4] + c[5] * z[i]) + z2[i] * (c[6] + c[7] * z[i]))
    };
    let p = [poly(&DIRECT_SIN_P, 0), poly(&DIRECT_SIN_P, 1)];
    let q = [poly(&DIRECT_COS_Q, 0), poly(&DIRECT_COS_Q, 1)];
    let s = [r[0] + (r[0] * z[0]) * p[0], r[1] + (r[1] * z[1]) * p[1]];
    let hz = [0.5 * z[0], 0.5 * z[1]];
    let one_minus = [1.0 - hz[0], 1.0 - hz[1]];
    let c = [
        one_minus[0] + (((1.0 - one_minus[0]) - hz[0]) + z2[0] * q[0]),
        one_minus[1] + (((1.0 - one_minus[1]) - hz[1]) + z2[1] * q[1]),
    ];
    let flip = [if folded[0] { SIGN } else { 0 }, if folded[1] { SIGN } else { 0 }];
    [(s[0], f64::from_bits(c[0].to_bits() ^ flip[0])), (s[1], f64::from_bits(c[1].to_bits() ^ flip[1]))]
}

#[inline(never)]
fn sin_cos_reduced_f64(x: f64) -> (f64, f64) {
    if !(x.abs() <= SIN_COS_RANGE_F64) {
        return ComplexField::sin_cos(x);
    }
    let shifted = x * FRAC_2_PI_F64 + ROUND_F64;
    let n = shifted - ROUND_F64;
    let quadrant = shifted.to_bits();
    // Cody–Waite: x − n·π/2 in three exact-or-nearly products.
    let r = (x - n * PIO2_1) - n * PIO2_2 - n * PIO2_2T;
    let z = r * r;
    let (s, c) = (kernel_sin_f64(r, z), kernel_cos_f64(z));
    quadrant_select_f64(s, c, quadrant)
}

/// Applies the quadrant `q mod 4` of the reduction: `(s, c)`, `(c, −s)`, `(−s, −c)`, `(−c, s)`.
#[inline(always)]
fn quadrant_select_f64(s: f64, c: f64, q: u64) -> (f64, f64) {
    let (sin, cos) = if q & 1 == 0 { (s, c) } else { (c, s) };
    // Sign of sin: negative in quadrants 2, 3; of cos: negative in quadrants 1, 2.
    let sin_sign = (q & 2) << 62;
    let cos_sign = ((q + 1) & 2) << 62;
    (f64::from_bits(sin.to_bits() ^ sin_sign), f64::from_bits(cos.to_bits() ^ cos_sign))
}

const PIO2_1_F32: f32 = 1.570_312_5;
const PIO2_2_F32: f32 = 4.837_512_969_970_703_125e-4;
const PIO2_3_F32: f32 = 7.549_789_954_891_882e-8;
const ROUND_F32: f32 = 12_582_912.0;

/// The `f32` direct path's sine polynomial (degree 9, fit error 2.7e-8), as [`DIRECT_SIN_P`].
pub const DIRECT_SIN_P_F32: [f32; 4] = [-0.166_666_66, 0.008_333_242, -0.000_198_227_4, 2.634_756_4e-6];
/// The `f32` direct path's cosine polynomial (degree 10, fit error 3.6e-9), as [`DIRECT_COS_Q`].
pub const DIRECT_COS_Q_F32: [f32; 4] = [0.041_666_668, -0.001_388_881_2, 2.478_608_3e-5, -2.654_606_7e-7];
/// `π − core::f32::consts::PI`, rounded to `f32`.
pub const PI_LO_F32: f32 = -8.742_278e-8;

/// The `f32` direct path for `|x| ≤ 3π/2`, as [`sin_cos_direct_f64`] with degree 9 and 10
/// (fit error 2.7e-8 and 3.6e-9).
#[inline(always)]
fn sin_cos_direct_f32(x: f32) -> (f32, f32) {
    const P: [f32; 4] = DIRECT_SIN_P_F32;
    const Q: [f32; 4] = DIRECT_COS_Q_F32;
    let folded = x.abs() > core::f32::consts::FRAC_PI_2;
    let r = if folded {
        f32::from_bits(((core::f32::consts::PI - x.abs()) + PI_LO_F32).to_bits() ^ (x.to_bits() & (1 << 31)))
    } else {
        x
    };
    let z = r * r;
    let z2 = z * z;
    let p = (P[0] + P[1] * z) + z2 * (P[2] + P[3] * z);
    let q = (Q[0] + Q[1] * z) + z2 * (Q[2] + Q[3] * z);
    let s = r + (r * z) * p;
    // 1 − z/2 + z²·q with the rounding error of 1 − z/2 recovered (as fdlibm's cos).
    let hz = 0.5 * z;
    let one_minus = 1.0 - hz;
    let c = one_minus + (((1.0 - one_minus) - hz) + z2 * q);
    (s, if folded { -c } else { c })
}

/// `(sin x, cos x)` in `f32` (no `f64` arithmetic: single-precision FPUs): the direct path
/// for `|x| ≤ 3π/2`, a Cody–Waite reduction for `|x| ≤ SIN_COS_RANGE_F32`, the full-range
/// function beyond.
#[inline(always)]
pub fn sin_cos_f32(x: f32) -> (f32, f32) {
    if x.abs() <= SIN_COS_DIRECT_RANGE as f32 {
        sin_cos_direct_f32(x)
    } else {
        sin_cos_reduced_f32(x)
    }
}

#[inline(never)]
fn sin_cos_reduced_f32(x: f32) -> (f32, f32) {
    if !(x.abs() <= SIN_COS_RANGE_F32) {
        return ComplexField::sin_cos(x);
    }
    let shifted = x * core::f32::consts::FRAC_2_PI + ROUND_F32;
    let n = shifted - ROUND_F32;
    let q = shifted.to_bits();
    let r = ((x - n * PIO2_1_F32) - n * PIO2_2_F32) - n * PIO2_3_F32;
    let z = r * r;
    let s = ((-1.951_529_589_1e-4 * z + 8.332_160_873_6e-3) * z - 1.666_665_461_1e-1) * z * r + r;
    let c = ((2.443_315_711_809_948e-5 * z - 1.388_731_625_493_765e-3) * z + 4.166_664_568_298_827e-2) * z * z
        - 0.5 * z
        + 1.0;
    let (sin, cos) = if q & 1 == 0 { (s, c) } else { (c, s) };
    let sin_sign = (q & 2) << 30;
    let cos_sign = ((q.wrapping_add(1)) & 2) << 30;
    (f32::from_bits(sin.to_bits() ^ sin_sign), f32::from_bits(cos.to_bits() ^ cos_sign))
}

const TAN_PI_8_F64: f64 = 0.414_213_562_373_095_048_80;
// The leading parts are the nearest doubles (core's constants); the `_LO` parts the rest.
const PIO4_HI: f64 = core::f64::consts::FRAC_PI_4;
const PIO4_LO: f64 = 3.061_616_997_868_383_017_93e-17;
const PIO2_HI: f64 = core::f64::consts::FRAC_PI_2;
const PIO2_LO: f64 = 6.123_233_995_736_766_035_87e-17;
const PI_HI: f64 = core::f64::consts::PI;
/// `π − PI_HI` (`PI_HI` is `core::f64::consts::PI`): what the folds `x ↦ ±π − x` add back.
pub const PI_LO: f64 = 1.224_646_799_147_353_207_17e-16;

/// `atan u` for `|u| ≤ 7/16` (fdlibm's polynomial, split into odd and even chains).
#[inline(always)]
fn kernel_atan_f64(u: f64) -> f64 {
    const AT: [f64; 11] = [
        3.333_333_333_333_293_180_27e-01,
        -1.999_999_999_987_648_324_76e-01,
        1.428_571_427_250_346_637_11e-01,
        -1.111_111_040_546_235_578_80e-01,
        9.090_887_133_436_506_561_96e-02,
        -7.691_876_205_044_829_994_95e-02,
        6.661_073_137_387_531_206_69e-02,
        -5.833_570_133_790_573_486_45e-02,
        4.976_877_994_615_932_360_17e-02,
        -3.653_157_274_421_691_552_70e-02,
        1.628_582_011_536_578_236_23e-02,
    ];
    let z = u * u;
    let w = z * z;
    let w2 = w * w;
    let s1 = z * (AT[0] + w * AT[2] + w2 * (AT[4] + w * AT[6] + w2 * (AT[8] + w * AT[10])));
    let s2 = w * (AT[1] + w * AT[3] + w2 * (AT[5] + w * AT[7] + w2 * AT[9]));
    u - u * (s1 + s2)
}

/// `atan2(y, x)` in `f64` (range `(−π, π]`), with one division: `|y|, |x|` are ordered, the
/// ratio `t = min/max ∈ [0, 1]` is reduced to `|u| ≤ tan(π/8)` by
/// `atan t = π/4 + atan((t − 1)/(t + 1))`, folded into the same division.
/// Zero, subnormal, huge or non-finite arguments take the full-range `atan2`.
#[inline]
pub fn atan2_f64(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = if ay > ax { (ax, ay) } else { (ay, ax) };
    // Fast path: 1e-150 < max < 1e150 (no overflow or underflow in the ratio's terms).
    if !(hi > 1e-150 && hi < 1e150) {
        return RealField::atan2(y, x);
    }
    let reduce = lo > TAN_PI_8_F64 * hi;
    let (num, den) = if reduce { (lo - hi, lo + hi) } else { (lo, hi) };
    let atan_t = if reduce { PIO4_HI + (kernel_atan_f64(num / den) + PIO4_LO) } else { kernel_atan_f64(num / den) };
    // Unfold the octant: |y| > |x| mirrors about π/4, x < 0 about π/2, y < 0 about 0.
    let a = if ay > ax { PIO2_HI - (atan_t - PIO2_LO) } else { atan_t };
    let a = if x.is_sign_negative() { PI_HI - (a - PI_LO) } else { a };
    if y.is_sign_negative() {
        -a
    } else {
        a
    }
}

/// `(atan2(y0, x0), atan2(y1, x1))`, each bit for bit [`atan2_f64`]: when both take its
/// fast path, the two run lane by lane, branch-free, so that the compiler packs them into
/// two-lane SIMD operations (one division for both).
#[inline(always)]
pub fn atan2_pair_f64(y0: f64, x0: f64, y1: f64, x1: f64) -> (f64, f64) {
    let (ax, ay) = ([x0.abs(), x1.abs()], [y0.abs(), y1.abs()]);
    let swap = [ay[0] > ax[0], ay[1] > ax[1]];
    let lo = [if swap[0] { ax[0] } else { ay[0] }, if swap[1] { ax[1] } else { ay[1] }];
    let hi = [if swap[0] { ay[0] } else { ax[0] }, if swap[1] { ay[1] } else { ax[1] }];
    let fast = |h: f64| h > 1e-150 && h < 1e150;
    if !(fast(hi[0]) && fast(hi[1])) {
        return (atan2_f64(y0, x0), atan2_f64(y1, x1));
    }
    let reduce = [lo[0] > TAN_PI_8_F64 * hi[0], lo[1] > TAN_PI_8_F64 * hi[1]];
    let num = [if reduce[0] { lo[0] - hi[0] } else { lo[0] }, if reduce[1] { lo[1] - hi[1] } else { lo[1] }];
    let den = [if reduce[0] { lo[0] + hi[0] } else { hi[0] }, if reduce[1] { lo[1] + hi[1] } else { hi[1] }];
    let u = [num[0] / den[0], num[1] / den[1]];
    let k = [kernel_atan_f64(u[0]), kernel_atan_f64(u[1])];
    let reduced = [PIO4_HI + (k[0] + PIO4_LO), PIO4_HI + (k[1] + PIO4_LO)];
    let t = [if reduce[0] { reduced[0] } else { k[0] }, if reduce[1] { reduced[1] } else { k[1] }];
    let mirrored = [PIO2_HI - (t[0] - PIO2_LO), PIO2_HI - (t[1] - PIO2_LO)];
    let a = [if swap[0] { mirrored[0] } else { t[0] }, if swap[1] { mirrored[1] } else { t[1] }];
    let back = [PI_HI - (a[0] - PI_LO), PI_HI - (a[1] - PI_LO)];
    let a = [if x0.is_sign_negative() { back[0] } else { a[0] }, if x1.is_sign_negative() { back[1] } else { a[1] }];
    const SIGN: u64 = 1 << 63;
    (f64::from_bits(a[0].to_bits() ^ (y0.to_bits() & SIGN)), f64::from_bits(a[1].to_bits() ^ (y1.to_bits() & SIGN)))
}

/// `atan2(y, x)` in `f32` (Cephes `atanf` kernel), the same reduction as [`atan2_f64`].
#[inline]
pub fn atan2_f32(y: f32, x: f32) -> f32 {
    use core::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = if ay > ax { (ax, ay) } else { (ay, ax) };
    if !(hi > 1e-18 && hi < 1e18) {
        return RealField::atan2(y, x);
    }
    let reduce = lo > 0.414_213_56 * hi;
    let (num, den) = if reduce { (lo - hi, lo + hi) } else { (lo, hi) };
    let u = num / den;
    let z = u * u;
    let k =
        (((8.053_744_495_38e-2 * z - 1.387_768_560_32e-1) * z + 1.997_771_064_78e-1) * z - 3.333_294_915_39e-1) * z * u
            + u;
    let atan_t = if reduce { FRAC_PI_4 + k } else { k };
    let a = if ay > ax { FRAC_PI_2 - atan_t } else { atan_t };
    let a = if x.is_sign_negative() { PI - a } else { a };
    if y.is_sign_negative() {
        -a
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Evenly spaced points over `[lo, hi]` plus the multiples of π/4 and their neighbours.
    fn sweep(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> {
        let grid = (0..=n).map(move |k| lo + (hi - lo) * k as f64 / n as f64);
        let quarter = (-40..=40).flat_map(|k| {
            let x = k as f64 * core::f64::consts::FRAC_PI_4;
            [x, f64::from_bits(x.to_bits() + 1), x - 1e-9, x + 1e-9]
        });
        grid.chain(quarter.filter(move |x| *x >= lo && *x <= hi))
    }

    #[test]
    fn sin_cos_f64_matches_full_range() {
        let mut worst = 0.0_f64;
        for x in sweep(-7.0, 7.0, 400_000).chain(sweep(-2e4, 2e4, 200_000)) {
            let (s, c) = sin_cos_f64(x);
            let (sr, cr) = ComplexField::sin_cos(x);
            worst = worst.max((s - sr).abs()).max((c - cr).abs());
        }
        // 1.5 ulp of 1: the direct path's sin polynomial near ±π/2 cancels r − r³/6 + …
        assert!(worst <= 3.4e-16, "worst {worst:e}");
        // Outside the fast range and non-finite: the full-range result exactly.
        for x in [1e6, -3e7, 1e300, f64::INFINITY, f64::NAN] {
            let (s, c) = sin_cos_f64(x);
            let (sr, cr) = ComplexField::sin_cos(x);
            assert!(s.to_bits() == sr.to_bits() || (s.is_nan() && sr.is_nan()));
            assert!(c.to_bits() == cr.to_bits() || (c.is_nan() && cr.is_nan()));
        }
        assert_eq!(sin_cos_f64(0.0), (0.0, 1.0));
    }

    #[test]
    fn sin_cos_f64_is_relatively_accurate_near_zeros() {
        // Near kπ the result is small; the reduction keeps its relative accuracy.
        for k in 1..=20 {
            let x = k as f64 * core::f64::consts::PI;
            let (s, _) = sin_cos_f64(x);
            let (sr, _) = ComplexField::sin_cos(x);
            assert!((s - sr).abs() <= 4.0 * f64::EPSILON * sr.abs(), "k = {k}: {s:e} vs {sr:e}");
        }
    }

    #[test]
    fn sin_cos_f32_matches_full_range() {
        let mut worst = 0.0_f64;
        for x in sweep(-7.0, 7.0, 200_000).chain(sweep(-4096.0, 4096.0, 100_000)) {
            let xf = x as f32;
            let (s, c) = sin_cos_f32(xf);
            let (sr, cr) = ComplexField::sin_cos(f64::from(xf));
            worst = worst.max((f64::from(s) - sr).abs()).max((f64::from(c) - cr).abs());
        }
        // 1.2 ulp of 1 (the full-range sinf/cosf: 3.3e-8).
        assert!(worst <= 1.4e-7, "worst {worst:e}");
    }

    #[test]
    fn atan2_matches_full_range_in_every_octant() {
        let (mut w64, mut w32) = (0.0_f64, 0.0_f64);
        for k in 0..=100_000 {
            let phi = -core::f64::consts::PI + core::f64::consts::TAU * k as f64 / 100_000.0;
            for r in [1e-9, 0.37, 1.0, 12.5, 3e7] {
                let (s, c) = ComplexField::sin_cos(phi);
                let (y, x) = (r * s, r * c);
                w64 = w64.max((atan2_f64(y, x) - RealField::atan2(y, x)).abs());
                let (yf, xf) = (y as f32, x as f32);
                let reference = RealField::atan2(f64::from(yf), f64::from(xf));
                w32 = w32.max((f64::from(atan2_f32(yf, xf)) - reference).abs());
            }
        }
        assert!(w64 <= 4.5e-16, "f64 worst {w64:e}");
        // About 1 ulp of π in f32 (the full-range atan2f: 2.3e-7 against the same reference).
        assert!(w32 <= 2.6e-7, "f32 worst {w32:e}");
        // Axes, zeros, signed zeros, non-finite: the full-range conventions.
        for (y, x) in [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0), (0.0, 0.0), (-0.0, -1.0), (f64::NAN, 1.0)] {
            let (a, b) = (atan2_f64(y, x), RealField::atan2(y, x));
            assert!((a - b).abs() <= 4.5e-16 || (a.is_nan() && b.is_nan()), "atan2({y}, {x}) = {a} vs {b}");
        }
    }

    /// Bits of a pair of results (NaNs compared as NaN).
    fn same(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    /// Angles of every path of `sin_cos_f64`: direct, Cody–Waite, full range, special.
    fn angles() -> impl Iterator<Item = f64> {
        let special = [0.0, -0.0, 1e-300, 1e6, -3e7, 1e300, f64::INFINITY, f64::NEG_INFINITY, f64::NAN];
        sweep(-7.0, 7.0, 3_000).chain(sweep(-300.0, 300.0, 3_000)).chain(special)
    }

    #[test]
    fn sin_cos_pair_is_two_sin_cos_bit_for_bit() {
        extern crate std;
        let xs: std::vec::Vec<f64> = angles().collect();
        // Every combination of paths: pairs of neighbours and of far-apart angles.
        for (i, &a) in xs.iter().enumerate() {
            for b in [xs[(i * 7919 + 13) % xs.len()], xs[(i + 1) % xs.len()], a + 4.0, -a] {
                let ((sa, ca), (sb, cb)) = sin_cos_pair_f64(a, b);
                let ((sa2, ca2), (sb2, cb2)) = (sin_cos_f64(a), sin_cos_f64(b));
                assert!(same(sa, sa2) && same(ca, ca2) && same(sb, sb2) && same(cb, cb2), "({a:e}, {b:e})");
            }
        }
    }

    #[test]
    fn atan2_pair_is_two_atan2_bit_for_bit() {
        extern crate std;
        let v: std::vec::Vec<f64> = sweep(-3.0, 3.0, 120)
            .chain([0.0, -0.0, 1e-160, -1e-160, 1e-300, 2e150, -1e200, f64::INFINITY, f64::NEG_INFINITY, f64::NAN])
            .collect();
        for (i, &y0) in v.iter().enumerate() {
            for (j, &x0) in v.iter().enumerate() {
                let (y1, x1) = (v[(i * 31 + j * 17 + 5) % v.len()], v[(i * 13 + j * 29 + 1) % v.len()]);
                let (a, b) = atan2_pair_f64(y0, x0, y1, x1);
                assert!(same(a, atan2_f64(y0, x0)), "atan2({y0:e}, {x0:e})");
                assert!(same(b, atan2_f64(y1, x1)), "atan2({y1:e}, {x1:e})");
            }
        }
    }
}
