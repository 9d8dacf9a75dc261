#!/usr/bin/env bash
# Instructions per sample, counted by callgrind (repeatable, unlike time):
# the run loop only (`radsense::run::run_state`, which `run::run`, resumed runs,
# shards and the command line all call; RUN_FN=radsense::run::run_observed for
# builds before it, RUN_FN=radsense::run::run before that),
# one thread.
#   scripts/instructions.sh [BINARY]   (default: target/release/radsense)
# Cases: the 128 × 128 Cornell-box camera at max depth 5, 4 samples per
# pixel (16 384 pixels × 4 = 65 536 samples, plus the floor patches'
# 16 × 4 pairs), and the parallel squares at 20 000 iterations.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-target/release/radsense}
run_fn=${RUN_FN:-radsense::run::run_state}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
count() { # name samples args...
  local name=$1 samples=$2; shift 2
  valgrind --tool=callgrind --callgrind-out-file="$tmp/$name.out" \
    --toggle-collect="$run_fn" "$bin" run "$@" --threads 1 -q >/dev/null 2>"$tmp/$name.log"
  local ir
  ir=$(grep -E '^(summary|totals):' "$tmp/$name.out" | head -1 | awk '{print $2}')
  printf '%-18s %14s instructions  %8.0f per sample\n' "$name" "$ir" "$(echo "$ir / $samples" | bc -l)"
}
count camera $((128 * 128 * 4 + 16 * 4)) scenes/cornell_box.json --sensors sensors/cornell_box.json --spp 4 --max-depth 5
count squares 20000 scenes/parallel_squares.json --sensors sensors/parallel_squares.json --spp 20000
