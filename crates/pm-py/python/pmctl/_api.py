"""``simulate`` and ``sweep``: the closed loop and the coefficient sweep, run in Rust."""

from __future__ import annotations

import os
import sys
import time
from typing import Any, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _pmctl, _sweeps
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


#: Largest seed: every seed must be writable to a scenario file (a signed 64-bit integer).
MAX_SEED: int = _pmctl.MAX_SEED
#: Largest sweep result held in memory (bytes); larger sweeps are refused up front.
MAX_SWEEP_BYTES = 4 * 1024**3


def _integer(name: str, value: Any, lo: int, hi: int) -> int:
    """``value`` as an int in ``[lo, hi]``: ints and numpy integers only (not bools, floats, strings)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise PmctlError(f"`{name}` must be an integer, got {type(value).__name__} {value!r}")
    v = int(value)
    if not lo <= v <= hi:
        raise PmctlError(f"`{name}` = {v} is outside [{lo}, {hi}]")
    return v


def _number(name: str, value: Any) -> float:
    """``value`` as a float: real numbers only (ints, floats, numpy scalars; not bools or strings)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise PmctlError(f"`{name}` must be a number, got {type(value).__name__} {value!r}")
    return float(value)


def _load(
    scenario: ScenarioLike,
    controller: Optional[str],
    noise_dbw: Optional[float],
    seed: Optional[int],
    overrides: Dict[str, Any],
    rig: Optional[Dict[str, Any]] = None,
) -> _pmctl.LoadedScenario:
    if isinstance(scenario, Mapping) and not isinstance(scenario, dict):
        scenario = dict(scenario)
    if controller is not None and not isinstance(controller, str):
        raise PmctlError(f"`controller` must be a name such as 'smc', got {controller!r}")
    if noise_dbw is not None:
        noise_dbw = _number("noise_dbw", noise_dbw)
    if seed is not None:
        seed = _integer("seed", seed, 0, MAX_SEED)
    return _pmctl.LoadedScenario.load(scenario, controller, noise_dbw, seed, overrides, rig)


def _rig(sensor: Any, valve: Any, faults: Any, switch: Any, supervisor: Any) -> Optional[Dict[str, Any]]:
    """The rig's tables given as keyword arguments (``None``: keep the scenario's), as the
    TOML tables ``[sensor]``, ``[valve]``, ``[[faults]]``, ``[switch]``, ``[supervisor]``."""
    def plain(v: Any) -> Any:
        if isinstance(v, Mapping):
            return dict(v)
        if isinstance(v, (list, tuple)):
            return [plain(x) for x in v]
        return v

    tables = {"sensor": sensor, "valve": valve, "faults": faults, "switch": switch, "supervisor": supervisor}
    out = {k: plain(v) for k, v in tables.items() if v is not None}
    return out or None


