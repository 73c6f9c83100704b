#!/usr/bin/python3
"""Tables 1-4 of Kuhn & Chang beside granbend's, and the initial loading curve.

Usage: make_report.py RESULTS_ROOT > tables.md
RESULTS_ROOT holds output directories named <shape>_<particles> (from
`granbend-gui --headless --preset presets/paper/<shape>_<particles>.json --out ROOT/<shape>_<particles>`).
Writes ROOT/initial_loading.png (needs python3-matplotlib) and prints Markdown tables.
"""
import csv
import glob
import json
import os
import sys

# The paper's values (Tables 1-4), for comparison only.
PAPER_T1 = {  # shape -> strain% -> (K_load, K_unload), 1024 particles
    "circle": {0: (0.855, 0.855), 1: (0.181, 0.425), 2: (0.173, 0.335), 15: (0.003, 0.212)},
    "oval": {0: (1.550, 1.550), 1: (0.823, 1.067), 2: (0.715, 0.695), 15: (0.057, 0.438)},
    "nobby": {0: (1.095, 1.095), 1: (0.119, 0.958), 2: (0.052, 0.867), 15: (0.046, 0.476)},
}
PAPER_T2 = {  # shape -> size -> (K_load, K_unload) at 1 %
    "circle": {256: (0.280, 0.542), 1024: (0.181, 0.425), 4096: (0.107, 0.396)},
    "oval": {256: (0.953, 1.072), 1024: (0.823, 1.067), 4096: (0.585, 1.102)},
    "nobby": {256: (0.117, 1.106), 1024: (0.119, 0.958), 4096: (0.110, 0.884)},
}
PAPER_T3 = {  # shape -> strain% -> (mean K_eps, K_psi), 1024 particles
    "circle": {0: (0.855, 0.806), 1: (0.303, 0.547), 2: (0.254, 0.398), 15: (0.107, 0.284)},
    "oval": {0: (1.550, 1.554), 1: (0.945, 1.215), 2: (0.704, 0.756), 15: (0.248, 0.427)},
    "nobby": {0: (1.095, 1.035), 1: (0.538, 0.720), 2: (0.459, 0.777), 15: (0.261, 0.367)},
}
PAPER_T4 = {  # shape -> size -> (mean K_eps, K_psi) at 1 %
    "circle": {256: (0.411, 0.675), 1024: (0.303, 0.547), 4096: (0.252, 0.444)},
    "oval": {256: (1.012, 1.334), 1024: (0.945, 1.215), 4096: (0.843, 1.087)},
    "nobby": {256: (0.612, 0.832), 1024: (0.538, 0.720), 4096: (0.497, 0.673)},
}
SHAPES = ["circle", "oval", "nobby"]


def load(root):
    runs = {}
    for d in sorted(glob.glob(os.path.join(root, "*_*"))):
        f = os.path.join(d, "results.json")
        if not os.path.isfile(f):
            continue
        shape, n = os.path.basename(d).rsplit("_", 1)
        runs[(shape, int(n))] = json.load(open(f))
    return runs


def stat(m, key):
    s = m.get(key)
    if not s or s.get("mean") is None:
        return "n/a"
    if s.get("n", 0) < 2:
        return f"{s['mean']:.3f} (one member: no error bar)"
    return f"{s['mean']:.3f} ± {s['stderr']:.3f}"


def state(r, strain_percent):
    for s in r["by_state"]:
        if abs(100 * s["strain"] - strain_percent) < 1e-6:
            return s["moduli"]
    return None


def seconds(r):
    return sum(m.get("wall_seconds", 0) for m in r["members"] if "error" not in m)


def table_by_strain(runs, paper, keys, header):
    out = [header, "|---|---|---|---|---|---|---|"]
    for shape in SHAPES:
        r = runs.get((shape, 1024))
        for strain, ref in paper[shape].items():
            m = state(r, strain) if r else None
            n = m[keys[0]]["n"] if m and keys[0] in m else 0
            ours = [stat(m, k) if m else "not run" for k in keys]
            out.append(f"| {shape} | {strain} % | {ref[0]:.3f} | {ours[0]} | {ref[1]:.3f} | {ours[1]} | {n} |")
    return "\n".join(out)


def table_by_size(runs, paper, keys, header):
    out = [header, "|---|---|---|---|---|---|---|"]
    for shape in SHAPES:
        for size, ref in paper[shape].items():
            r = runs.get((shape, size))
            m = state(r, 1) if r else None
            n = m[keys[0]]["n"] if m and keys[0] in m else 0
            ours = [stat(m, k) if m else "not run" for k in keys]
            out.append(f"| {shape} | {size} | {ref[0]:.3f} | {ours[0]} | {ref[1]:.3f} | {ours[1]} | {n} |")
    return "\n".join(out)


