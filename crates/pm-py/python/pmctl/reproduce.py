"""Reproduction of the dissertation's simulations: figures and ``REPORT.md``.

``pmctl reproduce --out DIR`` (or :func:`reproduce`) runs every simulation of chapters 5–8,
draws every figure the dissertation shows in kind, and writes a report with a table of each
claim (model specification, section 9) beside what pmctl measures, the setting that produced
it, and a verdict computed from the numbers by a stated rule. Nothing here is tuned to match:
every run uses the scenario exactly as built in (``pmctl show NAME`` prints it).
"""

from __future__ import annotations

import datetime as _dt
import json
import platform
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

import pmctl

__all__ = ["Claim", "reproduce"]

#: Seeds over which every noisy claim is measured (the worst over seeds is reported).
NOISE_SEEDS = (0, 1, 2, 3, 4)
#: Seeds of the chapter 6 "three random arms".
ARM_SEEDS = (0, 1, 2)


@dataclass
class Claim:
    """One claim of the dissertation beside what pmctl measured."""

    where: str
    claim: str
    measured: str
    setting: str
    verdict: str  # "holds", "partly", "does not hold"
    explanation: str
    figures: list[str] = field(default_factory=list)
    numbers: dict[str, Any] = field(default_factory=dict)


def _fmt(x: Sequence[float] | float, digits: int = 3) -> str:
    if isinstance(x, (list, tuple, np.ndarray)):
        return " / ".join(f"{float(v):.{digits}f}" for v in x)
    return f"{float(x):.{digits}f}"


def _worst(results: Sequence[Any], key: str = "max_error") -> list[float]:
    joints = results[0].joints
    return [max(float(r.metrics[key][j]) for r in results) for j in range(joints)]


class _Figures:
    """Saves figures under ``figures/`` and remembers their relative paths."""

    def __init__(self, root: Path, enabled: bool) -> None:
        self.root = root
        self.enabled = enabled
        self.dir = root / "figures"
        self.dir.mkdir(parents=True, exist_ok=True)

    def save(self, name: str, draw: Callable[[Any], None], *, nrows: int = 1, ncols: int = 1,
             size: tuple[float, float] = (8.0, 4.0)) -> str | None:
        if not self.enabled:
            return None
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(nrows, ncols, figsize=size, squeeze=False)
        draw(axes if (nrows, ncols) != (1, 1) else axes[0, 0])
        fig.tight_layout()
        path = self.dir / f"{name}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        return f"figures/{name}.png"


def _plots_available() -> bool:
    try:
        import matplotlib  # noqa: F401

        from pmctl import plot  # noqa: F401
    except ImportError:
        return False
    return True


def _transition_mask(r: Any, settle: float) -> np.ndarray:
    """Periods during the pseudo-square's ramps and `settle` seconds after each."""
    moving = np.abs(r.dtheta_ref[:, 0]) > 0
    mask = moving.copy()
    n_settle = int(round(settle / r.dt))
    idx = np.flatnonzero(moving)
    for i in idx:
        mask[i : i + n_settle + 1] = True
    return mask


# --------------------------------------------------------------------------- chapter 5


