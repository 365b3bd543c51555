#!/usr/bin/env python3
"""Time the Python baselines of the two-joint SMC closed loop (circle, 5 s = 500 periods).

    python benches/python/bench_baselines.py --repeat 20 --json out.json

For each baseline: one warm-up run (for numba this comes after a separate, timed compile call),
then ``--repeat`` timed 5 s runs with time.perf_counter; the median run time and the median
microseconds per control period are printed, with min/max, and each baseline's errors (max |e|
over t >= 1 s, and the final error) so the two can be compared with each other and with pmctl.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
if HERE not in sys.path:
    sys.path.insert(0, HERE)

import closed_loop_numpy  # noqa: E402

try:
    import closed_loop_numba  # noqa: E402
    import numba  # noqa: E402
except ImportError:  # numba not installed: numpy baseline only
    closed_loop_numba = None
    numba = None


def time_runs(simulate, n_periods, repeat):
    simulate(n_periods=n_periods)  # warm-up
    times = []
    result = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = simulate(n_periods=n_periods)
        times.append(time.perf_counter() - t0)
    return times, result


def summarize(name, times, result, n_periods, extra=None):
    med = statistics.median(times)
    err_max = closed_loop_numpy.max_errors(result)
    err_final = result["theta"][-1] - result["theta_ref"][-1]
    out = {
        "baseline": name,
        "periods": n_periods,
        "repeats": len(times),
        "run_s_median": med,
        "run_s_min": min(times),
        "run_s_max": max(times),
        "per_period_us_median": med / n_periods * 1e6,
        "per_period_us_min": min(times) / n_periods * 1e6,
        "max_abs_err_t_ge_1s_rad": [float(v) for v in err_max],
        "final_err_rad": [float(v) for v in err_final],
        "first_rows": [
            [float(result["t"][k]), *map(float, result["theta"][k]), *map(float, result["dP"][k])]
            for k in range(min(3, n_periods))
        ],
    }
    if extra:
        out.update(extra)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=20, help="timed runs per baseline (default 20)")
    ap.add_argument("--periods", type=int, default=500, help="control periods per run (default 500 = 5 s)")
    ap.add_argument("--json", metavar="PATH", help="write the results as JSON to PATH")
    args = ap.parse_args(argv)
    if args.repeat < 1 or args.periods < 1:
        ap.error("--repeat and --periods must be >= 1")

    results = []

    times, res_np = time_runs(closed_loop_numpy.simulate, args.periods, args.repeat)
    results.append(summarize("numpy", times, res_np, args.periods))

    agreement = None
    if closed_loop_numba is not None:
        compile_s = closed_loop_numba.compile_all()
        times, res_nb = time_runs(closed_loop_numba.simulate, args.periods, args.repeat)
        results.append(summarize("numba", times, res_nb, args.periods, {"compile_s": compile_s}))
        agreement = {
            key: float(np.max(np.abs(res_np[key] - res_nb[key]))) for key in ("theta", "theta_ref", "dP")
        }

    print(f"two-joint SMC closed loop, circle (7.38), {args.periods} periods of 10 ms, "
          f"median of {args.repeat} runs after a warm-up")
    print(f"{'baseline':<8} {'run [ms]':>10} {'per period [us]':>16} {'min [us]':>10}   "
          f"max|e| t>=1s (sh, el) [rad]   final e (sh, el) [rad]")
    for r in results:
        em = r["max_abs_err_t_ge_1s_rad"]
        ef = r["final_err_rad"]
        print(f"{r['baseline']:<8} {r['run_s_median'] * 1e3:>10.3f} {r['per_period_us_median']:>16.3f} "
              f"{r['per_period_us_min']:>10.3f}   {em[0]:.6f}, {em[1]:.6f}        {ef[0]:+.6f}, {ef[1]:+.6f}")
    if closed_loop_numba is None:
        print("numba not importable: numba baseline skipped")
    else:
        print(f"numba compile: {results[1]['compile_s']:.2f} s; "
              f"max |numpy - numba|: theta {agreement['theta']:.2e} rad, dP {agreement['dP']:.2e} kPa")

    if args.json:
        doc = {
            "benchmark": "two_joint_smc_circle",
            "dt_s": closed_loop_numpy.DT,
            "periods": args.periods,
            "python": sys.version.split()[0],
            "numpy": np.__version__,
            "numba": numba.__version__ if numba is not None else None,
            "machine": platform.machine(),
            "processor": platform.processor(),
            "results": results,
            "agreement_max_abs_diff": agreement,
        }
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(doc, fh, indent=2)
            fh.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
