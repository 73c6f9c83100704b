#!/bin/bash
# The workbench's frame rate while the engine steps (docs/gui.md, "Frame rate"): runs
# `granbend-gui --bench-view` RUNS times under Xvfb on presets/paper/circle_4096.json and prints
# one line per run (frames/s, the engine thread's share of a core, the swap and event-loop time).
#   bench/gui/frame_rate.sh LABEL RUNS [granbend-gui options, e.g. --engine-nice 0]
# Environment: BIN (default build/release/app/granbend-gui), GRANBEND_BENCH_FULL_WINDOW=1 for the
# whole window instead of the view alone. Other work on the machine changes the figures: pause it.
set -euo pipefail
cd "$(dirname "$0")/../.."
label=${1:?label}; runs=${2:?runs}; shift 2
bin=${BIN:-build/release/app/granbend-gui}
for i in $(seq "$runs"); do
  out=$(timeout 150 xvfb-run -a -s '-screen 0 1600x1000x24' "$bin" --preset presets/paper/circle_4096.json --run \
        --window 1280x800 --bench-warmup 35 --bench-view 8 "$@" 2>&1 || true)
  fps=$(grep -o "= [0-9.]* frames/s" <<<"$out" | head -1 || true)
  engine=$(grep -o "engine thread: [0-9]* % of a core.*steps/s" <<<"$out" || true)
  swap=$(grep -o "after the paint: .*" <<<"$out" || true)
  echo "$label run $i: ${fps:-no measurement} | $engine | $swap"
done
