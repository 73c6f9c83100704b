#!/usr/bin/env bash
# Runs the paper's presets (presets/paper/) and prints the comparison tables.
#   bench/reproduction/run_paper.sh ROOT [SHARD] [PRESET...]
# ROOT: output root (one directory per preset); SHARD: e.g. 0/2 to run every
# second member only (default: all); PRESET: names like circle_1024 (default: all).
# Needs build/release (bash scripts/granbend.sh run builds it). Resumable: a
# finished member is not run again.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
root="${1:?usage: run_paper.sh ROOT [SHARD] [PRESET...]}"
shard="${2:-0/1}"
shift $(( $# >= 2 ? 2 : $# ))
names=("$@")
if [ ${#names[@]} -eq 0 ]; then
  for f in "$here"/presets/paper/*.json; do names+=("$(basename "$f" .json)"); done
fi
mkdir -p "$root"
for n in "${names[@]}"; do
  "$here/build/release/app/granbend-gui" --headless --resume --shard "$shard" \
    --preset "$here/presets/paper/$n.json" --out "$root/$n" 2> "$root/$n.log" || echo "run_paper: $n exited with $?" >&2
done
/usr/bin/python3 "$here/bench/reproduction/make_report.py" "$root"
