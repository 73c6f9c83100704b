#!/usr/bin/python3
"""How the peak of the initial loading and the 0 % modulus depend on the particle template.

The paper gives the nobbies' recipe (five satellites around a central circle, one to three
contacts between neighbours) but no sizes; this study measures, for each template of a grid,
the strain and the stress ratio at the peak of the ensemble's mean loading curve and the 0 %
moduli (continued and relaxed probes), so that the template can be chosen by the paper's peak
strain and 0 % modulus (docs/reproduction.md, "Nobby template"). It never looks at the other
moduli.

The same for one preset key of the protocol instead of the template (`--vary`), e.g. the
packing's density (`assembly.compaction_friction`) or the loading rate (`biaxial.strain_rate`):
what sets the peak besides the outline (docs/reproduction.md, "Circles' and ovals' peaks").

Usage:
  shape_templates.py run ROOT [--shape nobby] [--count 1024] [--members 4] [--grid rho:d,...]
  shape_templates.py run ROOT --shape oval --count 256 --vary assembly.compaction_friction=0,0.1,0.3
  shape_templates.py report ROOT
`run` writes one preset per template (or value) under ROOT/presets and runs it with granbend-gui
(resumable); `report` prints one Markdown row per template, with the packings' mean solid
fraction and coordination.
"""
import argparse
import csv
import glob
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
TOP = os.path.dirname(os.path.dirname(HERE))
GUI = os.environ.get("GRANBEND_GUI") or os.path.join(TOP, "build", "release", "app", "granbend-gui")
DEFAULT_GRID = {
    "nobby": ["0.3:0.8", "0.3:1.0", "0.4:0.8", "0.4:1.0", "0.4:1.15", "0.5:0.9", "0.5:1.0", "0.5:1.15"],
    "oval": ["1.3:1.0"],  # aspect : end_radius_factor
    "circle": ["-:-"],
}


def preset(shape, template, count, members, base, states=None):
    with open(os.path.join(TOP, "presets", "paper", f"{shape}_1024.json")) as f:
        p = json.load(f)
    a, b = template.split(":")
    p["name"] = f"template_{shape}_{template.replace(':', '_')}"
    p["ensemble"] = members
    p["assembly"]["count"] = count
    if shape == "nobby":
        p["shapes"] = {"nobby": {"satellite_radius_ratio": float(a), "satellite_distance_ratio": float(b)}}
    elif shape == "oval":
        p["shapes"] = {"oval": {"aspect_ratio": float(a), "end_radius_factor": float(b)}}
    # The peak needs the loading curve up to `base`; `states` probes other states instead.
    p["biaxial"]["save_strains"] = states if states else [0.0, base]
    p["probes"]["compare_with"] = ["relaxed"]
    p["output"] = {"export_csv": False, "save_states": False}
    return p


def set_key(p, dotted, value):
    *parents, leaf = dotted.split(".")
    for k in parents:
        p = p.setdefault(k, {})
    p[leaf] = value


def variants(args):
    """(template, key, value) per preset to run: the grid's templates, or one template and --vary's values."""
    if not args.vary:
        return [(t, None, None) for t in (args.grid.split(",") if args.grid else DEFAULT_GRID[args.shape])]
    key, values = args.vary.split("=", 1)
    template = args.grid.split(",")[0] if args.grid else DEFAULT_GRID[args.shape][0]
    def value(v):
        try:
            return float(v)
        except ValueError:
            return v  # a choice, e.g. assembly.relaxation=damped,fire
    return [(template, key, value(v)) for v in values.split(",")]


def run(args):
    os.makedirs(os.path.join(args.root, "presets"), exist_ok=True)
    for t, key, value in variants(args):
        states = [float(x) for x in args.states.split(",")] if args.states else None
        p = preset(args.shape, t, args.count, args.members, args.strain, states)
        if key:
            set_key(p, key, value)
            p["name"] += f"_{key.split('.')[-1]}_{value:g}" if isinstance(value, float) else f"_{key.split('.')[-1]}_{value}"
        path = os.path.join(args.root, "presets", p["name"] + ".json")
        with open(path, "w") as f:
            json.dump(p, f, indent=2)
        out = os.path.join(args.root, p["name"])
        print(f"{p['name']}: running", file=sys.stderr, flush=True)
        subprocess.run([GUI, "--headless", "-q", "--resume", "--threads", str(args.threads), "--preset", path, "--out", out],
                       check=False)


