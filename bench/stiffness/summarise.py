#!/usr/bin/env python3
"""Summary of bench/stiffness/compare_dynamic.sh: per member and shape, the stiffness probes'
K_eps (compression) and K_psi (bending) against the relaxed dynamic probes of the same prepared
state, the two tight references' disagreement (the floor), and CPU per probe.

    /usr/bin/python3 bench/stiffness/summarise.py ROOT
"""
import glob
import os
import re
import statistics
import sys

NUM = r"(-?[0-9.]+(?:e[-+]?[0-9]+)?)"


def parse(path):
    out = {}
    for line in open(path):
        m = re.match(r"stiffness (\w+)\s+K_eps " + NUM + r".*K_psi " + NUM + r".*cpu " + NUM + " s", line)
        if m:
            out[("stiffness", m.group(1))] = (float(m.group(2)), float(m.group(3)), float(m.group(4)))
            continue
        m = re.match(r"(compression|extension|bending)\s+steps\s+(\d+)\s+K_eps " + NUM + r".*K_psi " + NUM + r".*cpu " + NUM + " s", line)
        if m:
            out[("dynamic", m.group(1))] = (float(m.group(3)), float(m.group(4)), float(m.group(5)), int(m.group(2)))
    return out


def main(root):
    print("| state | K_eps stiffness | K_eps dynamic a / b / preset | K_psi stiffness | K_psi dynamic a / b / preset "
          "| stiffness - a (K_eps, K_psi) | floor a - b | CPU stiffness / dynamic a (per probe) |")
    print("|---|---|---|---|---|---|---|---|")
    groups = {}
    for d in sorted(glob.glob(os.path.join(root, "*_*"))):
        if not os.path.isdir(d):
            continue
        group = os.path.basename(d)
        for fa in sorted(glob.glob(os.path.join(d, "seed*_a.txt"))):
            seed = os.path.basename(fa)[:-6]
            runs = {r: parse(os.path.join(d, "%s_%s.txt" % (seed, r))) for r in ("a", "b", "preset")
                    if os.path.exists(os.path.join(d, "%s_%s.txt" % (seed, r)))}
            if len(runs) < 3 or any(len(v) < 4 for v in runs.values()):
                continue
            a, b, p = runs["a"], runs["b"], runs["preset"]
            ks, ps = a[("stiffness", "compression")][0], a[("stiffness", "bending")][1]
            kd = [x[("dynamic", "compression")][0] for x in (a, b, p)]
            pd = [x[("dynamic", "bending")][1] for x in (a, b, p)]
            cpu_s = a[("stiffness", "compression")][2] + a[("stiffness", "bending")][2]
            cpu_d = a[("dynamic", "compression")][2] + a[("dynamic", "bending")][2]
            g = groups.setdefault(group, {"err_k": [], "err_p": [], "floor_k": [], "floor_p": [], "ratio": []})
            g["err_k"].append(ks - kd[0]); g["err_p"].append(ps - pd[0])
            g["floor_k"].append(kd[0] - kd[1]); g["floor_p"].append(pd[0] - pd[1])
            g["ratio"].append(cpu_d / cpu_s if cpu_s > 0 else float("nan"))
            print("| %s %s | %.4f | %.4f / %.4f / %.4f | %.4f | %.4f / %.4f / %.4f | %+.4f, %+.4f | %+.5f, %+.5f | %.4f / %.3f s (x%.0f) |" % (
                group, seed, ks, kd[0], kd[1], kd[2], ps, pd[0], pd[1], pd[2], ks - kd[0], ps - pd[0],
                kd[0] - kd[1], pd[0] - pd[1], cpu_s / 2, cpu_d / 2, cpu_d / cpu_s))
    print()
    print("| group | members | median |stiffness - a| K_eps, K_psi | median |a - b| (floor) K_eps, K_psi | median CPU ratio dynamic / stiffness |")
    print("|---|---|---|---|---|")
    for group, g in groups.items():
        med = lambda v: statistics.median([abs(x) for x in v])
        print("| %s | %d | %.4f, %.4f | %.5f, %.5f | %.0f |" % (group, len(g["err_k"]), med(g["err_k"]), med(g["err_p"]),
                                                         med(g["floor_k"]), med(g["floor_p"]), statistics.median(g["ratio"])))


if __name__ == "__main__":
    main(sys.argv[1])
