"""The ``pmctl`` command line: list, show, run and sweep scenarios, reproduce the dissertation.

Examples::

    pmctl list
    pmctl show ch7-circle > my-circle.toml        # copy a built-in and edit it
    pmctl run my-circle.toml --plot circle.png
    pmctl run ch8-circle --controller smc --noise-dbw 30 --set duration=3 --csv run.csv
    pmctl run ch6-sines --set k=40 --set controller.smc1.boundary_layer=0.5
    pmctl sweep ch7-circle --n 200 --spread 0.5 --json sweep.json --plot sweep.png
    pmctl run ch7-circle --sensor counts_per_rev=4096,delay_periods=1,velocity=levant --valve time_constant=0.05
    pmctl run ch8-circle --fault supply-loss:2:3:level=300 --fault sensor-dropout:1:1.2
    pmctl faults ch7-circle --out faults
    pmctl tune ch8-circle --controller sta --budget 2000 --out tuned.toml --plot convergence.png
    pmctl sweep ch6-sines --n 500 --param mass=10:30 --param noise_dbw=0,10,20 --design lhs --parquet s.parquet
    pmctl sweep ch7-circle --n 100000 --scheduler local:2       # or --scheduler tcp://host:8786
    pmctl reproduce --out report --quick
    pmctl identify bench.csv --mass 30 --out muscle.toml  # a muscle's coefficients from a bench record

User errors (an unknown scenario or parameter, a bad value, an unwritable file) are reported
on one line as ``pmctl: error: <message>`` with exit status 2; ``--traceback`` shows the
Python traceback instead, for bug reports.
"""

from __future__ import annotations

import argparse
import ast
import csv
import json
import math
import os
import re
import sys
from typing import Any, Optional, Sequence

__all__ = ["main", "parse_fault", "parse_set", "parse_table"]

def _metric_schema() -> dict:
    """``{name: (kind, unit, doc)}`` of every metric, from the extension (pm-sim's schema)."""
    return {name: (kind, unit, doc) for name, kind, unit, doc in _pmctl().metric_schema()}


class UsageError(Exception):
    """A mistake on the command line (reported on one line, exit status 2)."""


class _Parser(argparse.ArgumentParser):
    """argparse, with errors on one line (``pmctl: error: …``) instead of usage + message."""

    def error(self, message: str):  # type: ignore[override]
        raise UsageError(f"{message} (see '{self.prog} --help')")


# --------------------------------------------------------------------------- helpers


def _pmctl():
    import pmctl  # the package this module belongs to; imported late for fast --help

    return pmctl


def _user_errors() -> tuple:
    """Exceptions reported as user errors: PmctlError (a ValueError), bad values, files."""
    errors: list = [UsageError, ValueError, OSError]
    try:
        errors.insert(0, _pmctl().PmctlError)
    except Exception:  # noqa: BLE001 - the extension itself may be missing
        pass
    return tuple(errors)


def _version() -> str:
    try:
        from importlib.metadata import PackageNotFoundError, version
    except ImportError:  # pragma: no cover
        return "unknown"
    try:
        return version("pmctl")
    except PackageNotFoundError:
        pass
    try:
        return str(getattr(_pmctl(), "__version__", "unknown"))
    except Exception:  # noqa: BLE001
        return "unknown"


def parse_value(text: str) -> Any:
    """A --set value: a Python literal (int, float, list, bool …) when it parses, else the string.

    ``inf``, ``-inf`` and ``nan`` are floats (TOML spells them so).
    """
    stripped = text.strip()
    low = stripped.lower()
    if low in ("inf", "+inf", "infinity", "+infinity"):
        return math.inf
    if low in ("-inf", "-infinity"):
        return -math.inf
    if low == "nan":
        return math.nan
    try:
        value = ast.literal_eval(stripped)
    except (ValueError, SyntaxError, TypeError, MemoryError, RecursionError):
        return text
    if isinstance(value, tuple):
        value = list(value)
    return value


def parse_set(items: Optional[Sequence[str]]) -> dict:
    """``["k=40", "lambda=[5, 5]", "controller.ismc.anti_windup=conditional"]`` → overrides dict."""
    out: dict = {}
    for item in items or ():
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise UsageError(f"--set expects KEY=VALUE, got {item!r}")
        if not re.fullmatch(r"[A-Za-z_][\w-]*(\.[A-Za-z_][\w-]*)*", key):
            raise UsageError(f"--set: bad parameter name {key!r} (letters, digits, '_', '-', dotted paths)")
        if raw.strip() == "":
            raise UsageError(f"--set {key}= needs a value")
        out[key] = parse_value(raw)
    return out


def parse_table(text: str, flag: str) -> dict:
    """``"counts_per_rev=4096,velocity=levant"`` → ``{"counts_per_rev": 4096, "velocity": "levant"}``."""
    out: dict = {}
    for item in text.split(","):
        if not item.strip():
            continue
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or not re.fullmatch(r"[A-Za-z_]\w*", key) or raw.strip() == "":
            raise UsageError(f"{flag} expects KEY=VALUE[,KEY=VALUE...], got {text!r}")
        out[key] = parse_value(raw)
    return out


def parse_fault(text: str) -> dict:
    """``"supply-loss:2:3:level=300"`` → ``{"kind": "supply-loss", "start": 2.0, "end": 3.0, "level": 300}``.

    The form is ``KIND:START:END[:KEY=VALUE[,KEY=VALUE...]]``, times in seconds (``inf`` for
    an end after the run); the kinds and their keys are those of a ``[[faults]]`` table.
    """
    parts = text.split(":", 3)
    usage = f"--fault expects KIND:START:END[:KEY=VALUE,...], got {text!r}"
    if len(parts) < 3 or not parts[0].strip():
        raise UsageError(usage)
    times = []
    for raw in parts[1:3]:
        value = parse_value(raw)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise UsageError(usage)
        times.append(float(value))
    fault = {"kind": parts[0].strip(), "start": times[0], "end": times[1]}
    if len(parts) == 4:
        fault.update(parse_table(parts[3], "--fault"))
    return fault


