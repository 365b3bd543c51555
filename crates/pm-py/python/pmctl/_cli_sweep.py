"""What ``pmctl sweep`` adds for parameter designs and Dask: ``--param``, ``--scheduler``."""

from __future__ import annotations

import contextlib
from typing import Any, Dict, Iterator, List, Optional, Sequence, Tuple


def parse_params(items: Optional[Sequence[str]], error: Any) -> Dict[str, Any]:
    """``["mass=10:30", "k=20:80:4", "noise_dbw=0,10,20"]`` → ``{name: Uniform or levels}``:
    ``LOW:HIGH`` a range, ``LOW:HIGH:K`` a range with ``K`` grid levels, ``A,B,C`` levels."""
    from .design import Uniform

    out: Dict[str, Any] = {}
    for item in items or ():
        key, sep, spec = item.partition("=")
        key, spec = key.strip(), spec.strip()
        if not sep or not key or not spec:
            raise error(f"--param {item!r}: expected KEY=LOW:HIGH, KEY=LOW:HIGH:LEVELS or KEY=A,B,C")
        if key in out:
            raise error(f"--param {key} is given twice")
        try:
            if ":" in spec:
                parts = [p.strip() for p in spec.split(":")]
                if len(parts) not in (2, 3):
                    raise ValueError
                levels = int(parts[2]) if len(parts) == 3 else None
                out[key] = Uniform(float(parts[0]), float(parts[1]), levels)
            else:
                out[key] = [float(v) for v in spec.split(",") if v.strip()]
        except ValueError:
            raise error(f"--param {item!r}: expected numbers, as KEY=LOW:HIGH, KEY=LOW:HIGH:LEVELS or KEY=A,B,C") from None
    return out


@contextlib.contextmanager
def dask_client(spec: Optional[str], error: Any) -> Iterator[Any]:
    """A ``dask.distributed.Client`` for ``--scheduler``: ``local:N`` starts a LocalCluster of
    ``N`` one-thread worker processes on the loopback interface (no dashboard), anything
    else is a scheduler address (``tcp://host:8786``). ``None``: no client."""
    if spec is None:
        yield None
        return
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise error("--scheduler needs dask.distributed: pip install 'pmctl[dask]'") from None
    if spec.startswith("local:"):
        try:
            workers = int(spec[len("local:"):])
        except ValueError:
            raise error(f"--scheduler {spec}: expected local:N with N worker processes") from None
        if workers < 1:
            raise error("--scheduler local:N needs N >= 1")
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address=None) as cluster, Client(cluster) as client:
            yield client
        return
    try:
        client = Client(spec, timeout="30s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise error(f"--scheduler {spec}: cannot connect: {exc}") from None
    with client:
        yield client


def influence_lines(sw: Any, fmt: Any) -> List[str]:
    """The worst run's parameter values and each parameter's influence, as printed lines."""
    lines = ["worst run's parameters: " + ", ".join(f"{k} = {fmt(v)}" for k, v in sw.worst_params.items())]
    inf = sw.influence()
    width = max(len(n) for n in inf.names)
    lines.append(f"influence on the ranking (standardized rank regression coefficients, R² = {inf.r2:.3f}):")
    for i in inf.order():
        lines.append(f"  {inf.names[i]:<{width}}  {fmt(float(inf.coefficients[i])):>10}")
    return lines


def describe(sw: Any) -> Tuple[str, str]:
    """The sweep's kind for the header: ``("spread ±50 %", "")`` or the design."""
    spread = "" if sw.spread is None else f"spread ±{100 * float(sw.spread):g} %"
    design = f"design {sw.design} over {', '.join(sw.params)}" if sw.params else ""
    if getattr(sw, "noise_seeds", 1) > 1:
        spread += f", each draw under {sw.noise_seeds} noise seeds"
    if getattr(sw, "precision", "f64") != "f64":
        spread += f", in {sw.precision}"
    return spread, design
