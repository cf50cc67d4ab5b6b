#!/usr/bin/env bash
# How much slower this machine runs now than when the README's Performance table was measured:
# prints `factor F reference_ms R` where R is the best of ROUNDS criterion estimates of the
# Performance table's reference row (the paper's 3000-step mission, `mission_3000_steps_paper`)
# built from the commit at which that row was measured (REF_COMMIT, then REF_MS ms), and
# F = R / REF_MS. A time measured now divided by F is that time at the table's speed.
# (scripts/step-time-calibrated.sh interleaves the same reference with the current benches.)
# Usage: scripts/reference-speed.sh [ROUNDS]   (default 3; builds REF_COMMIT, ~10 min, in a
# temporary directory; with REF_TARGET_DIR the build is kept there, with its worktree at
# $REF_TARGET_DIR-src, for the next call: remove both with `git worktree remove` when done)
set -euo pipefail
# absolute, from the caller's directory: cargo reads CARGO_TARGET_DIR relative to the one it builds in
[ -z "${REF_TARGET_DIR:-}" ] || REF_TARGET_DIR=$(realpath -m "$REF_TARGET_DIR")
cd "$(dirname "$0")/.."
rounds=${1:-3}
# the reference build: REF_COMMIT, REF_MS, tmp, ref_src, ref_bin
source scripts/reference-build.sh
best=""
for _ in $(seq 1 "$rounds"); do
  ms=$(cd "$ref_src" && "$ref_bin" --bench --noplot --warm-up-time 1 --measurement-time 3 'mission_3000_steps_paper$' 2>&1 |
    awk '/time:/ { v = $4; u = $5; if (u == "µs" || u == "us") v /= 1000; if (u == "s") v *= 1000; print v; exit }')
  [ -n "$ms" ] || { echo "reference-speed: the reference bench printed no time" >&2; exit 2; }
  best=$(awk -v a="$ms" -v b="$best" 'BEGIN { print (b == "" || a < b) ? a : b }')
done
awk -v r="$best" -v ref="$REF_MS" 'BEGIN { printf "factor %.3f reference_ms %.3f\n", r / ref, r }'