def simulate(
    scenario: ScenarioLike,
    *,
    controller: Optional[str] = None,
    noise_dbw: Optional[float] = None,
    seed: Optional[int] = 0,
    compare_model: bool = False,
    precision: str = "f64",
    sensor: Optional[Mapping[str, Any]] = None,
    valve: Optional[Mapping[str, Any]] = None,
    faults: Optional[Sequence[Mapping[str, Any]]] = None,
    switch: Optional[Mapping[str, Any]] = None,
    supervisor: Optional[Mapping[str, Any]] = None,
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

    The rig (docs/rig.md; the TOML tables of the same names, ``None`` keeps the scenario's):
    ``sensor={"counts_per_rev": 4096, "delay_periods": 1, "noise_std": 0.0, "velocity":
    "levant"}`` (``velocity`` one of ``"measured"``, ``"levant"``, ``"difference"``; also
    ``lipschitz``, ``cutoff_hz``), ``valve={"time_constant": 0.05, "slew_rate": 2000.0,
    "bits": 12, "supply_pressure": 620.5}``, ``faults=[{"kind": "supply-loss", "start": 2.0,
    "end": 3.0, "level": 300.0}, ...]`` (kinds ``sensor-dropout``, ``sensor-frozen`` with
    optional ``joint``, ``encoder-glitch`` with ``counts``, ``supply-loss`` with ``level``
    (kPa), ``stuck-valve`` with ``muscle`` (0–3), ``payload`` with ``mass`` (kg), ``heat``
    with optional ``temperature`` (K)), ``switch={"at": 1.0, "to": "ismc"}`` (bumpless, the
    arm), ``supervisor={"timeout": 0.05, "ramp_time": 0.5, "co_contraction": 413.7}``. The
    result's ``theta_measured``, ``dtheta_estimated`` and ``valve_pressure`` show what the
    controller received and what the muscles got beside ``theta``, ``dtheta`` and
    ``pressure``; ``diagnostics["fault_active"]`` and ``diagnostics["switched"]`` mark the
    faults and the switch.
    """
    if not isinstance(precision, str):
        raise PmctlError(f"precision must be \"f64\" or \"f32\", got {precision!r}")
    sc = _load(scenario, controller, noise_dbw, seed, overrides, _rig(sensor, valve, faults, switch, supervisor))
    return Result._from_run(sc.run(bool(compare_model), precision), _pmctl.VALID_PRESSURE_RANGE)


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


def _bytes_per_run(sc: _pmctl.LoadedScenario) -> int:
    """Bytes one run of a sweep keeps: its metrics (pm-sim's schema), coefficients and rank."""
    joints = sc.joints
    size = {"per_joint": 8 * joints, "scalar": 8, "count": 8, "flag": 1}
    sets = 2 if joints == 2 else 1
    return sum(size[kind] for _, kind, _, _ in _pmctl.metric_schema()) + sets * 8 * 8 + 8


def _client_threads(client: Any) -> int:
    try:
        return max(1, sum(int(t) for t in client.nthreads().values()))
    except Exception as exc:  # noqa: BLE001 - any failure to reach the scheduler
        raise PmctlError(f"`client`: cannot ask the Dask scheduler for its workers: {exc}") from exc


def sweep(
    scenario: ScenarioLike,
    n: Optional[int] = None,
    *,
    spread: Optional[float] = None,
    seed: int = 0,
    params: Optional[Mapping[str, Any]] = None,
    design: Optional[str] = None,
    controller: Optional[str] = None,
    noise_dbw: Optional[float] = None,
    progress: Optional[bool] = None,
    sensor: Optional[Mapping[str, Any]] = None,
    valve: Optional[Mapping[str, Any]] = None,
    faults: Optional[Sequence[Mapping[str, Any]]] = None,
    switch: Optional[Mapping[str, Any]] = None,
    supervisor: Optional[Mapping[str, Any]] = None,
    noise_seeds: int = 1,
    client: Any = None,
    chunk: Optional[int] = None,
    precision: str = "f64",
    **overrides: Any,
) -> SweepResult:
    """Runs ``n`` closed loops in parallel in Rust (GIL released), keeping the metrics only.

    Without ``params``, a coefficient sweep: the simulated muscle coefficients of run ``i``
    are drawn uniformly within ``±spread`` of nominal (``spread`` defaults to 0.5), draw
    ``i`` of the stream seeded by ``seed``. ``noise_seeds = k > 1`` runs every draw under
    ``k`` perturbation sequences, seeds ``sim.seed, …, sim.seed + k − 1`` (``n·k`` runs; run
    ``i`` is draw ``i // k`` with seed ``sim.seed + i % k``, see ``SweepResult.draws`` and
    ``.noise_seed``).

    With ``params``, a parameter sweep: ``params`` maps parameter names (any numeric
    override key, e.g. ``mass``, ``noise_dbw``, ``k``, ``amplitude``, ``initial_position[0]``)
    to :class:`pmctl.Uniform` ranges or lists of values, and ``design`` (``"random"`` by
    default, ``"lhs"``, ``"grid"``, ``"points"``; see :mod:`pmctl.design`) says how the
    runs are drawn from them, seeded by ``seed``. The muscle sets are the scenario's, unless
    ``spread`` is given: then they are also drawn, as in the coefficient sweep.

    Run ``i`` depends only on ``(seed, i)`` (and its row of the design), so results do not
    depend on how the runs are split into calls or machines. ``client``, a
    ``dask.distributed.Client``, runs the chunks (``chunk`` runs each; by default about four
    per worker thread, at most 2048) as tasks on its workers, with the same result bit for
    bit (``pip install 'pmctl[dask]'``). ``progress=None`` shows a bar for ``n >= 2000``
    when stderr is a terminal (Dask's own progress display with a client); ``True`` forces
    it, ``False`` disables it. Other arguments as for :func:`simulate`; ``seed`` here seeds
    the draws, and every run keeps the scenario's ``sim.seed`` (noise, random limb
    uncertainty) unless it is swept, so the worst run is reproduced by
    ``simulate(tomllib.loads(result.worst_scenario_toml), seed=None)``. The rig's tables
    (``sensor``, ``valve``, ``faults``, ``switch``, ``supervisor``) as for :func:`simulate`.

    ``precision`` (``"f64"``, or ``"f32"`` as a microcontroller's FPU computes) is that of
    the coefficient sweep's runs; the metrics are ``float64`` either way, and the worst run
    is reproduced by :func:`simulate` with the same ``precision``. Where the SIMD lanes
    cover the scenario (the two-joint SMC with constant laws and the ideal rig, e.g.
    ``ch7-circle`` with ``controller="smc"``), several runs are stepped at once, with the
    same metrics to the bit as one at a time (docs/sweeps.md, "SIMD lanes").
    """
    seed = _integer("seed", seed, 0, MAX_SEED)
    if precision not in ("f64", "f32", "float64", "float32"):
        raise PmctlError(f"precision must be \"f64\" or \"f32\", got {precision!r}")
    precision = "f32" if precision in ("f32", "float32") else "f64"
    if params is not None and precision != "f64":
        raise PmctlError("`precision` applies to a coefficient sweep: a parameter sweep runs in f64")
    per_draw = _integer("noise_seeds", noise_seeds, 1, 2**31 - 1)
    if params is None:
        if design is not None:
            raise PmctlError("`design` applies to a parameter sweep: give `params` too")
        n = _integer("n", n, 1, 2**63 - 1)
        spread = _number("spread", 0.5 if spread is None else spread)
        keys, table = None, None
        n_draws, n = n, n * per_draw
    else:
        from .design import sample

        if per_draw != 1:
            raise PmctlError("`noise_seeds` applies to a coefficient sweep; sweep `seed` as a parameter instead")
        if n is not None:
            n = _integer("n", n, 1, 2**63 - 1)
        if spread is not None:
            spread = _number("spread", spread)
        keys, table = sample(params, "random" if design is None else design, n, seed)
        n = int(table.shape[0])
        if n < 1:
            raise PmctlError("the design has no runs")
        n_draws = n
    if chunk is not None:
        chunk = _integer("chunk", chunk, 1, 2**63 - 1)
    sc = _load(scenario, controller, noise_dbw, None, overrides, _rig(sensor, valve, faults, switch, supervisor))
    need = n * (_bytes_per_run(sc) + (0 if keys is None else 8 * len(keys)))
    if need > MAX_SWEEP_BYTES:
        what = f"{n_draws} draws × {per_draw} noise seeds" if per_draw > 1 else f"{n} runs"
        raise PmctlError(
            f"`n` = {what} would need {need / 1024**3:.3g} GiB of metrics (limit {MAX_SWEEP_BYTES / 1024**3:.0f} GiB); "
            "sweep in parts with disjoint index ranges, or on a cluster"
        )
    if keys is not None:
        # Refuse an unknown key or a bad value before any run: the first row, and each
        # parameter's smallest and largest value set on it.
        assert table is not None
        rows = [table[0]] + [np.where(np.arange(len(keys)) == j, ext(table[:, j]), table[0])
                             for j in range(len(keys)) for ext in (np.min, np.max)]
        for row in rows:
            _pmctl.param_sweep_scenario(sc, keys, [float(v) for v in row], 0, spread, seed)
    show = bool(progress) if progress is not None else (n >= PROGRESS_MIN_RUNS and _isatty())
    collector = _sweeps.Collector(n)
    if client is not None:
        try:
            import dask.distributed  # noqa: F401
        except ImportError:
            raise PmctlError("`client` needs dask.distributed: pip install 'pmctl[dask]'") from None
        size = chunk if chunk is not None else _sweeps.dask_chunk(n, _client_threads(client))
        _sweeps.run_dask(client, sc, n, size, spread, seed, keys, table, show, collector, per_draw, precision)
    else:
        size = chunk if chunk is not None else (max(1, int(CHUNK)) if show else min(n, MAX_CHUNK))
        bar = _Progress(n) if show else None
        if keys is None:
            assert spread is not None
            def call(start: int, count: int) -> Dict[str, Any]:
                return sc.sweep(spread, seed, start, count, per_draw, False, precision)
        else:
            assert table is not None
            def call(start: int, count: int) -> Dict[str, Any]:
                return _pmctl.param_sweep_chunk(sc, keys, table[start:start + count], start, spread, seed, None)
        _sweeps.run_local(call, n, size, collector, bar.update if bar is not None else None)
    metrics = collector.metrics
    assert collector.ranking is not None and collector.coefficients is not None
    assert collector.draws is not None and collector.noise_seed is not None
    # Rust's ranking: the sum of max_error over joints, +inf for diverged runs, the largest
    # finite float for empty windows (a diverged run ranks worst).
    worst = int(np.argmax(collector.ranking))
    worst_metrics: Dict[str, Any] = {}
    for k, v in metrics.items():
        worst_metrics[k] = v[worst].tolist() if v.ndim == 2 else v[worst].item()
    if keys is None:
        assert spread is not None
        worst_toml = sc.drawn(spread, seed, worst, per_draw).to_toml()
        columns: Dict[str, np.ndarray] = {}
    else:
        assert table is not None
        worst_toml = _pmctl.param_sweep_scenario(sc, keys, [float(v) for v in table[worst]], worst, spread, seed).to_toml()
        columns = {k: table[:, j] for j, k in enumerate(keys)}
    return SweepResult(
        n=n_draws,
        spread=spread,
        seed=seed,
        scenario=sc.name,
        controller=sc.controller,
        metrics=metrics,
        worst_index=worst,
        worst_metrics=worst_metrics,
        worst_coefficients=collector.coefficients[worst],
        worst_scenario_toml=worst_toml,
        coefficients=collector.coefficients,
        noise_seeds=per_draw,
        draws=collector.draws,
        noise_seed=collector.noise_seed,
        params=columns,
        design=None if keys is None else ("random" if design is None else design),
        ranking=collector.ranking,
        joints=sc.joints,
        precision=precision,
    )
