#!/usr/bin/env python3
"""pmctl against the Python baselines, in one run (docs/realtime.md, "Targets").

    python benches/python/bench_pmctl.py                       # everything, table
    python benches/python/bench_pmctl.py --repeat 20 --json out.json
    python benches/python/bench_pmctl.py --skip-sweep --skip-numpy

The loop is the same everywhere: the two-joint arm with four muscle groups (Table 3 plant,
nominal controller model), MIMO SMC (Lambda = 5, Phi = 1, K = 50) on the circle (7.38) by
inverse kinematics every period, 10 ms, one RK4 step per period, end stops, 500 periods
(5 s) from (-pi/4, pi/2); see benches/python/README.md. Timed, in this order:

1. ``numpy``: closed_loop_numpy.simulate, ``--repeat`` runs after a warm-up;
2. ``numba``: closed_loop_numba.simulate, after a timed compile and a warm-up;
3. ``rust``: the pure-Rust loop, ``cargo run --release --example closed_loop_timing --
   --json`` as a subprocess (``closed_loop::run`` = "arm2-5s-smc" and the scenario runner
   ``run_scenario`` = "scenario-ch7-circle-smc"; medians of 1000 runs);
4. ``pmctl.simulate("ch7-circle", controller="smc")``: the same scenario through the
   Python package (scenario resolution, the Rust loop with the GIL released, every
   period's record copied into NumPy arrays, the Result object);
5. ``pmctl.sweep`` of ``--sweep-n`` (10 000) runs of 5 s, with RAYON_NUM_THREADS=1 and
   =2 (a subprocess each, since rayon's pool is fixed at the first sweep), for the
   scaling with cores; "ch7-circle" under SMC and the built-in "ch8-circle" (ISMC).

Every figure is a median over repeated runs of this one invocation; ratios are formed
from those medians. The max |e| (t >= 1 s) of every implementation is printed so that
the runs are seen to compute the same loop.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
if HERE not in sys.path:
    sys.path.insert(0, HERE)

import closed_loop_numpy  # noqa: E402

try:
    import closed_loop_numba  # noqa: E402
    import numba  # noqa: E402
except ImportError:  # numba missing: skipped
    closed_loop_numba = None
    numba = None

try:
    import pmctl  # noqa: E402
except ImportError:  # the package is not installed: skipped
    pmctl = None

PERIODS = 500

# Targets of the issue ("Targets", 2-core development machine).
TARGET_VS_NUMBA = 1.7
TARGET_VS_NUMPY = 500.0
TARGET_5S_US = 150.0
TARGET_SIMULATE_FACTOR = 1.3
TARGET_SIMULATE_PLUS_US = 30.0
TARGET_SWEEP_S = 1.5


def median_time(fn, repeat, warmup=1):
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times), times


def max_err(res):
    return [float(v) for v in closed_loop_numpy.max_errors(res)]


def rust_loop(cargo, target_dir, repeat):
    env = dict(os.environ)
    if target_dir:
        env["CARGO_TARGET_DIR"] = target_dir
    cmd = [cargo, "run", "--quiet", "--release", "--example", "closed_loop_timing", "--", "--json",
           "--repeat", str(repeat)]
    out = subprocess.run(cmd, cwd=ROOT, env=env, check=True, capture_output=True, text=True).stdout
    return {d["loop"]: d for d in (json.loads(line) for line in out.splitlines() if line.startswith("{"))}


SWEEP_CHILD = r"""
import json, sys, time
import pmctl
scenario, controller, n = sys.argv[1], sys.argv[2] or None, int(sys.argv[3])
pmctl.sweep(scenario, 64, spread=0.5, seed=1, controller=controller, progress=False)  # warm-up, pool start
t0 = time.perf_counter()
r = pmctl.sweep(scenario, n, spread=0.5, seed=0, controller=controller, progress=False)
dt = time.perf_counter() - t0
print(json.dumps({"seconds": dt, "n": n, "diverged": int(r.metrics["diverged"].sum()),
                  "worst_max_error": r.worst_metrics["max_error"]}))
