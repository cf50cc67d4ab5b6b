#!/usr/bin/env bash
# Instructions per closed-loop step of paper-trajectory-realistic in each navigation mode, and
# of the paper mission (paper-trajectory.toml, the Performance table's reference row) (callgrind, counting only sim::engine::simulate: the run without its set-up), and the best
# wall time per step over interleaved repetitions (examples/step_cost.rs). Instruction counts
# do not depend on the machine's load; the times do, so their ratios are what to compare.
# Usage: scripts/step-cost.sh [ROUNDS]   (needs valgrind)
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-5}
command -v valgrind > /dev/null || { echo "step-cost: valgrind is not installed" >&2; exit 2; }
cargo build --release --quiet --example step_cost
bin=target/release/examples/step_cost
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for m in paper truth ideal tether acoustic; do
  valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.$m" --toggle-collect='hauv::sim::engine::simulate*' \
    "$bin" "$m" 10 > "$tmp/out.$m" 2> "$tmp/log.$m"
  refs=$(grep -oE 'refs: +[0-9,]+' "$tmp/log.$m" | tr -d ', ' | cut -d: -f2)
  steps=$(awk '{print $2}' "$tmp/out.$m")
  echo "$m $((refs / steps))" >> "$tmp/instr"
done
for _ in $(seq 1 "$rounds"); do
  for m in paper truth ideal tether acoustic; do "$bin" "$m" 30 5; done
done > "$tmp/times"
awk 'NR == FNR { instr[$1] = $2; next }
     { sub(":", "", $1); if (!($1 in best) || $5 < best[$1]) best[$1] = $5 }
     END {
       printf "%-9s %14s %8s %16s %8s\n", "mode", "instr/step", "ratio", "best us/step", "ratio"
       n = split("paper truth ideal tether acoustic", modes, " ")
       for (i = 1; i <= n; i++) { m = modes[i]
         printf "%-9s %13.1fk %7.2fx %16.3f %7.2fx\n", m, instr[m] / 1000, instr[m] / instr["truth"], best[m], best[m] / best["truth"] }
     }' "$tmp/instr" "$tmp/times"