def _chapter5(figs: _Figures) -> list[Claim]:
    hm = pmctl.HangingMass()  # 91.6 kg, g = 9.8, nominal coefficients
    bound = hm.max_stable_mass(c=0.1, b0=0.6)
    ev = hm.closed_loop_eigenvalues(c=0.1, b0=0.6)
    r = pmctl.simulate("ch5-hanging-mass")
    y = r.error[:, 0]
    # Envelope decay of the nonlinear run against Re λ of the linearisation.
    peaks = [i for i in range(1, len(y) - 1) if abs(y[i]) >= abs(y[i - 1]) and abs(y[i]) >= abs(y[i + 1])]
    rate = float("nan")
    if len(peaks) >= 4:
        tp = r.t[peaks]
        yp = np.log(np.abs(y[peaks]))
        rate = float(np.polyfit(tp, yp, 1)[0])
    lin_rate = float(np.real(ev[0]))
    # The same prediction with the mean of the inflation and deflation B0 (the muscle
    # inflates about half of each oscillation in the nonlinear run).
    coeffs = pmctl.Muscle("nominal").coefficients
    mean_b0 = 0.5 * (coeffs[4] + coeffs[6])
    mean_rate = float(np.real(hm.closed_loop_eigenvalues(c=0.1, b0=mean_b0)[0]))
    # Linear prediction y(t) from y(0) = 0.01, ẏ(0) = 0 by the closed-loop matrix D.
    a, b = hm.linearize()
    d = a + np.outer(b, [1.0, 0.1])
    w, v = np.linalg.eig(d)
    coeff = np.linalg.solve(v, np.array([y[0], 0.0]))
    y_lin = np.real((v @ (coeff[:, None] * np.exp(np.outer(w, r.t))))[0])
    stable_nl = bool(np.max(np.abs(y[-1000:])) < np.max(np.abs(y[:1000])))
    masses = [90.0, 100.0, 100.5, 110.0]
    table = {m: bool(np.all(np.real(pmctl.HangingMass(mass=m).closed_loop_eigenvalues(c=0.1, b0=0.6)) < 0))
             for m in masses}

    def draw(ax: Any) -> None:
        ax.plot(r.t, y * 1e3, label="nonlinear (5.6)")
        ax.plot(r.t, y_lin * 1e3, "--", label="linearised (5.11)")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("y = x − (F0 − Mg)/K0 (mm)")
        ax.set_title("Chapter 5: P = y1 + 0.1·y2, M = 91.6 kg")
        ax.legend()

    fig = figs.save("ch5_hanging_mass", draw)
    holds = bound is not None and abs(bound - 100.2) < 0.5 and lin_rate < 0 and stable_nl
    return [Claim(
        where="ch. 5",
        claim="state feedback with c = 0.1 stabilises the hanging mass for M < 100.2 kg",
        measured=(f"stable for M < {bound:.2f} kg (closed form of (5.15)); eigenvalues at 91.6 kg "
                  f"{ev[0].real:.5f} ± {abs(ev[0].imag):.4f}j; the nonlinear run decays at "
                  f"{rate:.5f} 1/s vs Re λ = {lin_rate:.5f} 1/s; stable at "
                  + ", ".join(f"{m} kg: {'yes' if s else 'no'}" for m, s in table.items())),
        setting="c = 0.1, B0 = 0.6, g = 9.8, nominal (5.2); nonlinear (5.6) without pressure limits from y(0) = 0.01 m, 600 s",
        verdict="holds" if holds else "does not hold",
        explanation=("The bound and the eigenvalues reproduce (5.14)–(5.16). The linearisation point P = 0 is "
                     "outside the valid pressure range and the equilibrium contraction is "
                     f"{hm.equilibrium_offset:.1f} m in these units, so this is a statement about the "
                     "mathematics of (5.6), not about a physical muscle. The decay is very slow "
                     f"(worst-case time constant ≈ {-1 / lin_rate:.0f} s). The nonlinear run decays faster than the "
                     "worst case B0 = 0.6 predicts because the muscle inflates during part of each oscillation "
                     f"(B0 = 1.01): with the mean B0 = {mean_b0:.3f} the linearisation predicts {mean_rate:.5f} 1/s."),
        figures=[f for f in [fig] if f],
        numbers={"max_stable_mass": bound, "eigenvalues": [str(e) for e in ev], "nonlinear_rate": rate,
                 "linear_rate": lin_rate},
    )]


# --------------------------------------------------------------------------- chapter 6


