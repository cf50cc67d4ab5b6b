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
REF_COMMIT=cfe77d9
REF_MS=3.95
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
if [ -n "${REF_TARGET_DIR:-}" ]; then
  # a kept build: its sources stay beside it (cargo rebuilds a crate whose path changed)
  ref_src="$REF_TARGET_DIR-src"
  ref_target=$REF_TARGET_DIR
  git worktree prune
  if [ ! -d "$ref_src" ]; then
    git worktree add --quiet --detach "$ref_src" "$REF_COMMIT"
  elif [ "$(git -C "$ref_src" rev-parse --short=7 HEAD)" != "$REF_COMMIT" ]; then
    echo "$(basename "$0"): $ref_src is not at $REF_COMMIT; remove it (git worktree remove) or choose another REF_TARGET_DIR" >&2
    exit 2
  fi
else
  ref_src="$tmp/ref"
  ref_target="$tmp/ref-target"
  git worktree add --quiet --detach "$ref_src" "$REF_COMMIT"
  trap 'git worktree remove --force "$ref_src" 2> /dev/null || true; rm -rf "$tmp"' EXIT
fi
if ! (cd "$ref_src" && CARGO_TARGET_DIR="$ref_target" cargo bench --quiet --bench closed_loop --no-run > "$tmp/ref-build.log" 2>&1); then
  echo "$(basename "$0"): building the reference $REF_COMMIT failed:" >&2
  tail -n 20 "$tmp/ref-build.log" >&2
  exit 2
fi
ref_bin=$(find "$ref_target/release/deps" -maxdepth 1 -type f -executable -name 'closed_loop-*' -printf '%T@ %p\n' | sort -n | tail -n 1 | cut -d' ' -f2)
[ -n "$ref_bin" ] || { echo "reference-speed: no closed_loop bench built from $REF_COMMIT" >&2; exit 2; }
best=""
for _ in $(seq 1 "$rounds"); do
  ms=$(cd "$ref_src" && "$ref_bin" --bench --noplot --warm-up-time 1 --measurement-time 3 'mission_3000_steps_paper$' 2>&1 |
    awk '/time:/ { v = $4; u = $5; if (u == "µs" || u == "us") v /= 1000; if (u == "s") v *= 1000; print v; exit }')
  [ -n "$ms" ] || { echo "reference-speed: the reference bench printed no time" >&2; exit 2; }
  best=$(awk -v a="$ms" -v b="$best" 'BEGIN { print (b == "" || a < b) ? a : b }')
done
awk -v r="$best" -v ref="$REF_MS" 'BEGIN { printf "factor %.3f reference_ms %.3f\n", r / ref, r }'
