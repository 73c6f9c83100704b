#!/usr/bin/env bash
# granbend vs LAMMPS on the very same dense periodic disk packing, one thread each.
#
#   bench/compare_lammps.sh [--sizes "4096 16384"] [--steps 2000] [--repeats 3]
#
# Builds nothing: it expects build/release (or $GRANBEND_BUILD_DIR) to hold
# bench/granbend_dense_run, and LAMMPS's `lmp` (see bench/lammps/README.md).
# For each size it runs, alternately and `repeats` times each,
#   granbend_dense_run --shape circle --n N --steps S --damping none --export-csv F
#   bench/lammps/run_lammps.sh F S DT KN KT MU SKIN
# with DT, KN, KT, MU and SKIN as granbend printed them (the CSV is exported
# from the cached packing each time, deterministically, and both codes run it:
# undamped, kn = kt = 1, mu = 0.5, skin 0.15, granbend's dt = 0.1 sqrt(m_min/kn)).
# It prints the median ns/particle-step of each code and the ratio
# granbend / LAMMPS (below 1: granbend is faster), with the machine, the load
# and each code's CPU use (CPU time / wall time of the timed loop; well below
# 1 means the run shared its core and the figure is pessimistic).
set -u -o pipefail

die() { echo "compare_lammps.sh: error: $*" >&2; exit 1; }

sizes="4096 16384" steps=2000 repeats=3
while [ $# -gt 0 ]; do
  case $1 in
    --sizes) sizes=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --repeats) repeats=$2; shift 2 ;;
    -h|--help) sed -n '2,18p' "$0"; exit 0 ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
done
[[ $steps =~ ^[1-9][0-9]*$ ]] || die "--steps must be a positive integer"
[[ $repeats =~ ^[1-9][0-9]*$ ]] || die "--repeats must be a positive integer"

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd) || die "cannot locate the source tree"
build=${GRANBEND_BUILD_DIR:-$root/build/release}
dense_run=$build/bench/granbend_dense_run
[ -x "$dense_run" ] || die "$dense_run not found: build first (cmake --preset release && cmake --build build/release)"
lammps=$root/bench/lammps/run_lammps.sh
[ -x "$lammps" ] || die "$lammps not found or not executable"

work=$(mktemp -d "${TMPDIR:-/tmp}/granbend_compare.XXXXXX") || die "cannot create a work directory"
trap 'rm -rf "$work"' EXIT

# value of key=... in a file (last occurrence)
get() { sed -n "s/^$2=//p" "$1" | tail -1; }
median() { python3 -c 'import statistics,sys; print(f"{statistics.median(float(x) for x in sys.argv[1:]):.4g}")' "$@"; }

echo "# granbend vs LAMMPS, circles, dense periodic packing, serial (1 thread each)"
echo "date=$(date -u +%Y-%m-%dT%H:%M:%SZ)"
echo "host_nproc=$(nproc)"
echo "host_cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1)"
echo "host_load_before=$(cut -d' ' -f1-3 /proc/loadavg)"
echo "granbend_commit=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)$(git -C "$root" diff --quiet HEAD -- engine 2>/dev/null || echo '+uncommitted-engine-changes')"
echo "steps=$steps repeats=$repeats"

summary=()
for n in $sizes; do
  csv=$work/circle_$n.csv
  g_ns=() l_ns=() g_cpu=() l_cpu=()
  for r in $(seq 1 "$repeats"); do
    g_out=$work/g_${n}_$r.out
    "$dense_run" --shape circle --n "$n" --steps "$steps" --damping none --export-csv "$csv" \
      >"$g_out" 2>"$work/g.err" || die "granbend_dense_run failed: $(tail -3 "$work/g.err")"
    dt=$(get "$g_out" granbend_dt) kn=$(get "$g_out" granbend_kn) kt=$(get "$g_out" granbend_kt)
    mu=$(get "$g_out" granbend_mu) skin=$(get "$g_out" granbend_skin)
    g_ns+=("$(get "$g_out" granbend_ns_per_particle_step)")
    g_cpu+=("$(get "$g_out" granbend_cpu_use)")

    l_out=$work/l_${n}_$r.out
    LAMMPS_KEEP=1 "$lammps" "$csv" "$steps" "$dt" "$kn" "$kt" "$mu" "$skin" >"$l_out" 2>"$work/l.err" \
      || die "run_lammps.sh failed: $(tail -3 "$work/l.err")"
    l_ns+=("$(get "$l_out" lammps_ns_per_particle_step)")
    kept=$(sed -n 's/^run_lammps.sh: keeping work directory //p' "$work/l.err")
    builds=? cpu=?
    if [ -n "$kept" ] && [ -f "$kept/log.lammps" ]; then
      # the timed run's block: the first "Loop time" with $steps steps
      block=$(awk -v s="$steps" '$0 ~ "^Loop time of .* for " s " steps" {on=1} on {print} /^Dangerous builds/ && on {exit}' "$kept/log.lammps")
      cpu=$(sed -n 's/^\([0-9.]*\)% CPU use.*/\1/p' <<<"$block" | head -1)
      [ -n "$cpu" ] && cpu=$(python3 -c "print(f'{$cpu/100:.3f}')")
      builds=$(sed -n 's/^Neighbor list builds = //p' <<<"$block" | head -1)
    fi
    [ -n "$kept" ] && rm -rf "$kept"
    l_cpu+=("${cpu:-?}")
    printf 'run n=%s rep=%s granbend_ns=%s (cpu_use %s, pair_builds %s, ke_final %s)  lammps_ns=%s (cpu_use %s, neigh_builds %s, ke_final %s)\n' \
      "$n" "$r" "${g_ns[-1]}" "${g_cpu[-1]}" "$(get "$g_out" granbend_pair_builds)" "$(get "$g_out" granbend_ke_final)" \
      "${l_ns[-1]}" "${l_cpu[-1]}" "${builds:-?}" "$(get "$l_out" lammps_ke_final)"
  done
  gm=$(median "${g_ns[@]}") lm=$(median "${l_ns[@]}")
  ratio=$(python3 -c "print(f'{$gm/$lm:.3g}')")
  echo "n=$n dt=$dt kn=$kn kt=$kt mu=$mu skin=$skin coordination=$(get "$g_out" granbend_coordination_initial) (lammps $(get "$l_out" lammps_coordination_initial))"
  echo "n=$n lammps_version=$(get "$l_out" lammps_version) lammps_pair_fraction=$(get "$l_out" lammps_pair_fraction) granbend_share_collide=$(get "$g_out" granbend_share_collide)"
  summary+=("$(printf '%-6s %-10s %-10s %-8s' "$n" "$gm" "$lm" "$ratio")")
done

echo "host_load_after=$(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "median ns per particle-step (lower is better); ratio = granbend / LAMMPS (< 1: granbend faster)"
printf '%-6s %-10s %-10s %-8s\n' N granbend LAMMPS ratio
for line in "${summary[@]}"; do echo "$line"; done
