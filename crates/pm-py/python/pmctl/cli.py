"""The ``pmctl`` command line: list, show, run and sweep scenarios, reproduce the dissertation.

Examples::

    pmctl list
    pmctl show ch7-circle > my-circle.toml        # copy a built-in and edit it
    pmctl run my-circle.toml --plot circle.png
    pmctl run ch8-circle --controller smc --noise-dbw 30 --set duration=3 --csv run.csv
    pmctl run ch6-sines --set k=40 --set controller.smc1.boundary_layer=0.5
    pmctl sweep ch7-circle --n 200 --spread 0.5 --json sweep.json --plot sweep.png
    pmctl reproduce --out report --quick

User errors (an unknown scenario or parameter, a bad value, an unwritable file) are reported
on one line as ``pmctl: error: <message>`` with exit status 2; ``--traceback`` shows the
Python traceback instead, for bug reports.
"""

from __future__ import annotations

import argparse
import ast
import json
import math
import os
import re
import sys
from typing import Any, Optional, Sequence

__all__ = ["main", "parse_set"]

_DESCRIPTIONS = {
    "ch5-hanging-mass": "Ch. 5: one muscle lifting 91.6 kg under state feedback P = y1 + c·y2 (Theorem 2)",
    "ch6-sines": "Ch. 6 (6.9): one-joint bicep/tricep limb, 14.6 kg, sum of sines, f and b within ±30 %",
    "ch6-sines-heavy": "Ch. 6 (6.9): the same limb with 29.2 kg",
    "ch6-square": "Ch. 6 (6.10): one-joint limb, pseudo-square wave, pressures within 206.8–620.5 kPa",
    "ch7-vertical-line": "Ch. 7 (7.36): two-joint arm, four muscle groups, vertical line",
    "ch7-spline": "Ch. 7 (7.37): two-joint arm, sinusoidal spline",
    "ch7-circle": "Ch. 7 (7.38): two-joint arm, circle about (0.366, 0.366) m",
    "ch8-spline": "Ch. 8 (8.24): two-joint arm, sinusoidal spline, random perturbation",
    "ch8-sloping-line": "Ch. 8 (8.25): two-joint arm, sloping line from (25°, 100°), random perturbation",
    "ch8-circle": "Ch. 8 (8.26): two-joint arm, circle about (0.366, 0.396) m, random perturbation",
}

_CONTROLLER_DESCRIPTIONS = {
    "state-feedback": "linear state feedback P = y1 + c·y2 (chapter 5)",
    "smc": "sliding mode control with a boundary layer (chapter 6; the chapter 7–8 baseline)",
    "fsmc": "fuzzy sliding mode control, bandwidth from a Mamdani system on e (chapter 7)",
    "ismc": "integral sliding mode control with a low-pass switching term (chapter 8)",
    "pid": "PID per joint, tuned from a bandwidth on the nominal model",
}

# Rust table names of the controllers in a scenario TOML, where they differ from the CLI names.
_CONTROLLER_TABLES = {"smc1": "smc"}

# Units of the metrics, for the table.
_METRIC_UNITS = {
    "max_error": "{u}",
    "rms_error": "{u}",
    "max_error_total": "{u}",
    "iae": "{u}·s",
    "effort_rms": "kPa",
    "chattering": "kPa/s",
    "time_at_joint_stop": "s",
    "time_at_pressure_limit": "s",
    "time_outside_valid_pressure": "s",
    "transient": "s",
    "duration": "s",
}

_METRIC_HELP = {
    "max_error": "max |e| after the transient",
    "rms_error": "RMS e after the transient",
    "max_error_total": "max |e| over the whole run",
    "iae": "integral of |e|",
    "effort_rms": "RMS of the command Δp",
    "chattering": "total variation of Δp per second",
    "time_at_joint_stop": "time on a joint end stop",
    "time_at_pressure_limit": "time any command was clamped",
    "time_outside_valid_pressure": "time outside 206.8–620.5 kPa",
    "transient": "metrics window starts at",
    "duration": "simulated time",
    "fault_periods": "periods with a controller fault",
    "reference_fault_periods": "periods with an unreachable reference",
    "periods": "control periods",
    "diverged": "diverged",
}