def _chapter6(figs: _Figures) -> list[Claim]:
    from pmctl import plot

    claims: list[Claim] = []
    for name, mass, fig_e, fig_u in (("ch6-sines", 14.6, 9, 10), ("ch6-sines-heavy", 29.2, 11, 12)):
        runs = [pmctl.simulate(name, seed=s) for s in ARM_SEEDS]
        worst = _worst(runs)[0]
        bound = float(runs[0].bound[0])
        chatter = max(float(r.metrics["chattering"][0]) for r in runs)
        outside = max(float(r.metrics["time_outside_valid_pressure"]) for r in runs)
        pmax = max(float(np.max(r.pressure)) for r in runs)
        tricep_zero = max(float(np.mean(r.pressure[:, 1] <= 0.0)) for r in runs)
        above = max(float(np.mean(r.pressure[:, 0] > 620.5)) for r in runs)
        figures = []

        def draw_err(ax: Any, runs: list[Any] = runs) -> None:
            for r in runs:
                ax.plot(r.t, r.error[:, 0], label=f"δf = {r.uncertainty[0]:+.2f}, δb = {r.uncertainty[1]:+.2f}")
            ax.axhline(bound, ls="--", c="k", lw=0.8)
            ax.axhline(-bound, ls="--", c="k", lw=0.8, label="±Φ/λ")
            ax.set_xlabel("t (s)")
            ax.set_ylabel("e (rad)")
            ax.set_title(f"Figure {fig_e} in kind: tracking errors, three random arms, M = {mass} kg")
            ax.legend(fontsize=8)

        figures.append(figs.save(f"fig{fig_e:02d}_{name}_errors", draw_err))
        figures.append(figs.save(f"fig{fig_u:02d}_{name}_dp", lambda ax, r=runs[0]: plot.control_effort(r, ax=ax)))
        figures.append(figs.save(f"fig{fig_u:02d}b_{name}_pressures", lambda ax, r=runs[0]: plot.pressures(r, ax=ax)))
        holds = worst <= bound
        claims.append(Claim(
            where="ch. 6, (6.9)",
            claim=f"three random arms, M = {mass} kg: error within Φ/λ = 0.1 rad, smooth Δp",
            measured=(f"worst max |e| after 1 s over the three arms {worst:.4f} rad (bound {bound:.2f}); "
                      f"Δp total variation ≤ {chatter:.1f} kPa/s; peak pressure {pmax:.0f} kPa, "
                      f"{outside:.1f} s of 60 s outside 206.8–620.5 kPa"),
            setting=f"λ = 10, η = 10, Φ = 1, β = √(1.3/0.7); δf, δb ~ U(±0.3) from seeds {ARM_SEEDS}; limits [0, ∞)",
            verdict="holds" if holds else "does not hold",
            explanation=(("The error bound holds" if holds else "The error bound is exceeded")
                         + f" (worst {worst / bound:.0%} of Φ/λ) and Δp varies smoothly. The pressures the controller "
                         f"needs leave the model's valid range: the bicep is above 620.5 kPa for {above:.0%} of the run "
                         f"and the tricep is floored at 0 kPa for {tricep_zero:.0%} (the text: 'tricep pressure is "
                         "mostly zero' for 29.2 kg). With the spec's [0, ∞) limits this is simulated as the text "
                         "describes; a physical muscle would need more pairs in parallel."),
            figures=[f for f in figures if f],
            numbers={"max_error": worst, "chattering": chatter, "time_outside_valid_pressure": outside},
        ))

    r = pmctl.simulate("ch6-square", seed=0)
    mask = _transition_mask(r, settle=1.0)
    after = r.t >= 1.0
    plateau_err = float(np.max(np.abs(r.error[after & ~mask, 0]))) if np.any(after & ~mask) else float("nan")
    stop = float(r.metrics["time_at_joint_stop"][0])

    def draw_sq(ax: Any) -> None:
        ax.plot(r.t, r.theta_ref[:, 0], "k--", label="θ_d (6.10)")
        ax.plot(r.t, r.theta[:, 0], label="θ")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("θ (rad)")
        ax.set_title("Figure 13 in kind: pseudo-square wave, limits 206.8–620.5 kPa")
        ax.legend()

    f13 = [figs.save("fig13_ch6_square", draw_sq), figs.save("fig13b_ch6_square_error",
                                                            lambda ax: plot.tracking_error(r, ax=ax))]
    claims.append(Claim(
        where="ch. 6, (6.10)",
        claim="error within 0.03 rad except during fast transitions, where pressures saturate",
        measured=(f"max |e| on the plateaus (1 s after each ramp) {plateau_err:.3f} rad; joint on its end stop "
                  f"{stop:.1f} s of {r.metrics['duration']:.0f} s; commands clamped "
                  f"{r.metrics['time_at_pressure_limit']:.1f} s"),
        setting="λ = 10, η = 10, Φ = 0.3, f = 0.1 Hz, limits 206.8–620.5 kPa, δ from seed 0",
        verdict="holds" if plateau_err <= 0.03 else "does not hold",
        explanation=("Within 206.8–620.5 kPa the bicep cannot hold 14.6 kg at π/4 or 3π/4: at π/4 it gives at most "
                     "≈ 32 N·m against 46.6 N·m of gravity. The arm falls onto its stop at θ = 0, where the bicep's "
                     "moment arm a·sin θ vanishes, and it cannot lift itself again. The plateaus are lost, not only "
                     "the transitions."),
        figures=[f for f in f13 if f],
        numbers={"plateau_max_error": plateau_err, "time_at_stop": stop},
    ))
    return claims


# --------------------------------------------------------------------------- chapter 7


