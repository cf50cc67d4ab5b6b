#!/usr/bin/env bash
# The closed-loop step time of the EKF modes, on the criterion bench (benches/closed_loop.rs),
# expressed at the machine speed of the README's Performance table.
#
# This machine is a shared VM whose speed changes between sessions (up to 2.8x). So this script
# times, interleaved in one session: the README's reference row (the paper's 3000-step mission,
# `mission_3000_steps_paper`) built from the commit at which that row was measured (REF_COMMIT,
# then REF_MS ms), and the current build's closed-loop benches. The factor
# `f = reference now / REF_MS` is how much slower the machine runs now, and each current time
# divided by `f` is that time at the Performance table's speed.
# Usage: scripts/step-time-calibrated.sh [ROUNDS]   (default 3; builds REF_COMMIT once, ~10 min)
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-3}
# the commit whose README measured the paper mission at 3.8-4.1 ms (the midpoint is the reference)
REF_COMMIT=cfe77d9
REF_MS=3.95
tmp=$(mktemp -d)
cleanup() {
  git worktree remove --force "$tmp/ref" 2> /dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
git worktree add --quiet --detach "$tmp/ref" "$REF_COMMIT"
ref_target=${REF_TARGET_DIR:-$tmp/ref-target}
(cd "$tmp/ref" && CARGO_TARGET_DIR="$ref_target" cargo bench --quiet --bench closed_loop --no-run 2>&1 | tail -n 1) >&2
cargo bench --quiet --bench closed_loop --no-run > /dev/null 2>&1
bench_bin() { find "$1/release/deps" -maxdepth 1 -type f -executable -name 'closed_loop-*' -printf '%T@ %p\n' | sort -n | tail -n 1 | cut -d' ' -f2; }
ref_bin=$(bench_bin "$ref_target")
cur_bin=$(bench_bin target)
# criterion's point estimate (the middle of "time: [lo est hi]") in ms
estimate() {
  "$@" 2>&1 | awk '/time:/ { v = $4; u = $5; if (u == "µs" || u == "us") v /= 1000; if (u == "s") v *= 1000; print v; exit }'
}
args=(--bench --noplot --warm-up-time 1 --measurement-time 3)
for r in $(seq 1 "$rounds"); do
  echo "reference $r $(cd "$tmp/ref" && estimate "$ref_bin" "${args[@]}" 'mission_3000_steps_paper$')"
  for b in paper ekf_ideal_link ekf_tether ekf_acoustic; do
    echo "$b $r $(estimate "$cur_bin" "${args[@]}" "mission_3000_steps_${b}\$")"
  done
done > "$tmp/times"
awk -v ref="$REF_MS" -v commit="$REF_COMMIT" '
  { if (!($1 in best) || $3 < best[$1]) best[$1] = $3 }
  END {
    f = best["reference"] / ref
    printf "reference (%s, paper mission): %.2f ms now, %.2f ms in the Performance table: the machine runs %.2fx slower now\n", commit, best["reference"], ref, f
    printf "%-16s %12s %14s %22s\n", "bench", "ms now", "us/step now", "us/step at table speed"
    n = split("paper ekf_ideal_link ekf_tether ekf_acoustic", b, " ")
    for (i = 1; i <= n; i++) {
      m = best[b[i]]
      printf "%-16s %12.2f %14.2f %22.2f\n", b[i], m, m / 3, m / 3 / f
    }
  }' "$tmp/times"
