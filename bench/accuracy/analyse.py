#!/usr/bin/python3
"""Errors, Pareto front, plots and tables of an accuracy_study run (bench/accuracy/run_study.sh).

    /usr/bin/python3 bench/accuracy/analyse.py OUT      # reads OUT/study.csv, writes OUT/*.png, OUT/tables.md

The error of a row is its modulus minus the same assembly's and state's reference row
(axis "reference": dt factor 0.05, ramp 4x slower, tolerance 1e-7; for the loading-rate axis the
reference row of the slowest rate). Errors are aggregated over the assemblies of a group as the
root mean square. The "floor" is the RMS difference between the two equally converged
references (reference_b: dt factor 0.04), i.e. the path sensitivity of the frictional packing.
"""
import csv
import math
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MODULI = ["K_eps_load", "K_eps_unload", "K_psi", "K_theta"]
LABEL = {"K_eps_load": "K_eps load", "K_eps_unload": "K_eps unload", "K_psi": "K_psi", "K_theta": "K_theta"}
AXES = ["dt", "damping", "tolerance", "ramp", "increment", "rate"]
AXIS_TITLE = {
    "dt": "time-step factor",
    "damping": "damping scheme and coefficient",
    "tolerance": "relaxation tolerance (force and moment ratio)",
    "ramp": "probe ramp steps",
    "increment": "probe increment (2000 ramp steps)",
    "rate": "loading rate of the initial compression",
}
DEFAULT = {"dt": "0.1", "damping": "local 0.7", "tolerance": "1e-05", "ramp": "2000", "increment": "0.0001",
           "rate": "2e-05"}


def fnum(x):
    try:
        v = float(x)
    except ValueError:
        return float("nan")
    return v


def group_of(assembly):
    """circle256_s3 -> circle256."""
    return assembly.split("_s")[0]


def rms(values):
    v = [x for x in values if not math.isnan(x)]
    return math.sqrt(sum(x * x for x in v) / len(v)) if v else float("nan")


def mean(values):
    v = [x for x in values if not math.isnan(x)]
    return sum(v) / len(v) if v else float("nan")


def median(values):
    v = sorted(x for x in values if not math.isnan(x))
    if not v:
        return float("nan")
    k = len(v) // 2
    return v[k] if len(v) % 2 else 0.5 * (v[k - 1] + v[k])