"""


def sweep(scenario, controller, n, threads):
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
    out = subprocess.run([sys.executable, "-c", SWEEP_CHILD, scenario, controller or "", str(n)],
                         env=env, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=20, help="timed runs of the NumPy and numba loops (default 20)")
    ap.add_argument("--simulate-repeat", type=int, default=200, help="timed pmctl.simulate calls (default 200)")
    ap.add_argument("--rust-repeat", type=int, default=1000, help="timed runs of the Rust loop (default 1000)")
    ap.add_argument("--sweep-n", type=int, default=10_000, help="runs per sweep (default 10000)")
    ap.add_argument("--skip-numpy", action="store_true")
    ap.add_argument("--skip-sweep", action="store_true")
    ap.add_argument("--cargo", default=os.environ.get("CARGO", "cargo"))
    ap.add_argument("--cargo-target-dir", default=os.environ.get("CARGO_TARGET_DIR"),
                    help="CARGO_TARGET_DIR for the Rust timing (default: the environment's)")
    ap.add_argument("--json", metavar="PATH", help="write every figure as JSON to PATH")
    args = ap.parse_args(argv)

    doc = {"benchmark": "two_joint_smc_circle_5s", "periods": PERIODS, "python": sys.version.split()[0],
           "numpy": np.__version__, "numba": numba.__version__ if numba else None,
           "pmctl": getattr(pmctl, "__version__", None) if pmctl else None,
           "machine": platform.machine(), "cpus": os.cpu_count(), "results": {}}
    res = doc["results"]

    if not args.skip_numpy:
        med, mn, _ = median_time(lambda: closed_loop_numpy.simulate(n_periods=PERIODS), args.repeat)
        res["numpy"] = {"run_s_median": med, "run_s_min": mn,
                        "max_abs_err": max_err(closed_loop_numpy.simulate(n_periods=PERIODS))}
    if closed_loop_numba is not None:
        compile_s = closed_loop_numba.compile_all()
        med, mn, _ = median_time(lambda: closed_loop_numba.simulate(n_periods=PERIODS), args.repeat)
        res["numba"] = {"run_s_median": med, "run_s_min": mn, "compile_s": compile_s,
                        "max_abs_err": max_err(closed_loop_numba.simulate(n_periods=PERIODS))}

    rust = rust_loop(args.cargo, args.cargo_target_dir, args.rust_repeat)
    for key, name in (("arm2-5s-smc", "rust_loop"), ("scenario-ch7-circle-smc", "rust_scenario")):
        d = rust[key]
        res[name] = {"run_s_median": d["run_ns_median"] * 1e-9, "run_s_min": d["run_ns_min"] * 1e-9,
                     "max_abs_err": d["max_abs_err_t_ge_1s_rad"], "source": f"closed_loop_timing {key}"}

    if pmctl is not None:
        sim = lambda: pmctl.simulate("ch7-circle", controller="smc")  # noqa: E731
        med, mn, _ = median_time(sim, args.simulate_repeat, warmup=5)
        r = sim()
        res["pmctl_simulate"] = {"run_s_median": med, "run_s_min": mn,
                                 "max_abs_err": [float(v) for v in r.metrics["max_error"]]}
        if not args.skip_sweep:
            sw = {}
            for scenario, controller in (("ch7-circle", "smc"), ("ch8-circle", None)):
                for threads in (1, 2):
                    sw[f"{scenario}/{controller or 'default'}/{threads}"] = sweep(scenario, controller,
                                                                                args.sweep_n, threads)
            res["pmctl_sweep"] = sw

    # ---- report --------------------------------------------------------------------------
    print(f"two-joint SMC closed loop, circle (7.38), {PERIODS} periods (5 s); medians of one run "
          f"(NumPy/numba {args.repeat}, Rust {args.rust_repeat}, pmctl.simulate {args.simulate_repeat} runs)")
    print(f"{'implementation':<16} {'5 s run':>12} {'per period':>12}   max|e| t>=1s (sh, el) [rad]")
    for name in ("numpy", "numba", "rust_loop", "rust_scenario", "pmctl_simulate"):
        if name in res:
            r = res[name]
            e = r["max_abs_err"]
            print(f"{name:<16} {r['run_s_median'] * 1e6:>9.1f} us {r['run_s_median'] / PERIODS * 1e9:>9.1f} ns"
                  f"   {e[0]:.6f}, {e[1]:.6f}")
    rl = res["rust_loop"]["run_s_median"]
    checks = []

    def check(what, value, target, ok):
        checks.append({"check": what, "value": value, "target": target, "met": bool(ok)})

    check("5 s two-joint loop [us]", rl * 1e6, f"< {TARGET_5S_US}", rl * 1e6 < TARGET_5S_US)
    if "numba" in res:
        x = res["numba"]["run_s_median"] / rl
        check("speed-up vs numba", x, f">= {TARGET_VS_NUMBA}", x >= TARGET_VS_NUMBA)
    if "numpy" in res:
        x = res["numpy"]["run_s_median"] / rl
        check("speed-up vs NumPy", x, f">= {TARGET_VS_NUMPY}", x >= TARGET_VS_NUMPY)
    if "pmctl_simulate" in res:
        s = res["pmctl_simulate"]["run_s_median"]
        bound = TARGET_SIMULATE_FACTOR * rl + TARGET_SIMULATE_PLUS_US * 1e-6
        check("pmctl.simulate [us] (vs closed_loop::run)", s * 1e6,
              f"<= 1.3 x {rl * 1e6:.1f} + 30 = {bound * 1e6:.1f}", s <= bound)
        rs = res["rust_scenario"]["run_s_median"]
        bound_s = TARGET_SIMULATE_FACTOR * rs + TARGET_SIMULATE_PLUS_US * 1e-6
        check("pmctl.simulate [us] (vs run_scenario)", s * 1e6,
              f"<= 1.3 x {rs * 1e6:.1f} + 30 = {bound_s * 1e6:.1f}", s <= bound_s)
        check("pmctl.simulate overhead over run_scenario [us]", (s - rs) * 1e6, "(info)", True)
    if "pmctl_sweep" in res:
        print(f"\npmctl.sweep, {args.sweep_n} runs of 5 s (spread 0.5), wall time per sweep")
        for key, d in res["pmctl_sweep"].items():
            print(f"  {key:<28} {d['seconds']:7.3f} s   {d['seconds'] / d['n'] * 1e6:7.1f} us/run   "
                  f"diverged {d['diverged']}")
        for sc in ("ch7-circle/smc", "ch8-circle/default"):
            one, two = res["pmctl_sweep"][f"{sc}/1"]["seconds"], res["pmctl_sweep"][f"{sc}/2"]["seconds"]
            check(f"sweep {sc} on 2 cores [s]", two, f"< {TARGET_SWEEP_S}", two < TARGET_SWEEP_S)
            check(f"sweep {sc} scaling 1 -> 2 threads", one / two, "~2 (info)", True)
    print("\ntargets")
    for c in checks:
        v = c["value"]
        vs = f"{v:.3f}" if isinstance(v, float) else str(v)
        flag = "" if c["target"].endswith("(info)") else ("met" if c["met"] else "MISSED")
        print(f"  {c['check']:<48} {vs:>12}   {c['target']:<34} {flag}")
    doc["checks"] = checks
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(doc, fh, indent=2)
            fh.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