_COEFFICIENT_NAMES = ("F0", "F1", "K0", "K1", "B0i", "B1i", "B0d", "B1d")
_NOMINAL_COEFFICIENTS = (179.2, 1.39, 5.71, 0.0307, 1.01, 0.00691, 0.6, -0.000803)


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
    """``["k=40", "lambda=[5, 5]", "controller.ismc.anti_windup=clamp"]`` → overrides dict."""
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


def _load_toml(text: str) -> dict:
    try:
        import tomllib  # Python ≥ 3.11
    except ImportError:  # pragma: no cover - 3.9/3.10: a line-based reading of the few keys used here
        data: dict = {"controller": {}, "sim": {}}
        section = ""
        for line in text.splitlines():
            line = line.strip()
            m = re.match(r"^\[+([^\]]+)\]+$", line)
            if m:
                section = m.group(1)
                parts = section.split(".")
                if parts[0] == "controller" and len(parts) > 1:
                    data["controller"].setdefault(parts[1], {})
                continue
            m = re.match(r"^(\w+)\s*=\s*(.+)$", line)
            if m and section == "sim":
                data["sim"][m.group(1)] = parse_value(m.group(2))
        return data
    try:
        return tomllib.loads(text)
    except Exception:  # noqa: BLE001 - informative columns only
        return {}


def _scenario_summary(name: str) -> tuple:
    """(default controller, duration, noise) of a built-in, read from its TOML."""
    pm = _pmctl()
    try:
        data = _load_toml(pm.scenario_toml(name))
    except Exception:  # noqa: BLE001 - list must not fail on one scenario
        return ("?", None, None)
    ctrl = data.get("controller", {})
    controller = next(iter(ctrl), "?") if isinstance(ctrl, dict) else str(ctrl)
    controller = _CONTROLLER_TABLES.get(controller, controller)
    sim = data.get("sim", {}) if isinstance(data.get("sim"), dict) else {}
    return (controller, sim.get("duration"), sim.get("noise_dbw"))