def _rig_kwargs(args) -> dict:
    """The rig's tables from --sensor, --valve, --fault and --switch (absent: the scenario's)."""
    out: dict = {}
    if getattr(args, "sensor", None):
        out["sensor"] = {k: v for spec in args.sensor for k, v in parse_table(spec, "--sensor").items()}
    if getattr(args, "valve", None):
        out["valve"] = {k: v for spec in args.valve for k, v in parse_table(spec, "--valve").items()}
    if getattr(args, "fault", None):
        out["faults"] = [parse_fault(f) for f in args.fault]
    if getattr(args, "switch", None):
        at, sep, to = args.switch.partition(":")
        value = parse_value(at)
        if not sep or isinstance(value, bool) or not isinstance(value, (int, float)) or not to.strip():
            raise UsageError(f"--switch expects AT:CONTROLLER (e.g. 1.0:ismc), got {args.switch!r}")
        out["switch"] = {"at": float(value), "to": to.strip()}
    return out


def _fmt(value: Any, width: int = 0) -> str:
    if isinstance(value, bool):
        s = "yes" if value else "no"
    elif isinstance(value, int):
        s = str(value)
    elif isinstance(value, float):
        if math.isnan(value):
            s = "nan"
        elif math.isinf(value):
            s = "inf" if value > 0 else "-inf"
        elif value == 0:
            s = "0"
        elif abs(value) < 1e-3 or abs(value) >= 1e6:
            s = f"{value:.3e}"
        elif abs(value) >= 1000:
            s = f"{value:.1f}"
        else:
            s = f"{value:.4g}"
    else:
        try:
            import numpy as np

            if isinstance(value, np.generic):
                return _fmt(value.item(), width)
        except ImportError:  # pragma: no cover
            pass
        s = str(value)
    return s.rjust(width) if width else s


def _joint_labels(joints: int, muscles: Optional[int] = None) -> list:
    if joints == 2:
        return ["shoulder", "elbow"]
    if muscles == 1:
        return ["mass"]
    return ["joint"]


def _jsonable(value: Any) -> Any:
    """numpy arrays/scalars → lists/numbers; non-finite floats → null (strict JSON)."""
    try:
        import numpy as np
    except ImportError:  # pragma: no cover
        np = None
    if np is not None:
        if isinstance(value, np.ndarray):
            return _jsonable(value.tolist())
        if isinstance(value, np.generic):
            return _jsonable(value.item())
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    return value


def _write_json(path: str, payload: dict) -> None:
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(_jsonable(payload), fh, indent=2, allow_nan=False)
        fh.write("\n")


def _check_output(path: Optional[str], flag: str) -> None:
    """Fails early (before a long run) when an output file's directory does not exist."""
    if path is None:
        return
    parent = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(parent):
        raise UsageError(f"{flag} {path}: directory {parent} does not exist")


def _resolve_scenario(text: str) -> str:
    """A scenario name, or a path to a .toml file (which must exist)."""
    if text.endswith(".toml") or os.sep in text or (os.altsep and os.altsep in text):
        if not os.path.isfile(text):
            raise UsageError(f"scenario file {text} does not exist")
    return text


def _split_overrides(overrides: dict, flags: dict, reserved: Sequence[str], taken: dict) -> dict:
    """Moves --set keys that are keyword arguments of the API call (seed, noise_dbw …) into ``flags``.

    ``flags`` holds the values of the dedicated options (None when not given); a key given
    both ways is an error, a key in ``taken`` (e.g. ``n`` → ``--n``) must use its option.
    """
    for key, option in taken.items():
        if key in overrides:
            raise UsageError(f"--set {key}=… is not a scenario parameter here; use {option}")
    for key in reserved:
        if key in overrides:
            value = overrides.pop(key)
            if flags.get(key) is not None:
                raise UsageError(f"{key} given twice (as --{key.replace('_', '-')} and --set {key}=…)")
            flags[key] = value
    return overrides


def _call(fn, *args, **kwargs):
    """Calls into the extension, reporting a TypeError for a bad keyword value as a user error."""
    try:
        return fn(*args, **kwargs)
    except TypeError as exc:
        if kwargs and any(k in str(exc) for k in kwargs) or "argument" in str(exc):
            raise UsageError(str(exc)) from exc
        raise


# --------------------------------------------------------------------------- metrics table


def format_metrics(metrics: dict, joints: int, muscles: Optional[int] = None, bound=None) -> str:
    """The metrics dict as an aligned text table (per-joint columns for per-joint lists)."""
    labels = _joint_labels(joints, muscles)
    unit = "m" if muscles == 1 else "rad"
    schema = _metric_schema()
    rows: list = []
    scalars: list = []
    for key, value in metrics.items():
        _, u, help_ = schema.get(key, ("", "", ""))
        u = u.format(u=unit)
        name = f"{key} ({u})" if u else key
        if isinstance(value, (list, tuple)) or (hasattr(value, "ndim") and getattr(value, "ndim", 0) == 1):
            rows.append((name, [_fmt(v) for v in list(value)], help_))
        else:
            scalars.append((name, _fmt(value), help_))
    if bound is not None:
        try:
            rows.append((f"bound Φ/λ ({unit})", [_fmt(float(v)) for v in list(bound)], "predicted tracking bound"))
        except TypeError:
            pass
    width = max([len(r[0]) for r in rows + scalars] + [6]) + 2
    col = max([len(c) for r in rows for c in r[1]] + [len(x) for x in labels] + [8]) + 2
    lines = []
    if rows:
        lines.append("metric".ljust(width) + "".join(x.rjust(col) for x in labels))
        for name, vals, help_ in rows:
            cells = "".join(v.rjust(col) for v in vals)
            lines.append(name.ljust(width) + cells + (f"   {help_}" if help_ else ""))
    for name, val, help_ in scalars:
        lines.append(name.ljust(width) + val.rjust(col) + (f"   {help_}" if help_ else ""))
    return "\n".join(lines)


# --------------------------------------------------------------------------- commands


