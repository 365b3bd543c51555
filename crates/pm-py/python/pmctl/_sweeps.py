"""Running a sweep's chunks: here on every core, or as tasks on a Dask cluster.

Every chunk is one Rust call (GIL released) on a contiguous index range; run ``i`` depends
only on ``(seed, i)`` and its row of the design, so a chunk gives the same bits wherever and
however often it runs. The client keeps only the metrics, copied into columns allocated once
(``n`` rows), so its memory is the result's size plus one chunk.
"""

from __future__ import annotations

import math
import threading
import uuid
from typing import Any, Callable, Dict, List, Optional, Sequence, Union

import numpy as np

from . import _pmctl
from ._pmctl import PmctlError

#: Largest chunk of a Dask sweep (runs per task): ~0.2 s of a 5 s arm loop on one core,
#: 40 times Dask's per-task overhead, ~0.5 MB of metrics.
DASK_MAX_CHUNK = 2048
#: Smallest chunk a Dask sweep cuts by default.
DASK_MIN_CHUNK = 16


#: Scenarios a worker process has loaded, by their TOML text (most recent last).
_LOADED: Dict[str, "_pmctl.LoadedScenario"] = {}


def _scenario(sc: Union[str, "_pmctl.LoadedScenario"]) -> "_pmctl.LoadedScenario":
    """A task's scenario: shipped as its TOML text, loaded (parsed and validated) once per
    worker process and kept for the sweep's other chunks."""
    if not isinstance(sc, str):
        return sc
    loaded = _LOADED.get(sc)
    if loaded is None:
        loaded = _pmctl.scenario_from_toml(sc)
        while len(_LOADED) >= 8:
            _LOADED.pop(next(iter(_LOADED)))
        _LOADED[sc] = loaded
    return loaded


def run_chunk(
    sc: Union[str, "_pmctl.LoadedScenario"],
    spread: Optional[float],
    seed: int,
    start: int,
    count: int,
    keys: Optional[List[str]],
    values: Optional[np.ndarray],
    threads: Optional[int],
    noise_seeds: int = 1,
    precision: str = "f64",
) -> Dict[str, Any]:
    """One chunk: ``count`` runs from ``start`` (a Dask task calls this on a worker; ``sc``
    may be the scenario's TOML text); a coefficient sweep runs each draw under
    ``noise_seeds`` noise seeds, in ``precision``."""
    sc = _scenario(sc)
    if keys is None:
        spread = float(spread if spread is not None else 0.0)
        return _pmctl.sweep_chunk(sc, spread, seed, start, count, threads, noise_seeds, False, precision)
    if values is None:
        raise PmctlError("internal: a parameter chunk without its values")
    return _pmctl.param_sweep_chunk(sc, keys, values, start, spread, seed, threads)


#: A chunk's per-run arrays besides the metrics.
_RUN_FIELDS = ("ranking", "coefficients", "draw", "noise_seed")


def pack(part: Dict[str, Any]) -> np.ndarray:
    """A chunk's result as one structured array (one row per run: every metric, the ranking,
    the coefficients, the draw and the noise seed), so that a Dask task ships one buffer
    instead of twenty arrays."""
    fields = [(f"m:{k}", v.dtype, v.shape[1:]) for k, v in part["metrics"].items()]
    fields += [(k, part[k].dtype, part[k].shape[1:]) for k in _RUN_FIELDS]
    out = np.empty(len(part["ranking"]), dtype=np.dtype(fields))
    for k, v in part["metrics"].items():
        out[f"m:{k}"] = v
    for k in _RUN_FIELDS:
        out[k] = part[k]
    return out


def unpack(packed: np.ndarray) -> Dict[str, Any]:
    """The dict of :func:`pack`'s fields (views)."""
    names = packed.dtype.names or ()
    return {
        "metrics": {k[2:]: packed[k] for k in names if k.startswith("m:")},
        **{k: packed[k] for k in _RUN_FIELDS},
    }


def run_packed_chunk(*args: Any) -> np.ndarray:
    """:func:`run_chunk`, its result packed (what a Dask task runs)."""
    return pack(run_chunk(*args))


