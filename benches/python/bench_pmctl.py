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
   scaling with cores; "ch7-circle" under SMC in f64 and in f32 (both in SIMD lanes,
   ``pm_sim::lanes``) and the built-in "ch8-circle" (ISMC, one run at a time).

6. the 60 s ISMC case (issue #10, item 6): ``pmctl.simulate("ch8-circle",
   controller="ismc", noise_dbw=float("-inf"), duration=60.0)`` with its full record,
   against the same loop without a record (``LoadedScenario.run_metrics``: the scenario
   loaded once, then ``pm_sim::run_scenario``, the loop a sweep runs for each draw, metrics
   only) and against ``closed_loop_numba.simulate_ismc`` (6000 periods, the same loop,
   recording t, theta, theta_ref, dP and the pressures). ``--only-60s`` runs this case alone.

Steps 1-4 and 6 run pinned to one CPU (``--cpu``, default 0; the Rust subprocess inherits
it), so that every implementation runs under the same conditions; the sweeps get every
CPU.

The implementations are timed in interleaved rounds (``--rounds``, default 7): the
machine is shared, and its speed drifts by up to 1.5x for seconds at a time, for all
implementations alike. A time is the median over the rounds of each round's median; a
ratio is formed within each round (both sides measured seconds apart) and the median
over the rounds is quoted. All figures come from one invocation. The max |e| (t >= 1 s) of every implementation is printed so that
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
# Issue #12, item 6: 10,000 × 5 s on 2 cores by stepping runs in SIMD lanes.
TARGET_LANES_SWEEP_S = 0.25
# Issue #10, item 6: the 60 s ISMC case.
ISMC_PERIODS = 6000
TARGET_RECORD_OVER_LOOP = 1.15
TARGET_NUMBA_OVER_SIMULATE = 1.7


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
scenario, controller, n, precision = sys.argv[1], sys.argv[2] or None, int(sys.argv[3]), sys.argv[4]
kw = dict(spread=0.5, controller=controller, progress=False, precision=precision)
pmctl.sweep(scenario, 64, seed=1, **kw)  # warm-up, pool start
t0 = time.perf_counter()
r = pmctl.sweep(scenario, n, seed=0, **kw)
dt = time.perf_counter() - t0
print(json.dumps({"seconds": dt, "n": n, "diverged": int(r.metrics["diverged"].sum()),
                  "worst_max_error": r.worst_metrics["max_error"]}))