def _cmd_list(args) -> int:
    pm = _pmctl()
    names = list(pm.scenarios())
    info = {n: pm.scenario_info(n) for n in names}
    w_name = max([len(n) for n in names] + [8]) + 2
    w_ctrl = max([len(info[n]["controller"]) for n in names] + [10]) + 2
    print("Scenarios (pmctl run NAME; pmctl show NAME prints the TOML to copy and edit):")
    print("  " + "name".ljust(w_name) + "controller".ljust(w_ctrl) + "duration  noise     description")
    for n in names:
        i = info[n]
        dur = f"{_fmt(float(i['duration']))} s"
        noi = f"{_fmt(float(i['noise_dbw']))} dBW" if math.isfinite(i["noise_dbw"]) else "none"
        print("  " + n.ljust(w_name) + i["controller"].ljust(w_ctrl) + dur.ljust(10) + noi.ljust(10)
              + (i["description"] or ""))
    print()
    print("Controllers (pmctl run NAME --controller C):")
    ctrls = list(pm.controller_descriptions())
    w = max([len(c) for c, _ in ctrls] + [6]) + 2
    for c, description in ctrls:
        print("  " + c.ljust(w) + description)
    return 0


def _cmd_show(args) -> int:
    text = _pmctl().scenario_toml(args.scenario)
    sys.stdout.write(text if text.endswith("\n") else text + "\n")
    return 0


def _run_figure(result):
    """Tracking error, control effort, pressures and (for the arm) the end-effector path."""
    from . import plot

    plt = plot._pyplot()
    arm = getattr(result, "end_effector", None) is not None
    if arm:
        fig = plt.figure(figsize=(14.0, 9.0), layout="constrained")
        grid = fig.add_gridspec(3, 2, width_ratios=(1.6, 1.0))
        axes = [fig.add_subplot(grid[0, 0])]
        axes += [fig.add_subplot(grid[i, 0], sharex=axes[0]) for i in (1, 2)]
        axes.append(fig.add_subplot(grid[:, 1]))
    else:
        fig, ax = plt.subplots(3, 1, figsize=(10.0, 10.0), sharex=True, layout="constrained")
        axes = list(ax)
    plot.tracking_error(result, ax=axes[0])
    plot.control_effort(result, ax=axes[1])
    plot.pressures(result, ax=axes[2])
    if arm:
        plot.end_effector_path(result, ax=axes[3])
    for a in axes[:2]:
        a.set_xlabel("")
    for a in axes:  # the figure title names the run once
        a.set_title(a.get_title().split(" (")[0])
    noise = plot._noise_dbw(result)
    fig.suptitle(f"{result.scenario}, {result.controller}" + (f", {noise:g} dBW" if noise is not None else ""))
    return fig


def _save_figure(fig, path: str) -> None:
    from . import plot

    try:
        plot.save(fig, path)
    finally:
        plot._pyplot().close(fig)


def _use_agg() -> None:
    """A non-interactive backend for writing files, unless the user chose one."""
    if "MPLBACKEND" not in os.environ:
        try:
            import matplotlib
        except ImportError as exc:
            from . import plot

            raise UsageError(plot._INSTALL_HINT) from exc
        matplotlib.use("Agg")


def _cmd_run(args) -> int:
    overrides = parse_set(args.set)
    scenario = _resolve_scenario(args.scenario)
    for path, flag in ((args.plot, "--plot"), (args.csv, "--csv"), (args.json, "--json")):
        _check_output(path, flag)
    flags: dict = dict(controller=args.controller, noise_dbw=args.noise_dbw, seed=args.seed,
                       compare_model=True if args.compare_model else None, precision=args.precision)
    _split_overrides(overrides, flags, ("controller", "noise_dbw", "seed", "compare_model", "precision"), {})
    kwargs = {k: v for k, v in flags.items() if v is not None}
    # No --seed: keep the scenario's own (a file's sim.seed reruns its draw); never a default.
    kwargs.setdefault("seed", None)
    pm = _pmctl()
    if args.plot:
        _use_agg()
    result = _call(pm.simulate, scenario, **kwargs, **_rig_kwargs(args), **overrides)
    joints = int(result.joints)
    muscles = int(getattr(result, "muscles", 0)) or None
    header = f"{result.scenario}  controller {result.controller}"
    noise = result.noise_dbw
    if math.isfinite(noise):
        header += f"  noise {_fmt(float(noise))} dBW"
    header += f"  seed {result.seed}  dt {_fmt(float(result.dt))} s"
    if overrides:
        header += "  " + " ".join(f"{k}={v!r}" for k, v in overrides.items())
    print(header)
    metrics = dict(result.metrics)
    print(format_metrics(metrics, joints, muscles, getattr(result, "bound", None)))
    if metrics.get("diverged"):
        print(f"warning: the run diverged (the state became non-finite after {metrics['periods']} periods); "
              "its errors are reported as inf", file=sys.stderr)
    elif metrics.get("window_periods") == 0:
        print(f"note: no period lies after the {_fmt(metrics['transient'])} s transient in this "
              f"{_fmt(metrics['duration'])} s run, so max_error and rms_error are NaN; "
              "lengthen the run or shorten `transient`", file=sys.stderr)
    if args.csv:
        result.to_csv(args.csv)
        print(f"wrote {args.csv}")
    if args.json:
        payload = {
            "scenario": result.scenario,
            "controller": result.controller,
            "seed": result.seed,
            "noise_dbw": noise,
            "overrides": overrides,
            "joints": joints,
            "muscles": muscles,
            "dt": result.dt,
            "metrics": metrics,
            "bound": getattr(result, "bound", None),
            "pressure_limits": getattr(result, "pressure_limits", None),
            "config_toml": getattr(result, "config_toml", None),
        }
        _write_json(args.json, payload)
        print(f"wrote {args.json}")
    if args.plot:
        _save_figure(_run_figure(result), args.plot)
        print(f"wrote {args.plot}")
    return 0


def _coefficient_labels(sets: int, joints: int) -> list:
    if sets == 2 and joints == 2:
        return ["shoulder", "elbow"]
    if sets == 2:
        return ["bicep", "tricep"]
    if sets == 1:
        return ["muscle"]
    return [f"set {i + 1}" for i in range(sets)]


