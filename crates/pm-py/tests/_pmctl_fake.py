"""A small stand-in for the pmctl extension, for testing pmctl.plot and pmctl.cli without it.

It mimics the documented API (``scenarios``, ``controllers``, ``scenario_toml``,
``simulate``, ``sweep``, ``fuzzy_bandwidth``, ``PmctlError``) with synthetic but
plausible arrays: an arm that tracks its path inverse kinematics with a decaying error,
a one-joint limb on a sum of sines, a hanging mass. It is not a model of anything.
"""

from __future__ import annotations

import csv
import math
import os
import sys
from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np

__version__ = "0.0.0+fake"

VALID = (206.8, 620.5)
LINKS = np.array([0.46, 0.46])

_SCENARIOS = {
    # name: (kind, controller, duration, noise, path centre/amplitude/phase)
    "ch5-hanging-mass": ("mass", "state-feedback", 600.0, None),
    "ch6-sines": ("limb", "smc", 60.0, None),
    "ch6-sines-heavy": ("limb", "smc", 60.0, None),
    "ch6-square": ("limb", "smc", 30.0, None),
    "ch7-vertical-line": ("arm", "fsmc", 5.0, None),
    "ch7-spline": ("arm", "fsmc", 5.0, None),
    "ch7-circle": ("arm", "fsmc", 5.0, None),
    "ch8-spline": ("arm", "ismc", 5.0, 10.0),
    "ch8-sloping-line": ("arm", "ismc", 5.0, 10.0),
    "ch8-circle": ("arm", "ismc", 5.0, 10.0),
}
_CONTROLLERS = ["state-feedback", "smc", "fsmc", "ismc", "pid"]
_KNOWN_OVERRIDES = {"duration", "dt", "transient", "seed", "noise_dbw", "k", "lambda", "boundary_layer",
                    "mass", "lambda1", "lambda2", "substeps"}


class PmctlError(ValueError):
    """Fake of pmctl.PmctlError."""


def scenarios() -> list:
    return list(_SCENARIOS)


def controllers() -> list:
    return list(_CONTROLLERS)


def _toml_for(name: str, controller: str, duration: float, noise, extra: Optional[dict] = None, seed: int = 0) -> str:
    table = {"smc": "smc1", "state-feedback": "state-feedback"}.get(controller, controller)
    kind = _SCENARIOS.get(name, ("arm",))[0]
    if kind == "arm" and controller == "smc":
        table = "smc"
    lines = [f'name = "{name}"', ""]
    if kind == "arm":
        lines += ["[plant.arm2]", 'shoulder = "table3-shoulder"', 'elbow = "table3-elbow"',
                  "pressure_limits = [206.8, 620.5]", ""]
    elif kind == "limb":
        lims = "[206.8, 620.5]" if name == "ch6-square" else "[0.0, inf]"
        lines += ["[plant.one-joint]", "mass = 14.6", f"pressure_limits = {lims}", ""]
    else:
        lines += ["[plant.hanging-mass]", "mass = 91.6", ""]
    lines.append(f"[controller.{table}]")
    if controller in ("smc", "fsmc"):
        lines.append("boundary_layer = [1.0, 1.0]" if kind == "arm" else "boundary_layer = 1.0")
    elif controller == "ismc":
        lines.append("lambda1 = [40.0, 40.0]")
    else:
        lines.append("c = 0.1")
    lines += ["", "[sim]", "dt = 0.01", f"duration = {float(duration)!r}", "transient = 1.0",
              f"seed = {int(seed)}", f"noise_dbw = {'-inf' if noise is None else repr(float(noise))}"]
    for k, v in (extra or {}).items():
        lines.append(f"# override {k} = {v!r}")
    return "\n".join(lines) + "\n"


def scenario_toml(name: str) -> str:
    if name not in _SCENARIOS:
        raise PmctlError(f"unknown scenario `{name}`; built-ins: {', '.join(_SCENARIOS)}")
    kind, ctrl, duration, noise = _SCENARIOS[name]
    return _toml_for(name, ctrl, duration, noise)


def fuzzy_bandwidth(e, *, breakpoints=(-0.01, -0.005, 0.005, 0.01), bandwidths=(25, 5, 25)):
    e = np.atleast_1d(np.asarray(e, dtype=float))
    d1, d2, d3, d4 = breakpoints
    r1 = np.clip((d2 - e) / (d2 - d1), 0, 1)
    r3 = np.clip((e - d3) / (d4 - d3), 0, 1)
    r2 = np.minimum(np.clip((e - d1) / (d2 - d1), 0, 1), np.clip((d4 - e) / (d4 - d3), 0, 1))
    mu = np.column_stack([r1, r2, r3])
    return mu @ np.asarray(bandwidths, dtype=float) / mu.sum(axis=1), mu