class Collector:
    """The sweep's columns, allocated at the first chunk and filled in place by index."""

    def __init__(self, n: int) -> None:
        self.n = n
        self.metrics: Dict[str, np.ndarray] = {}
        self.coefficients: Optional[np.ndarray] = None
        self.ranking: Optional[np.ndarray] = None
        self.draws: Optional[np.ndarray] = None
        self.noise_seed: Optional[np.ndarray] = None
        self.filled = 0

    def add(self, start: int, part: Dict[str, Any]) -> None:
        count = len(part["ranking"])
        if not self.metrics:
            for k, v in part["metrics"].items():
                self.metrics[k] = np.empty((self.n,) + v.shape[1:], dtype=v.dtype)
            c = part["coefficients"]
            self.coefficients = np.empty((self.n,) + c.shape[1:], dtype=c.dtype)
            self.ranking = np.empty(self.n, dtype=float)
            self.draws = np.empty(self.n, dtype=part["draw"].dtype)
            self.noise_seed = np.empty(self.n, dtype=part["noise_seed"].dtype)
        stop = start + count
        for k, v in part["metrics"].items():
            self.metrics[k][start:stop] = v
        assert self.coefficients is not None and self.ranking is not None
        self.coefficients[start:stop] = part["coefficients"]
        self.ranking[start:stop] = part["ranking"]
        assert self.draws is not None and self.noise_seed is not None
        self.draws[start:stop] = part["draw"]
        self.noise_seed[start:stop] = part["noise_seed"]
        self.filled += count


def dask_chunk(n: int, threads: int) -> int:
    """Default runs per task: about four tasks per worker thread, within the bounds above."""
    return max(DASK_MIN_CHUNK, min(DASK_MAX_CHUNK, math.ceil(n / (4 * max(1, threads)))))


def _show_dask_progress(client: Any, futures: Sequence[Any]) -> Optional[threading.Thread]:
    """Dask's own progress display: a widget in a notebook, else its text bar (which blocks,
    so it runs on a thread; it holds the futures until all are done)."""
    from dask.distributed import progress
    from distributed.utils import is_kernel

    address = client.scheduler.address
    if is_kernel():
        from IPython.display import display

        display(progress(list(futures), notebook=True, scheduler=address))
        return None
    t = threading.Thread(
        target=progress, args=(list(futures),), kwargs={"notebook": False, "scheduler": address}, daemon=True
    )
    t.start()
    return t


def run_dask(
    client: Any,
    sc: "_pmctl.LoadedScenario",
    n: int,
    chunk: int,
    spread: Optional[float],
    seed: int,
    keys: Optional[List[str]],
    table: Optional[np.ndarray],
    show_progress: bool,
    collector: Collector,
    noise_seeds: int = 1,
    precision: str = "f64",
) -> None:
    """Submits one task per chunk (``client.submit``; the scenario as its TOML text, loaded
    once per worker process), gathers them as they finish and
    releases each result once copied. A worker that dies loses its running chunks, which the
    scheduler runs again elsewhere (Dask's ``allowed-failures``); a chunk that raises stops
    the sweep with its error."""
    try:
        from dask.distributed import as_completed
    except ImportError as exc:  # pragma: no cover - checked by the caller
        raise PmctlError("a Dask sweep needs dask.distributed: pip install 'pmctl[dask]'") from exc
    token = uuid.uuid4().hex[:16]
    starts: Dict[str, int] = {}
    live: Dict[str, Any] = {}
    text = sc.to_toml()  # round-trips exactly (Scenario::to_toml / from_toml)
    for start in range(0, n, chunk):
        count = min(chunk, n - start)
        values = None if table is None else np.ascontiguousarray(table[start:start + count])
        key = f"pmctl-sweep-{token}-{start}"
        live[key] = client.submit(run_packed_chunk, text, spread, seed, start, count, keys, values, 1, noise_seeds,
                                  precision, key=key)
        starts[key] = start
    bar = _show_dask_progress(client, list(live.values())) if show_progress else None
    try:
        for future, part in as_completed(list(live.values()), with_results=True):
            collector.add(starts[future.key], unpack(part))
            # Dropping the last reference releases the result on the worker (unless the
            # progress display still holds the future).
            del live[future.key]
    except BaseException:
        client.cancel(list(live.values()))
        raise
    if bar is not None:
        bar.join(timeout=5.0)
    if collector.filled != n:
        raise PmctlError(f"internal: the Dask sweep gathered {collector.filled} of {n} runs")


def run_local(
    call: Callable[[int, int], Dict[str, Any]],
    n: int,
    chunk: int,
    collector: Collector,
    update: Optional[Callable[[int], None]],
) -> None:
    """The chunks one after the other, each on every core."""
    for start in range(0, n, chunk):
        count = min(chunk, n - start)
        collector.add(start, call(start, count))
        if update is not None:
            update(start + count)