def _description(name: str) -> str:
    pm = _pmctl()
    for attr in ("scenario_description", "describe_scenario"):
        fn = getattr(pm, attr, None)
        if callable(fn):
            try:
                return str(fn(name))
            except Exception:  # noqa: BLE001
                break
    return _DESCRIPTIONS.get(name, "")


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
    rows: list = []
    scalars: list = []
    for key, value in metrics.items():
        u = _METRIC_UNITS.get(key, "").format(u=unit)
        name = f"{key} ({u})" if u else key
        if isinstance(value, (list, tuple)) or (hasattr(value, "ndim") and getattr(value, "ndim", 0) == 1):
            rows.append((name, [_fmt(v) for v in list(value)], _METRIC_HELP.get(key, "")))
        else:
            scalars.append((name, _fmt(value), _METRIC_HELP.get(key, "")))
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
    info = {n: _scenario_summary(n) for n in names}
    w_name = max([len(n) for n in names] + [8]) + 2
    w_ctrl = max([len(info[n][0]) for n in names] + [10]) + 2
    print("Scenarios (pmctl run NAME; pmctl show NAME prints the TOML to copy and edit):")
    print("  " + "name".ljust(w_name) + "controller".ljust(w_ctrl) + "duration  noise     description")
    for n in names:
        ctrl, duration, noise = info[n]
        dur = f"{_fmt(float(duration))} s" if isinstance(duration, (int, float)) else "?"
        if isinstance(noise, (int, float)) and math.isfinite(noise):
            noi = f"{_fmt(float(noise))} dBW"
        else:
            noi = "none"
        print("  " + n.ljust(w_name) + ctrl.ljust(w_ctrl) + dur.ljust(10) + noi.ljust(10) + _description(n))
    print()
    print("Controllers (pmctl run NAME --controller C):")
    ctrls = list(pm.controllers())
    w = max([len(c) for c in ctrls] + [6]) + 2
    for c in ctrls:
        print("  " + c.ljust(w) + _CONTROLLER_DESCRIPTIONS.get(c, ""))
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
    pm = _pmctl()
    if args.plot:
        _use_agg()
    result = _call(pm.simulate, scenario, **kwargs, **overrides)
    joints = int(result.joints)
    muscles = int(getattr(result, "muscles", 0)) or None
    header = f"{result.scenario}  controller {result.controller}"
    noise = _sim_value(result, "noise_dbw", kwargs.get("noise_dbw"))
    if isinstance(noise, (int, float)) and math.isfinite(noise):
        header += f"  noise {_fmt(float(noise))} dBW"
    header += f"  seed {_sim_value(result, 'seed', kwargs.get('seed', 0))}  dt {_fmt(float(result.dt))} s"
    if overrides:
        header += "  " + " ".join(f"{k}={v!r}" for k, v in overrides.items())
    print(header)
    metrics = dict(result.metrics)
    print(format_metrics(metrics, joints, muscles, getattr(result, "bound", None)))
    if metrics.get("diverged"):
        print("warning: the run diverged (non-finite state); metrics after the divergence are meaningless",
              file=sys.stderr)
    if args.csv:
        result.to_csv(args.csv)
        print(f"wrote {args.csv}")
    if args.json:
        payload = {
            "scenario": result.scenario,
            "controller": result.controller,
            "seed": _sim_value(result, "seed", kwargs.get("seed", 0)),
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


def _sim_value(result, key: str, default: Any) -> Any:
    """A value of the run's [sim] table (as simulated), else ``default``."""
    sim = _load_toml(getattr(result, "config_toml", "") or "").get("sim", {})
    value = sim.get(key, default) if isinstance(sim, dict) else default
    return default if value is None else value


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

    if args.n < 1:
        raise UsageError("--n must be at least 1")
    if not args.spread >= 0:
        raise UsageError("--spread must be non-negative")
    overrides = parse_set(args.set)
    scenario = _resolve_scenario(args.scenario)
    for path, flag in ((args.plot, "--plot"), (args.json, "--json"), (args.worst_toml, "--worst-toml")):
        _check_output(path, flag)
    flags: dict = dict(spread=args.spread, seed=args.seed, controller=args.controller, noise_dbw=args.noise_dbw,
                       progress=args.progress)
    _split_overrides(overrides, flags, ("controller", "noise_dbw", "seed"),
                     {"n": "--n", "spread": "--spread", "progress": "--progress"})
    kwargs = {k: v for k, v in flags.items() if v is not None}
    pm = _pmctl()
    if args.plot:
        _use_agg()
    sw = _call(pm.sweep, scenario, args.n, **kwargs, **overrides)
    me = np.asarray(sw.metrics["max_error"], dtype=float)
    if me.ndim == 1:
        me = me[:, None]
    joints = me.shape[1]
    labels = _joint_labels(joints)
    print(f"sweep {sw.scenario}  controller {sw.controller}  n {sw.n}  spread ±{100 * float(sw.spread):g} %"
          f"  seed {sw.seed}")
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
    bad = int((~np.isfinite(me).all(axis=1)).sum())
    diverged = sw.metrics.get("diverged")
    n_div = int(np.asarray(diverged, dtype=bool).sum()) if diverged is not None else 0
    if bad or n_div:
        print(f"  {max(bad, n_div)} of {sw.n} draws diverged or gave a non-finite error")
    worst = int(sw.worst_index)
    wm = sw.worst_metrics or {}
    worst_err = wm.get("max_error", me[worst] if 0 <= worst < me.shape[0] else [])
    print(f"worst draw #{worst}: max |e| " + " / ".join(_fmt(float(v)) for v in np.atleast_1d(worst_err)) + " rad")
    wc = np.atleast_2d(np.asarray(sw.worst_coefficients, dtype=float))
    set_labels = _coefficient_labels(wc.shape[0], joints)
    cw = 11
    lw = max(len(x) for x in set_labels + ["nominal (5.2)"]) + 4
    print("worst coefficient sets (F in N, K in N/m, B in N·s/m; P in kPa):")
    print(" " * lw + "".join(n.rjust(cw) for n in _COEFFICIENT_NAMES[: wc.shape[1]]))
    for label, row in zip(set_labels, wc):
        print(f"  {label}".ljust(lw) + "".join(f"{v:.4g}".rjust(cw) for v in row))
    print("  nominal (5.2)".ljust(lw) + "".join(f"{v:.4g}".rjust(cw) for v in _NOMINAL_COEFFICIENTS[: wc.shape[1]]))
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
    return 0


def _cmd_reproduce(args) -> int:
    try:
        from pmctl.reproduce import reproduce
    except ImportError as exc:
        raise UsageError(f"pmctl.reproduce is not available: {exc}") from exc
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        raise UsageError(f"--out {args.out} exists and is not a directory")
    _use_agg()
    path = reproduce(args.out, quick=args.quick)
    print(path)
    return 0


# --------------------------------------------------------------------------- parser


def _add_simulation_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--controller", "-c", metavar="C",
                   help="controller instead of the scenario's default (see 'pmctl list')")
    p.add_argument("--noise-dbw", type=float, metavar="P",
                   help="external perturbation intensity in dBW (σ² = 10^(P/10) rad²/s⁴), replacing the "
                        "scenario's; write negative values as --noise-dbw=-10")
    p.add_argument("--seed", type=int, metavar="N", help="seed of every random draw (default 0)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                   help="override a scenario parameter, e.g. duration=2, k=40, lambda=[5,5], "
                        "controller.ismc.anti_windup=clamp (repeatable; values are Python literals, else strings)")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="pmctl",
        description="Simulate and control pneumatic-muscle robots: the scenarios of L. Yang's 2006 "
                    "dissertation (one muscle, a one-joint limb, a two-joint arm) with state feedback, "
                    "SMC, fuzzy SMC, integral SMC and PID.",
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
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("sweep", help="run a scenario over random muscle coefficient sets",
                       description="Draw N muscle coefficient sets uniformly within ±spread of nominal, run the "
                                   "scenario with each and print the distribution of the maximum tracking "
                                   "error (median, 90th percentile, max) and the worst coefficient set.")
    p.add_argument("scenario", metavar="SCENARIO", help="a built-in scenario name or a path to a .toml file")
    p.add_argument("--n", type=int, required=True, metavar="N", help="number of draws")
    p.add_argument("--spread", type=float, default=0.5, metavar="S",
                   help="relative half-width of the uniform draws (default 0.5 = ±50 %%)")
    _add_simulation_options(p)
    p.add_argument("--json", metavar="FILE", help="write the per-draw metrics and the worst draw as JSON")
    p.add_argument("--plot", metavar="FILE", help="write histograms of the maximum error per joint")
    p.add_argument("--worst-toml", metavar="FILE", help="write the worst draw as a scenario TOML (to rerun it)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--progress", dest="progress", action="store_true", default=None,
                   help="show a progress bar on stderr (default: for long sweeps on a terminal)")
    g.add_argument("--no-progress", dest="progress", action="store_false", help="never show a progress bar")
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser("reproduce", help="rerun the dissertation's simulations and write a report",
                       description="Rerun the dissertation's simulations, write figures and REPORT.md (claims "
                                   "beside measurements) to DIR, and print the report's path.")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created if missing)")
    p.add_argument("--quick", action="store_true", help="shorter runs and fewer sweep draws, for a quick look")
    p.set_defaults(func=_cmd_reproduce)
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
