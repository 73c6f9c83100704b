#!/usr/bin/python3
"""Moduli of the boundary and the contact sums of continued probes, with their fit errors.

Usage: sum_noise.py SERIES.csv...
SERIES.csv: `probe_study --series` output (one row per sample of the fit window). For each
compression, extension and bending probe: the least-squares slope of the through-centres
sigma_11 (sigma_121 for bending) against the imposed measure, from the boundary sums and from
the contact sums, each with its standard error (docs/reproduction.md, "The moduli of the two
sums"). Slopes are in stress per strain (per psi for bending), not normalised.
"""
import csv
import math
import sys


def fit(x, y):
    """Slope and its standard error, sqrt(s^2 / Sxx)."""
    n = len(x)
    mx, my = sum(x) / n, sum(y) / n
    sxx = sum((a - mx) ** 2 for a in x)
    slope = sum((a - mx) * (b - my) for a, b in zip(x, y)) / sxx
    res = [b - my - slope * (a - mx) for a, b in zip(x, y)]
    return slope, math.sqrt(sum(r * r for r in res) / (n - 2) / sxx)


def main():
    for path in sys.argv[1:]:
        rows = list(csv.DictReader(open(path)))
        for kind in ("compression", "extension", "bending"):
            r = [q for q in rows if q["kind"] == kind]
            if len(r) < 3:
                continue
            bend = kind == "bending"
            x = [float(q["psi" if bend else "eps"]) for q in r]
            key = "sigma121_tc" if bend else "sigma11_tc"
            sb, eb = fit(x, [float(q[key]) for q in r])
            sc, ec = fit(x, [float(q[key + "_contact"]) for q in r])
            print(f"{path}: {kind:11s} boundary {sb:+.4g} ± {eb:.2g}  contact {sc:+.4g} ± {ec:.2g}  "
                  f"stderr contact/boundary {ec / eb:.2f}  difference / boundary stderr {(sb - sc) / eb:+.1f}")


if __name__ == "__main__":
    main()