"""


def all_cpus():
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, range(os.cpu_count() or 1))


def sweep(scenario, controller, n, threads, precision="f64"):
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
    out = subprocess.run([sys.executable, "-c", SWEEP_CHILD, scenario, controller or "", str(n), precision],
                         env=env, check=True, capture_output=True, text=True, preexec_fn=all_cpus).stdout
    return json.loads(out.strip().splitlines()[-1])


def ismc_60s(rounds, per_round):
    """The 60 s ISMC case: pmctl.simulate with its record, the same loop without a record,
    the numba baseline; interleaved rounds, per-round medians, ratios within each round."""
    overrides = {"duration": ISMC_PERIODS * 0.01}
    args = dict(controller="ismc", noise_dbw=float("-inf"))
    simulate = lambda: pmctl.simulate("ch8-circle", **args, **overrides)  # noqa: E731
    loaded = pmctl._pmctl.LoadedScenario.load("ch8-circle", args["controller"], args["noise_dbw"], 0, overrides)
    loop = lambda: loaded.run_metrics()  # noqa: E731
    impls = {"pmctl_simulate": simulate, "loop_without_record": loop}
    if closed_loop_numba is not None:
        impls["numba_ismc"] = lambda: closed_loop_numba.simulate_ismc(n_periods=ISMC_PERIODS)
    r = simulate()
    assert r.t.shape == (ISMC_PERIODS,), r.t.shape
    errs = {"pmctl_simulate": [float(v) for v in r.metrics["max_error"]],
            "loop_without_record": [float(v) for v in loop()["max_error"]]}
    assert errs["pmctl_simulate"] == errs["loop_without_record"], errs
    if "numba_ismc" in impls:
        errs["numba_ismc"] = max_err(impls["numba_ismc"]())
    samples = {k: [] for k in impls}
    for _ in range(rounds):
        for name, fn in impls.items():
            samples[name].append(median_time(fn, per_round, warmup=2)[0])
    out = {name: {"run_s_median": statistics.median(v), "run_s_min": min(v), "round_medians_s": v,
                  "ns_per_period": statistics.median(v) / ISMC_PERIODS * 1e9, "max_abs_err": errs[name]}
           for name, v in samples.items()}
    ratios = {"pmctl_simulate/loop_without_record": statistics.median(
        a / b for a, b in zip(samples["pmctl_simulate"], samples["loop_without_record"]))}
    if "numba_ismc" in samples:
        ratios["numba_ismc/pmctl_simulate"] = statistics.median(
            a / b for a, b in zip(samples["numba_ismc"], samples["pmctl_simulate"]))
    return {"periods": ISMC_PERIODS, "rounds": rounds, "runs_per_round": per_round, "results": out,
            "paired_ratios": ratios}


def report_ismc_60s(d, check):
    print(f"\n60 s ISMC loop, ch8-circle (8.26), no perturbation, {d['periods']} periods; {d['rounds']} interleaved "
          f"rounds of {d['runs_per_round']} runs each (time = median over rounds of each round's median)")
    print(f"{'implementation':<22} {'60 s run':>10} {'per period':>12} {'best round':>12}   max|e| t>=1s (sh, el) [rad]")
    for name, r in d["results"].items():
        e = r["max_abs_err"]
        print(f"{name:<22} {r['run_s_median'] * 1e3:>7.3f} ms {r['ns_per_period']:>9.1f} ns"
              f" {r['run_s_min'] * 1e3:>9.3f} ms   {e[0]:.6f}, {e[1]:.6f}")
    pr = d["paired_ratios"]
    x = pr["pmctl_simulate/loop_without_record"]
    check("60 s ISMC: simulate / loop without record", x, f"<= {TARGET_RECORD_OVER_LOOP}",
          x <= TARGET_RECORD_OVER_LOOP)
    if "numba_ismc/pmctl_simulate" in pr:
        x = pr["numba_ismc/pmctl_simulate"]
        check("60 s ISMC: numba / simulate", x, f">= {TARGET_NUMBA_OVER_SIMULATE}", x >= TARGET_NUMBA_OVER_SIMULATE)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=28,
                    help="timed runs of the NumPy loop, over all rounds (numba: 5x; default 28)")
    ap.add_argument("--simulate-repeat", type=int, default=280,
                    help="timed pmctl.simulate calls, over all rounds (default 280)")
    ap.add_argument("--rust-repeat", type=int, default=1400,
                    help="timed runs of the Rust loop, over all rounds (default 1400)")
    ap.add_argument("--sweep-n", type=int, default=10_000, help="runs per sweep (default 10000)")
    ap.add_argument("--rounds", type=int, default=7, help="interleaved measurement rounds (default 7)")
    ap.add_argument("--sweep-rounds", type=int, default=3, help="sweeps per configuration (default 3)")
    ap.add_argument("--ismc-repeat", type=int, default=70,
                    help="timed runs of each implementation in the 60 s ISMC case, over all rounds (default 70)")
    ap.add_argument("--only-60s", action="store_true", help="run the 60 s ISMC case only")
    ap.add_argument("--skip-60s", action="store_true", help="skip the 60 s ISMC case")
    ap.add_argument("--skip-numpy", action="store_true")
    ap.add_argument("--skip-sweep", action="store_true")
    ap.add_argument("--cpu", type=int, default=0,
                    help="pin the single-threaded timings (this process and the Rust subprocess) to this CPU, "
                         "-1 for no pinning (default 0); sweeps always get every CPU")
    ap.add_argument("--cargo", default=os.environ.get("CARGO", "cargo"))
    ap.add_argument("--cargo-target-dir", default=os.environ.get("CARGO_TARGET_DIR"),
                    help="CARGO_TARGET_DIR for the Rust timing (default: the environment's)")
    ap.add_argument("--json", metavar="PATH", help="write every figure as JSON to PATH")
    args = ap.parse_args(argv)

    if args.cpu >= 0 and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {args.cpu})
    doc = {"benchmark": "two_joint_smc_circle_5s", "pinned_cpu": args.cpu, "periods": PERIODS, "python": sys.version.split()[0],
           "numpy": np.__version__, "numba": numba.__version__ if numba else None,
           "pmctl": getattr(pmctl, "__version__", None) if pmctl else None,
           "machine": platform.machine(), "cpus": os.cpu_count(), "results": {}}
    res = doc["results"]
    checks = []

    def check(what, value, target, ok):
        checks.append({"check": what, "value": value, "target": target, "met": bool(ok)})

    def print_checks():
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

    ismc = None
    ismc_per_round = max(1, args.ismc_repeat // args.rounds)
    if args.only_60s:
        if pmctl is None:
            print("the 60 s ISMC case needs the pmctl package", file=sys.stderr)
            return 1
        if closed_loop_numba is not None:
            closed_loop_numba.compile_all()
        res["ismc_60s"] = ismc = ismc_60s(args.rounds, ismc_per_round)
        report_ismc_60s(ismc, check)
        print_checks()
        return 0

    # Interleaved rounds: each round times every implementation once more, so that load
    # from other processes on the machine falls on all of them alike; the figures are
    # medians over all rounds (per-run samples for Python, per-round medians for Rust).
    samples = {k: [] for k in ("numpy", "numba", "rust_loop", "rust_scenario", "pmctl_simulate")}
    compile_s = closed_loop_numba.compile_all() if closed_loop_numba is not None else None
    errs = {}
    if not args.skip_numpy:
        errs["numpy"] = max_err(closed_loop_numpy.simulate(n_periods=PERIODS))
    if closed_loop_numba is not None:
        errs["numba"] = max_err(closed_loop_numba.simulate(n_periods=PERIODS))
    sim = None
    if pmctl is not None:
        sim = lambda: pmctl.simulate("ch7-circle", controller="smc")  # noqa: E731
        errs["pmctl_simulate"] = [float(v) for v in sim().metrics["max_error"]]
    rust_errs = {}
    per_round = max(1, args.repeat // args.rounds)
    for _ in range(args.rounds):
        if not args.skip_numpy:
            samples["numpy"].append(median_time(lambda: closed_loop_numpy.simulate(n_periods=PERIODS), per_round)[0])
        if closed_loop_numba is not None:
            samples["numba"].append(median_time(lambda: closed_loop_numba.simulate(n_periods=PERIODS),
                                                per_round * 5)[0])
        rust = rust_loop(args.cargo, args.cargo_target_dir, max(1, args.rust_repeat // args.rounds))
        for key, name in (("arm2-5s-smc", "rust_loop"), ("scenario-ch7-circle-smc", "rust_scenario")):
            samples[name].append(rust[key]["run_ns_median"] * 1e-9)
            rust_errs[name] = rust[key]["max_abs_err_t_ge_1s_rad"]
        if sim is not None:
            samples["pmctl_simulate"].append(
                median_time(sim, max(1, args.simulate_repeat // args.rounds), warmup=3)[0])
    errs.update(rust_errs)
    for name, v in samples.items():
        if v:
            res[name] = {"run_s_median": statistics.median(v), "run_s_min": min(v), "round_medians_s": v,
                         "max_abs_err": errs[name]}
    # Paired ratios: formed within each round (same machine state), median over rounds.
    def paired(a, b):
        if a in res and b in res:
            return statistics.median(x / y for x, y in zip(samples[a], samples[b]))
        return None
    doc["paired_ratios"] = {
        "numpy/rust_loop": paired("numpy", "rust_loop"),
        "numba/rust_loop": paired("numba", "rust_loop"),
        "pmctl_simulate/rust_loop": paired("pmctl_simulate", "rust_loop"),
        "pmctl_simulate/rust_scenario": paired("pmctl_simulate", "rust_scenario"),
    }
    if compile_s is not None:
        res["numba"]["compile_s"] = compile_s
    if pmctl is not None and not args.skip_60s:
        res["ismc_60s"] = ismc = ismc_60s(args.rounds, ismc_per_round)
    if pmctl is not None and not args.skip_sweep:
        sw = {}
        for _ in range(args.sweep_rounds):
            for scenario, controller, precision in (("ch7-circle", "smc", "f64"), ("ch7-circle", "smc", "f32"),
                                                    ("ch8-circle", None, "f64")):
                for threads in (1, 2):
                    tag = "" if precision == "f64" else f"-{precision}"
                    key = f"{scenario}/{controller or 'default'}{tag}/{threads}"
                    sw.setdefault(key, []).append(sweep(scenario, controller, args.sweep_n, threads, precision))
        res["pmctl_sweep"] = {
            key: {"seconds": statistics.median(d["seconds"] for d in runs), "n": runs[0]["n"],
                  "diverged": runs[0]["diverged"], "rounds": [d["seconds"] for d in runs]}
            for key, runs in sw.items()
        }

    # ---- report --------------------------------------------------------------------------
    print(f"two-joint SMC closed loop, circle (7.38), {PERIODS} periods (5 s); one invocation, "
          f"{args.rounds} interleaved rounds (per round: NumPy {max(1, args.repeat // args.rounds)} runs, "
          f"numba {5 * max(1, args.repeat // args.rounds)}, Rust {max(1, args.rust_repeat // args.rounds)}, "
          f"pmctl.simulate {max(1, args.simulate_repeat // args.rounds)});\n"
          f"time = median over rounds of each round's median; ratios = median over rounds of the "
          f"ratio within the round")
    print(f"{'implementation':<16} {'5 s run':>12} {'per period':>12} {'best round':>13}   "
          f"max|e| t>=1s (sh, el) [rad]")
    for name in ("numpy", "numba", "rust_loop", "rust_scenario", "pmctl_simulate"):
        if name in res:
            r = res[name]
            e = r["max_abs_err"]
            print(f"{name:<16} {r['run_s_median'] * 1e6:>9.1f} us {r['run_s_median'] / PERIODS * 1e9:>9.1f} ns"
                  f" {r['run_s_min'] * 1e6:>10.1f} us   {e[0]:.6f}, {e[1]:.6f}")
    rl = res["rust_loop"]["run_s_median"]
    check("5 s two-joint loop [us]", rl * 1e6, f"< {TARGET_5S_US}", rl * 1e6 < TARGET_5S_US)
    pr = doc["paired_ratios"]
    if "numba" in res:
        x = pr["numba/rust_loop"]
        check("speed-up vs numba (paired)", x, f">= {TARGET_VS_NUMBA}", x >= TARGET_VS_NUMBA)
    if "numpy" in res:
        x = pr["numpy/rust_loop"]
        check("speed-up vs NumPy (paired)", x, f">= {TARGET_VS_NUMPY}", x >= TARGET_VS_NUMPY)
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
        check("pmctl.simulate / closed_loop::run (paired)", pr["pmctl_simulate/rust_loop"], "(info)", True)
    if "pmctl_sweep" in res:
        print(f"\npmctl.sweep, {args.sweep_n} runs of 5 s (spread 0.5), wall time per sweep")
        for key, d in res["pmctl_sweep"].items():
            rounds = ", ".join(f"{x:.3f}" for x in d["rounds"])
            print(f"  {key:<28} {d['seconds']:7.3f} s   {d['seconds'] / d['n'] * 1e6:7.1f} us/run   "
                  f"diverged {d['diverged']}   (rounds: {rounds} s)")
        for sc in ("ch7-circle/smc", "ch7-circle/smc-f32", "ch8-circle/default"):
            one, two = res["pmctl_sweep"][f"{sc}/1"]["seconds"], res["pmctl_sweep"][f"{sc}/2"]["seconds"]
            check(f"sweep {sc} on 2 cores [s]", two, f"< {TARGET_SWEEP_S}", two < TARGET_SWEEP_S)
            check(f"sweep {sc} scaling 1 -> 2 threads", one / two, "~2 (info)", True)
        lanes = res["pmctl_sweep"]["ch7-circle/smc/2"]["seconds"]
        check("sweep ch7-circle/smc (SIMD lanes) on 2 cores [s] (#12.6)", lanes, f"< {TARGET_LANES_SWEEP_S}",
              lanes < TARGET_LANES_SWEEP_S)
        lanes32 = res["pmctl_sweep"]["ch7-circle/smc-f32/2"]["seconds"]
        check("sweep ch7-circle/smc-f32 (SIMD lanes) on 2 cores [s] (#12.6)", lanes32, f"< {TARGET_LANES_SWEEP_S}",
              lanes32 < TARGET_LANES_SWEEP_S)
    if ismc is not None:
        report_ismc_60s(ismc, check)
    print_checks()
    return 0


if __name__ == "__main__":
    sys.exit(main())
