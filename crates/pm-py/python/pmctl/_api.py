"""``simulate`` and ``sweep``: the closed loop and the coefficient sweep, run in Rust."""

from __future__ import annotations

import os
import sys
import time
from typing import Any, Dict, List, Mapping, Optional, Union

import numpy as np

from . import _pmctl
from ._pmctl import PmctlError
from ._result import Result, SweepResult

__all__ = ["simulate", "sweep"]

ScenarioLike = Union[str, "os.PathLike[str]", Mapping[str, Any]]

#: Runs per Rust call when a sweep reports progress.
CHUNK = 256
#: Runs per Rust call otherwise (bounds the memory of one call's outcomes).
MAX_CHUNK = 16384
#: Sweeps of at least this many runs show a progress bar on a terminal by default.
PROGRESS_MIN_RUNS = 2000


def _load(
    scenario: ScenarioLike,
    controller: Optional[str],
    noise_dbw: Optional[float],
    seed: Optional[int],
    overrides: Dict[str, Any],
) -> _pmctl.LoadedScenario:
    if isinstance(scenario, Mapping) and not isinstance(scenario, dict):
        scenario = dict(scenario)
    return _pmctl.LoadedScenario.load(scenario, controller, noise_dbw, seed, overrides)


def simulate(
    scenario: ScenarioLike,
    *,
    controller: Optional[str] = None,
    noise_dbw: Optional[float] = None,
    seed: Optional[int] = 0,
    compare_model: bool = False,
    precision: str = "f64",
    **overrides: Any,
) -> Result:
    """Runs one closed loop in Rust (GIL released) and returns every period's records.

    ``scenario`` is a built-in name (:func:`pmctl.scenarios`), a dict in the structure of
    the TOML files (:func:`pmctl.scenario_toml`), or a path to a ``.toml`` file.
    ``controller`` switches to another controller at its defaults for the plant;
    ``noise_dbw`` sets the perturbation power (``float("-inf")`` for none; ``None`` keeps
    the scenario's); ``seed`` sets ``sim.seed``, which seeds every random draw of the run
    (``None`` keeps the scenario's, e.g. a TOML file's). ``overrides`` set parameters by
    name (``duration=2``, ``k=40``, ``lambda_=10``, ``**{"controller.ismc.lambda2": 300}``).
    ``compare_model`` records the controller model's ``â, Ĝ`` against the arm's ``a, G``.
    ``precision="f32"`` runs the loop in single precision (results as float64).
    """
    sc = _load(scenario, controller, noise_dbw, seed, overrides)
    return Result._from_fields(sc.run(bool(compare_model), precision))


class _Progress:
    def __init__(self, total: int) -> None:
        self.total = total
        self.start = time.perf_counter()
        self.last = 0.0

    def update(self, done: int) -> None:
        now = time.perf_counter()
        if done < self.total and now - self.last < 0.1:
            return
        self.last = now
        width = 30
        fill = int(width * done / self.total)
        elapsed = now - self.start
        eta = elapsed / done * (self.total - done) if done else 0.0
        sys.stderr.write(
            f"\rpmctl sweep [{'#' * fill}{'.' * (width - fill)}] {done}/{self.total} runs"
            f"  {elapsed:5.1f} s  eta {eta:5.1f} s"
        )
        if done >= self.total:
            sys.stderr.write("\n")
        sys.stderr.flush()


def _isatty() -> bool:
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


def sweep(
    scenario: ScenarioLike,
    n: int,
    *,
    spread: float = 0.5,
    seed: int = 0,
    controller: Optional[str] = None,
    noise_dbw: Optional[float] = None,
    progress: Optional[bool] = None,
    **overrides: Any,
) -> SweepResult:
    """Runs ``n`` closed loops whose simulated muscle coefficients are drawn uniformly
    within ``±spread`` of nominal (draw ``i`` of the stream seeded by ``seed``), in
    parallel in Rust (GIL released), keeping the metrics only.

    Draw ``i`` depends only on ``(seed, i)``, so results do not depend on how the runs are
    split into calls. ``progress=None`` shows a bar on stderr for ``n ≥ 2000`` when stderr
    is a terminal; ``True`` forces it, ``False`` disables it. Other arguments as for
    :func:`simulate`; ``seed`` here seeds the coefficient draws, and every run keeps the
    scenario's ``sim.seed`` (noise, random limb uncertainty), so the worst run is reproduced
    by ``simulate(tomllib.loads(result.worst_scenario_toml), seed=None)``.
    """
    try:
        n = int(n)
    except (TypeError, ValueError):
        raise PmctlError("`n` must be a positive integer") from None
    if n < 1:
        raise PmctlError("`n` must be a positive integer")
    sc = _load(scenario, controller, noise_dbw, None, overrides)
    show = bool(progress) if progress is not None else (n >= PROGRESS_MIN_RUNS and _isatty())
    chunk = max(1, int(CHUNK)) if show else min(n, MAX_CHUNK)
    bar = _Progress(n) if show else None
    parts: List[Dict[str, Any]] = []
    for start in range(0, n, chunk):
        count = min(chunk, n - start)
        parts.append(sc.sweep(float(spread), int(seed), start, count))
        if bar is not None:
            bar.update(start + count)
    keys = list(parts[0]["metrics"])
    metrics = {k: np.concatenate([p["metrics"][k] for p in parts]) for k in keys}
    coefficients = np.concatenate([p["coefficients"] for p in parts])
    worst = int(np.argmax(metrics["max_error"].sum(axis=1)))
    worst_metrics: Dict[str, Any] = {}
    for k, v in metrics.items():
        worst_metrics[k] = v[worst].tolist() if v.ndim == 2 else v[worst].item()
    return SweepResult(
        n=n,
        spread=float(spread),
        seed=int(seed),
        scenario=sc.name,
        controller=sc.controller,
        metrics=metrics,
        worst_index=worst,
        worst_metrics=worst_metrics,
        worst_coefficients=coefficients[worst],
        worst_scenario_toml=sc.drawn(float(spread), int(seed), worst).to_toml(),
        coefficients=coefficients,
    )
