#!/usr/bin/env bash
# The stiffness probes against the relaxed dynamic probes on the same prepared states at 0 %
# (issue 13: "stiffness moduli equal the dynamic relaxed probes' within the dynamic probes' own
# floor", and "at 1024 particles a stiffness probe takes at most 1/100 of the dynamic probes' CPU").
#
#   bench/stiffness/compare_dynamic.sh ROOT [MEMBERS_256] [MEMBERS_1024]
#
# For each shape: saved 0 % states of presets/paper/<shape>_{256,1024}.json (probes off), then
# bench/reproduction/probe_study --style relaxed --stiffness on each state with two equally tight
# dynamic references (increment 1e-7, force and moment ratio 1e-9; reference a: dt factor 0.1 and a
# 2000-step ramp, b: dt factor 0.05 and 4000 steps) and with the presets' own settings (1e-4, 1e-5).
# The references' increment is that small because a tangent holds only up to the next contact event:
# on 256-circle states at 0 % the relaxed dynamic K_psi of one member is 0.977 at 1e-7, 0.895 at 1e-6
# and 0.885 at 1e-5 (the stiffness probe: 0.978), a contact slipping within the larger ramps.
# Each run prepares its state with its own relaxation, and its stiffness probe sees that state.
# Results: ROOT/<shape>_<n>/seed<k>_<ref>.txt; summarise with bench/stiffness/summarise.py ROOT.
set -euo pipefail
root=${1:?usage: compare_dynamic.sh ROOT [MEMBERS_256] [MEMBERS_1024]}
m256=${2:-4}
m1024=${3:-1}
here=$(cd "$(dirname "$0")/../.." && pwd)
bin=${GRANBEND_BUILD:-$here/build/release}
mkdir -p "$root"
for n in 256 1024; do
  members=$m256
  [ "$n" = 1024 ] && members=$m1024
  [ "$members" -gt 0 ] || continue
  for shape in circle oval nobby; do
    dir=$root/${shape}_$n
    mkdir -p "$dir"
    /usr/bin/python3 - "$here/presets/paper/${shape}_$n.json" "$dir" "$members" <<'PY'
import json, sys
src, out, members = sys.argv[1], sys.argv[2], int(sys.argv[3])
p = json.load(open(src))
p["name"] = p["name"] + "_states0"
p["ensemble"] = members
p["probes"]["enabled"] = False
p["biaxial"]["save_strains"] = [0.0]
p["output"] = {"export_csv": False, "save_states": True}
json.dump(p, open(out + "/states.json", "w"), indent=1)
for ref, dt, ramp, inc, tol in (("a", 0.1, 2000, 1e-7, 1e-9), ("b", 0.05, 4000, 1e-7, 1e-9), ("preset", None, None, None, None)):
    q = json.loads(json.dumps(p))
    if dt is not None:
        q["integration"]["time_step_factor"] = dt
        q["probes"]["ramp_steps"] = ramp
        q["probes"]["strain_increment"] = inc
        q["probes"]["relax"] = {"force_ratio": tol, "moment_ratio": tol, "max_steps": 4000000}
    json.dump(q, open(out + "/ref_%s.json" % ref, "w"), indent=1)
PY
    [ -f "$dir/states/results.json" ] || "$bin/app/granbend-gui" --headless --preset "$dir/states.json" --out "$dir/states" --threads 1 -q
    for state in "$dir"/states/states/seed*_strain0.000.state; do
      seed=$(basename "$state" | sed 's/_strain.*//')
      for ref in preset a b; do
        out=$dir/${seed}_$ref.txt
        [ -s "$out" ] && continue
        "$bin/bench/probe_study" --state "$state" --preset "$dir/ref_$ref.json" --style relaxed --stiffness \
          --kinds compression,bending > "$out.tmp" && mv "$out.tmp" "$out"
      done
    done
  done
done
echo "done: /usr/bin/python3 $here/bench/stiffness/summarise.py $root"
