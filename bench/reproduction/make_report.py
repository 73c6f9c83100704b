#!/usr/bin/python3
"""Tables 1-4 of Kuhn & Chang beside granbend's, and the initial loading curve.

Usage: make_report.py RESULTS_ROOT > tables.md
RESULTS_ROOT holds output directories named <shape>_<particles> (from
`granbend-gui --headless --preset presets/paper/<shape>_<particles>.json --out ROOT/<shape>_<particles>`).
The presets run the paper's continued probes and, on the same states, the relaxed ones
(`probes.compare_with`): each table gives the paper, then granbend's continued and relaxed
moduli (mean ± standard error over the unflagged members, n, and how many were flagged).
An entry matches when it is within two standard errors or 10 % of the paper's value.
Writes ROOT/initial_loading.png when python3-matplotlib is there.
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
# (suffix of the ensemble keys, column name): the continued probes' boundary sums, the same
# probes' contact sums (without the RVE's inertia, engine/probe.hpp; records from before they
# were kept have none), the relaxed probes.
STYLES = [("", "continued"), ("@contact", "contact sums"), ("@relaxed", "relaxed")]


def load(root):
    runs = {}
    for d in sorted(glob.glob(os.path.join(root, "*_*"))):
        f = os.path.join(d, "results.json")
        if not os.path.isfile(f):
            continue
        shape, n = os.path.basename(d).rsplit("_", 1)
        if not n.isdigit():
            continue
        runs[(shape, int(n))] = json.load(open(f))
    return runs


def state(r, strain_percent):
    if not r:
        return None
    for s in r["by_state"]:
        if abs(100 * s["strain"] - strain_percent) < 1e-6:
            return s["moduli"]
    return None


class Tally:
    """Counts the entries that match the paper (within 2 standard errors or 10 %)."""

    def __init__(self):
        self.rows = []  # (table, label, matched)

    def add(self, table, label, paper, s):
        if not s or s.get("mean") is None:
            return ""
        se = s.get("stderr") or 0.0
        ok = abs(s["mean"] - paper) <= max(2.0 * se, 0.1 * abs(paper))
        self.rows.append((table, label, ok))
        return " ✓" if ok else ""


def cell(s, tally, table, label, paper):
    if not s:
        return "not run"
    if s.get("mean") is None:  # run, but every member's probe was flagged
        return f"all flagged ({s['flagged']})" if s.get("flagged") else "not run"
    flagged = s.get("flagged", 0)
    mark = tally.add(table, label, paper, s) if tally else ""
    if "n_load" in s:  # the mean K_eps: half the sum of the loading and unloading means, each over its members
        err = f" ± {s['stderr']:.3f}" if min(s["n_load"], s["n_unload"]) > 1 else " (one member)"
        return f"{s['mean']:.3f}{err}{mark} ({s['n_load']} load, {s['n_unload']} unload)"
    err = f" ± {s['stderr']:.3f}" if s.get("n", 0) > 1 else " (one member)"
    return f"{s['mean']:.3f}{err}{mark} ({s['n']}{f', {flagged} flagged' if flagged else ''})"


def table(runs, paper, keys, names, by, tally, title, contact_tally=None):
    out = [f"| shape | {by} | paper {names[0]} | continued | contact sums | relaxed | paper {names[1]} | continued | "
           "contact sums | relaxed |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for shape in SHAPES:
        for x, ref in paper[shape].items():
            r = runs.get((shape, 1024 if by == "strain" else x))
            m = state(r, x if by == "strain" else 1) or {}
            cols = []
            for i, key in enumerate(keys):
                for suffix, style in STYLES:
                    label = f"{shape} {x}{' %' if by == 'strain' else ''} {names[i]} ({style})"
                    t = {"": tally, "@contact": contact_tally}.get(suffix)
                    cols.append(cell(m.get(key + suffix), t, title, label, ref[i]))
            unit = " %" if by == "strain" else ""
            out.append(f"| {shape} | {x}{unit} | {ref[0]:.3f} | {cols[0]} | {cols[1]} | {cols[2]} | {ref[1]:.3f} | "
                       f"{cols[3]} | {cols[4]} | {cols[5]} |")
    return "\n".join(out)


def ratios(runs, tally, contact_tally):
    """The central finding: K_psi over the mean K_eps at 1 % and 2 %, by the paper's ratios."""
    out = ["| run | strain | paper K_psi / mean K_eps | continued | contact sums | relaxed | continued, encompassing | "
           "simple material: paper | simple material: continued | "
           "K_theta (continued) | measured theta_3,1 / imposed | RVE particles | not reloaded / members |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for (shape, n), r in sorted(runs.items()):
        for s in r["by_state"]:
            m = s["moduli"]
            strain = round(100 * s["strain"])
            ref = None
            if n == 1024 and strain in PAPER_T3[shape]:
                ref = PAPER_T3[shape][strain][1] / PAPER_T3[shape][strain][0]
            elif strain == 1 and n in PAPER_T4[shape]:
                ref = PAPER_T4[shape][n][1] / PAPER_T4[shape][n][0]

            def ratio(a, b):
                if not m.get(a) or not m.get(b) or m[a]["mean"] is None or m[b]["mean"] is None or m[b]["mean"] == 0:
                    return None
                return m[a]["mean"] / m[b]["mean"]

            cont, rel, enc = ratio("K_psi", "K_eps_mean"), ratio("K_psi@relaxed", "K_eps_mean@relaxed"), \
                ratio("K_psi@encompassing", "K_eps_mean@encompassing")
            con = ratio("K_psi@contact", "K_eps_mean@contact")
            mark = cmark = ""
            if ref and cont and strain in (1, 2):
                ok = abs(cont - ref) <= 0.1 * ref
                tally.rows.append(("ratios", f"{shape} {n} {strain} %", ok))
                mark = " ✓" if ok else ""
            if ref and con and strain in (1, 2):
                ok = abs(con - ref) <= 0.1 * ref
                contact_tally.rows.append(("ratios", f"{shape} {n} {strain} %", ok))
                cmark = " ✓" if ok else ""
            fmt = lambda v: f"{v:.2f}" if v else "n/a"
            # What a simple (local) material with the loading modulus in the compressed half and the
            # unloading one in the extended half gives: a bimodular beam's reduced modulus
            # 4 E_l E_u / (sqrt E_l + sqrt E_u)^2 (Timoshenko, Strength of Materials I, beams of two
            # moduli), over the mean of the two.
            def simple(kl, ku):
                if kl is None or ku is None or kl <= 0 or ku <= 0:
                    return None
                return 4 * kl * ku / (kl ** 0.5 + ku ** 0.5) ** 2 / (0.5 * (kl + ku))
            paper_simple = None
            if n == 1024 and strain in PAPER_T1[shape]:
                paper_simple = simple(*PAPER_T1[shape][strain])
            elif strain == 1 and n in PAPER_T2[shape]:
                paper_simple = simple(*PAPER_T2[shape][n])
            get = lambda key: m[key]["mean"] if m.get(key) else None
            ours_simple = simple(get("K_eps_load"), get("K_eps_unload"))
            rve = [st["flexible"]["rve"]["members"] for mem in r["members"] if "error" not in mem
                   for st in mem["states"] if "flexible" in st and abs(st["strain"] - s["strain"]) < 1e-9]
            parts = [st["flexible"]["conversion"]["particles"] for mem in r["members"] if "error" not in mem
                     for st in mem["states"] if "flexible" in st and abs(st["strain"] - s["strain"]) < 1e-9]
            reload = [st["flexible"].get("reload", {}) for mem in r["members"] if "error" not in mem
                      for st in mem["states"] if "flexible" in st and abs(st["strain"] - s["strain"]) < 1e-9]
            failed = sum(1 for x in reload if x.get("loading") and not x.get("recovered"))
            kt = m.get("K_theta")
            kt_s = f"{kt['mean']:.4f} ± {kt['stderr']:.4f}" if kt and kt.get("mean") is not None else "n/a"
            th = m.get("theta_31_over_minus_psi")
            th_s = f"{th['mean']:.2f} ± {th['stderr']:.2f}" if th and th.get("mean") is not None else "n/a"
            out.append(f"| {shape} {n} | {strain} % | {fmt(ref)} | {fmt(cont)}{mark} | {fmt(con)}{cmark} | {fmt(rel)} | {fmt(enc)} | "
                       f"{fmt(paper_simple)} | {fmt(ours_simple)} | {kt_s} | {th_s} | {sum(rve) / max(1, len(rve)):.0f} of {sum(parts) / max(1, len(parts)):.0f} | "
                       f"{failed} / {len(reload)} |")
    return "\n".join(out)


def costs(runs):
    out = ["| run | members | largest sum mismatch | wall time per member |", "|---|---|---|---|"]
    for (shape, n), r in sorted(runs.items()):
        done = [m for m in r["members"] if "error" not in m]
        wall = sum(m.get("wall_seconds", 0) for m in done) / max(1, len(done))
        out.append(f"| {shape} {n} | {r['members_finished']} | {r['checks']['max_sum_mismatch']:.1e} | {wall:.0f} s |")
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
    tally, contact_tally = Tally(), Tally()
    body = [
        "## Table 1: K_eps, 1024 particles", "",
        table(runs, PAPER_T1, ["K_eps_load", "K_eps_unload"], ["K_load", "K_unload"], "strain", tally, "T1", contact_tally), "",
        "## Table 2: K_eps against size, 1 % strain", "",
        table(runs, PAPER_T2, ["K_eps_load", "K_eps_unload"], ["K_load", "K_unload"], "size", tally, "T2", contact_tally), "",
        "## Table 3: mean K_eps and K_psi, 1024 particles", "",
        table(runs, PAPER_T3, ["K_eps_mean", "K_psi"], ["mean K_eps", "K_psi"], "strain", tally, "T3", contact_tally), "",
        "## Table 4: mean K_eps and K_psi against size, 1 % strain", "",
        table(runs, PAPER_T4, ["K_eps_mean", "K_psi"], ["mean K_eps", "K_psi"], "size", tally, "T4", contact_tally), "",
        "## The central finding, K_theta, kinematics", "", ratios(runs, tally, contact_tally), "",
        "## Checks and cost", "", costs(runs)]
    matched = sum(1 for _, _, ok in tally.rows if ok)
    print(f"**{matched} of {len(tally.rows)} entries match the paper** (continued probes; within two standard errors or "
          f"10 % of the paper's value, ✓; for the ratios, within 10 %).\n")
    by_table = {}
    for t, _, ok in tally.rows:
        a, b = by_table.get(t, (0, 0))
        by_table[t] = (a + ok, b + 1)
    print(", ".join(f"{t}: {a} of {b}" for t, (a, b) in by_table.items()) + "\n")
    if contact_tally.rows:
        cm = sum(1 for _, _, ok in contact_tally.rows if ok)
        print(f"With the contact sums' moduli (the same continued probes): {cm} of {len(contact_tally.rows)} entries match.\n")
    print("\n".join(body))
    png = plot_curves(root, runs)
    if png:
        print(f"\n(curve written to {png})")


if __name__ == "__main__":
    main()