def _chapter7(figs: _Figures) -> list[Claim]:
    from pmctl import plot

    claims: list[Claim] = []
    res: dict[str, dict[str, Any]] = {}
    fig_no = {"ch7-vertical-line": (16, 17), "ch7-spline": (18, 19), "ch7-circle": (20, 21)}
    for name, (f_smc, f_fsmc) in fig_no.items():
        smc = pmctl.simulate(name, controller="smc", compare_model=True)
        fsmc = pmctl.simulate(name, controller="fsmc", compare_model=True)
        res[name] = {"smc": smc, "fsmc": fsmc}
        figs.save(f"fig{f_smc}_{name}_smc", lambda ax, r=smc: plot.tracking_error(r, ax=ax))
        figs.save(f"fig{f_fsmc}_{name}_fsmc", lambda ax, r=fsmc: plot.tracking_error(r, ax=ax))
        figs.save(f"fig{f_smc}b_{name}_path", lambda ax, r=fsmc: plot.end_effector_path(r, ax=ax), size=(5.5, 5.5))
        figs.save(f"{name}_compare", lambda ax, a=smc, b=fsmc: plot.compare([a, b], ax=ax))

    v = res["ch7-vertical-line"]
    lam = v["fsmc"].diagnostics["bandwidth"][v["fsmc"].t >= 1.0]
    frac_high = float(np.mean(lam > 20.0))
    e_s = [float(x) for x in v["smc"].metrics["max_error"]]
    e_f = [float(x) for x in v["fsmc"].metrics["max_error"]]
    claims.append(Claim(
        where="ch. 7, vertical line",
        claim="FSMC both joints within 0.01 rad; SMC 0.035 (elbow), 0.06 (shoulder)",
        measured=f"FSMC {_fmt(e_f)} rad, SMC {_fmt(e_s)} rad (shoulder / elbow, max |e| after 1 s)",
        setting="Table 3 arm, nominal model; FSMC figure 15 memberships, (25, 5, 25), Φ = 1, k = 50; SMC Λ = 5, Φ = 1, k = 50; no noise",
        verdict=("holds" if max(e_f) <= 0.01 else ("partly" if all(f < s for f, s in zip(e_f, e_s)) else "does not hold")),
        explanation=("FSMC is clearly better than SMC on both joints, as claimed, but its error is about "
                     f"{max(e_f) / 0.01:.1f}× the 0.01 rad the text reports, and SMC's is about "
                     f"{e_s[0] / 0.06:.1f}× / {e_s[1] / 0.035:.1f}× the text's. After 1 s the fuzzy bandwidth is above "
                     f"20 1/s for {frac_high:.0%} of the samples (|e| beyond the 0.005–0.01 rad breakpoints), so "
                     "FSMC behaves mostly as an SMC with λ = 25, and the measured error lies within that SMC's "
                     "Φ/λ = 0.04 rad."
                     if max(e_f) > 0.01 else "Reproduced."),
        figures=["figures/fig16_ch7-vertical-line_smc.png", "figures/fig17_ch7-vertical-line_fsmc.png"] if figs.enabled else [],
        numbers={"fsmc": e_f, "smc": e_s},
    ))

    better = {n: all(float(f) < float(s) for f, s in zip(res[n]["fsmc"].metrics["max_error"], res[n]["smc"].metrics["max_error"]))
              for n in ("ch7-spline", "ch7-circle")}
    circle = res["ch7-circle"]["fsmc"]
    mc = circle.model_comparison
    a_err = np.abs(mc["a_hat"] - mc["a"])
    a_bound = np.array([25.0, 15.0])
    frac_a = [float(np.mean(a_err[:, i] < a_bound[i])) for i in range(2)]
    g_hat, g = mc["g_hat"], mc["g"]
    # (7.16b) as printed: G = (I + Δ)Ĝ with Δ diagonal, |Δ_ii| ≤ 0.5. The implied
    # Δ = G·Ĝ⁻¹ − I; G = D⁻¹·diag(τ1) and Ĝ = D⁻¹·diag(τ̂1) make G = Ĝ·diag(τ1/τ̂1), i.e. the
    # column form G = Ĝ(I + Δ) — check both.
    eye = np.eye(2)
    d_row = np.einsum("nij,njk->nik", g, np.linalg.inv(g_hat)) - eye
    d_col = np.einsum("nij,njk->nik", np.linalg.inv(g_hat), g) - eye
    off = lambda d: np.max(np.abs(d[:, [0, 1], [1, 0]]))  # noqa: E731
    diag = lambda d: np.max(np.abs(d[:, [0, 1], [0, 1]]))  # noqa: E731
    row_ok = off(d_row) < 1e-6 and diag(d_row) <= 0.5
    col_ok = off(d_col) < 1e-6 and diag(d_col) <= 0.5
    frac_g = float(np.mean((np.abs(g / g_hat - 1.0) <= 0.5)))
    figs.save("fig22_ch7-circle_model_error", lambda ax: plot.model_error(circle, ax=ax))
    figs.save("fig23_ch7-circle_gain_matrix", lambda axes: plot.gain_matrix(circle, axes=axes), nrows=2, ncols=2,
              size=(9, 6))
    figs.save("fig15_memberships", lambda ax: plot.fuzzy_memberships(ax=ax))
    meas = "; ".join(
        f"{n}: FSMC {_fmt(res[n]['fsmc'].metrics['max_error'])} vs SMC {_fmt(res[n]['smc'].metrics['max_error'])} rad"
        for n in ("ch7-spline", "ch7-circle"))
    holds_bounds = min(frac_a) == 1.0 and (row_ok or col_ok)
    claims.append(Claim(
        where="ch. 7, spline, circle",
        claim="FSMC better than SMC; abs(â − a) stays below A; G inside its bounds",
        measured=(f"{meas}; |â − a| < A = (25, 15) for {frac_a[0]:.0%} / {frac_a[1]:.0%} of the circle run; "
                  f"G = (I + Δ)Ĝ with diagonal Δ as printed: max |Δ_ij| off the diagonal {off(d_row):.2f}, on it "
                  f"{diag(d_row):.2f}; column form G = Ĝ(I + Δ): off-diagonal {off(d_col):.1e}, diagonal "
                  f"{diag(d_col):.2f}; every g_ij within ±50 % of ĝ_ij for {frac_g:.0%} of samples"),
        setting="as above; figures 22–23 from the FSMC circle run",
        verdict="holds" if all(better.values()) and holds_bounds else ("partly" if all(better.values()) else "does not hold"),
        explanation=("FSMC beats SMC on both paths. "
                     + ("|â − a| stays below A throughout. " if min(frac_a) == 1.0 else
                        f"|â − a| exceeds A for part of the run (joint 2: {1 - frac_a[1]:.0%} of samples): with the "
                        "Table 3 sets the drift error is larger than the A the text chose. ")
                     + ("G lies in the printed form's range." if row_ok else
                        ("G is not of the printed form (I + Δ)Ĝ with diagonal Δ, but it is exactly Ĝ(I + Δ) with "
                         "diagonal |Δ_ii| ≤ 0.5 (the muscles scale the columns of Ĝ); the elementwise ranges of "
                         "figure 23 hold." if col_ok else "G leaves its assumed ranges."))),
        figures=["figures/fig22_ch7-circle_model_error.png", "figures/fig23_ch7-circle_gain_matrix.png"] if figs.enabled else [],
        numbers={"fsmc_better": better, "frac_a_inside": frac_a, "frac_g_inside": frac_g,
                 "delta_row_offdiag": float(off(d_row)), "delta_col_diag": float(diag(d_col))},
    ))

    lq = {n: [float(x) for x in res[n]["smc"].metrics["max_error"]] for n in fig_no}
    claims.append(Claim(
        where="[LQ04]",
        claim="SMC (Λ = 5, Φ = 1) within Φ/λ = 0.2 rad after transients on spline, line, circle",
        measured="; ".join(f"{n}: {_fmt(e)} rad" for n, e in lq.items()),
        setting="SMC Λ = 5, Φ = 1, k = 50, Table 3 arm, no noise, max |e| after 1 s",
        verdict="holds" if all(max(e) <= 0.2 for e in lq.values()) else "does not hold",
        explanation="The theorem's bound Φ/λ = 0.2 rad holds on all three paths.",
        numbers=lq,
    ))
    return claims