def _cmd_sweep(args) -> int:
    import numpy as np

    from . import _cli_sweep

    params = _cli_sweep.parse_params(args.param, UsageError)
    if args.n is None and not (params and args.design in ("grid", "points")):
        raise UsageError("--n is required (except for --design grid or points)")
    if args.n is not None and args.n < 1:
        raise UsageError("--n must be at least 1")
    if args.spread is not None and not args.spread >= 0:
        raise UsageError("--spread must be non-negative")
    if args.design is not None and not params:
        raise UsageError("--design needs at least one --param")
    if args.chunk is not None and args.chunk < 1:
        raise UsageError("--chunk must be at least 1")
    if args.noise_seeds is not None and args.noise_seeds < 1:
        raise UsageError("--noise-seeds must be at least 1")
    if args.noise_seeds is not None and args.noise_seeds > 1 and params:
        raise UsageError("--noise-seeds applies to a coefficient sweep; sweep the seed with --param seed=... instead")
    if args.precision == "f32" and params:
        raise UsageError("--precision f32 applies to a coefficient sweep: a parameter sweep runs in f64")
    overrides = parse_set(args.set)
    scenario = _resolve_scenario(args.scenario)
    for path, flag in ((args.plot, "--plot"), (args.json, "--json"), (args.worst_toml, "--worst-toml"),
                       (args.parquet, "--parquet")):
        _check_output(path, flag)
    flags: dict = dict(spread=args.spread, seed=args.seed, controller=args.controller, noise_dbw=args.noise_dbw,
                       progress=args.progress, design=args.design, chunk=args.chunk, noise_seeds=args.noise_seeds,
                       precision=args.precision)
    _split_overrides(overrides, flags, ("controller", "noise_dbw", "seed"),
                     {"n": "--n", "spread": "--spread", "progress": "--progress", "params": "--param",
                      "design": "--design", "client": "--scheduler", "chunk": "--chunk",
                      "noise_seeds": "--noise-seeds", "precision": "--precision"})
    kwargs = {k: v for k, v in flags.items() if v is not None}
    if params:
        kwargs["params"] = params
    pm = _pmctl()
    if args.plot:
        _use_agg()
    with _cli_sweep.dask_client(args.scheduler, UsageError) as client:
        sw = _call(pm.sweep, scenario, args.n, client=client, **kwargs, **_rig_kwargs(args), **overrides)
    me = np.asarray(sw.metrics["max_error"], dtype=float)
    if me.ndim == 1:
        me = me[:, None]
    joints = me.shape[1]
    labels = _joint_labels(joints)
    kind = "  ".join(x for x in _cli_sweep.describe(sw) if x)
    print(f"sweep {sw.scenario}  controller {sw.controller}  n {sw.n}  {kind}  seed {sw.seed}")
    col = 12
    width = 34
    print("max |e| after the transient (rad)".ljust(width) + "".join(x.rjust(col) for x in labels))
    with np.errstate(all="ignore"):
        stats = [
            ("  median", np.nanmedian(me, axis=0) if np.isfinite(me).any() else me[0] * math.nan),
            ("  p90", np.nanpercentile(me, 90, axis=0) if np.isfinite(me).any() else me[0] * math.nan),
            ("  max", np.nanmax(me, axis=0) if not np.isnan(me).all() else me[0] * math.nan),
        ]
    for name, vals in stats:
        print(name.ljust(width) + "".join(_fmt(float(v)).rjust(col) for v in vals))
    n_div = int(np.asarray(sw.metrics["diverged"], dtype=bool).sum())
    n_empty = int((np.asarray(sw.metrics["window_periods"]) == 0).sum())
    if n_div:
        print(f"  {n_div} of {sw.n} draws diverged (max |e| = inf: they rank worst)")
    if n_empty:
        print(f"  {n_empty} of {sw.n} draws have no period after the transient (max |e| = NaN)")
    worst = int(sw.worst_index)
    wm = sw.worst_metrics or {}
    worst_err = wm.get("max_error", me[worst] if 0 <= worst < me.shape[0] else [])
    print(f"worst draw #{worst}: max |e| " + " / ".join(_fmt(float(v)) for v in np.atleast_1d(worst_err)) + " rad")
    if sw.params:
        for line in _cli_sweep.influence_lines(sw, _fmt):
            print(line)
    wc = np.atleast_2d(np.asarray(sw.worst_coefficients, dtype=float))
    set_labels = _coefficient_labels(wc.shape[0], joints)
    cw = 11
    lw = max(len(x) for x in set_labels + ["nominal (5.2)"]) + 4
    print("worst coefficient sets (F in N, K in N/m, B in N·s/m; P in kPa):")
    print(" " * lw + "".join(n.rjust(cw) for n in _pmctl().Muscle.symbols()[: wc.shape[1]]))
    for label, row in zip(set_labels, wc):
        print(f"  {label}".ljust(lw) + "".join(f"{v:.4g}".rjust(cw) for v in row))
    nominal = _pmctl().Muscle().coefficients
    print("  nominal (5.2)".ljust(lw) + "".join(f"{v:.4g}".rjust(cw) for v in nominal[: wc.shape[1]]))
    if args.worst_toml:
        with open(args.worst_toml, "w", encoding="utf-8") as fh:
            fh.write(sw.worst_scenario_toml)
        print(f"wrote {args.worst_toml}  (pmctl run {args.worst_toml} reruns the worst draw)")
    if args.json:
        payload = {
            "scenario": sw.scenario,
            "controller": sw.controller,
            "n": sw.n,
            "spread": sw.spread,
            "seed": sw.seed,
            "noise_dbw": kwargs.get("noise_dbw"),
            "overrides": overrides,
            "summary": {name.strip(): vals for name, vals in stats},
            "metrics": dict(sw.metrics),
            "worst_index": worst,
            "worst_metrics": wm,
            "worst_coefficients": wc,
            "worst_scenario_toml": sw.worst_scenario_toml,
            "coefficients": getattr(sw, "coefficients", None),
        }
        if sw.params:
            payload.update(design=sw.design, params=dict(sw.params), worst_params=sw.worst_params,
                           influence=sw.influence().as_dict())
        _write_json(args.json, payload)
        print(f"wrote {args.json}")
    if args.plot:
        from . import plot

        plt = plot._pyplot()
        fig, axes = plt.subplots(1, joints, figsize=(6.0 * joints, 4.5), layout="constrained", squeeze=False)
        for j in range(joints):
            plot.sweep_histogram(sw, ax=axes[0, j], joint=j)
        _save_figure(fig, args.plot)
        print(f"wrote {args.plot}")
    if args.parquet:
        sw.to_parquet(args.parquet)
        print(f"wrote {args.parquet}")
    return 0


