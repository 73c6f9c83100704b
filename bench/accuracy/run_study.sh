#!/usr/bin/env bash
# Run time against error of the probe moduli, one command (docs/benchmarks.md):
#   bench/accuracy/run_study.sh OUT [accuracy_study options, e.g. --assemblies circle256_s1 --jobs 2]
# Builds accuracy_study in build/release (or $GRANBEND_BUILD), runs it at nice 10 (do not wrap the script
# in nice as well: niceness adds up, and at 19 it barely runs on a busy machine; packings and biaxial states are
# cached in OUT/cache, so a second run only re-measures), writes OUT/study.csv, OUT/meta.txt,
# and the plots and tables of bench/accuracy/analyse.py (OUT/*.png, OUT/tables.md).
# The default plan (14 assemblies, 828 rows) needs about 40 min of CPU; 2026-12-13 measured 611 rows in
# 884 CPU s plus about 10 min of preparation (bench/accuracy/results/2026-12-13/meta.txt).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
out="${1:?usage: run_study.sh OUT [accuracy_study options]}"
shift
mkdir -p "$out"
build="${GRANBEND_BUILD:-$here/build/release}"
cmake --build "$build" --target accuracy_study >/dev/null
{
  echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "commit: $(git -C "$here" rev-parse HEAD) (dirty files: $(git -C "$here" status --short -- engine app | wc -l))"
  echo "machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
  echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "args: $*"
} > "$out/meta.txt"
start=$(date +%s)
nice -n 10 "$build/bench/accuracy_study" --out "$out/study.csv" --cache "$out/cache" \
  --presets "$here/presets/paper" "$@" 2> "$out/study.log"
{
  echo "wall seconds: $(( $(date +%s) - start ))"
  echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
} >> "$out/meta.txt"
/usr/bin/python3 "$here/bench/accuracy/analyse.py" "$out"
