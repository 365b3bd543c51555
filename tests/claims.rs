//! The dissertation's comparative claims (spec section 9) against this faithful
//! implementation.
//!
//! Where a claim holds, the test asserts it with a margin that the measurement clears
//! comfortably. Where it does not, the test asserts the relation as measured, so that a
//! behaviour change is seen; the reproduction report explains each of those (they are
//! marked "NOT REPRODUCED" below). Noisy claims are checked over the noise seeds 0–3, not
//! only the built-in seed 0, so that no assertion rests on one lucky draw. All numbers in
//! the comments are `max |e|` for t ≥ 1 s (rad) unless stated, shoulder / elbow.
//!
//! Chapter 5 (stability below 100.2 kg) and the Φ/λ bounds of Theorems 1 and 3 under their
//! assumptions are in `tests/theorems.rs`.

mod common;

use pmctl::control::metrics::Metrics;
use pmctl::control::scenario::{ControllerKind, ControllerSpec, Scenario, ScenarioName};
use pmctl::control::AntiWindup;

use ControllerKind::{Fsmc, Ismc, Smc};
use ScenarioName::*;

const SEEDS: [u64; 4] = [0, 1, 2, 3];

fn run(name: ScenarioName, kind: ControllerKind, noise_dbw: f64, seed: u64) -> Metrics<2> {
    let mut sc = common::scenario(name, kind);
    sc.sim.noise_dbw = noise_dbw;
    sc.sim.seed = seed;
    let out = common::run_metrics(&sc);
    assert!(!out.diverged, "{} {} {noise_dbw} dBW seed {seed}", name.as_str(), kind.as_str());
    out.metrics
}

fn quiet(name: ScenarioName, kind: ControllerKind) -> Metrics<2> {
    run(name, kind, f64::NEG_INFINITY, 0)
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = v.collect();
    v.iter().sum::<f64>() / v.len() as f64
}

// ---------------------------------------------------------------------------------------------
// Chapter 6

/// ch. 6, (6.9): "three random arms, M = 14.6 and 29.2 kg: error within Φ/λ = 0.1 rad,
/// smooth Δp" — HOLDS. Measured (seeds 0, 1, 2): 0.019, 0.016, 0.022 (14.6 kg);
/// 0.012, 0.045, 0.052 (29.2 kg).
#[test]
fn ch6_sines_random_arms_track_within_phi_over_lambda_with_smooth_effort() {
    for name in [Ch6Sines, Ch6SinesHeavy] {
        for seed in [0, 1, 2] {
            let mut sc = Scenario::builtin(name);
            sc.sim.seed = seed;
            let out = common::run_metrics(&sc);
            let (d_f, d_b) = out.uncertainty.unwrap();
            assert!(d_f.abs() <= 0.3 && d_b.abs() <= 0.3);
            let m = out.metrics;
            let label = format!("{} seed {seed} (δ_f = {d_f:.3}, δ_b = {d_b:.3})", name.as_str());
            let bound = sc.theorem_bound().unwrap()[0];
            assert_eq!(bound, 0.1);
            assert!(m.max_error[0] <= 0.6 * bound, "{label}: {}", m.max_error[0]);
            // Smooth: the total variation rate of Δp is below that of a sinusoid at the
            // reference's highest frequency (0.09 Hz) with the same RMS, 4√2·f·rms = 0.51·rms.
            // Measured 0.025–0.070·rms.
            let smooth = 4.0 * 2f64.sqrt() * 0.09 * m.effort_rms[0];
            assert!(m.chattering[0] <= smooth, "{label}: chattering {} > {smooth}", m.chattering[0]);
        }
    }
}

