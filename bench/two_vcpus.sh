#!/usr/bin/env bash
# Do this machine's two processors slow each other, or only the exchange between them?
#   bench/two_vcpus.sh [SHAPE N STEPS]      (default: circle 4096 16000; build/release first)
# Three rounds of: one single-thread run alone; two of them started together; one run on two
# threads. Prints the engine's ns per particle-step of each (docs/benchmarks.md, "Two threads depend on
# the hour"); then the cost of an OpenMP barrier between two threads (200 000 of them).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="${GRANBEND_BUILD:-$here/../build/release}"
run="$build/bench/granbend_dense_run"
shape="${1:-circle}" n="${2:-4096}" steps="${3:-16000}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
ns() { "$run" --shape "$shape" --n "$n" --steps "$steps" --no-profile --sort-spatially "$@" 2>/dev/null |
  sed -n 's/^granbend_ns_per_particle_step=//p'; }
for round in 1 2 3; do
  alone="$(ns)"
  ns > "$tmp/a" &
  ns > "$tmp/b" &
  wait
  team="$(ns --threads 2)"
  echo "$shape $n, round $round: one alone $alone; two at once $(cat "$tmp/a") $(cat "$tmp/b"); one on two threads $team (ns per particle-step)"
done
cat > "$tmp/barrier.cpp" <<'CPP'
#include <omp.h>
#include <cstdio>
int main() {
  const int n = 200000;
  const double t0 = omp_get_wtime();
#pragma omp parallel num_threads(2)
  for (int k = 0; k < n; ++k) {
#pragma omp barrier
  }
  std::printf("an OpenMP barrier of two threads: %.2f us\n", (omp_get_wtime() - t0) / n * 1e6);
}
CPP
g++ -O2 -fopenmp "$tmp/barrier.cpp" -o "$tmp/barrier"
for round in 1 2 3; do "$tmp/barrier"; done
