"""The results of :func:`pmctl.simulate` and :func:`pmctl.sweep`."""

from __future__ import annotations

import os
from dataclasses import dataclass, field, fields
from functools import cached_property
from typing import Any, Dict, Optional, Tuple, Union

import numpy as np

from . import _sweep_result

__all__ = ["Result", "SweepResult"]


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
    per-muscle arrays ``(n, muscles)``; all float64 unless stated. The columns, their units
    and meaning are the record schema (:func:`pmctl.record_schema`): the trajectory columns
    are attributes, the loop's and the controller's own columns are in ``diagnostics`` (a
    controller has only its own: ``surface``, ``equivalent``, ``switching``, … for the
    sliding modes, ``p``, ``i``, ``d`` for PID), the model comparison in
    ``model_comparison``. The arrays are views of the two row buffers the run wrote into
    (no copy). ``dp`` is an alias of ``command``; ``end_effector`` and ``end_effector_ref``
    are computed on first use (forward kinematics in Rust). ``noise_dbw``, ``seed`` and
    ``boundary_layer`` (Φ per joint, or ``None``) are the simulated scenario's, as in
    ``config_toml``.

    With a rig (``sensor``, ``valve``, ``faults``, ``switch`` of :func:`pmctl.simulate`),
    ``theta`` and ``dtheta`` are the true state, ``theta_measured`` and ``dtheta_estimated``
    what the controller received (NaN during a sensor dropout), ``pressure`` the controller's
    set points and ``valve_pressure`` what the muscles received; without one each pair is
    equal. ``diagnostics["fault_active"]`` (one bit per fault kind) and
    ``diagnostics["switched"]`` are recorded in runs with a rig.
    """

    scenario: str
    controller: str
    plant: str
    joints: int
    muscles: int
    dt: float
    t: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    theta_measured: np.ndarray
    dtheta_estimated: np.ndarray
    theta_ref: np.ndarray
    dtheta_ref: np.ndarray
    ddtheta_ref: np.ndarray
    error: np.ndarray
    command: np.ndarray
    perturbation: np.ndarray
    pressure: np.ndarray
    valve_pressure: np.ndarray
    saturated: np.ndarray
    diagnostics: Dict[str, np.ndarray]
    metrics: Dict[str, Any]
    bound: Optional[np.ndarray]
    pressure_limits: np.ndarray
    valid_pressure_range: Tuple[float, float]
    uncertainty: Optional[Tuple[float, float]]
    model_comparison: Optional[Dict[str, np.ndarray]]
    link_lengths: Optional[np.ndarray]
    noise_dbw: float
    seed: int
    boundary_layer: Optional[np.ndarray]
    config_toml: str

    @classmethod
    def _from_run(cls, run: Dict[str, Any], valid_pressure_range: Tuple[float, float]) -> "Result":
        """The result of one run from the binding's row buffers and layout: each column a
        view of its buffer, placed by its group (set without the frozen dataclass's
        ``__init__``, which would cost ~7 us of field-by-field ``object.__setattr__``)."""
        floats, flags = run["floats"], run["flags"]
        n = int(run["periods"])
        values: Dict[str, Any] = {}
        diagnostics: Dict[str, np.ndarray] = {}
        comparison: Dict[str, np.ndarray] = {}
        joints = int(run["joints"])
        for name, buffer, offset, width, group, kind in run["layout"]:
            if buffer == "floats":
                view = floats[:n, offset] if width == 1 and name == "t" else floats[:n, offset:offset + width]
            elif kind == "bits":
                view = flags[:n, offset]
            else:
                view = flags[:n, offset:offset + width].view(np.bool_)
                if name == "reference_fault":
                    view = view[:, 0]
            if group == "trajectory":
                values[name] = view
            elif group == "model_comparison":
                comparison[name] = view.reshape(n, joints, joints) if width == joints * joints else view
            else:
                diagnostics[name] = view
        values.update(
            scenario=run["scenario"],
            controller=run["controller"],
            plant=run["plant"],
            joints=joints,
            muscles=int(run["muscles"]),
            dt=float(run["dt"]),
            diagnostics=diagnostics,
            metrics=run["metrics"],
            bound=run["bound"],
            pressure_limits=run["pressure_limits"],
            valid_pressure_range=valid_pressure_range,
            uncertainty=run["uncertainty"],
            model_comparison=comparison or None,
            link_lengths=run["link_lengths"],
            noise_dbw=float(run["noise_dbw"]),
            seed=int(run["seed"]),
            boundary_layer=run["boundary_layer"],
            config_toml=run["config_toml"],
        )
        if values.keys() != _RESULT_FIELDS:
            missing, extra = _RESULT_FIELDS - values.keys(), values.keys() - _RESULT_FIELDS
            raise RuntimeError(f"pmctl: the record schema and Result disagree (missing {missing}, extra {extra})")
        obj = object.__new__(cls)
        obj.__dict__.update(values)
        return obj

    @property
    def dp(self) -> np.ndarray:
        """Alias of :attr:`command` (the commanded ``Δp`` per joint), kept for scripts that use it."""
        return self.command

    @cached_property
    def end_effector(self) -> Optional[np.ndarray]:
        """End-effector positions ``(n, 2)`` (m) of ``theta`` for the arm, else ``None``."""
        return _forward_kinematics(self.theta) if self.link_lengths is not None else None

    @cached_property
    def end_effector_ref(self) -> Optional[np.ndarray]:
        """End-effector positions ``(n, 2)`` (m) of ``theta_ref`` for the arm, else ``None``."""
        return _forward_kinematics(self.theta_ref) if self.link_lengths is not None else None

    def to_csv(self, path: Union[str, "os.PathLike[str]"]) -> None:
        """Writes ``t, theta_i, theta_ref_i, error_i, command_i, pressure_j`` (0-based ``i``, ``j``)."""
        j, m = range(self.joints), range(self.muscles)
        names = (
            ["t"]
            + [f"theta_{i}" for i in j]
            + [f"theta_ref_{i}" for i in j]
            + [f"error_{i}" for i in j]
            + [f"command_{i}" for i in j]
            + [f"pressure_{k}" for k in m]
        )
        data = np.column_stack(
            [self.t, self.theta, self.theta_ref, self.error, self.command, self.pressure]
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


def _forward_kinematics(theta: np.ndarray) -> np.ndarray:
    from . import _pmctl

    return _pmctl.forward_kinematics(theta)


_RESULT_FIELDS = {f.name for f in fields(Result)}


@dataclass(frozen=True, eq=False, repr=False)
class SweepResult(_sweep_result.SweepColumns):
    """``n`` closed loops over muscle coefficient sets drawn within ``±spread`` of nominal,
    or over a design of named parameters (``params``, ``design``).

    ``metrics`` holds one array per metric: per-joint metrics ``(n, joints)``, the others
    ``(n,)``. ``coefficients`` is ``(n, sets, 8)``: one set for the hanging mass and the
    limb, shoulder and elbow for the arm (what each run simulated). ``params`` holds the
    swept parameters' values, one ``(n,)`` array per name (empty for a coefficient sweep);
    ``spread`` is ``None`` for a parameter sweep that keeps the scenario's muscle sets.
    ``ranking`` is the worst-run ranking per run: the sum over joints of ``max_error``, and
    +inf for a diverged run (or one with an empty metrics window), which ranks worst of all;
    the worst run has the largest. ``worst_scenario_toml`` reproduces it with
    :func:`pmctl.simulate` (pass ``seed=None`` to keep its ``sim.seed``); ``worst_params``
    are its parameter values. Columns as a table: :meth:`columns`, :meth:`to_pandas`,
    :meth:`to_parquet`; each parameter's influence: :meth:`influence`,
    :meth:`partial_dependence`.
    """

    n: int
    spread: Optional[float]
    seed: int
    scenario: str
    controller: str
    metrics: Dict[str, np.ndarray]
    worst_index: int
    worst_metrics: Dict[str, Any]
    worst_coefficients: np.ndarray
    worst_scenario_toml: str
    coefficients: np.ndarray
    #: Noise seeds per draw (``metrics`` then has ``n·noise_seeds`` rows).
    noise_seeds: int = 1
    #: The draw of each run.
    draws: Optional[np.ndarray] = None
    #: The ``sim.seed`` of each run.
    noise_seed: Optional[np.ndarray] = None
    params: Dict[str, np.ndarray] = field(default_factory=dict)
    design: Optional[str] = None
    ranking: Optional[np.ndarray] = None
    joints: Optional[int] = None
    #: The precision the runs were simulated in (``"f64"`` or ``"f32"``).
    precision: str = "f64"

    @property
    def worst_params(self) -> Dict[str, float]:
        """The worst run's parameter values (empty for a coefficient sweep)."""
        return {k: float(v[self.worst_index]) for k, v in self.params.items()}

    def __repr__(self) -> str:
        me = self.metrics["max_error"]
        spread = "None" if self.spread is None else f"{self.spread:g}"
        design = f", design={self.design!r}, params={list(self.params)}" if self.params else ""
        head = (
            f"SweepResult(scenario={self.scenario!r}, controller={self.controller!r}, n={self.n}, "
            f"spread={spread}, seed={self.seed}{design})"
        )
        lines = [
            head,
            f"  max_error median  {_fmt(np.median(me, axis=0))}",
            f"  max_error worst   {_fmt(me[self.worst_index])} (run {self.worst_index})",
            f"  diverged          {int(np.count_nonzero(self.metrics['diverged']))} of {len(self.metrics['diverged'])} runs",
            "worst run:",
            _metrics_lines(self.worst_metrics),
        ]
        if self.params:
            lines.append(_metrics_lines(self.worst_params))
        return "\n".join(lines)