def plot_curves(root, runs):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    colours = {"circle": "tab:blue", "oval": "tab:orange", "nobby": "tab:green"}
    for (shape, n), r in sorted(runs.items()):
        if n != 1024:
            continue
        for k, m in enumerate(r["members"]):
            if "biaxial" not in m:
                continue
            rows = list(csv.DictReader(open(os.path.join(root, f"{shape}_{n}", m["biaxial"]["curve"]))))
            e = [100 * float(x["strain_11"]) for x in rows]
            a1.plot(e, [float(x["stress_ratio"]) for x in rows], color=colours[shape], lw=0.8, alpha=0.5,
                    label=shape if k == 0 else None)
            a2.plot(e, [100 * float(x["volumetric_strain"]) for x in rows], color=colours[shape], lw=0.8, alpha=0.5,
                    label=shape if k == 0 else None)
    for s in (1, 2, 15):
        for ax in (a1, a2):
            ax.axvline(s, color="grey", lw=0.5, ls=":")
    a1.set_xlabel("strain $-\\varepsilon_{11}$ (%)")
    a1.set_ylabel("stress ratio $\\sigma_{11}/\\sigma_{22}$")
    a2.set_xlabel("strain $-\\varepsilon_{11}$ (%)")
    a2.set_ylabel("volumetric strain (%), contraction positive")
    a1.legend()
    a1.set_title("Initial biaxial compression, 1024 particles")
    fig.tight_layout()
    path = os.path.join(root, "initial_loading.png")
    fig.savefig(path, dpi=110)
    return path


def main():
    root = sys.argv[1]
    runs = load(root)
    print(table_by_strain(runs, PAPER_T1, ["K_eps_load", "K_eps_unload"],
                          "| shape | strain | paper K_load | granbend K_load | paper K_unload | granbend K_unload | n |"))
    print()
    print(table_by_size(runs, PAPER_T2, ["K_eps_load", "K_eps_unload"],
                        "| shape | size | paper K_load | granbend K_load | paper K_unload | granbend K_unload | n |"))
    print()
    print(table_by_strain(runs, PAPER_T3, ["K_eps_mean", "K_psi"],
                          "| shape | strain | paper mean K_eps | granbend mean K_eps | paper K_psi | granbend K_psi | n |"))
    print()
    print(table_by_size(runs, PAPER_T4, ["K_eps_mean", "K_psi"],
                        "| shape | size | paper mean K_eps | granbend mean K_eps | paper K_psi | granbend K_psi | n |"))
    print()
    print("| run | members | K_theta (through centres), by strain | largest sum mismatch | wall time per member |")
    print("|---|---|---|---|---|")
    for (shape, n), r in sorted(runs.items()):
        kt = ", ".join(f"{100 * s['strain']:g} %: {stat(s['moduli'], 'K_theta')}" for s in r["by_state"])
        print(f"| {shape} {n} | {r['members_finished']} | {kt} | {r['checks']['max_sum_mismatch']:.1e} | "
              f"{seconds(r) / max(1, r['members_finished']):.0f} s |")
    print()
    print("| run | strain | K_psi / mean K_eps (through centres) | same, encompassing | K_mu (Eq. 7 as written) | "
          "measured theta_3,1 / imposed | RVE particles |")
    print("|---|---|---|---|---|---|---|")
    for (shape, n), r in sorted(runs.items()):
        for s in r["by_state"]:
            m = s["moduli"]
            def ratio(a, b):
                if not m.get(a) or not m.get(b) or m[a]["mean"] is None or m[b]["mean"] is None:
                    return "n/a"
                return f"{m[a]['mean'] / m[b]['mean']:.2f}"
            rve = [st["flexible"]["rve"]["members"] for mem in r["members"] if "error" not in mem
                   for st in mem["states"] if "flexible" in st and abs(st["strain"] - s["strain"]) < 1e-9]
            parts = [st["flexible"]["conversion"]["particles"] for mem in r["members"] if "error" not in mem
                     for st in mem["states"] if "flexible" in st and abs(st["strain"] - s["strain"]) < 1e-9]
            print(f"| {shape} {n} | {100 * s['strain']:g} % | {ratio('K_psi', 'K_eps_mean')} | "
                  f"{ratio('K_psi@encompassing', 'K_eps_mean@encompassing')} | {stat(m, 'K_mu')} | "
                  f"{stat(m, 'theta_31_over_minus_psi')} | "
                  f"{sum(rve) / max(1, len(rve)):.0f} of {sum(parts) / max(1, len(parts)):.0f} |")
    png = plot_curves(root, runs)
    if png:
        print(f"\n(curve written to {png})")


if __name__ == "__main__":
    main()