def mean_curve(d, step=0.0005, smooth=5):
    curves = []
    for f in sorted(glob.glob(os.path.join(d, "initial_loading_seed*.csv"))):
        with open(f) as fh:
            curves.append([(float(r["strain_11"]), float(r["stress_ratio"])) for r in csv.DictReader(fh)])
    if not curves:
        return []
    top = min(c[-1][0] for c in curves)
    grid = [step * i for i in range(int(top / step) + 1)]
    mean = []
    for g in grid:
        vals = []
        for c in curves:
            # Linear interpolation in the member's record.
            for (e0, s0), (e1, s1) in zip(c, c[1:]):
                if e0 <= g <= e1:
                    vals.append(s0 + (s1 - s0) * (g - e0) / (e1 - e0) if e1 > e0 else s0)
                    break
        if len(vals) == len(curves):
            mean.append((g, sum(vals) / len(vals)))
    # Moving average over `smooth` grid points each side: the members' curves are jagged.
    out = []
    for i in range(len(mean)):
        w = mean[max(0, i - smooth): i + smooth + 1]
        out.append((mean[i][0], sum(v for _, v in w) / len(w)))
    return out


def report(args):
    print(f"| template | members | packing steps | solid fraction | coordination | peak strain | peak stress ratio | K_eps {100 * args.at:g} % load (continued) | unload | load (relaxed) | unload |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for d in sorted(glob.glob(os.path.join(args.root, "template_*"))):
        if not os.path.isfile(os.path.join(d, "results.json")):
            continue
        with open(os.path.join(d, "results.json")) as f:
            r = json.load(f)
        curve = mean_curve(d)
        peak = max(curve, key=lambda t: t[1]) if curve else (float("nan"), float("nan"))
        m0 = next((s["moduli"] for s in r["by_state"] if abs(s["strain"] - args.at) < 1e-12), {})

        def cell(key):
            s = m0.get(key, {})
            return f"{s['mean']:.3f} ± {s['stderr']:.3f}" if s.get("mean") is not None else "n/a"

        packed = [m["assembly"] for m in r.get("members", []) if "assembly" in m]

        def mean_of(key):
            vals = [a[key] for a in packed if key in a]
            return f"{sum(vals) / len(vals):.4f}" if vals else "n/a"

        name = os.path.basename(d).replace("template_", "")
        steps = [a["steps"] for a in packed if "steps" in a]
        steps_s = f"{sum(steps) / len(steps):.0f}" if steps else "n/a"
        print(f"| {name} | {r['members_finished']} | {steps_s} | {mean_of('solid_fraction')} | {mean_of('coordination')} | "
              f"{100 * peak[0]:.2f} % | {peak[1]:.3f} | {cell('K_eps_load')} | "
              f"{cell('K_eps_unload')} | {cell('K_eps_load@relaxed')} | {cell('K_eps_unload@relaxed')} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("root")
    r.add_argument("--shape", default="nobby", choices=sorted(DEFAULT_GRID))
    r.add_argument("--count", type=int, default=1024)
    r.add_argument("--members", type=int, default=4)
    r.add_argument("--threads", type=int, default=0, help="members in parallel (0: all cores)")
    r.add_argument("--strain", type=float, default=0.03, help="loading up to this strain (the last saved state)")
    r.add_argument("--states", default="", help="probe these strains instead of 0 and --strain (comma separated)")
    r.add_argument("--grid", default="", help="templates rho:d (nobby) or aspect:end_radius_factor (oval), comma separated")
    r.add_argument("--vary", default="", help="KEY=v1,v2,...: one preset per value of this dotted preset key (the first template)")
    p = sub.add_parser("report")
    p.add_argument("root")
    p.add_argument("--at", type=float, default=0.0, help="the moduli of this state (strain)")
    a = ap.parse_args()
    run(a) if a.cmd == "run" else report(a)


if __name__ == "__main__":
    main()