# --------------------------------------------------------------------------- chapter 8


def _ch8_runs(name: str, controller: str, noise: float, seeds: Sequence[int]) -> list[Any]:
    return [pmctl.simulate(name, controller=controller, noise_dbw=noise, seed=s) for s in seeds]


def _chapter8(figs: _Figures, seeds: Sequence[int]) -> list[Claim]:
    from pmctl import plot

    claims: list[Claim] = []
    runs: dict[tuple[str, str, float], list[Any]] = {}
    for name in ("ch8-spline", "ch8-sloping-line", "ch8-circle"):
        for ctl in ("smc", "ismc"):
            runs[(name, ctl, 10.0)] = _ch8_runs(name, ctl, 10.0, seeds)
    for noise in (30.0, 50.0):
        for ctl in ("smc", "ismc"):
            runs[("ch8-circle", ctl, noise)] = _ch8_runs("ch8-circle", ctl, noise, seeds)

    figmap = {("ch8-spline", 10.0): (24, 25), ("ch8-sloping-line", 10.0): (28, 29), ("ch8-circle", 10.0): (32, 33),
              ("ch8-circle", 30.0): (36, 37), ("ch8-circle", 50.0): (38, 39)}
    for (name, noise), (fs, fi) in figmap.items():
        s0, i0 = runs[(name, "smc", noise)][0], runs[(name, "ismc", noise)][0]
        figs.save(f"fig{fs}_{name}_{int(noise)}dbw_smc", lambda ax, r=s0: plot.tracking_error(r, ax=ax))
        figs.save(f"fig{fi}_{name}_{int(noise)}dbw_ismc", lambda ax, r=i0: plot.tracking_error(r, ax=ax))
        if noise == 10.0:
            figs.save(f"fig{fi + 1}_{name}_tracking", lambda ax, r=i0: plot.tracking(r, ax=ax))
            figs.save(f"fig{fi + 2}_{name}_path_arm", lambda ax, r=i0: plot.end_effector_path(r, ax=ax), size=(5.5, 5.5))
            figs.save(f"{name}_ismc_pressures", lambda ax, r=i0: plot.pressures(r, ax=ax))

    def worst(name: str, ctl: str, noise: float, key: str = "max_error") -> list[float]:
        return _worst(runs[(name, ctl, noise)], key)

    setting = (f"Table 3 arm, nominal model; ISMC λ1 = 40, λ2 = 400, τ = 0.01 s, k = 50 (seed's form, no anti-windup); "
               f"SMC Λ = 5, Φ = 1, k = 50; worst over noise seeds {tuple(seeds)}; max |e| after 1 s")
    i_sp, s_sp = worst("ch8-spline", "ismc", 10.0), worst("ch8-spline", "smc", 10.0)
    holds = i_sp[0] <= 0.01 and i_sp[1] <= 0.03
    claims.append(Claim(
        where="ch. 8, spline, 10 dBW",
        claim="ISMC shoulder ≤ 0.01, elbow ≤ 0.03 after transients; SMC to 0.07 / 0.06",
        measured=f"ISMC {_fmt(i_sp)} rad, SMC {_fmt(s_sp)} rad (shoulder / elbow)",
        setting=setting,
        verdict="holds" if holds else ("partly" if all(i < s for i, s in zip(i_sp, s_sp)) else "does not hold"),
        explanation=_ismc_explanation(runs[("ch8-spline", "ismc", 10.0)]),
        numbers={"ismc": i_sp, "smc": s_sp},
    ))

    parts = []
    better_all = True
    smooth_all = True
    for name in ("ch8-sloping-line", "ch8-circle"):
        i_w, s_w = worst(name, "ismc", 10.0), worst(name, "smc", 10.0)
        i_c, s_c = worst(name, "ismc", 10.0, "chattering"), worst(name, "smc", 10.0, "chattering")
        better = all(i < s for i, s in zip(i_w, s_w))
        better_all &= better
        smooth_all &= all(i <= s for i, s in zip(i_c, s_c))
        parts.append(f"{name}: ISMC {_fmt(i_w)} vs SMC {_fmt(s_w)} rad; Δp variation ISMC {_fmt(i_c, 0)} vs SMC "
                     f"{_fmt(s_c, 0)} kPa/s")
    claims.append(Claim(
        where="ch. 8, sloping line and circle, 10 dBW",
        claim="ISMC better than SMC, no chattering",
        measured="; ".join(parts),
        setting=setting,
        verdict="holds" if better_all and smooth_all else ("partly" if better_all or any(
            all(i < s for i, s in zip(worst(n, "ismc", 10.0), worst(n, "smc", 10.0)))
            for n in ("ch8-sloping-line", "ch8-circle")) else "does not hold"),
        explanation=("ISMC chatters: its switching term ±Ĝ⁻¹·K·sgn(S) (about ±150 kPa with k = 50) flips every period, "
                     "and the τ = 0.01 s filter equals the 10 ms period, so it passes 63 % of each flip instead of "
                     "averaging it. Pressures hit their limits for roughly half of each run. On the sloping line, "
                     "whose start (25°, 100°) lies close to the path, ISMC is more accurate than SMC nonetheless; on "
                     "the circle the saturation costs more than the integral action gains."),
        numbers={},
    ))

    i30, s30 = worst("ch8-circle", "ismc", 30.0), worst("ch8-circle", "smc", 30.0)
    claims.append(Claim(
        where="ch. 8, circle, 30 dBW",
        claim="ISMC shoulder ≤ 0.03, elbow ≤ 0.04; SMC up to 0.08 / 0.06",
        measured=f"ISMC {_fmt(i30)} rad, SMC {_fmt(s30)} rad",
        setting=setting.replace("10 dBW", "30 dBW"),
        verdict="holds" if i30[0] <= 0.03 and i30[1] <= 0.04 else "does not hold",
        explanation=("At 30 dBW the perturbation has σ = 31.6 rad/s² per joint, held for 10 ms: a velocity kick of "
                     "0.3 rad/s every period. Neither controller can reject it to the claimed level with pressures "
                     "limited to 206.8–620.5 kPa (|G| ≈ 0.2–0.4 rad/s² per kPa)."),
        numbers={"ismc": i30, "smc": s30},
    ))

    i50, s50 = worst("ch8-circle", "ismc", 50.0), worst("ch8-circle", "smc", 50.0)
    i10 = worst("ch8-circle", "ismc", 10.0)
    unchanged = all(a <= 1.5 * b + 0.01 for a, b in zip(i50, i10))
    stops = max(max(r.metrics["time_at_joint_stop"]) for r in runs[("ch8-circle", "ismc", 50.0)])
    claims.append(Claim(
        where="ch. 8, circle, 50 dBW",
        claim="ISMC unchanged; SMC fails to track",
        measured=(f"ISMC {_fmt(i50)} rad (at 10 dBW: {_fmt(i10)}), SMC {_fmt(s50)} rad; ISMC arm on an end stop up to "
                  f"{stops:.2f} s"),
        setting=setting.replace("10 dBW", "50 dBW"),
        verdict="holds" if unchanged and min(s50) > 3 * max(i50) else "does not hold",
        explanation=("σ = 316 rad/s² is two orders of magnitude above the acceleration the muscles can produce; both "
                     "controllers lose the path and the arm is driven into its end stops. Under the spec's reading of "
                     "'dBW' (σ² = 10^(p/10), the MATLAB wgn convention) the claim cannot hold for any controller with "
                     "bounded pressures; the dissertation's simulation must have used a different noise scaling."),
        numbers={"ismc": i50, "smc": s50},
    ))
    return claims