@dataclass
class Result:
    scenario: str
    controller: str
    joints: int
    muscles: int
    dt: float
    t: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    theta_ref: np.ndarray
    dtheta_ref: np.ndarray
    ddtheta_ref: np.ndarray
    error: np.ndarray
    dp: np.ndarray
    perturbation: np.ndarray
    pressure: np.ndarray
    saturated: np.ndarray
    diagnostics: dict
    metrics: dict
    bound: Optional[np.ndarray]
    pressure_limits: np.ndarray
    valid_pressure_range: tuple = VALID
    uncertainty: Any = None
    model_comparison: Optional[dict] = None
    end_effector: Optional[np.ndarray] = None
    end_effector_ref: Optional[np.ndarray] = None
    link_lengths: Optional[np.ndarray] = None
    config_toml: str = ""

    def to_csv(self, path) -> None:
        cols = {"t": self.t}
        for j in range(self.joints):
            for name in ("theta", "theta_ref", "error", "dp"):
                cols[f"{name}{j + 1}"] = getattr(self, name)[:, j]
        for m in range(self.muscles):
            cols[f"pressure{m + 1}"] = self.pressure[:, m]
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(list(cols))
            for row in zip(*cols.values()):
                w.writerow([f"{v:.9g}" for v in row])


@dataclass
class SweepResult:
    n: int
    spread: float
    seed: int
    scenario: str
    controller: str
    metrics: dict
    worst_index: int
    worst_metrics: dict
    worst_coefficients: np.ndarray
    worst_scenario_toml: str
    coefficients: np.ndarray = field(repr=False, default=None)


def _ik(p: np.ndarray) -> np.ndarray:
    l1, l2 = LINKS
    c2 = (p[:, 0] ** 2 + p[:, 1] ** 2 - l1 ** 2 - l2 ** 2) / (2 * l1 * l2)
    th2 = np.arccos(np.clip(c2, -1, 1))
    th1 = np.arctan2(p[:, 1], p[:, 0]) - np.arctan2(l2 * np.sin(th2), l1 + l2 * np.cos(th2))
    return np.column_stack([th1, th2])


def _fk(th: np.ndarray) -> np.ndarray:
    l1, l2 = LINKS
    return np.column_stack([
        l1 * np.cos(th[:, 0]) + l2 * np.cos(th[:, 0] + th[:, 1]),
        l1 * np.sin(th[:, 0]) + l2 * np.sin(th[:, 0] + th[:, 1]),
    ])


def _metrics(t, err, dp, transient, sat, stop):
    w = t >= transient
    ew = err[w] if w.any() else err
    joints = err.shape[1]
    return {
        "max_error": [float(np.max(np.abs(ew[:, j]))) for j in range(joints)],
        "rms_error": [float(np.sqrt(np.mean(ew[:, j] ** 2))) for j in range(joints)],
        "max_error_total": [float(np.max(np.abs(err[:, j]))) for j in range(joints)],
        "iae": [float(np.sum(np.abs(err[:, j])) * (t[1] - t[0] if t.size > 1 else 0.0)) for j in range(joints)],
        "effort_rms": [float(np.sqrt(np.mean(dp[:, j] ** 2))) for j in range(joints)],
        "chattering": [float(np.sum(np.abs(np.diff(dp[:, j]))) / max(t[-1], 1e-9)) for j in range(joints)],
        "time_at_joint_stop": [float(np.sum(stop[:, j]) * 0.01) for j in range(joints)],
        "time_at_pressure_limit": float(np.any(sat, axis=1).sum() * 0.01),
        "time_outside_valid_pressure": 0.0,
        "transient": float(transient),
        "duration": float(t[-1] + (t[1] - t[0] if t.size > 1 else 0.0)),
        "fault_periods": 0,
        "reference_fault_periods": 0,
        "periods": int(t.size),
        "diverged": False,
    }