/// ch. 6, 29.2 kg: "tricep pressure is mostly zero" — HOLDS (measured: at 0 kPa in every
/// period for seed 0), with the bicep far above the valid 620.5 kPa (max 1765 kPa) as
/// spec section 3 predicts.
#[test]
fn ch6_heavy_load_floors_the_tricep_and_overdrives_the_bicep() {
    let (out, recs) = common::run_recorded::<f64>(&Scenario::builtin(Ch6SinesHeavy));
    let zero = recs.iter().filter(|r| r.pressure[1] == 0.0).count() as f64 / recs.len() as f64;
    assert!(zero > 0.5, "tricep at 0 kPa in {:.0} % of the periods", 100.0 * zero);
    let p_max = recs.iter().map(|r| r.pressure[0]).fold(0.0, f64::max);
    assert!(p_max > 1000.0, "bicep peak {p_max} kPa");
    assert!(out.metrics.time_outside_valid_pressure > 0.9 * out.metrics.duration);
}

/// ch. 6, (6.10): "error within 0.03 except during fast transitions, where pressures
/// saturate" — NOT REPRODUCED. Within 206.8–620.5 kPa the bicep cannot hold 14.6 kg at
/// θ = π/4 (≈ 32 N·m against 46.6 N·m of gravity, spec section 3): the limb falls from the
/// first plateau onto its θ = 0 stop (at t = 1.24 s) and stays there, since the bicep's
/// moment arm a·sin θ vanishes at θ = 0. Measured max error 2.356 rad (= 3π/4).
#[test]
fn ch6_square_wave_loses_the_plateaus_and_rests_on_the_stop() {
    let sc = Scenario::builtin(Ch6Square);
    let (out, recs) = common::run_recorded::<f64>(&sc);
    let first = recs.iter().find(|r| r.at_stop[0]).map(|r| r.t).expect("reaches the stop");
    assert!(first < 2.0, "first on the stop at {first} s");
    assert!(recs.iter().filter(|r| r.t >= first).all(|r| r.theta[0] == 0.0), "stays on the θ = 0 stop");
    let m = out.metrics;
    assert!(m.time_at_joint_stop[0] > 0.9 * m.duration, "{} s on the stop", m.time_at_joint_stop[0]);
    assert!((m.max_error[0] - 3.0 * std::f64::consts::FRAC_PI_4).abs() < 1e-6, "{}", m.max_error[0]);
    assert!(m.time_at_pressure_limit > 0.9 * m.duration, "the bicep is at its limit throughout");
}

// ---------------------------------------------------------------------------------------------
// Chapter 7 (no perturbation; Table 3 arm)

const CH7: [ScenarioName; 3] = [Ch7VerticalLine, Ch7Spline, Ch7Circle];

/// ch. 7: "FSMC better than SMC" on the vertical line, spline and circle — HOLDS, by a
/// factor of ~4.5: FSMC/SMC max error 0.0188/0.0898, 0.0356/0.1605 (line);
/// 0.0186/0.0861, 0.0276/0.1165 (spline); 0.0180/0.0862, 0.0286/0.1275 (circle).
#[test]
fn ch7_fsmc_beats_smc_on_every_path() {
    for name in CH7 {
        let (f, s) = (quiet(name, Fsmc), quiet(name, Smc));
        for j in 0..2 {
            let label = format!("{} joint {j}", name.as_str());
            assert!(
                f.max_error[j] < 0.4 * s.max_error[j],
                "{label}: FSMC {} vs SMC {}",
                f.max_error[j],
                s.max_error[j]
            );
            assert!(
                f.rms_error[j] < 0.4 * s.rms_error[j],
                "{label}: rms FSMC {} vs SMC {}",
                f.rms_error[j],
                s.rms_error[j]
            );
        }
    }
}

/// ch. 7, vertical line: "FSMC both joints within 0.01 rad; SMC 0.035 (elbow), 0.06
/// (shoulder)" — NOT REPRODUCED in absolute terms: FSMC 0.0188 / 0.0356, SMC 0.0898 /
/// 0.1605, and for SMC the elbow, not the shoulder, is the worse joint. (The text's arm
/// used unprinted worst-case coefficient sets; ours is the Table 3 arm.)
#[test]
fn ch7_vertical_line_absolute_errors_as_measured() {
    let (f, s) = (quiet(Ch7VerticalLine, Fsmc), quiet(Ch7VerticalLine, Smc));
    for j in 0..2 {
        assert!(f.max_error[j] > 0.01 && f.max_error[j] < 0.05, "FSMC joint {j}: {}", f.max_error[j]);
    }
    assert!(s.max_error[0] > 0.06 && s.max_error[0] < 0.12, "SMC shoulder {}", s.max_error[0]);
    assert!(s.max_error[1] > 0.035 && s.max_error[1] < 0.2, "SMC elbow {}", s.max_error[1]);
    assert!(s.max_error[1] > 1.3 * s.max_error[0], "SMC: elbow worse than shoulder");
}