def _ismc_explanation(runs: Sequence[Any]) -> str:
    sat = max(float(r.metrics["time_at_pressure_limit"]) for r in runs)
    return ("ISMC is better than SMC here but not to the claimed level. The seed's ISMC saturates the pressures "
            f"for {sat:.1f} s of 5 s: the sign-switching term through a filter whose time constant equals the 10 ms "
            "period chatters (see the sloping-line/circle row), and the integral winds up while the pressures are "
            "clamped.")


# --------------------------------------------------------------------------- extra studies


def _studies(figs: _Figures, quick: bool) -> dict[str, Any]:
    """Comparisons the issue asks for beyond the claims: anti-windup, PID, robustness sweep,
    and the sensitivity of ISMC to its filter and gain (labelled as such, not a reproduction)."""
    from pmctl import plot

    out: dict[str, Any] = {}
    aw = {}
    for name in ("ch7-vertical-line", "ch8-spline", "ch8-sloping-line", "ch8-circle"):
        seed_form = pmctl.simulate(name, controller="ismc")
        cond = pmctl.simulate(name, controller="ismc", **{"anti_windup": "conditional"})
        aw[name] = {"seed form": [float(x) for x in seed_form.metrics["max_error"]],
                    "conditional": [float(x) for x in cond.metrics["max_error"]],
                    "saturated seed": float(seed_form.metrics["time_at_pressure_limit"]),
                    "saturated conditional": float(cond.metrics["time_at_pressure_limit"])}
    out["anti_windup"] = aw

    n = 100 if quick else 1000
    sweeps = {}
    for ctl in ("pid", "smc", "fsmc", "ismc"):
        sw = pmctl.sweep("ch7-circle", n, spread=0.5, seed=7, controller=ctl, progress=False)
        me = np.asarray(sw.metrics["max_error"])
        worst_sum = me.sum(axis=1)
        sweeps[ctl] = {"median": [float(x) for x in np.median(me, axis=0)],
                       "p90": [float(x) for x in np.percentile(me, 90, axis=0)],
                       "worst": [float(x) for x in me[sw.worst_index]],
                       "fraction_over_0.2": float(np.mean(worst_sum > 0.4))}
        if ctl in ("pid", "fsmc"):
            figs.save(f"sweep_ch7-circle_{ctl}", lambda ax, s=sw: plot.sweep_histogram(s, ax=ax))
    out["sweep"] = {"n": n, "spread": 0.5, "scenario": "ch7-circle", "results": sweeps}

    sens = []
    for tau in (0.01, 0.05, 0.2):
        for k in (50.0, 10.0):
            r = pmctl.simulate("ch8-circle", controller="ismc", filter_time_constant=tau, k=k)
            sens.append({"tau": tau, "k": k, "max_error": [float(x) for x in r.metrics["max_error"]],
                         "chattering": [float(x) for x in r.metrics["chattering"]],
                         "time_at_pressure_limit": float(r.metrics["time_at_pressure_limit"])})
    out["ismc_sensitivity"] = sens
    return out