def make_result(scenario: str = "ch7-circle", controller: Optional[str] = None, duration: Optional[float] = None,
                dt: float = 0.01, seed: int = 0, compare_model: bool = True, noise_dbw=None,
                scale: float = 1.0) -> Result:
    """A synthetic result shaped like pmctl.simulate's."""
    kind, default_ctrl, default_duration, default_noise = _SCENARIOS.get(scenario, ("arm", "fsmc", 5.0, None))
    controller = controller or default_ctrl
    duration = float(default_duration if duration is None else duration)
    if kind == "mass" and duration > 20:
        duration = 20.0
    noise = default_noise if noise_dbw is None else noise_dbw
    rng = np.random.default_rng(seed)
    n = max(int(round(duration / dt)), 2)
    t = np.arange(n) * dt
    decay = np.exp(-t / 0.3)[:, None]
    transient = 1.0 if kind != "mass" else 0.0
    if kind == "arm":
        joints, muscles = 2, 4
        w = 0.4 * math.pi
        centre = (0.36576, 0.36576)
        p_ref = np.column_stack([centre[0] + 0.3048 * np.cos(w * t), centre[1] + 0.3048 * np.sin(w * t)])
        theta_ref = _ik(p_ref)
        err = scale * (0.05 * decay * np.array([1.0, -0.6]) + 0.004 * np.sin(np.outer(t, [3.0, 4.0])))
        err += scale * 0.0005 * rng.standard_normal(err.shape)
        theta = theta_ref + err
        ee, ee_ref = _fk(theta), _fk(theta_ref)
        p0 = np.array([310.3, 449.6, 310.5, 310.3])
        dp = 60.0 * np.sin(np.outer(t, [w, 2 * w])) + 30.0 * decay * np.array([1.0, -1.0])
        pressure = np.clip(p0 + np.column_stack([dp[:, 0], -dp[:, 0], dp[:, 1], -dp[:, 1]]), *VALID)
        limits = np.array(VALID)
        bound = np.array([0.2, 0.2]) if controller in ("smc", "fsmc") else None
        links = LINKS.copy()
    elif kind == "limb":
        joints, muscles = 1, 2
        theta_ref = (math.pi / 2 + 0.5 * sum(np.sin(2 * math.pi * f * t) for f in (0.02, 0.05, 0.09)) / 3)[:, None]
        err = scale * (0.02 * decay + 0.01 * np.sin(np.outer(t, [0.5]))) + 0.0003 * rng.standard_normal((n, 1))
        theta = theta_ref + err
        dp = 100.0 * np.sin(np.outer(t, [0.3]))
        pressure = np.column_stack([344.7 + dp[:, 0], np.maximum(344.7 - dp[:, 0], 0.0)])
        limits = np.array([0.0, np.inf])
        bound = np.array([0.1])
        ee = ee_ref = links = None
    else:
        joints, muscles = 1, 1
        theta_ref = np.full((n, 1), 0.5)
        err = 0.01 * np.exp(-t / 5.0)[:, None] * np.cos(0.07 * t)[:, None]
        theta = theta_ref + err
        dp = (theta - 0.5) + 0.1 * np.gradient(theta[:, 0], dt)[:, None]
        pressure = dp.copy()
        limits = np.array([-np.inf, np.inf])
        bound = None
        ee = ee_ref = links = None
    dtheta_ref = np.gradient(theta_ref, dt, axis=0)
    ddtheta_ref = np.gradient(dtheta_ref, dt, axis=0)
    dtheta = np.gradient(theta, dt, axis=0)
    saturated = (pressure <= limits[0] + 1e-9) | (pressure >= limits[1] - 1e-9)
    lam = 5.0 if controller == "smc" else 10.0
    surface = np.gradient(err, dt, axis=0) + lam * err
    stop = np.zeros((n, joints), dtype=bool)
    diagnostics = {
        "surface": surface,
        "equivalent": dp * 0.9,
        "switching": dp * 0.1,
        "bandwidth": np.full((n, joints), lam),
        "gain": np.full((n, joints), 50.0),
        "integral": np.cumsum(err, axis=0) * dt,
        "faults": np.zeros(n, dtype=np.uint8),
        "at_stop": stop,
        "reference_fault": np.zeros(n, dtype=bool),
        "heat_scale": np.ones((n, muscles)),
    }
    mc = None
    if kind == "arm" and compare_model:
        a = 10.0 * np.sin(np.outer(t, [1.0, 1.3]))
        a_hat = a + np.column_stack([8 * np.sin(2 * t), 5 * np.cos(1.5 * t)])
        g_hat = np.empty((n, 2, 2))
        g_hat[:, 0, 0], g_hat[:, 0, 1] = 0.05 + 0.01 * np.sin(t), -0.02
        g_hat[:, 1, 0], g_hat[:, 1, 1] = -0.03, 0.09 + 0.01 * np.cos(t)
        g = g_hat * (1.0 + np.array([0.3, -0.2])[None, :, None])
        mc = {"a_hat": a_hat, "a": a, "g_hat": g_hat, "g": g}
    return Result(
        scenario=scenario, controller=controller, joints=joints, muscles=muscles, dt=dt, t=t,
        theta=theta, dtheta=dtheta, theta_ref=theta_ref, dtheta_ref=dtheta_ref, ddtheta_ref=ddtheta_ref,
        error=theta - theta_ref, dp=dp, perturbation=np.zeros((n, joints)), pressure=pressure,
        saturated=saturated, diagnostics=diagnostics,
        metrics=_metrics(t, theta - theta_ref, dp, transient, saturated, stop), bound=bound,
        pressure_limits=limits, model_comparison=mc, end_effector=ee, end_effector_ref=ee_ref,
        link_lengths=links, config_toml=_toml_for(scenario, controller, duration, noise, seed=seed),
    )


