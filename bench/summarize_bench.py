#!/usr/bin/env python3
"""Summarize granbend_bench JSON output (run with --benchmark_repetitions=R
--benchmark_out=FILE --benchmark_out_format=json) as Markdown tables.

    python3 bench/summarize_bench.py FILE [FILE ...]

Several files (passes at different times) are pooled: the median and the range
are taken over every repetition of every file. Standard library only.
"""
import json
import statistics
import sys
from collections import defaultdict


def main(paths):
    runs = defaultdict(list)  # name -> list of iteration runs
    medians = defaultdict(list)  # name -> aggregate medians (files written with report_aggregates_only)
    context = None
    for path in paths:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
        context = context or data.get("context", {})
        for b in data["benchmarks"]:
            if b.get("run_type") == "aggregate":
                if b.get("aggregate_name") == "median":
                    medians[b["run_name"]].append(b)
                continue
            runs[b.get("run_name", b["name"])].append(b)
    for name, entries in medians.items():
        runs.setdefault(name, entries)  # no raw repetitions: use the medians

    def med(name, key):
        vals = [r[key] for r in runs[name] if key in r]
        return statistics.median(vals) if vals else float("nan")

    def rng(name, key):
        vals = [r[key] for r in runs[name] if key in r]
        return (min(vals), max(vals)) if vals else (float("nan"), float("nan"))

    shapes, sizes = [], []
    for name in runs:
        kind, shape, n = name.split("/")
        if shape not in shapes:
            shapes.append(shape)
        if int(n) not in sizes:
            sizes.append(int(n))
    sizes.sort()
    order = {"circle": 0, "oval": 1, "nobby": 2}
    shapes.sort(key=lambda s: order.get(s, 99))

    if context:
        print(f"context: date {context.get('date')}, host {context.get('host_name')}, "
              f"{context.get('num_cpus')} CPUs at {context.get('mhz_per_cpu')} MHz, "
              f"load {context.get('load_avg')}, files {len(paths)}")
        print()
    print("BM_Step (timers off): ns per particle-step, median of all repetitions [min - max]")
    print()
    print("| shape | N | ns/particle-step | contacts/particle | Z = 2C/N | pairs/particle | reps |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for shape in shapes:
        for n in sizes:
            name = f"BM_Step/{shape}/{n}"
            if name not in runs:
                continue
            lo, hi = rng(name, "ns_per_particle_step")
            print(f"| {shape} | {n} | **{med(name, 'ns_per_particle_step'):.1f}** [{lo:.1f} - {hi:.1f}] | "
                  f"{med(name, 'contacts_per_particle'):.3f} | {med(name, 'coordination'):.3f} | "
                  f"{med(name, 'pairs_per_particle'):.3f} | {len(runs[name])} |")
    print()
    print("BM_Stage (timers on, the engine default): ns per particle-step by stage, medians")
    print()
    stages = ["pairs", "geometry", "collide", "integrate", "checks"]
    print("| shape | N | total | " + " | ".join(stages) + " | collide share |")
    print("| --- | ---: | ---: | " + " | ".join("---:" for _ in stages) + " | ---: |")
    for shape in shapes:
        for n in sizes:
            name = f"BM_Stage/{shape}/{n}"
            if name not in runs:
                continue
            cells = " | ".join(f"{med(name, s + '_ns'):.1f}" for s in stages)
            print(f"| {shape} | {n} | {med(name, 'ns_per_particle_step'):.1f} | {cells} | "
                  f"{100 * med(name, 'collide_share'):.0f}% |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