def _cmd_faults(args) -> int:
    """The fault campaign: every controller × (rig conditions, each fault), as a table."""
    from . import _faults_report as fr

    scenario = _resolve_scenario(args.scenario)
    for path, flag in ((args.json, "--json"),):
        _check_output(path, flag)
    if args.out and os.path.exists(args.out) and not os.path.isdir(args.out):
        raise UsageError(f"--out {args.out} exists and is not a directory")
    if not (math.isfinite(args.start) and math.isfinite(args.end)) or not args.end > args.start >= 0:
        raise UsageError(f"--start/--end must satisfy 0 <= start < end, got {args.start}, {args.end}")
    rows = fr.campaign(scenario, args.controller or None, start=args.start, end=args.end,
                       duration=args.duration, seed=args.seed)
    print(f"fault campaign {scenario}  faults active {_fmt(args.start)}–{_fmt(args.end)} s")
    print(fr.format_table(rows))
    if args.json:
        _write_json(args.json, {"scenario": scenario, "start": args.start, "end": args.end, "rows": fr.to_json(rows)})
        print(f"wrote {args.json}")
    if args.out:
        from pathlib import Path

        out = os.path.abspath(args.out)
        os.makedirs(out, exist_ok=True)
        _use_agg()
        label = os.path.splitext(os.path.basename(scenario))[0]
        for name in fr.figures(rows, Path(out), label, args.start, args.end):
            print(f"wrote {os.path.join(out, name)}")
    return 0


def _cmd_tune(args) -> int:
    if args.n < 1:
        raise UsageError("--n must be at least 1")
    if args.budget < 1:
        raise UsageError("--budget must be at least 1")
    if not 0 <= args.spread < 1:
        raise UsageError("--spread must be in [0, 1)")
    if args.seed < 0:
        raise UsageError("--seed must be non-negative")
    if args.noise_seeds is not None and args.noise_seeds < 1:
        raise UsageError("--noise-seeds must be at least 1")
    overrides = parse_set(args.set)
    scenario = _resolve_scenario(args.scenario)
    for path, flag in ((args.out, "--out"), (args.plot, "--plot"), (args.json, "--json")):
        _check_output(path, flag)
    for key in ("controller", "spread", "n", "budget", "seed", "noise_seeds"):
        if key in overrides:
            raise UsageError(f"--set {key}=… is not a scenario parameter here; use --{key.replace('_', '-')}")
    if args.plot:
        _use_agg()
    from .tune import plot_convergence, tune

    result = tune(scenario, controller=args.controller, spread=args.spread, n=args.n, budget=args.budget,
                  seed=args.seed, noise_seeds=args.noise_seeds, progress=args.progress, **overrides)
    s = result.settings
    print(f"tune {result.scenario}  controller {result.controller}  spread ±{100 * s['spread']:g} %  n {s['n']}  "
          f"noise seeds {s['noise_seeds']}  seed {s['seed']}  {result.evaluations} of {s['budget']} evaluations"
          + ("  (interrupted: best so far)" if result.interrupted else ""))
    width = max(len(k) for k in result.parameters) + 4
    print("gain".ljust(width) + "".join(x.rjust(12) for x in _joint_labels(len(next(iter(result.parameters.values()))))))
    for k, v in result.parameters.items():
        print(f"  {k}".ljust(width) + "".join(_fmt(float(x)).rjust(12) for x in v))
    print(f"objective J {_fmt(result.objective)} (start {_fmt(result.start_objective)}; J ≤ 1 meets every target):"
          + "  " + "  ".join(f"{k} {_fmt(v)}" for k, v in result.terms.items()))
    for label, w in result.worst.items():
        print(f"  worst on {'the scenario plant' if label == 'base' else 'the draws'} ({w['runs']} runs): max |e| "
              + " / ".join(_fmt(float(x)) for x in w["max_error"]) + " rad, chattering "
              + " / ".join(_fmt(float(x)) for x in w["chattering"])
              + f" kPa/s, at pressure limits {_fmt(w['time_at_pressure_limit'])} s, on stops "
              f"{_fmt(w['time_at_joint_stop'])} s")
    if args.out:
        result.write_toml(args.out)
        print(f"wrote {args.out}  (pmctl run {args.out} runs it)")
    if args.json:
        _write_json(args.json, {
            "scenario": result.scenario, "controller": result.controller, "parameters": result.parameters,
            "objective": result.objective, "start_objective": result.start_objective, "terms": result.terms,
            "worst": result.worst, "history": result.history, "evaluations": result.evaluations,
            "interrupted": result.interrupted, "settings": s, "scenario_toml": result.scenario_toml,
        })
        print(f"wrote {args.json}")
    if args.plot:
        from . import plot

        ax = plot_convergence(result)
        _save_figure(ax.figure, args.plot)
        print(f"wrote {args.plot}")
    if result.interrupted:
        print("pmctl: interrupted; the best gains so far were reported", file=sys.stderr)
        return 130
    return 0


def _cmd_reproduce(args) -> int:
    try:
        from pmctl.reproduce import reproduce
    except ImportError as exc:
        raise UsageError(f"pmctl.reproduce is not available: {exc}") from exc
    if not args.out.strip():
        raise UsageError("--out needs a directory name (an empty one would write into the current folder)")
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        raise UsageError(f"--out {args.out} exists and is not a directory")
    _use_agg()
    try:
        path = reproduce(args.out, quick=args.quick, progress=not args.quiet, claims=args.claim or None)
    except KeyboardInterrupt as exc:  # Ctrl-C: one line naming the step, no traceback
        detail = str(exc)
        print(f"pmctl: interrupted{': ' + detail if detail else ''}", file=sys.stderr)
        return 130
    print(path)
    return 0


