#!/usr/bin/env bash
# Runs a paper preset's packing and initial loading with one setting changed and the probes off, for
# bench/reproduction/loading_step_study.py to compare with the kept records of the same seeds
# (docs/benchmarks.md, "The loading's own time step"; the study reads curves and states, no modulus):
#   bench/reproduction/run_loading_variant.sh NAME MEMBERS OUT KEY=VALUE [KEY=VALUE...]
# NAME a preset of presets/paper (circle_1024, nobby_4096, ...), MEMBERS the first seeds to run, OUT
# the output directory, KEY a dotted preset path and VALUE JSON, e.g.
#   bench/reproduction/run_loading_variant.sh circle_1024 16 /tmp/c02 biaxial.time_step_factor=0.2
#   bench/reproduction/loading_step_study.py bench/reproduction/results/circle_1024 /tmp/c02 --seeds 1-16
# GRANBEND_GUI names the binary (default build/release/app/granbend-gui), GRANBEND_THREADS the members
# run side by side (default 2).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
name="${1:?usage: run_loading_variant.sh NAME MEMBERS OUT KEY=VALUE...}"
members="${2:?members}"
out="${3:?output directory}"
shift 3
[ $# -gt 0 ] || { echo "run_loading_variant: give at least one KEY=VALUE" >&2; exit 2; }
preset="$repo/presets/paper/$name.json"
[ -f "$preset" ] || { echo "run_loading_variant: $preset: no such preset" >&2; exit 2; }
mkdir -p "$out"
variant="$out/preset.json"
/usr/bin/python3 - "$preset" "$variant" "$members" "$@" <<'EOF'
import json, sys
src, dst, members, *settings = sys.argv[1:]
d = json.load(open(src))
d["ensemble"] = int(members)
d.setdefault("probes", {})["enabled"] = False
for kv in settings:
    key, sep, value = kv.partition("=")
    if not sep:
        sys.exit(f"run_loading_variant: {kv!r}: expected KEY=VALUE")
    node = d
    *path, last = key.split(".")
    for p in path:
        node = node.setdefault(p, {})
    node[last] = json.loads(value)
d["name"] = d.get("name", "variant") + "_variant"
json.dump(d, open(dst, "w"), indent=1)
EOF
"${GRANBEND_GUI:-$repo/build/release/app/granbend-gui}" --headless --resume --threads "${GRANBEND_THREADS:-2}" \
  --preset "$variant" --out "$out" -q
