#!/usr/bin/env bash
# Runs every libFuzzer target of a build for a bounded time.
#   scripts/fuzz.sh BUILD_DIR SECONDS
# Each BUILD_DIR/tests/fuzz/fuzz_* executable runs for SECONDS (-max_total_time) on a copy of its
# seed corpus tests/fuzz/corpus/<name>/ in a temporary folder (the seeds in the repository are never
# modified). Exits non-zero as soon as a target crashes, leaks or times out; the reproducer
# (crash-*, leak-*, timeout-*) is kept in BUILD_DIR/fuzz-artifacts/<name>/.
set -euo pipefail

if [ $# -ne 2 ]; then
  echo "usage: $0 BUILD_DIR SECONDS" >&2
  exit 2
fi
build_dir=$1
seconds=$2
root="$(cd "$(dirname "$0")/.." && pwd)"

shopt -s nullglob
targets=("$build_dir"/tests/fuzz/fuzz_*)
if ((${#targets[@]} == 0)); then
  echo "fuzz: no fuzz_* executables in $build_dir/tests/fuzz (configure with -DARABESQUE_FUZZ=ON)" >&2
  exit 1
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

status=0
for target in "${targets[@]}"; do
  [ -x "$target" ] && [ -f "$target" ] || continue
  name=$(basename "$target")
  corpus="$work/$name"
  mkdir -p "$corpus"
  if [ -d "$root/tests/fuzz/corpus/$name" ]; then
    cp -r "$root/tests/fuzz/corpus/$name/." "$corpus/"
  fi
  artifacts="$(cd "$build_dir" && pwd)/fuzz-artifacts/$name"
  mkdir -p "$artifacts"
  echo "fuzz: $name for ${seconds}s ($(ls "$corpus" | wc -l) seeds)"
  # -max_len: a few kB reaches every statement and the line-length limit (4096 bytes);
  # -timeout: one input taking over 10 s is a hang; -rss_limit_mb keeps to the shared machine.
  if ! "$target" "$corpus" -max_total_time="$seconds" -max_len=8192 -timeout=10 \
      -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$artifacts/" \
      >"$work/$name.log" 2>&1; then
    tail -n 40 "$work/$name.log" >&2
    echo "fuzz: $name FAILED; reproducers in $artifacts" >&2
    status=1
    break
  fi
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$work/$name.log" | sed "s/^/fuzz: $name /" || true
  rmdir "$artifacts" 2>/dev/null || true
  echo "fuzz: $name ok"
done
rmdir "$build_dir/fuzz-artifacts" 2>/dev/null || true
exit $status