def load(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k in MODULI + ["max_sum_mismatch", "cpu_flexible", "cpu_probes", "strain", "increment", "loading_rate"]:
            r[k] = fnum(r[k])
        for k in ["steps_flexible", "steps_probes"]:
            r[k] = int(r[k])
        r["ok"] = r["ok"] == "1"
        r["converged"] = r["converged"] == "1"
        r["cpu"] = r["cpu_flexible"] + r["cpu_probes"]
        r["steps"] = r["steps_flexible"] + r["steps_probes"]
        r["group"] = group_of(r["assembly"])
    return rows


def errors(rows):
    """Adds err_<modulus> to every row that has a reference."""
    # The default row of a state that also has a loading-rate axis is that axis's 2e-5 point,
    # measured against the slowest rate's reference.
    has_rate = {(r["assembly"], r["strain"]) for r in rows if r["axis"] == "rate_reference"}
    for r in [r for r in rows if r["axis"] == "default" and (r["assembly"], r["strain"]) in has_rate]:
        q = dict(r)
        q["axis"], q["value"] = "rate", DEFAULT["rate"]
        rows.append(q)
    ref = {}
    for r in rows:
        if r["axis"] in ("reference", "rate_reference") and r["ok"]:
            ref[(r["assembly"], r["strain"], r["axis"])] = r
    for r in rows:
        key = "rate_reference" if r["axis"] == "rate" else "reference"
        base = ref.get((r["assembly"], r["strain"], key))
        for m in MODULI:
            r["err_" + m] = (r[m] - base[m]) if (base and r["ok"]) else float("nan")
        r["err_max"] = max(abs(r["err_" + m]) for m in MODULI[:3]) if base and r["ok"] else float("nan")


def aggregate(rows, group, strain):
    """(axis, value) -> summary over the group's assemblies at that strain."""
    cells = defaultdict(list)
    for r in rows:
        if r["group"] == group and abs(r["strain"] - strain) < 1e-9:
            cells[(r["axis"], r["value"])].append(r)
    out = {}
    for key, rs in cells.items():
        s = {"n": len(rs), "ok": sum(r["ok"] for r in rs), "converged": sum(r["converged"] for r in rs),
             "cpu": mean([r["cpu"] for r in rs if r["ok"]]), "steps": mean([r["steps"] for r in rs if r["ok"]]),
             "mismatch": max([r["max_sum_mismatch"] for r in rs if r["ok"]] or [float("nan")]),
             "err_max": rms([r["err_max"] for r in rs]),
             # The typical error: a member's bending or loading response can flip between two
             # outcomes (a slip event or not) with any change of the numerical path, which
             # dominates the RMS; the median |dK| is what most members see.
             "med_max": median([r["err_max"] for r in rs])}
        for m in MODULI:
            s["err_" + m] = rms([r["err_" + m] for r in rs])
            s["med_" + m] = median([abs(r["err_" + m]) for r in rs])
            s[m] = mean([r[m] for r in rs])
            # Signed mean error over the assemblies and its standard error: the bias an ensemble
            # average would carry (the scatter about it averages out like sampling noise).
            d = [r["err_" + m] for r in rs if not math.isnan(r["err_" + m])]
            s["bias_" + m] = mean(d)
            s["bias_se_" + m] = (math.sqrt(sum((x - s["bias_" + m]) ** 2 for x in d) / (len(d) - 1) / len(d))
                                 if len(d) > 1 else float("nan"))
        out[key] = s
    return out


def axis_points(agg, axis):
    """The axis's points in factor order, the default row included where it belongs."""
    pts = [(v, s) for (a, v), s in agg.items() if a == axis]
    if axis != "rate" and ("default", "default") in agg:
        pts.append((DEFAULT[axis], agg[("default", "default")]))

    def order(p):
        v = p[0]
        if axis == "damping":
            style, c = v.split()
            return (style, float(c))
        return ("", float(v))

    return sorted({v: (v, s) for v, s in pts}.values(), key=order)


def pareto(points):
    """Non-dominated (cpu, err) points, cheapest first."""
    pts = sorted([p for p in points if not math.isnan(p[1]) and not math.isnan(p[2])], key=lambda p: (p[1], p[2]))
    front, best = [], float("inf")
    for p in pts:
        if p[2] < best:
            front.append(p)
            best = p[2]
    return front


def fmt(x, digits=3):
    if isinstance(x, float) and math.isnan(x):
        return "-"
    if isinstance(x, float):
        if x == 0:
            return "0"
        if abs(x) < 1e-3 or abs(x) >= 1e4:
            return f"{x:.1e}"
        return f"{x:.{digits}g}"
    return str(x)


def bias(s, m):
    b, se = s["bias_" + m], s["bias_se_" + m]
    if math.isnan(b):
        return "-"
    return f"{b:+.3f}" + ("" if math.isnan(se) else f" ± {se:.3f}")


def plot_group(rows_agg, group, strain, out_png, floor):
    fig, axs = plt.subplots(2, 2, figsize=(11, 8.5), sharex=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for mi, m in enumerate(MODULI):
        ax = axs[mi // 2][mi % 2]
        for ai, axis in enumerate(AXES):
            pts = axis_points(rows_agg, axis)
            if axis == "rate" or not pts:
                continue
            xs = [s["cpu"] for _, s in pts]
            ys = [max(s["med_" + m], 1e-6) for _, s in pts]
            if axis == "damping":
                for style, marker in (("local", "o-"), ("viscous", "s--")):
                    sel = [(x, y, v) for (v, _), x, y in zip(pts, xs, ys) if v.startswith(style)]
                    ax.plot([p[0] for p in sel], [p[1] for p in sel], marker, color=colours[ai], ms=4,
                            label=f"damping ({style})" if mi == 0 else None)
                    for x, y, v in sel:
                        ax.annotate(v.split()[1], (x, y), fontsize=6, color=colours[ai])
                continue
            ax.plot(xs, ys, "o-", color=colours[ai], ms=4, label=AXIS_TITLE[axis] if mi == 0 else None)
            for (v, _), x, y in zip(pts, xs, ys):
                ax.annotate(v, (x, y), fontsize=6, color=colours[ai])
        d = rows_agg.get(("default", "default"))
        if d:
            ax.plot([d["cpu"]], [max(d["med_" + m], 1e-6)], "k*", ms=12, label="preset default" if mi == 0 else None)
        if not math.isnan(floor.get(m, float("nan"))):
            ax.axhline(max(floor[m], 1e-6), color="grey", ls=":", label="floor (median, two references)" if mi == 0 else None)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(f"{LABEL[m]}: median |dK| vs reference")
        ax.grid(True, which="both", alpha=0.3)
        if mi >= 2:
            ax.set_xlabel("CPU seconds per state (conversion + relaxation + 3 probes)")
    fig.legend(loc="lower center", ncol=4, fontsize=8)
    fig.suptitle(f"{group} at {strain * 100:.0f} % strain: run time against error "
                 f"(one factor at a time around the defaults)")
    fig.tight_layout(rect=(0, 0.07, 1, 0.96))
    fig.savefig(out_png, dpi=110)
    plt.close(fig)


def main(out):
    rows = load(os.path.join(out, "study.csv"))
    md = []
    md.append(f"Rows: {len(rows)}, failed: {sum(not r['ok'] for r in rows)}, "
              f"not converged: {sum(r['ok'] and not r['converged'] for r in rows)}; "
              f"total CPU {sum(r['cpu'] for r in rows):.0f} s of measured rows.\n")
    errors(rows)
    groups = sorted({(r["group"], r["strain"]) for r in rows})
    for group, strain in groups:
        agg = aggregate(rows, group, strain)
        n_asm = len({r["assembly"] for r in rows if r["group"] == group and abs(r["strain"] - strain) < 1e-9})
        floor_rows = [r for r in rows if r["group"] == group and abs(r["strain"] - strain) < 1e-9
                      and r["axis"] == "reference_b"]
        floor = {m: rms([r["err_" + m] for r in floor_rows]) for m in MODULI}
        floor["err_max"] = rms([r["err_max"] for r in floor_rows])
        floor_med = {m: median([abs(r["err_" + m]) for r in floor_rows]) for m in MODULI}
        ref = agg.get(("reference", "ref"))
        md.append(f"\n### {group}, {strain * 100:.0f} % strain ({n_asm} assemblies)\n")
        if ref:
            md.append(f"Reference (mean over assemblies): K_eps load {fmt(ref['K_eps_load'])}, unload "
                      f"{fmt(ref['K_eps_unload'])}, K_psi {fmt(ref['K_psi'])}, K_theta {fmt(ref['K_theta'])}; "
                      f"{fmt(ref['cpu'])} CPU s and {fmt(ref['steps'], 4)} steps per state. Floor (RMS difference of "
                      f"the two references): load {fmt(floor['K_eps_load'])}, unload {fmt(floor['K_eps_unload'])}, "
                      f"K_psi {fmt(floor['K_psi'])}, K_theta {fmt(floor['K_theta'])}; median |difference|: load "
                      f"{fmt(floor_med['K_eps_load'])}, unload {fmt(floor_med['K_eps_unload'])}, K_psi "
                      f"{fmt(floor_med['K_psi'])}, K_theta {fmt(floor_med['K_theta'])}.\n")
        md.append("| factor | value | CPU s/state | steps/state | RMS dK_load | RMS dK_unload | RMS dK_psi | "
                  "RMS dK_theta | median max(dK) | bias K_load | bias K_unload | bias K_psi | max sum mismatch | converged |")
        md.append("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        cand = []
        for axis in ["default"] + AXES + ["increment_rate", "increment_ref", "reference_b"]:
            if axis == "default":
                pts = [("default", agg[("default", "default")])] if ("default", "default") in agg else []
            elif axis in ("increment_rate", "increment_ref", "reference_b"):
                pts = sorted([(v, s) for (a, v), s in agg.items() if a == axis], key=lambda p: float(p[0])
                             if axis != "reference_b" else 0)
            else:
                pts = [(v, s) for v, s in axis_points(agg, axis) if axis == "rate" or v != DEFAULT[axis]]
            for v, s in pts:
                md.append(f"| {axis} | {v} | {fmt(s['cpu'])} | {fmt(s['steps'], 4)} | {fmt(s['err_K_eps_load'])} | "
                          f"{fmt(s['err_K_eps_unload'])} | {fmt(s['err_K_psi'])} | {fmt(s['err_K_theta'])} | "
                          f"{fmt(s['med_max'])} | {bias(s, 'K_eps_load')} | {bias(s, 'K_eps_unload')} | {bias(s, 'K_psi')} | "
                          f"{fmt(s['mismatch'])} | {s['converged']}/{s['n']} |")
                if axis in ("default", "dt", "damping", "tolerance", "ramp"):
                    cand.append((f"{axis} {v}", s["cpu"], s["err_max"], s["med_max"]))
        # The compact table of docs/benchmarks.md: CPU relative to the default and the errors that
        # matter (typical, RMS, ensemble bias).
        d0 = agg.get(("default", "default"))
        if d0:
            cm = ["| factor | value | CPU / default | median max abs(dK) | RMS dK_load | RMS dK_psi | bias K_load | "
                  "bias K_psi | sum mismatch | relaxed |", "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
            for axis in ["default", "dt", "damping", "tolerance", "ramp", "rate", "reference_b"]:
                if axis == "default":
                    pts = [("(0.1, local 0.7, 1e-5, 2000)", d0)]
                elif axis == "reference_b":
                    pts = [(v, x) for (a, v), x in agg.items() if a == axis]
                else:
                    pts = [(v, x) for v, x in axis_points(agg, axis) if axis == "rate" or v != DEFAULT[axis]]
                for v, x in pts:
                    cm.append(f"| {axis} | {v} | {x['cpu'] / d0['cpu']:.2f} | {fmt(x['med_max'])} | "
                              f"{fmt(x['err_K_eps_load'])} | {fmt(x['err_K_psi'])} | {bias(x, 'K_eps_load')} | "
                              f"{bias(x, 'K_psi')} | {fmt(x['mismatch'])} | {x['converged']}/{x['n']} |")
            with open(os.path.join(out, f"compact_{group}_{strain * 100:.0f}pct.md"), "w") as f:
                f.write(f"{n_asm} assemblies; default {fmt(d0['cpu'])} CPU s per state\n\n" + "\n".join(cm) + "\n")
        front = pareto([(n, c, e) for n, c, e, _ in cand])
        md.append("\nPareto front (CPU against the largest RMS error of K_load, K_unload, K_psi): " +
                  ", ".join(f"{name} ({fmt(c)} s, {fmt(e)})" for name, c, e in front) + "\n")
        front = pareto([(n, c, e) for n, c, _, e in cand])
        md.append("\nPareto front (CPU against the median over assemblies of the largest |dK|): " +
                  ", ".join(f"{name} ({fmt(c)} s, {fmt(e)})" for name, c, e in front) + "\n")
        if ("increment", "0.004") in agg or ("rate", "1e-05") in agg:
            pass
        plot_group(agg, group, strain, os.path.join(out, f"accuracy_{group}_{strain * 100:.0f}pct.png"), floor_med)

    # Moduli against the probe increment (docs/reproduction.md's open question at 15 %).
    circle = [(g, s) for g, s in groups if g.startswith("circle")]
    if circle:
        fig, axs = plt.subplots(1, len(circle), figsize=(5 * len(circle), 4.2), squeeze=False)
        for k, (group, strain) in enumerate(circle):
            ax = axs[0][k]
            agg = aggregate(rows, group, strain)
            for axis, style, lab in (("increment", "o-", "2000 ramp steps"), ("increment_rate", "s--", "default rate"),
                                     ("increment_ref", "^:", "reference settings")):
                pts = sorted([(float(v), s) for (a, v), s in agg.items() if a == axis], key=lambda p: p[0])
                base = agg.get(("default", "default") if axis != "increment_ref" else ("reference", "ref"))
                if base:
                    pts = sorted(pts + [(1e-4, base)], key=lambda p: p[0])
                for m, c in (("K_eps_load", "C0"), ("K_eps_unload", "C1"), ("K_psi", "C2")):
                    ax.plot([p[0] for p in pts], [p[1][m] for p in pts], style, color=c, ms=4,
                            label=f"{LABEL[m]}, {lab}")
            ax.set_xscale("log")
            ax.set_xlabel("probe increment |d eps_11|")
            ax.set_ylabel("modulus (mean over assemblies)")
            ax.set_title(f"{group} at {strain * 100:.0f} %")
            ax.grid(True, which="both", alpha=0.3)
        axs[0][0].legend(fontsize=6)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "accuracy_increment.png"), dpi=110)
        plt.close(fig)

    # Error against the boundary/contact-sum mismatch.
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for group in sorted({g for g, _ in groups}):
        sel = [r for r in rows if r["group"] == group and r["ok"] and not math.isnan(r["err_max"])
               and r["axis"] not in ("increment", "increment_rate", "increment_ref", "reference")]
        ax.scatter([max(r["max_sum_mismatch"], 1e-9) for r in sel], [max(r["err_max"], 1e-6) for r in sel], s=8,
                   label=group)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("largest boundary/contact-sum mismatch (Eqs. 5-8)")
    ax.set_ylabel("largest |dK| of K_load, K_unload, K_psi")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "accuracy_mismatch.png"), dpi=110)
    plt.close(fig)

    # Loading rate: CPU of the initial compression (cached .cpu files: seconds and steps to 15 %).
    cache = os.path.join(out, "cache")
    if os.path.isdir(cache):
        md.append("\n### Initial compression: CPU per run (to the largest saved strain)\n")
        md.append("| assembly | loading rate | CPU s |")
        md.append("|---|---|---:|")
        for f in sorted(os.listdir(cache)):
            if f.endswith(".cpu"):
                name, rate = f[:-4].split("_rate")
                cpu, steps = open(os.path.join(cache, f)).read().split()
                md.append(f"| {name} | {rate} | {float(cpu):.1f} |")
    with open(os.path.join(out, "tables.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
