#!/usr/bin/python3
"""Do the probe checks select? Flagged against unflagged probes, and the central ratio under three selections.

The tables leave every flagged probe out of the means (docs/reproduction.md, "Checks"). A flag that
goes with the value it flags would bias them. From the kept member records (RESULTS/<name>/seed*.json.gz,
bench/reproduction/results; nothing is run), for each continued probe kind and probed state:
the mean modulus (through-centres RVE, imposed measure, as the tables) of the unflagged and of the
flagged probes, their difference with its standard error, and the flags; then K_psi / mean K_eps
(mean K_eps the half sum of the loading and unloading means, as the tables) over the unflagged
probes (the tables), over every probe but those flagged out_of_bounds (a non-positive bending or
unloading modulus, or one above the Voigt bound: the selection on the value itself), and over all.

Usage: flag_selection.py NAME [NAME ...] [--results DIR]
  e.g. flag_selection.py circle_1024 oval_1024 nobby_1024 circle_256 oval_256 nobby_256
"""
import argparse
import collections
import glob
import gzip
import json
import os
import statistics as st

HERE = os.path.dirname(os.path.abspath(__file__))
KINDS = ("compression", "extension", "bending")


def modulus(probe):
    key = "K_psi" if probe["kind"] == "bending" else "K_eps"
    centres = probe["variants"]["through_centers"]
    return centres[key]["imposed"] if key in centres else None


def probes(results, name):
    """{strain: {kind: [(value, flags)]}} over the name's member records."""
    out = collections.defaultdict(lambda: collections.defaultdict(list))
    paths = sorted(glob.glob(os.path.join(results, name, "seed*.json.gz")))
    if not paths:
        raise SystemExit(f"flag_selection.py: no member records {os.path.join(results, name, 'seed*.json.gz')}")
    for path in paths:
        with gzip.open(path) as fh:
            record = json.load(fh)
        for state in record.get("states", []):
            flexible = state.get("flexible")
            if not flexible:
                continue
            for kind in KINDS:
                probe = flexible["probes"].get(kind)
                value = modulus(probe) if probe else None
                if value is not None:
                    out[round(state["strain"], 6)][kind].append((value, tuple(probe["flags"])))
    return out


def mean_se(values):
    if not values:
        return float("nan"), float("nan"), 0
    se = st.stdev(values) / len(values) ** 0.5 if len(values) > 1 else float("nan")
    return st.mean(values), se, len(values)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="+")
    ap.add_argument("--results", default=os.path.join(HERE, "results"))
    args = ap.parse_args()
    print("| run | strain | probe | unflagged | flagged | unflagged - flagged | flags |")
    print("|---|---|---|---|---|---|---|")
    ratios = []
    for name in args.names:
        table = probes(args.results, name)
        for strain in sorted(table):
            kinds = table[strain]
            for kind in KINDS:
                ok = [v for v, f in kinds[kind] if not f]
                bad = [v for v, f in kinds[kind] if f]
                if len(bad) < 2:
                    continue
                (a, sa, na), (b, sb, nb) = mean_se(ok), mean_se(bad)
                flags = collections.Counter(flag for _, f in kinds[kind] for flag in f)
                print(f"| {name} | {100 * strain:g} % | {kind} | {a:.3f} ± {sa:.3f} ({na}) | {b:.3f} ± {sb:.3f} ({nb}) "
                      f"| {a - b:+.3f} ± {(sa ** 2 + sb ** 2) ** 0.5:.3f} | "
                      + ", ".join(f"{k} {n}" for k, n in sorted(flags.items())) + " |")
            if strain > 0 and kinds["bending"]:
                row = [name, f"{100 * strain:g} %"]
                for keep in (lambda f: not f, lambda f: "out_of_bounds" not in f, lambda f: True):
                    sel = {k: [v for v, f in kinds[k] if keep(f)] for k in KINDS}
                    half_sum = (st.mean(sel["compression"]) + st.mean(sel["extension"])) / 2
                    row.append(f"{st.mean(sel['bending']) / half_sum:.2f} ({len(sel['bending'])})")
                ratios.append(row)
    print()
    print("| run | strain | K_psi / mean K_eps: unflagged (the tables) | all but out_of_bounds | all |")
    print("|---|---|---|---|---|")
    for row in ratios:
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
