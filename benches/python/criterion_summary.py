#!/usr/bin/env python3
"""The last `cargo bench` run as a table: median, mean and min per iteration of every
criterion benchmark, read from ``$CARGO_TARGET_DIR/criterion/*/new/`` (docs/realtime.md).

    cargo bench && python benches/python/criterion_summary.py [--target-dir DIR] [--markdown]

Criterion prints the mean; on a shared machine a burst of load from other processes
shifts the mean but rarely the median, so the median is the figure quoted in the docs.
"min" is the fastest sample (a sample is the mean of many iterations).
"""

from __future__ import annotations

import argparse
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def fmt(ns: float) -> str:
    if ns >= 1e6:
        return f"{ns / 1e6:.3f} ms"
    if ns >= 1e3:
        return f"{ns / 1e3:.2f} µs"
    return f"{ns:.2f} ns"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--target-dir", default=os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target")))
    ap.add_argument("--markdown", action="store_true", help="print a Markdown table")
    args = ap.parse_args(argv)
    base = os.path.join(args.target_dir, "criterion")
    if not os.path.isdir(base):
        print(f"no criterion results under {base}: run `cargo bench` first", file=sys.stderr)
        return 1
    rows = []
    for d in sorted(os.listdir(base)):
        new = os.path.join(base, d, "new")
        try:
            with open(os.path.join(new, "estimates.json"), encoding="utf-8") as fh:
                est = json.load(fh)
            with open(os.path.join(new, "benchmark.json"), encoding="utf-8") as fh:
                name = json.load(fh)["full_id"]
            with open(os.path.join(new, "sample.json"), encoding="utf-8") as fh:
                s = json.load(fh)
        except (OSError, KeyError, ValueError):
            continue
        fastest = min(t / n for t, n in zip(s["times"], s["iters"]))
        rows.append((name, est["median"]["point_estimate"], est["mean"]["point_estimate"], fastest))
    if args.markdown:
        print("| benchmark | median | mean | fastest sample |")
        print("| --- | ---: | ---: | ---: |")
        for name, med, mean, fastest in rows:
            print(f"| `{name}` | {fmt(med)} | {fmt(mean)} | {fmt(fastest)} |")
    else:
        print(f"{'benchmark':<46} {'median':>12} {'mean':>12} {'fastest':>12}")
        for name, med, mean, fastest in rows:
            print(f"{name:<46} {fmt(med):>12} {fmt(mean):>12} {fmt(fastest):>12}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
