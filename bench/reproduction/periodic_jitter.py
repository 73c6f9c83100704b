#!/usr/bin/python3
"""How much the periodic loading's stress ratio moves over a reload's strain.

For each member's initial loading (ROOT/initial_loading_seed*.csv) and each strain eps of a probed
state, sigma_11/sigma_22 at eps + delta over its value at eps (linear interpolation in the record):
the spread that the continued probes' starts inherit from the loading itself (docs/reproduction.md,
"Start of the probes").

Usage: periodic_jitter.py ROOT [ROOT ...] [--delta 2e-3] [--strains 0.01,0.02,0.10]
"""
import argparse
import csv
import glob
import os
import statistics as st


def load(path):
    with open(path) as fh:
        return [(float(r["strain_11"]), float(r["stress_ratio"])) for r in csv.DictReader(fh)]


def at(curve, g):
    for (e0, s0), (e1, s1) in zip(curve, curve[1:]):
        if e0 <= g <= e1:
            return s0 + (s1 - s0) * (g - e0) / (e1 - e0) if e1 > e0 else s0
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("roots", nargs="+")
    ap.add_argument("--delta", type=float, default=2e-3, help="the reload's strain")
    ap.add_argument("--strains", default="0.01,0.02,0.10")
    a = ap.parse_args()
    for root in a.roots:
        curves = [load(f) for f in sorted(glob.glob(os.path.join(root, "initial_loading_seed*.csv")))]
        for eps in (float(x) for x in a.strains.split(",")):
            r = []
            for c in curves:
                x, y = at(c, eps), at(c, eps + a.delta)
                if x and y:
                    r.append(y / x)
            if r:
                print(f"{os.path.basename(root.rstrip('/'))} {100 * eps:g} %: ratio(eps + {a.delta:g}) / ratio(eps) "
                      f"{min(r):.3f}-{max(r):.3f}, median {st.median(r):.3f}, beyond 5 %: {sum(abs(v - 1) > 0.05 for v in r)} of {len(r)}")


if __name__ == "__main__":
    main()
