#!/usr/bin/env python3
"""Does the initial loading's time step change the states it reaches? (docs/benchmarks.md,
"The loading's time step")

Compares the initial-loading curves of two ensembles run from the same packings (the same seeds,
`biaxial.time_step_factor` different), member by member: at each strain the mean of each ensemble
and the mean paired difference with its standard error, for the stress ratio sigma_11 / sigma_22,
the volumetric strain and the coordination number; the steps and the engine's seconds of the
loading from the member records. It reads the curves only, never a modulus.

    loading_step_study.py REFERENCE_DIR OTHER_DIR [--seeds 1-16]

A directory holds initial_loading_seedS.csv (or .csv.gz, as bench/reproduction/results/ keeps
them) and, for the steps, members/seedS.json (or the results' seedS.json.gz).
"""
import argparse
import csv
import gzip
import io
import json
import math
import os

STRAINS = [0.0025, 0.005, 0.0075, 0.01, 0.015, 0.02, 0.03, 0.05, 0.10, 0.15]
COLUMNS = [("stress_ratio", "sigma_11 / sigma_22"), ("volumetric_strain", "volumetric strain"),
           ("coordination", "coordination")]


def open_text(path):
    if os.path.exists(path):
        return open(path)
    if os.path.exists(path + ".gz"):
        return io.TextIOWrapper(gzip.open(path + ".gz"))
    return None


def curve(d, seed):
    f = open_text(os.path.join(d, f"initial_loading_seed{seed}.csv"))
    if f is None:
        return None
    with f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def member(d, seed):
    for p in (os.path.join(d, "members", f"seed{seed}.json"), os.path.join(d, f"seed{seed}.json")):
        f = open_text(p)
        if f is not None:
            with f:
                return json.load(f)
    return None


def at(rows, strain, column):
    """Linear interpolation of `column` at strain_11 = strain (None past the curve's end)."""
    for a, b in zip(rows, rows[1:]):
        if a["strain_11"] <= strain <= b["strain_11"]:
            if b["strain_11"] == a["strain_11"]:
                return a[column]
            t = (strain - a["strain_11"]) / (b["strain_11"] - a["strain_11"])
            return a[column] + t * (b[column] - a[column])
    return None


def mean_se(values):
    n = len(values)
    m = sum(values) / n
    if n < 2:
        return m, float("nan")
    v = sum((x - m) ** 2 for x in values) / (n - 1)
    return m, math.sqrt(v / n)


def median(values):
    v = sorted(values)
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def seeds_of(text):
    out = []
    for part in text.split(","):
        a, _, b = part.partition("-")
        out.extend(range(int(a), int(b or a) + 1))
    return out


PACKING = [("packing: " + k, lambda m, k=k: m["assembly"][k]) for k in ("solid_fraction", "coordination", "pressure", "steps")]
LOADING_END = [("loading's end: " + k, lambda m, k=k: m["biaxial"]["final"][k])
               for k in ("strain_11", "stress_ratio", "volumetric_strain", "coordination")]


def record_table(records, rows):
    """One row per measure of the member records [(reference, other), ...]: each ensemble's mean, the
    difference of the means (unpaired: for members that do not share a packing) and the paired one."""
    print("| | reference | other | difference of the means | other - reference (paired) | members |")
    print("|---|---|---|---|---|---|")
    for label, f in rows:
        va = [f(a) for a, _ in records]
        vb = [f(b) for _, b in records]
        (ma, sa), (mb, sb), (md, sd) = mean_se(va), mean_se(vb), mean_se([y - x for x, y in zip(va, vb)])
        print(f"| {label} | {ma:.6g} ± {sa:.2g} | {mb:.6g} ± {sb:.2g} | {mb - ma:+.3g} ± {math.hypot(sa, sb):.2g} | "
              f"{md:+.3g} ± {sd:.2g} | {len(va)} |")
    print()


