#!/usr/bin/env bash
# Runs every stress case of granbend_stress into OUT (default /tmp/granbend_stress),
# one CSV per case, at nice 10. About an hour on 2 cores, most of it `long`.
#   bench/stress/run_stress.sh [OUT] [BUILD_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out=${1:-/tmp/granbend_stress}
build=${2:-$here/../../build/release}
bin=$build/bench/stress/granbend_stress
[ -x "$bin" ] || { echo "run_stress.sh: $bin not built (cmake --build $build --target granbend_stress)" >&2; exit 1; }
mkdir -p "$out"
for c in overlap timestep friction stiffness ovals overhead long; do
  echo "== $c ($(date -u +%H:%M:%S))" >&2
  nice -n 10 "$bin" "$c" > "$out/$c.csv"
done
echo "results in $out" >&2