_BENCH_COLUMNS = ("t", "pressure", "contraction")


def _read_bench_csv(path: str) -> dict:
    """Columns ``t`` (s), ``pressure`` (kPa), ``contraction`` (m) and optional ``force`` (N) of a
    bench record; lines starting with ``#`` are comments."""
    try:
        fh = open(path, newline="", encoding="utf-8")  # noqa: SIM115 - closed below
    except OSError as exc:
        raise UsageError(f"cannot read {path}: {exc.strerror or exc}") from exc
    with fh:
        reader = csv.reader(line for line in fh if line.strip() and not line.lstrip().startswith("#"))
        header = next(reader, None)
        if header is None:
            raise UsageError(f"{path} is empty (expected a header line: t,pressure,contraction[,force])")
        names = [h.strip().lower() for h in header]
        missing = [c for c in _BENCH_COLUMNS if c not in names]
        if missing:
            raise UsageError(f"{path}: missing column(s) {', '.join(missing)} (found: {', '.join(names)}); "
                             "expected t, pressure (kPa), contraction (m) and optionally force (N)")
        wanted = [c for c in _BENCH_COLUMNS + ("force",) if c in names]
        index = {c: names.index(c) for c in wanted}
        data: dict = {c: [] for c in wanted}
        for row_number, row in enumerate(reader, start=2):
            if len(row) != len(names):
                raise UsageError(f"{path}: data row {row_number - 1} has {len(row)} fields; the header has "
                                 f"{len(names)}")
            for c in wanted:
                text = row[index[c]].strip()
                try:
                    data[c].append(float(text))
                except ValueError:
                    raise UsageError(f"{path}: data row {row_number - 1}, column {c}: {text!r} is not a "
                                     "number") from None
    if not data["t"]:
        raise UsageError(f"{path} has a header but no data rows")
    return data


def _cmd_identify(args) -> int:
    for path, flag in ((args.out, "--out"), (args.scenario_out, "--scenario-out"), (args.plot, "--plot"),
                       (args.json, "--json")):
        _check_output(path, flag)
    data = _read_bench_csv(args.csv)
    pm = _pmctl()
    if args.plot:
        _use_agg()
    kwargs: dict = dict(mass=args.mass, g=args.g, deadband=args.deadband, bootstrap=args.bootstrap, seed=args.seed)
    if args.window is not None:
        kwargs["window"] = args.window
    ident = pm.identify(data["t"], data["pressure"], data["contraction"], force=data.get("force"), **kwargs)
    t = ident.t
    print(f"{args.csv}: {t.size} samples over {_fmt(float(t[-1] - t[0]))} s, mass {_fmt(float(args.mass))} kg"
          + (", with force" if "force" in data else ""))
    from .identify import COEFFICIENT_UNITS  # noqa: PLC0415

    print(f"{'coefficient':<22}{'value':>14}   95 % interval (residual bootstrap, {ident.bootstrap} replicates)")
    for k in ident.coefficients:
        lo, hi = ident.intervals[k]
        print(f"  {k + ' (' + COEFFICIENT_UNITS[k] + ')':<20}{ident.coefficients[k]:>14.6g}   [{lo:.6g}, {hi:.6g}]")
    print(f"fit: R² {ident.r2:.6f}, residual RMS {_fmt(ident.residual_rms)} m, condition {_fmt(ident.condition)}, "
          f"{ident.counts['inflating']} inflating / {ident.counts['deflating']} deflating sample intervals")
    if args.out:
        with open(args.out, "w", encoding="utf-8") as fh:
            fh.write(ident.to_toml())
        print(f"wrote {args.out}  (the muscle table: [custom] coefficients = [...])")
    if args.scenario_out:
        text = ident.scenario_toml(args.base)
        with open(args.scenario_out, "w", encoding="utf-8") as fh:
            fh.write(text)
        print(f"wrote {args.scenario_out}  (pmctl run {args.scenario_out} simulates {args.base} with this muscle)")
    if args.json:
        payload = {
            "csv": args.csv, "mass": args.mass, "g": args.g, "coefficients": ident.coefficients,
            "intervals": ident.intervals, "r2": ident.r2, "residual_rms": ident.residual_rms,
            "condition": ident.condition, "counts": ident.counts, "start": ident.start,
            "initial_state": ident.initial_state, "window": ident.window, "bootstrap": ident.bootstrap,
            "block": ident.block, "refined": ident.refined,
        }
        _write_json(args.json, payload)
        print(f"wrote {args.json}")
    if args.plot:
        axes = ident.plot()
        _save_figure(axes[0].figure, args.plot)
        print(f"wrote {args.plot}")
    return 0


# --------------------------------------------------------------------------- parser


def _add_simulation_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--controller", "-c", metavar="C",
                   help="controller instead of the scenario's default (see 'pmctl list')")
    p.add_argument("--noise-dbw", type=float, metavar="P",
                   help="external perturbation intensity in dBW (σ² = 10^(P/10) rad²/s⁴), replacing the "
                        "scenario's; write negative values as --noise-dbw=-10")
    p.add_argument("--seed", type=int, metavar="N",
                   help="seed of every random draw, 0 to 2**63-1 (default: the scenario's; 0 for the built-ins)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                   help="override a scenario parameter, e.g. duration=2, k=40, lambda=[5,5], "
                        "controller.ismc.anti_windup=conditional (repeatable; values are Python literals, else strings)")


def _add_rig_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--sensor", action="append", metavar="KEY=VALUE,...",
                   help="joint sensors, e.g. counts_per_rev=4096,delay_periods=1,velocity=levant "
                        "(keys of a [sensor] table; docs/rig.md)")
    p.add_argument("--valve", action="append", metavar="KEY=VALUE,...",
                   help="valves, e.g. time_constant=0.05,slew_rate=2000,bits=12,supply_pressure=620.5")
    p.add_argument("--fault", action="append", metavar="KIND:START:END[:KEY=VALUE,...]",
                   help="a scheduled fault (repeatable), e.g. supply-loss:2:3:level=300, sensor-dropout:1:1.2, "
                        "stuck-valve:2:3:muscle=1, payload:2:4:mass=5, sensor-frozen:1:2:joint=0, "
                        "encoder-glitch:1:1.1:counts=50, heat:0:5:temperature=40")
    p.add_argument("--switch", metavar="AT:CONTROLLER",
                   help="switch controller mid-run without a pressure jump, e.g. 1.0:ismc (the arm)")