def _resolve(scenario) -> str:
    if isinstance(scenario, dict):
        return str(scenario.get("name", "ch7-circle"))
    s = os.fspath(scenario)
    if s.endswith(".toml"):
        if not os.path.isfile(s):
            raise PmctlError(f"cannot read scenario file {s}: no such file")
        with open(s) as fh:
            for line in fh:
                if line.startswith("name"):
                    return line.split("=", 1)[1].strip().strip('"')
        raise PmctlError(f"{s}: missing field `name`")
    if s not in _SCENARIOS:
        raise PmctlError(f"unknown scenario `{s}`; built-ins: {', '.join(_SCENARIOS)}")
    return s


def _check_overrides(overrides: dict) -> Optional[float]:
    for key, value in overrides.items():
        leaf = key.rsplit(".", 1)[-1]
        if leaf not in _KNOWN_OVERRIDES:
            raise PmctlError(f"unknown parameter `{key}`")
        if not isinstance(value, (int, float, list, tuple)) or isinstance(value, bool):
            raise PmctlError(f"bad value for `{key}`: expected a number, got {value!r}")
    d = overrides.get("duration")
    if d is not None and d <= 0:
        raise PmctlError("bad value for `duration`: must be positive")
    return d


def simulate(scenario, *, controller=None, noise_dbw=None, seed=0, compare_model=False, precision="f64",
             **overrides) -> Result:
    name = _resolve(scenario)
    if controller is not None and controller not in _CONTROLLERS:
        raise PmctlError(f"unknown controller `{controller}`; one of: {', '.join(_CONTROLLERS)}")
    if precision not in ("f32", "f64"):
        raise PmctlError(f"precision must be 'f32' or 'f64', got {precision!r}")
    duration = _check_overrides(overrides)
    return make_result(name, controller, duration, seed=seed, compare_model=compare_model, noise_dbw=noise_dbw)


def make_sweep(scenario: str = "ch7-circle", n: int = 40, spread: float = 0.5, seed: int = 0,
               controller: Optional[str] = None) -> SweepResult:
    rng = np.random.default_rng(seed)
    kind = _SCENARIOS.get(scenario, ("arm",))[0]
    joints = 2 if kind == "arm" else 1
    sets = 2 if kind == "arm" else 1
    me = np.abs(rng.lognormal(mean=-4.0, sigma=0.5, size=(n, joints)))
    nominal = np.array([179.2, 1.39, 5.71, 0.0307, 1.01, 0.00691, 0.6, -0.000803])
    coeffs = nominal * (1 + spread * rng.uniform(-1, 1, size=(n, sets, 8)))
    worst = int(np.argmax(me.sum(axis=1)))
    metrics = {"max_error": me, "rms_error": me / 3, "time_at_pressure_limit": rng.uniform(0, 1, n),
               "diverged": np.zeros(n, dtype=bool)}
    return SweepResult(
        n=n, spread=spread, seed=seed, scenario=scenario,
        controller=controller or _SCENARIOS.get(scenario, ("", "fsmc"))[1], metrics=metrics, worst_index=worst,
        worst_metrics={"max_error": list(me[worst]), "rms_error": list(me[worst] / 3)},
        worst_coefficients=coeffs[worst], worst_scenario_toml=scenario_toml(scenario) if scenario in _SCENARIOS
        else "", coefficients=coeffs,
    )


def sweep(scenario, n, *, spread=0.5, seed=0, controller=None, noise_dbw=None, progress=None, **overrides):
    name = _resolve(scenario)
    if int(n) < 1:
        raise PmctlError("n must be at least 1")
    _check_overrides(overrides)
    out = make_sweep(name, int(n), spread, seed, controller)
    if progress:
        print(f"sweep: {int(n)}/{int(n)}", file=sys.stderr)
    return out


def fake_reproduce(out_dir, quick=False) -> str:
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(os.fspath(out_dir), "REPORT.md")
    with open(path, "w") as fh:
        fh.write(f"# fake report (quick={quick})\n")
    return path