# --------------------------------------------------------------------------- report


def _write_report(out: Path, claims: list[Claim], studies: dict[str, Any], quick: bool, seeds: Sequence[int],
                  figures: list[str]) -> Path:
    lines = [
        "# pmctl reproduction report",
        "",
        f"pmctl {pmctl.__version__}, generated {_dt.datetime.now(_dt.timezone.utc):%Y-%m-%d %H:%M UTC} on "
        f"{platform.machine()} / Python {platform.python_version()}"
        + (" (quick mode: fewer sweep runs)" if quick else "") + ".",
        "",
        "Source: L. Yang, *Sliding mode control of robotics systems actuated by pneumatic muscles*, University of "
        "Louisville, 2006. Conventions and every deviation from the printed equations: `docs/conventions.md`. "
        "Every run uses the built-in scenario unchanged (`pmctl show NAME` prints it); nothing was tuned to match. "
        "Verdicts are computed from the numbers: *holds* when every stated bound is met, *partly* when the "
        "comparative part holds but the absolute numbers do not, *does not hold* otherwise.",
        "",
        "## Claims",
        "",
        "| where | claim | pmctl measures | verdict |",
        "| --- | --- | --- | --- |",
    ]
    for c in claims:
        lines.append(f"| {c.where} | {c.claim} | {c.measured} | **{c.verdict}** |")
    lines += ["", "## Settings and explanations", ""]
    for c in claims:
        lines += [f"### {c.where}: {c.claim}", "", f"*Setting:* {c.setting}", "", f"*Measured:* {c.measured}", "",
                  f"*Verdict:* **{c.verdict}**. {c.explanation}", ""]
        for f in c.figures:
            lines.append(f"![{f}]({f})")
        lines.append("")

    lines += ["## Further comparisons", "", "### ISMC anti-windup (seed's form vs conditional integration)", "",
              "| scenario | seed's form max |e| | conditional max |e| | clamped s (seed / cond.) |", "| --- | --- | --- | --- |"]
    for name, v in studies["anti_windup"].items():
        lines.append(f"| {name} | {_fmt(v['seed form'])} | {_fmt(v['conditional'])} | "
                     f"{v['saturated seed']:.2f} / {v['saturated conditional']:.2f} |")
    aw = studies["anti_windup"]
    better = sum(max(v["conditional"]) < max(v["seed form"]) for v in aw.values())
    lines += ["", f"Conditional integration lowers the worst joint error in {better} of {len(aw)} scenarios. "
              "The clamping time barely changes with it: the saturation comes mostly from the switching term, "
              "not from integral wind-up.", ""]

    sw = studies["sweep"]
    lines += [f"### Robustness sweep: {sw['n']} coefficient sets within ±{sw['spread']:.0%} of nominal on "
              f"{sw['scenario']}", "",
              "The dissertation argues that a fixed PID fails under coefficient changes (section 6.4) and that the "
              "sliding-mode controllers do not (chapter 7 kept the worst of many random sets). Max |e| after 1 s, "
              "shoulder / elbow:", "",
              "| controller | median | 90th percentile | worst run | runs with mean error > 0.2 rad |",
              "| --- | --- | --- | --- | --- |"]
    for ctl, v in sw["results"].items():
        lines.append(f"| {ctl} | {_fmt(v['median'])} | {_fmt(v['p90'])} | {_fmt(v['worst'])} | "
                     f"{v['fraction_over_0.2']:.1%} |")
    res = sw["results"]
    pid_w, smc_w = max(res["pid"]["worst"]), max(res["smc"]["worst"])
    most_robust = min(res, key=lambda c: max(res[c]["worst"])).upper()
    lines += ["", f"PID's worst run reaches {pid_w:.3f} rad against SMC's {smc_w:.3f} rad: "
              + ("on this path PID does not fail under ±50 % coefficient changes, contrary to the argument of "
                 f"section 6.4; {most_robust} has the smallest worst run." if pid_w <= 2 * smc_w else
                 "PID degrades far more than the sliding-mode controllers, as section 6.4 argues."),
              "", "`pmctl sweep ch7-circle --n N --controller C` reproduces a row; the worst set is printed.", ""]

    lines += ["### Sensitivity of ISMC to its filter and gain (not a reproduction: parameters changed)", "",
              "ch8-circle, 10 dBW, seed 0.", "", "| τ (s) | k | max |e| | Δp variation (kPa/s) | clamped (s) |",
              "| --- | --- | --- | --- | --- |"]
    for s in studies["ismc_sensitivity"]:
        lines.append(f"| {s['tau']} | {s['k']:.0f} | {_fmt(s['max_error'])} | {_fmt(s['chattering'], 0)} | "
                     f"{s['time_at_pressure_limit']:.2f} |")
    sens = studies["ismc_sensitivity"]
    best = min(sens, key=lambda d: max(d["max_error"]))
    smooth = min(sens, key=lambda d: max(d["chattering"]))
    lines += ["", f"The smoothest setting (τ = {smooth['tau']} s, k = {smooth['k']:.0f}) cuts the Δp variation to "
              f"{_fmt(smooth['chattering'], 0)} kPa/s; the most accurate (τ = {best['tau']} s, k = {best['k']:.0f}) reaches "
              f"{_fmt(best['max_error'])} rad. Chattering and saturation come from the seed's τ = 0.01 s and k = 50 at a "
              "100 Hz period.", ""]

    lines += ["## Figures", ""] + [f"- [{f}]({f})" for f in figures] + [
        "", "## Reproduce", "", "```", "pmctl reproduce --out DIR" + (" --quick" if quick else ""), "```", ""]
    path = out / "REPORT.md"
    path.write_text("\n".join(lines), encoding="utf-8")
    data = {"claims": [asdict(c) for c in claims], "studies": studies, "noise_seeds": list(seeds)}
    (out / "results.json").write_text(json.dumps(data, indent=2, default=str), encoding="utf-8")
    return path


def reproduce(out_dir: str | Path, *, quick: bool = False, plots: bool | None = None) -> Path:
    """Runs every simulation of the dissertation into ``out_dir`` and writes ``REPORT.md``.

    ``quick`` uses two noise seeds and 100-run sweeps instead of five seeds and 1000 runs.
    ``plots=None`` draws figures when matplotlib is installed. Returns the report's path.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    enabled = _plots_available() if plots is None else plots
    figs = _Figures(out, enabled)
    seeds = NOISE_SEEDS[:2] if quick else NOISE_SEEDS
    claims = _chapter5(figs) + _chapter6(figs) + _chapter7(figs) + _chapter8(figs, seeds)
    for c in claims:
        c.figures = [f for f in c.figures if (out / f).exists()]
    studies = _studies(figs, quick)
    figures = sorted(f"figures/{p.name}" for p in figs.dir.glob("*.png"))
    return _write_report(out, claims, studies, quick, seeds, figures)