/// ch. 7: FSMC "without obvious chattering" — HOLDS relative to the other sliding modes:
/// the total variation of Δp per second is at most ~2.2× the boundary-layer SMC's (76–104
/// against 42–76 kPa/s) and 1/50 of the ISMC's (6100–10100 kPa/s).
#[test]
fn ch7_fsmc_does_not_chatter() {
    for name in CH7 {
        let (f, s, i) = (quiet(name, Fsmc), quiet(name, Smc), quiet(name, Ismc));
        for j in 0..2 {
            let label = format!("{} joint {j}", name.as_str());
            assert!(
                f.chattering[j] < 3.0 * s.chattering[j],
                "{label}: FSMC {} vs SMC {}",
                f.chattering[j],
                s.chattering[j]
            );
            assert!(
                f.chattering[j] < 0.05 * i.chattering[j],
                "{label}: FSMC {} vs ISMC {}",
                f.chattering[j],
                i.chattering[j]
            );
        }
    }
}

/// ch. 7, figures 22–23 (circle, FSMC): "|â − a| stays below A; G inside its bounds".
/// * |â1 − a1| < A1 = 25: HOLDS (max 17.1 rad/s²).
/// * |â2 − a2| < A2 = 15: NOT REPRODUCED (max 22.1 rad/s²) with the Table 3 arm.
/// * G = (I + Δ)·Ĝ with |Δ_ii| ≤ 0.5, Δ_ij = 0 (7.16b): NOT REPRODUCED as printed — with the
///   same inertia in G = D⁻¹·diag(τ1) and Ĝ = D⁻¹·diag(τ̂1), G·Ĝ⁻¹ = D⁻¹·diag(τ1/τ̂1)·D is
///   not diagonal (|Δ21| up to 1.96). The right-multiplicative form G = Ĝ·(I + Δ) HOLDS:
///   Ĝ⁻¹·G − I = diag(−0.453, +0.202). Element-wise, G_ij/Ĝ_ij ∈ {0.547, 1.202} ⊂ [0.5, 1.5]
///   (figure 23's "inside the bounds"): HOLDS.
#[test]
fn ch7_circle_model_errors_against_the_bounds_of_7_16() {
    use nalgebra::Matrix2;
    let sc = common::scenario(Ch7Circle, Fsmc);
    let mut da = [0.0f64; 2];
    let mut left = [[0.0f64; 2]; 2];
    let mut right = Matrix2::<f64>::zeros();
    let mut right_diag = [[f64::INFINITY, f64::NEG_INFINITY]; 2];
    let mut ratio = [f64::INFINITY, f64::NEG_INFINITY];
    pmctl::control::scenario::run_scenario_with::<f64, _>(&sc, true, |r| {
        let c = r.model_error.expect("model comparison requested");
        let g = Matrix2::new(c.g[0], c.g[1], c.g[2], c.g[3]);
        let gh = Matrix2::new(c.g_hat[0], c.g_hat[1], c.g_hat[2], c.g_hat[3]);
        let gh_inv = gh.try_inverse().unwrap();
        let (l, rr) = (g * gh_inv - Matrix2::identity(), gh_inv * g - Matrix2::identity());
        for i in 0..2 {
            da[i] = da[i].max((c.a_hat[i] - c.a[i]).abs());
            right_diag[i] = [right_diag[i][0].min(rr[(i, i)]), right_diag[i][1].max(rr[(i, i)])];
            for j in 0..2 {
                left[i][j] = left[i][j].max(l[(i, j)].abs());
                if i != j {
                    right[(i, j)] = right[(i, j)].max(rr[(i, j)].abs());
                }
            }
        }
        for k in 0..4 {
            let q = c.g[k] / c.g_hat[k];
            ratio = [ratio[0].min(q), ratio[1].max(q)];
        }
    })
    .unwrap();
    assert!(da[0] < 25.0, "|â1 − a1| max {}", da[0]);
    assert!(da[1] > 15.0 && da[1] < 30.0, "|â2 − a2| max {} (A2 = 15)", da[1]);
    assert!(left[1][0] > 0.5, "printed (7.16b): off-diagonal Δ21 up to {}", left[1][0]);
    assert!(right.norm() < 1e-9, "Ĝ⁻¹·G is diagonal: {right}");
    for d in right_diag {
        assert!(d[0] >= -0.5 && d[1] <= 0.5, "diagonal of Ĝ⁻¹·G − I in {d:?}");
    }
    assert!(ratio[0] >= 0.5 && ratio[1] <= 1.5, "G_ij/Ĝ_ij in {ratio:?}");
}

