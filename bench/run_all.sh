#!/usr/bin/env bash
# Every figure of docs/benchmarks.md in one go (builds nothing; expects
# build/release, or $GRANBEND_BUILD_DIR, and LAMMPS's lmp):
#
#   bench/run_all.sh OUTDIR [PASSES]
#
# Each pass runs granbend_bench (5 repetitions of every benchmark in random
# order, so that a burst of load on a shared machine spreads over all of
# them) and then bench/compare_lammps.sh; passes are separated by a pause.
# OUTDIR gets machine.txt, bench_<k>.json/.log, compare_<k>.txt and
# summary.md (medians pooled over all passes, bench/summarize_bench.py).
set -u -o pipefail
die() { echo "run_all.sh: error: $*" >&2; exit 1; }
[ $# -ge 1 ] || die "usage: $0 OUTDIR [PASSES]"
out=$1 passes=${2:-1}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${GRANBEND_BUILD_DIR:-$root/build/release}
bench=$build/bench/granbend_bench
[ -x "$bench" ] || die "$bench not found: build first (cmake --preset release && cmake --build build/release)"
mkdir -p "$out" || die "cannot create $out"

{
  echo "date=$(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "nproc=$(nproc)"
  echo "cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1)"
  echo "cpu_family_model=$(sed -n 's/^cpu family[[:space:]]*: //p' /proc/cpuinfo | head -1)/$(sed -n 's/^model[[:space:]]*: //p' /proc/cpuinfo | head -1)"
  echo "kernel=$(uname -r)"
  echo "compiler=$(${CXX:-c++} --version | head -1)"
  echo "commit=$(git -C "$root" rev-parse --short HEAD 2>/dev/null)"
  echo "engine_diff_sha1=$(git -C "$root" diff HEAD -- engine 2>/dev/null | sha1sum | cut -c1-12)"
} >"$out/machine.txt"
cat "$out/machine.txt"

jsons=()
for k in $(seq 1 "$passes"); do
  [ "$k" -gt 1 ] && sleep 60
  echo "pass $k: load $(cut -d' ' -f1-3 /proc/loadavg)"
  {
    echo "load_before=$(cut -d' ' -f1-3 /proc/loadavg) $(date -u +%H:%M:%SZ)"
    "$bench" --benchmark_repetitions=5 --benchmark_enable_random_interleaving=true \
      --benchmark_display_aggregates_only=true \
      --benchmark_out="$out/bench_$k.json" --benchmark_out_format=json 2>&1
    echo "load_after=$(cut -d' ' -f1-3 /proc/loadavg) $(date -u +%H:%M:%SZ)"
  } >"$out/bench_$k.log" || die "granbend_bench failed (see $out/bench_$k.log)"
  jsons+=("$out/bench_$k.json")
  "$root/bench/compare_lammps.sh" >"$out/compare_$k.txt" 2>&1 || die "compare_lammps.sh failed (see $out/compare_$k.txt)"
  tail -4 "$out/compare_$k.txt"
done
python3 "$root/bench/summarize_bench.py" "${jsons[@]}" >"$out/summary.md"
cat "$out/summary.md"
