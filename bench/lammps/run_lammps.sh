#!/usr/bin/env bash
# Run a granbend assembly CSV through LAMMPS (serial, one MPI rank, one thread)
# with the same contact law and report LAMMPS's cost per particle-step.
#
#   run_lammps.sh CSV STEPS DT KN KT MU SKIN
#
# Prints, on success (exit 0):
#   lammps_version=<version string>
#   lammps_atoms=<N>  lammps_steps=<steps>  lammps_loop_seconds=<s>
#   lammps_pair_fraction=<0..1>            (share of the loop in pair forces)
#   lammps_coordination_initial=<z>  lammps_coordination_final=<z>
#   lammps_ns_per_particle_step=<value>    (loop time * 1e9 / (steps * atoms))
# On any failure it prints "run_lammps.sh: error: ..." to stderr and exits
# non-zero. Set LAMMPS_BIN to use another binary, LAMMPS_KEEP=1 to keep the
# work directory (data file and log), LAMMPS_DENSITY_CONVENTION=area for
# LAMMPS builds that compute 2d sphere masses from the area.
set -u -o pipefail

die() { echo "run_lammps.sh: error: $*" >&2; exit 1; }

[ $# -eq 7 ] || die "usage: $0 CSV STEPS DT KN KT MU SKIN (got $# arguments)"
csv=$1 steps=$2 dt=$3 kn=$4 kt=$5 mu=$6 skin=$7

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd) || die "cannot locate script directory"
[ -r "$csv" ] || die "cannot read CSV file '$csv'"
[[ $steps =~ ^[1-9][0-9]*$ ]] || die "STEPS must be a positive integer, got '$steps'"
num='^[+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?$'
for pair in "DT=$dt" "KN=$kn" "KT=$kt" "MU=$mu" "SKIN=$skin"; do
  [[ ${pair#*=} =~ $num ]] || die "${pair%%=*} must be a non-negative number, got '${pair#*=}'"
done

lmp=${LAMMPS_BIN:-}
if [ -z "$lmp" ]; then
  for cand in lmp lmp_serial lammps lmp_mpi; do
    if command -v "$cand" >/dev/null 2>&1; then lmp=$cand; break; fi
  done
fi
[ -n "$lmp" ] || die "no LAMMPS binary found (tried lmp, lmp_serial, lammps, lmp_mpi; install with 'apt-get install -y lammps' or set LAMMPS_BIN)"
command -v "$lmp" >/dev/null 2>&1 || die "LAMMPS binary '$lmp' not found"

work=$(mktemp -d "${TMPDIR:-/tmp}/granbend_lammps.XXXXXX") || die "cannot create a work directory"
if [ "${LAMMPS_KEEP:-0}" = 1 ]; then
  echo "run_lammps.sh: keeping work directory $work" >&2
else
  trap 'rm -rf "$work"' EXIT
fi

conv=${LAMMPS_DENSITY_CONVENTION:-volume}
python3 "$here/csv_to_data.py" --density-convention "$conv" "$csv" "$work/packing.data" \
  >"$work/convert.out" 2>"$work/convert.err" \
  || die "converting '$csv' failed: $(cat "$work/convert.err")"
[ -s "$work/convert.err" ] && cat "$work/convert.err" >&2

export OMP_NUM_THREADS=1
(cd "$work" && "$lmp" -nocite -log log.lammps -screen none -in "$here/in.granbend_disks" \
    -var data packing.data -var steps "$steps" -var dt "$dt" \
    -var kn "$kn" -var kt "$kt" -var mu "$mu" -var skin "$skin" \
    </dev/null >lmp.stdout 2>lmp.stderr)
rc=$?
log=$work/log.lammps
if [ $rc -ne 0 ] || ! grep -q '^granbend_final ' "$log" 2>/dev/null; then
  msg=$(grep -h -E '^(ERROR|granbend_error)' "$log" "$work/lmp.stdout" "$work/lmp.stderr" 2>/dev/null | head -3)
  [ -n "$msg" ] || msg=$(tail -5 "$work/lmp.stderr" 2>/dev/null)
  die "LAMMPS ($lmp) failed with exit code $rc: ${msg:-no error message}"
fi

python3 - "$log" "$steps" <<'EOF' || exit 1
import math, re, sys
log_path, steps = sys.argv[1], int(sys.argv[2])
text = open(log_path, encoding="utf-8", errors="replace").read()

def die(msg):
    print(f"run_lammps.sh: error: {msg}", file=sys.stderr)
    sys.exit(1)

m = re.search(r"^LAMMPS \((.+?)\)\s*$", text, re.M)
version = m.group(1) if m else "unknown"
loops = re.findall(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms",
                   text, re.M)
timed = [l for l in loops if int(l[2]) == steps]
if not timed:
    die(f"no 'Loop time of ... for {steps} steps' line in the LAMMPS log")
seconds, procs, nsteps, atoms = float(timed[0][0]), int(timed[0][1]), int(timed[0][2]), int(timed[0][3])
if procs != 1:
    die(f"LAMMPS ran on {procs} procs, expected 1")
if atoms <= 0 or not math.isfinite(seconds) or seconds <= 0.0:
    die(f"implausible loop line: {timed[0]}")

# timing breakdown of the timed run: first "Pair |" line after its Loop line
start = text.index(f"for {steps} steps with {atoms} atoms")
pm = re.search(r"^Pair\s*\|.*\|\s*(\S+)\s*$", text[start:], re.M)
pair_fraction = float(pm.group(1)) / 100.0 if pm else float("nan")

def kv(tag):
    m = re.search(rf"^{tag} (.*)$", text, re.M)
    if not m:
        die(f"no '{tag}' line in the LAMMPS log")
    return dict(f.split("=", 1) for f in m.group(1).split())

check, final = kv("granbend_check"), kv("granbend_final")
if int(final["atoms"]) != atoms:
    die(f"atoms lost: {atoms} at start of run, {final['atoms']} at the end")
for name in ("ke", "erot"):
    if not math.isfinite(float(final[name])):
        die(f"final {name} is not finite ({final[name]}): the run is unstable")
for line in re.findall(r"^\s*\d+\s+\d+\s+.*$", text, re.M):
    if re.search(r"nan|inf", line, re.I):
        die(f"non-finite thermo output: {line.strip()}")

print(f"lammps_version={version.replace(' ', '_')}")
print(f"lammps_atoms={atoms}")
print(f"lammps_steps={nsteps}")
print(f"lammps_loop_seconds={seconds:.6g}")
print(f"lammps_pair_fraction={pair_fraction:.4f}")
print(f"lammps_coordination_initial={check['coordination']}")
print(f"lammps_coordination_final={final['coordination']}")
print(f"lammps_ke_final={final['ke']}")
print(f"lammps_ns_per_particle_step={seconds * 1e9 / (nsteps * atoms):.6g}")
EOF