/// [LQ04]: "SMC (Λ = 5, Φ = 1) within Φ/λ = 0.2 rad after transients on spline, line,
/// circle" — HOLDS without perturbation (worst: 0.1605, vertical line elbow).
#[test]
fn lq04_smc_within_phi_over_lambda() {
    for name in [Ch7VerticalLine, Ch7Spline, Ch7Circle, Ch8SlopingLine] {
        let sc = common::scenario(name, Smc);
        let bound = sc.theorem_bound().unwrap();
        let m = run(name, Smc, f64::NEG_INFINITY, 0);
        for j in 0..2 {
            assert_eq!(bound[j], 0.2);
            assert!(m.max_error[j] <= bound[j], "{} joint {j}: {}", name.as_str(), m.max_error[j]);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Chapter 8 (Table 3 arm, Gaussian perturbation)

/// The ISMC runs saturate their pressures for about half of each run, and where a
/// saturation burst falls is sensitive to the smallest change (one period's inflation
/// status moves the ch8-spline elbow max error from 0.039 to 0.098). The ch. 8 claims are
/// therefore checked per seed only where every seed group 0–3, 4–7, 8–11, 12–15 clears the
/// margin, and otherwise on the mean over seeds 0–3; the ranges in the comments are over
/// the 16 seeds.
fn ch8_pair(name: ScenarioName, noise: f64) -> Vec<(Metrics<2>, Metrics<2>)> {
    SEEDS.iter().map(|&s| (run(name, Ismc, noise, s), run(name, Smc, noise, s))).collect()
}

/// ch. 8, sloping line, 10 dBW: "ISMC better than SMC" — HOLDS, by a factor 4–8 in max
/// and RMS error (ISMC/SMC ≤ 0.24; seed 0: ISMC 0.0093 / 0.0141, SMC 0.0790 / 0.0816).
#[test]
fn ch8_sloping_line_ismc_beats_smc() {
    for (seed, (i, s)) in SEEDS.iter().zip(ch8_pair(Ch8SlopingLine, 10.0)) {
        for j in 0..2 {
            let label = format!("seed {seed} joint {j}");
            assert!(
                i.max_error[j] < 0.35 * s.max_error[j],
                "{label}: ISMC {} vs SMC {}",
                i.max_error[j],
                s.max_error[j]
            );
            assert!(
                i.rms_error[j] < 0.35 * s.rms_error[j],
                "{label}: rms ISMC {} vs SMC {}",
                i.rms_error[j],
                s.rms_error[j]
            );
        }
    }
}

/// ch. 8, spline, 10 dBW: "ISMC shoulder ≤ 0.01, elbow ≤ 0.03 after transients; SMC to
/// 0.07 / 0.06" — the ranking HOLDS: ISMC/SMC RMS error ≤ 0.38 at every seed, mean max
/// error ratio 0.34–0.62 (single seeds up to 0.97); seed 0: ISMC 0.0240 / 0.0391, SMC
/// 0.0894 / 0.1169. The absolute numbers are NOT REPRODUCED: ISMC 0.016–0.043 / 0.035–0.070,
/// SMC 0.089–0.094 / 0.110–0.124.
#[test]
fn ch8_spline_10_dbw() {
    let runs = ch8_pair(Ch8Spline, 10.0);
    for j in 0..2 {
        let (i, s) = (mean(runs.iter().map(|r| r.0.max_error[j])), mean(runs.iter().map(|r| r.1.max_error[j])));
        assert!(i < 0.8 * s, "joint {j}: mean max ISMC {i} vs SMC {s}");
        assert!(i > [0.01, 0.03][j], "joint {j}: mean ISMC max {i} (text: ≤ 0.01 / 0.03)");
    }
    for (seed, (i, s)) in SEEDS.iter().zip(&runs) {
        for j in 0..2 {
            assert!(
                i.rms_error[j] < 0.5 * s.rms_error[j],
                "seed {seed} joint {j}: rms {} vs {}",
                i.rms_error[j],
                s.rms_error[j]
            );
        }
        assert!(s.max_error[0] > 0.07 && s.max_error[1] > 0.06, "seed {seed}: SMC {:?}", s.max_error);
    }
}

/// ch. 8, circle, 10 dBW: "ISMC better than SMC" — NOT REPRODUCED in max error: ISMC's
/// switching term saturates the pressures (2.2–2.5 s of 5 s at a limit, SMC 0.07 s) and
/// the bursts give ISMC 1.3–2.3× SMC's max error at every seed (seed 0: ISMC 0.1417 /
/// 0.2313, SMC 0.0850 / 0.1350). In RMS error ISMC is better on average (mean ratio 0.57 /
/// 0.75).
#[test]
fn ch8_circle_10_dbw_ismc_worse_in_max_better_in_rms() {
    let runs = ch8_pair(Ch8Circle, 10.0);
    for (seed, (i, s)) in SEEDS.iter().zip(&runs) {
        for j in 0..2 {
            let label = format!("seed {seed} joint {j}");
            assert!(
                i.max_error[j] > 1.2 * s.max_error[j],
                "{label}: ISMC {} vs SMC {}",
                i.max_error[j],
                s.max_error[j]
            );
        }
        assert!(i.time_at_pressure_limit > 2.0 && s.time_at_pressure_limit < 0.2, "seed {seed}");
    }
    for j in 0..2 {
        let (i, s) = (mean(runs.iter().map(|r| r.0.rms_error[j])), mean(runs.iter().map(|r| r.1.rms_error[j])));
        assert!(i < 0.9 * s, "joint {j}: mean rms ISMC {i} vs SMC {s}");
    }
}

/// ch. 8, circle, 30 dBW: "ISMC shoulder ≤ 0.03, elbow ≤ 0.04; SMC up to 0.08 / 0.06" —
/// NOT REPRODUCED: ISMC 0.19–0.46 / 0.26–0.74 and SMC 0.16–0.25 / 0.37–0.57 at every seed;
/// ISMC's mean shoulder max error is 1.4–2.0× SMC's, the elbows are comparable (mean ratio
/// 0.8–1.3 depending on the seed group), so ISMC is not better on either joint.
#[test]
fn ch8_circle_30_dbw_ismc_not_better_than_smc() {
    let runs = ch8_pair(Ch8Circle, 30.0);
    let ratio = |j: usize| mean(runs.iter().map(|r| r.0.max_error[j])) / mean(runs.iter().map(|r| r.1.max_error[j]));
    assert!(ratio(0) > 1.2, "shoulder: mean ISMC/SMC {}", ratio(0));
    assert!(ratio(1) > 0.6, "elbow: mean ISMC/SMC {}", ratio(1));
    for (seed, (i, s)) in SEEDS.iter().zip(&runs) {
        assert!(i.max_error[0] > 0.15 && i.max_error[1] > 0.2, "seed {seed}: ISMC {:?}", i.max_error);
        assert!(s.max_error[0] > 0.08 && s.max_error[1] > 0.06, "seed {seed}: SMC {:?}", s.max_error);
    }
}

/// ch. 8, circle, 50 dBW: "ISMC unchanged; SMC fails to track" — NOT REPRODUCED: at
/// σ = 316 rad/s² per period both fail (max errors 1.8–2.7 rad: the joints are thrown
/// between their stops); ISMC's error is > 5× its 10 dBW value.
#[test]
fn ch8_circle_50_dbw_both_fail() {
    for seed in SEEDS {
        let (i, s) = (run(Ch8Circle, Ismc, 50.0, seed), run(Ch8Circle, Smc, 50.0, seed));
        let i10 = run(Ch8Circle, Ismc, 10.0, seed);
        for j in 0..2 {
            assert!(
                i.max_error[j] > 1.0 && s.max_error[j] > 1.0,
                "seed {seed} joint {j}: {} {}",
                i.max_error[j],
                s.max_error[j]
            );
            assert!(i.max_error[j] > 5.0 * i10.max_error[j], "seed {seed} joint {j}");
        }
    }
}

/// ch. 8: ISMC "no chattering" — NOT REPRODUCED: `−Ĝ⁻¹·K·sgn(S)` with K = 50 through the
/// τ = 0.01 s filter swings Δp by ~100 kPa from period to period; its total variation is
/// 14–19× SMC's at 10 dBW (7400–9900 against 500–600 kPa/s) and ~150× without noise, and
/// it drives the pressures to their limits 2.3–3.1 s of 5 s.
#[test]
fn ch8_ismc_chatters() {
    for name in [Ch8Spline, Ch8SlopingLine, Ch8Circle] {
        let (i, s) = (run(name, Ismc, 10.0, 0), run(name, Smc, 10.0, 0));
        let (iq, sq) = (quiet(name, Ismc), quiet(name, Smc));
        for j in 0..2 {
            let label = format!("{} joint {j}", name.as_str());
            assert!(i.chattering[j] > 10.0 * s.chattering[j], "{label}: {} vs {}", i.chattering[j], s.chattering[j]);
            assert!(
                iq.chattering[j] > 50.0 * sq.chattering[j],
                "{label}: {} vs {}",
                iq.chattering[j],
                sq.chattering[j]
            );
        }
        assert!(i.time_at_pressure_limit > 2.0, "{}: {}", name.as_str(), i.time_at_pressure_limit);
    }
}

/// Spec section 6 asks for the anti-windup option to be compared. Measured at 10 dBW:
/// conditional integration does not help — the saturation comes from the switching term,
/// not from integral wind-up. Mean max error with/without over seeds 0–3: 1.43 / 1.28
/// (spline), 1.22 / 1.16 (circle); over other seed groups 0.92–1.11 and 1.02–1.21.
#[test]
fn ch8_ismc_conditional_anti_windup_does_not_help() {
    for name in [Ch8Spline, Ch8Circle] {
        let mut with = Vec::new();
        let mut without = Vec::new();
        for seed in SEEDS {
            without.push(run(name, Ismc, 10.0, seed));
            let mut sc = Scenario::builtin(name);
            sc.sim.seed = seed;
            match &mut sc.controller {
                ControllerSpec::Ismc(p) => p.anti_windup = AntiWindup::Conditional,
                _ => unreachable!(),
            }
            with.push(common::run_metrics(&sc).metrics);
        }
        for j in 0..2 {
            let (a, b) = (mean(with.iter().map(|m| m.max_error[j])), mean(without.iter().map(|m| m.max_error[j])));
            assert!(a > 0.85 * b, "{} joint {j}: mean max error with {a}, without {b}", name.as_str());
        }
        let (a, b) = (
            mean(with.iter().map(|m| m.time_at_pressure_limit)),
            mean(without.iter().map(|m| m.time_at_pressure_limit)),
        );
        assert!(a > 0.9 * b, "{}: time at a pressure limit with {a}, without {b}", name.as_str());
    }
}
