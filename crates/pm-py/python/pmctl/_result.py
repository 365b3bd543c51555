"""The results of :func:`pmctl.simulate` and :func:`pmctl.sweep`."""

from __future__ import annotations

import os
from dataclasses import dataclass, fields
from typing import Any, Dict, Optional, Tuple, Union

import numpy as np

__all__ = ["Result", "SweepResult"]

_PER_JOINT = (
    "max_error",
    "rms_error",
    "max_error_total",
    "iae",
    "effort_rms",
    "chattering",
    "time_at_joint_stop",
)


def _fmt(v: Any) -> str:
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return f"{float(v):.6g}"


def _metrics_lines(metrics: Dict[str, Any], width: int = 0) -> str:
    width = max([width] + [len(k) for k in metrics])
    return "\n".join(f"  {k:<{width}}  {_fmt(v)}" for k, v in metrics.items())


@dataclass(frozen=True, eq=False, repr=False)
class Result:
    """One closed-loop run: every period's records and the metrics.

    Arrays have one row per control period ``t_k = k*dt``: the state measured at ``t_k``
    and what was applied over ``[t_k, t_{k+1})``. Per-joint arrays are ``(n, joints)``,
    per-muscle arrays ``(n, muscles)``; all float64 unless stated.
    """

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
    diagnostics: Dict[str, np.ndarray]
    metrics: Dict[str, Any]
    bound: Optional[np.ndarray]
    pressure_limits: np.ndarray
    valid_pressure_range: Tuple[float, float]
    uncertainty: Optional[Tuple[float, float]]
    model_comparison: Optional[Dict[str, np.ndarray]]
    end_effector: Optional[np.ndarray]
    end_effector_ref: Optional[np.ndarray]
    link_lengths: Optional[np.ndarray]
    config_toml: str

    @classmethod
    def _from_fields(cls, values: Dict[str, Any]) -> "Result":
        """The result of one run from the binding's dict of every field, without the
        generated ``__init__`` (a frozen dataclass sets its 27 fields one
        ``object.__setattr__`` at a time: ~7 us of a ~170 us ``simulate``)."""
        if values.keys() != _RESULT_FIELDS:
            return cls(**values)
        obj = object.__new__(cls)
        obj.__dict__.update(values)
        return obj

    def to_csv(self, path: Union[str, "os.PathLike[str]"]) -> None:
        """Writes ``t, theta_i, theta_ref_i, error_i, dp_i, pressure_j`` (0-based ``i``, ``j``)."""
        j, m = range(self.joints), range(self.muscles)
        names = (
            ["t"]
            + [f"theta_{i}" for i in j]
            + [f"theta_ref_{i}" for i in j]
            + [f"error_{i}" for i in j]
            + [f"dp_{i}" for i in j]
            + [f"pressure_{k}" for k in m]
        )
        data = np.column_stack(
            [self.t, self.theta, self.theta_ref, self.error, self.dp, self.pressure]
        )
        np.savetxt(os.fspath(path), data, delimiter=",", header=",".join(names), comments="", fmt="%.17g")

    def __repr__(self) -> str:
        head = (
            f"Result(scenario={self.scenario!r}, controller={self.controller!r}, "
            f"joints={self.joints}, muscles={self.muscles}, periods={self.t.shape[0]}, dt={self.dt:g})"
        )
        extra: Dict[str, Any] = {}
        if self.bound is not None:
            extra["bound (Φ/λ)"] = self.bound
        if self.uncertainty is not None:
            extra["uncertainty (δf, δb)"] = self.uncertainty
        width = max(len(k) for k in list(self.metrics) + list(extra))
        lines = [head, _metrics_lines(self.metrics, width)]
        if extra:
            lines.append(_metrics_lines(extra, width))
        return "\n".join(lines)


_RESULT_FIELDS = {f.name for f in fields(Result)}


@dataclass(frozen=True, eq=False, repr=False)
class SweepResult:
    """``n`` closed loops over muscle coefficient sets drawn within ``±spread`` of nominal.

    ``metrics`` holds one array per metric: per-joint metrics ``(n, joints)``, the others
    ``(n,)``. ``coefficients`` is ``(n, sets, 8)``: one set for the hanging mass and the
    limb, shoulder and elbow for the arm. The worst run has the largest sum over joints of
    ``max_error``; ``worst_scenario_toml`` reproduces it with :func:`pmctl.simulate`
    (pass ``seed=None`` to keep its ``sim.seed``).
    """

    n: int
    spread: float
    seed: int
    scenario: str
    controller: str
    metrics: Dict[str, np.ndarray]
    worst_index: int
    worst_metrics: Dict[str, Any]
    worst_coefficients: np.ndarray
    worst_scenario_toml: str
    coefficients: np.ndarray

    def __repr__(self) -> str:
        me = self.metrics["max_error"]
        head = (
            f"SweepResult(scenario={self.scenario!r}, controller={self.controller!r}, n={self.n}, "
            f"spread={self.spread:g}, seed={self.seed})"
        )
        lines = [
            head,
            f"  max_error median  {_fmt(np.median(me, axis=0))}",
            f"  max_error worst   {_fmt(me[self.worst_index])} (run {self.worst_index})",
            f"  diverged          {int(np.count_nonzero(self.metrics['diverged']))} of {self.n}",
            "worst run:",
            _metrics_lines(self.worst_metrics),
        ]
        return "\n".join(lines)