def build_parser() -> argparse.ArgumentParser:
    """The ``pmctl`` command's argument parser (the documentation's CLI reference is generated from it)."""
    parser = _Parser(
        prog="pmctl",
        description="Simulate and control pneumatic-muscle robots: the scenarios of L. Yang's 2006 "
                    "dissertation (one muscle, a one-joint limb, a two-joint arm) with state feedback, "
                    "SMC, fuzzy SMC, integral SMC, super-twisting SMC and PID.",
        epilog="Run 'pmctl COMMAND --help' for the options of a command.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    parser.add_argument("--traceback", action="store_true", help="show Python tracebacks for errors (debugging)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    p = sub.add_parser("list", help="list the built-in scenarios and the controllers",
                       description="List the built-in scenarios (default controller, duration, perturbation, "
                                   "description) and the controllers.")
    p.set_defaults(func=_cmd_list)

    p = sub.add_parser("show", help="print a built-in scenario as TOML (to copy and edit)",
                       description="Print a built-in scenario as TOML. Save it, edit it and pass the file to "
                                   "'pmctl run'.")
    p.add_argument("scenario", metavar="SCENARIO", help="a built-in scenario name (see 'pmctl list')")
    p.set_defaults(func=_cmd_show)

    p = sub.add_parser("run", help="simulate a scenario and print its metrics",
                       description="Simulate one scenario and print the metrics table; optionally write the "
                                   "trajectory (CSV), the metrics (JSON) and a figure.")
    p.add_argument("scenario", metavar="SCENARIO", help="a built-in scenario name or a path to a .toml file")
    _add_simulation_options(p)
    p.add_argument("--compare-model", action="store_true",
                   help="also record the controller's model against the true arm (arm scenarios)")
    p.add_argument("--precision", choices=("f64", "f32"), default="f64", help="floating-point precision (default f64)")
    p.add_argument("--plot", metavar="FILE",
                   help="write a figure (tracking error, control effort, pressures, and the path for the arm); "
                        "format from the extension (.png, .pdf, .svg)")
    p.add_argument("--csv", metavar="FILE", help="write the trajectory as CSV")
    p.add_argument("--json", metavar="FILE", help="write the metrics and the configuration as JSON")
    _add_rig_options(p)
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("sweep", help="run a scenario over random muscle coefficient sets or a parameter design",
                       description="Draw N muscle coefficient sets uniformly within ±spread of nominal, run the "
                                   "scenario with each and print the distribution of the maximum tracking "
                                   "error (median, 90th percentile, max) and the worst coefficient set. With "
                                   "--param, run a design over named parameters instead and print each one's "
                                   "influence. --scheduler runs the chunks on a Dask cluster (docs/sweeps.md).")
    p.add_argument("scenario", metavar="SCENARIO", help="a built-in scenario name or a path to a .toml file")
    p.add_argument("--n", type=int, metavar="N", help="number of draws (runs)")
    p.add_argument("--spread", type=float, metavar="S",
                   help="relative half-width of the uniform coefficient draws (default 0.5 = ±50 %% without "
                        "--param; with --param the scenario's muscle sets are kept unless --spread is given)")
    p.add_argument("--param", action="append", metavar="KEY=SPEC", default=[],
                   help="sweep a parameter instead of (or with --spread, besides) the coefficients: "
                        "KEY=LOW:HIGH (a range), KEY=LOW:HIGH:LEVELS (a range with grid levels) or KEY=A,B,C "
                        "(levels), e.g. mass=10:30, noise_dbw=0,10,20, initial_position[0]=-0.9:-0.6 (repeatable)")
    p.add_argument("--design", choices=("random", "lhs", "grid", "points"),
                   help="how --param runs are drawn: random (default), lhs (Latin hypercube), grid (full "
                        "factorial; --n not needed), points (run i takes value i of each A,B,C list)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the chunks on a Dask cluster: a scheduler address (tcp://host:8786) or local:N "
                        "(a local cluster of N worker processes); needs pip install 'pmctl[dask]'")
    p.add_argument("--chunk", type=int, metavar="N", help="runs per chunk (a Dask task; default: automatic)")
    p.add_argument("--precision", choices=("f64", "f32"), default=None,
                   help="precision of a coefficient sweep's runs (default f64; metrics are f64 either way)")
    p.add_argument("--noise-seeds", type=int, metavar="K",
                   help="run every coefficient draw under K noise seeds, sim.seed ... sim.seed+K-1 (default 1)")
    p.add_argument("--parquet", metavar="FILE", help="write every run's parameters and metrics as Parquet "
                                                     "(needs pyarrow)")
    _add_simulation_options(p)
    p.add_argument("--json", metavar="FILE", help="write the per-draw metrics and the worst draw as JSON")
    p.add_argument("--plot", metavar="FILE", help="write histograms of the maximum error per joint")
    p.add_argument("--worst-toml", metavar="FILE", help="write the worst draw as a scenario TOML (to rerun it)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--progress", dest="progress", action="store_true", default=None,
                   help="show a progress bar on stderr (default: for long sweeps on a terminal)")
    g.add_argument("--no-progress", dest="progress", action="store_false", help="never show a progress bar")
    _add_rig_options(p)
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser("faults", help="run every controller under the rig conditions and each fault",
                       description="The fault campaign: every controller the scenario takes under ideal sensing, "
                                   "θ-only sensing (4096 counts/rev, one period of delay, Levant), 20 and 50 ms valve "
                                   "lags, and each fault kind active over [--start, --end); prints the maximum tracking error after the "
                                   "transient, the recovery time, the time on the end stops and at the pressure "
                                   "limits (docs/rig.md).")
    p.add_argument("scenario", metavar="SCENARIO", help="a built-in scenario name or a path to a .toml file")
    p.add_argument("--controller", "-c", metavar="C", action="append",
                   help="a controller to include (repeatable; default: every one the plant takes)")
    p.add_argument("--start", type=float, default=2.0, metavar="S", help="fault start (s, default 2)")
    p.add_argument("--end", type=float, default=3.0, metavar="S", help="fault end (s, default 3)")
    p.add_argument("--duration", type=float, metavar="S", help="run length (s; default the scenario's)")
    p.add_argument("--seed", type=int, metavar="N", help="seed of every random draw (default the scenario's)")
    p.add_argument("--json", metavar="FILE", help="write the table as JSON")
    p.add_argument("--out", metavar="DIR", help="write one figure per fault into DIR")
    p.set_defaults(func=_cmd_faults)
    p = sub.add_parser("tune", help="search a controller's gains on a scenario and its coefficient sweep",
                       description="Search the controller's gains (differential evolution, seeded and "
                                   "deterministic) to minimise the worst maximum tracking error after the transient over the "
                                   "scenario's own plant and N muscle coefficient sets within ±spread of nominal, "
                                   "each under several noise seeds, with the chattering, the time at the pressure "
                                   "limits and the time on end stops penalised beyond their bounds. Each "
                                   "evaluation is one parallel sweep. Ctrl-C stops and reports the best so far.")
    p.add_argument("scenario", metavar="SCENARIO", help="a built-in scenario name or a path to a .toml file")
    p.add_argument("--controller", "-c", metavar="C", help="controller to tune (default: the scenario's)")
    p.add_argument("--spread", type=float, default=0.3, metavar="S",
                   help="relative half-width of the coefficient draws (default 0.3 = ±30 %%)")
    p.add_argument("--n", type=int, default=20, metavar="N", help="coefficient draws per evaluation (default 20)")
    p.add_argument("--budget", type=int, default=2000, metavar="B", help="objective evaluations (default 2000)")
    p.add_argument("--seed", type=int, default=0, metavar="N", help="seed of the optimiser and the draws (default 0)")
    p.add_argument("--noise-seeds", type=int, metavar="K",
                   help="noise seeds per plant (default 5 for a perturbed scenario, else 1)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                   help="override a scenario parameter before tuning (e.g. allocation=saturation-aware)")
    p.add_argument("--out", metavar="FILE.toml", help="write the scenario with the tuned gains")
    p.add_argument("--plot", metavar="FILE", help="write the convergence plot (objective against evaluations)")
    p.add_argument("--json", metavar="FILE", help="write the result (gains, objective, history) as JSON")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--progress", dest="progress", action="store_true", default=None,
                   help="show a progress bar on stderr (default: on a terminal)")
    g.add_argument("--no-progress", dest="progress", action="store_false", help="never show a progress bar")
    p.set_defaults(func=_cmd_tune)

    p = sub.add_parser("reproduce", help="rerun the dissertation's simulations and write a report",
                       description="Rerun the dissertation's simulations, write figures and REPORT.md (claims "
                                   "beside measurements) to DIR, and print the report's path.")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created if missing)")
    p.add_argument("--quick", action="store_true",
                   help="two noise seeds instead of the claims table's five and fewer sweep draws, for a quick look")
    p.add_argument("--claim", action="append", metavar="ID",
                   help="only this claim of the table (repeatable; the ids are in the report); skips the further "
                        "comparisons")
    p.add_argument("--quiet", "-q", action="store_true",
                   help="no progress on stderr (by default a line per claim, or a bar on a terminal)")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("identify", help="identify a muscle's coefficients from a bench record (CSV)",
                       description="Fit the eight coefficients F0, F1, K0, K1, B0i, B1i, B0d, B1d of (5.2) to a "
                                   "bench record (a muscle lifting a mass; CSV columns t in s, pressure in kPa, "
                                   "contraction in m, optionally force in N) and print them with 95 %% intervals.")
    p.add_argument("csv", metavar="CSV", help="the bench record")
    p.add_argument("--mass", type=float, required=True, metavar="M", help="the lifted mass (kg)")
    p.add_argument("--g", type=float, default=9.81, metavar="G", help="gravity (m/s², default 9.81)")
    p.add_argument("--out", metavar="FILE", help="write the muscle table as TOML ([custom] coefficients = [...])")
    p.add_argument("--scenario-out", metavar="FILE",
                   help="write the scenario --base with this muscle as TOML (for 'pmctl run')")
    p.add_argument("--base", default="ch5-hanging-mass", metavar="SCENARIO",
                   help="the scenario --scenario-out starts from (default ch5-hanging-mass)")
    p.add_argument("--deadband", type=float, default=0.0, metavar="KPA",
                   help="hysteresis of the inflation status for noisy measured pressures (kPa, default 0)")
    p.add_argument("--bootstrap", type=int, default=200, metavar="N", help="bootstrap replicates (default 200)")
    p.add_argument("--seed", type=int, default=0, metavar="N", help="seed of the bootstrap (default 0)")
    p.add_argument("--window", type=int, metavar="N", help="Savitzky–Golay window in samples (odd; default: automatic)")
    p.add_argument("--plot", metavar="FILE", help="write a figure of the data against the model")
    p.add_argument("--json", metavar="FILE", help="write the coefficients, intervals and fit as JSON")
    p.set_defaults(func=_cmd_identify)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of the ``pmctl`` console script; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    traceback_wanted = "--traceback" in argv
    try:
        parser = build_parser()
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:  # --help, --version
            return int(exc.code or 0) if not isinstance(exc.code, str) else 2
        if args.command is None:
            parser.print_help(sys.stderr)
            return 2
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("pmctl: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. pmctl show ... | head
        try:
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - silence the flush at exit
        except OSError:
            pass
        return 0
    except Exception as exc:  # noqa: BLE001 - filtered below
        if traceback_wanted or not isinstance(exc, _user_errors()):
            raise
        message = str(exc) or type(exc).__name__
        message = " ".join(message.split())  # one line
        print(f"pmctl: error: {message}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
