#!/usr/bin/env bash
# Runs every Google Benchmark program of a build and prints its figures.
#   scripts/bench.sh [BUILD_DIR] [FILTER]
# Figures from one run are comparable with each other (the machine is shared and noisy): read
# ratios between rows of the same run rather than absolute times across runs. The machine is
# named at the top (CPU model, cores, load) so a table in the README can say where it came from.
set -euo pipefail
build_dir=${1:-build}
filter=${2:-.}
shopt -s nullglob
benches=("$build_dir"/tests/bench/bench_*)
if ((${#benches[@]} == 0)); then
  echo "bench: no bench_* programs in $build_dir/tests/bench (make build first)" >&2
  exit 1
fi
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "build:   $(grep -m1 CMAKE_BUILD_TYPE "$build_dir/CMakeCache.txt" | cut -d= -f2)"
for b in "${benches[@]}"; do
  [ -x "$b" ] || continue
  echo
  echo "== $(basename "$b")"
  "$b" --benchmark_filter="$filter" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
    --benchmark_counters_tabular=true 2>&1 | grep -v '^\*\*\*WARNING'
done
