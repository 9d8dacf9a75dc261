#!/usr/bin/env bash
# Mutation checks of the statistical tests (docs/validation.md, "Mutation
# checks"): each mutation is applied to a detached worktree of HEAD, the
# tests that should catch it are run, and the failures are listed. Not
# part of CI (each mutation is a rebuild and minutes of tests).
#
#   scripts/mutations.sh [WORKTREE_DIR]      # default /tmp/radsense-mutations
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
wt="${1:-/tmp/radsense-mutations}"
git -C "$repo" worktree remove --force "$wt" 2>/dev/null || true
git -C "$repo" worktree add --detach -q "$wt" HEAD
cd "$wt"
export CARGO_PROFILE_RELEASE_LTO=false CARGO_PROFILE_RELEASE_CODEGEN_UNITS=16
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$wt/target-fast}"
mutate() { # name file old new test-filters...
  local name=$1 file=$2 old=$3 new=$4; shift 4
  git checkout -q -- .
  python3 - "$file" "$old" "$new" <<'PY'
import sys
p, old, new = sys.argv[1:4]
s = open(p).read()
assert old in s, "pattern missing: " + old
open(p, "w").write(s.replace(old, new, 1))
PY
  local out
  out=$(cargo test --release --test suite -- "$@" 2>&1 | grep -E "^test .* (ok|FAILED)$" || true)
  echo "$name: $(grep -c FAILED <<<"$out" || true) of $(grep -c . <<<"$out") fail: $(grep FAILED <<<"$out" | sed 's/test //; s/ ... FAILED//' | tr '\n' ' ')"
}
sigma='return (acc * f / (f - 1.0)).sqrt();'
mutate bias_1pct src/run/tally.rs "s / self.n as f64" "1.01 * s / self.n as f64" analytic::
mutate sigma_half src/run/tally.rs "$sigma" "return 0.5 * (acc * f / (f - 1.0)).sqrt();" analytic:: stopping::rel_error_stopping_bias_is_bounded_long
mutate sigma_double src/run/tally.rs "$sigma" "return 2.0 * (acc * f / (f - 1.0)).sqrt();" analytic:: stopping::rel_error_stopping_bias_is_bounded_long
mutate stop_early src/run/mod.rs "t.std_error(i) <= e * t.mean(i).abs() + stop.abs_error" \
  "t.std_error(i) <= 1.45 * (e * t.mean(i).abs() + stop.abs_error)" stopping::rel_error_stops stopping::abs_error
git checkout -q -- .
cd "$repo" && git worktree remove --force "$wt"