def compare_records(args):
    seeds = [s for s in seeds_of(args.seeds) if member(args.reference, s) and member(args.other, s)]
    if not seeds:
        raise SystemExit("no seed has a curve or a member record in both directories")
    records = [(member(args.reference, s), member(args.other, s)) for s in seeds]
    print(f"{len(records)} members (seeds {seeds[0]}-{seeds[-1]}), member records only (no curves)")
    print()
    record_table(records, PACKING + LOADING_END)
    ta = sum(a["profile"]["steps"] for a, _ in records)
    tb = sum(b["profile"]["steps"] for _, b in records)
    print(f"steps to the loading's end, mean: reference {ta / len(records):.0f}, other {tb / len(records):.0f} "
          f"({tb / ta:.3f})")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("reference")
    ap.add_argument("other")
    ap.add_argument("--seeds", default="1-16")
    args = ap.parse_args()
    pairs = []
    for s in seeds_of(args.seeds):
        a, b = curve(args.reference, s), curve(args.other, s)
        if a and b:
            pairs.append((s, a, b))
    if not pairs:
        # Records without their curves (bench/reproduction/results/ keeps none at 4096): the loading's
        # end from each member record, and the packings.
        return compare_records(args)
    same_start = all(a[0] == b[0] for _, a, b in pairs)
    print(f"{len(pairs)} members paired (seeds {pairs[0][0]}-{pairs[-1][0]}); "
          f"{'every pair starts from the same packing (first row identical)' if same_start else 'NOT the same packings'}")
    print()
    for column, label in COLUMNS:
        print(f"| strain | {label}: reference | other | other - reference (paired) | difference of the means | members |")
        print("|---|---|---|---|---|---|")
        for e in STRAINS:
            va, vb, d = [], [], []
            for _, a, b in pairs:
                x, y = at(a, e, column), at(b, e, column)
                if x is not None and y is not None:
                    va.append(x)
                    vb.append(y)
                    d.append(y - x)
            if len(d) < 2:
                continue
            (ma, sa), (mb, sb), (md, sd) = mean_se(va), mean_se(vb), mean_se(d)
            # (unpaired: the two ensembles' means and their combined standard error, for ensembles whose
            # members do not share a packing, e.g. two packing methods)
            print(f"| {100 * e:g} % | {ma:.4f} ± {sa:.4f} | {mb:.4f} ± {sb:.4f} | {md:+.4f} ± {sd:.4f} | "
                  f"{mb - ma:+.4f} ± {math.hypot(sa, sb):.4f} | {len(d)} |")
        print()
    # The saved states' energies (the members' records): the kinetic energy over the contacts'
    # elastic energy (how far from static the state handed to a continued probe is), the body
    # damping's share of the boundary work since the loading began, the energy budget's error.
    measures = [("kinetic / elastic", lambda e: e["kinetic"] / (e["elastic_normal"] + e["elastic_tangential"])),
                ("body damping / boundary work", lambda e: e["body_damping"] / e["boundary_work"]),
                ("energy budget's relative error", lambda e: abs(e["relative_error"]))]
    records = [(member(args.reference, s), member(args.other, s)) for s, _, _ in pairs]
    if all(ma and mb for ma, mb in records):
        print("| state | measure | reference: mean, median | other: mean, median | other / reference, paired (mean ± s.e.) | members |")
        print("|---|---|---|---|---|---|")
        for k, st in enumerate(records[0][0]["states"]):
            for label, f in measures:
                va, vb, r = [], [], []
                for ma, mb in records:
                    ea, eb = ma["states"][k].get("energy_budget"), mb["states"][k].get("energy_budget")
                    if not ea or not eb:
                        continue
                    x, y = f(ea), f(eb)
                    va.append(x)
                    vb.append(y)
                    if x > 0:
                        r.append(y / x)
                if len(r) < 2:
                    continue
                (ma_, _), (mb_, _), (mr, sr) = mean_se(va), mean_se(vb), mean_se(r)
                print(f"| {100 * st['strain']:g} % | {label} | {ma_:.3g}, {median(va):.3g} | {mb_:.3g}, {median(vb):.3g} | "
                      f"{mr:.3f} ± {sr:.3f} | {len(r)} |")
        print()
    # The packings (the members' assembly records): what a packing method must reproduce.
    if all(ma and mb for ma, mb in records):
        record_table(records, PACKING)
    steps = [(a[-1]["step"] - a[0]["step"], b[-1]["step"] - b[0]["step"]) for _, a, b in pairs]
    sa = sum(x for x, _ in steps) / len(steps)
    sb = sum(y for _, y in steps) / len(steps)
    print(f"loading steps, mean: reference {sa:.0f}, other {sb:.0f} ({sb / sa:.3f})")


if __name__ == "__main__":
    main()
