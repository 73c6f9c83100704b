#!/usr/bin/env bash
# Keeps the member records of paper-preset runs in the repository, so that a later session can
# add members to an ensemble (granbend-gui --resume skips the members it finds) or remake the
# tables without running them again:
#   bench/reproduction/save_results.sh ROOT [NAME...]
# ROOT holds output directories <shape>_<particles> (bench/reproduction/run_paper.sh, or
# granbend-gui --merge); NAME like nobby_1024 (default: every such directory). Each member's
# record (members/seed<S>.json) goes gzipped into bench/reproduction/results/<NAME>/, replacing what
# was there for the same seed, and so does its loading curve (initial_loading_seed<S>.csv) for the
# 1024-particle ensembles, the ones make_report.py draws and tabulates (GRANBEND_SAVE_CURVES=1: for
# every ensemble; the curves are about half of the bytes).
# bench/reproduction/restore_results.sh is the way back. GRANBEND_RESULTS_DIR replaces
# bench/reproduction/results (the tests keep theirs in a scratch folder).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
results="${GRANBEND_RESULTS_DIR:-$here/results}"
root="${1:?usage: save_results.sh ROOT [NAME...]}"
shift
names=("$@")
if [ ${#names[@]} -eq 0 ]; then
  for d in "$root"/*_*; do [ -d "$d/members" ] && names+=("$(basename "$d")"); done
fi
for n in "${names[@]}"; do
  src="$root/$n"
  [ -d "$src/members" ] || { echo "save_results: $src/members: no such directory" >&2; exit 2; }
  dst="$results/$n"
  mkdir -p "$dst"
  count=0
  for m in "$src"/members/seed*.json; do
    [ -e "$m" ] || continue
    s="$(basename "$m" .json)"           # seed<S>
    gzip -9 -n -c "$m" > "$dst/$s.json.gz"   # -n: no name or time stamp, so equal records give equal files
    c="$src/initial_loading_${s}.csv"
    if [ -f "$c" ] && { [ "${n##*_}" = 1024 ] || [ "${GRANBEND_SAVE_CURVES:-0}" = 1 ]; }; then
      gzip -9 -n -c "$c" > "$dst/initial_loading_${s}.csv.gz"
    fi
    count=$((count + 1))
  done
  echo "save_results: $n: $count member(s) -> $dst"
done
