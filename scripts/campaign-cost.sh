#!/usr/bin/env bash
# Instructions per run and per step of one paper-robustness campaign run (callgrind, counting
# only sim::engine::simulate: the closed loop with the streaming metrics and the connection
# loads, without the scenario set-up), and of the whole run with its set-up. Instruction counts do not depend on the machine's load,
# so they compare builds where wall times on a shared machine cannot.
# Usage: scripts/campaign-cost.sh [RUNS]   (default 2; needs valgrind; HAUV_BIN=path counts that
# binary, e.g. the x86-64-v3 build of scripts/cpu-build.sh, instead of building target/release/hauv)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-2}
command -v valgrind > /dev/null || { echo "campaign-cost: valgrind is not installed" >&2; exit 2; }
hauv=${HAUV_BIN:-target/release/hauv}
[[ -n "${HAUV_BIN:-}" ]] || cargo build --release --quiet --bin hauv
[[ -x "$hauv" ]] || { echo "campaign-cost: no executable $hauv" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sed -e "s#^scenario = \"\.\./#scenario = \"$PWD/#" -e "s/^runs = .*/runs = $runs/" campaigns/paper-robustness.toml > "$tmp/c.toml"
valgrind --tool=callgrind --callgrind-out-file="$tmp/cg" --toggle-collect='hauv::sim::engine::simulate*' \
  "$hauv" campaign "$tmp/c.toml" --out "$tmp/out" --threads 1 -q --no-report 2> "$tmp/log" > /dev/null
refs=$(grep -oE 'refs: +[0-9,]+' "$tmp/log" | tr -d ', ' | cut -d: -f2)
# steps of one run: the manifest's duration over the base scenario's [simulation] dt
dt=$(sed -n '/^\[simulation\]/,/^\[/s/^dt *= *\([0-9.eE+-]*\).*/\1/p' scenarios/paper-trajectory.toml | head -n 1)
steps=$(python3 -c 'import json, sys; print(round(json.load(open(sys.argv[1]))["duration"] / float(sys.argv[2])))' \
  "$tmp/out/manifest.json" "$dt")
# the whole run as a campaign worker does it: the draws, the scenario built from the file, the
# plant, the driver, the simulation and the row (everything under runner::run_one)
rm -rf "$tmp/out"
valgrind --tool=callgrind --callgrind-out-file="$tmp/cg-run" --toggle-collect='hauv::app::campaign::runner::run_one*' \
  "$hauv" campaign "$tmp/c.toml" --out "$tmp/out" --threads 1 -q --no-report 2> "$tmp/log-run" > /dev/null
whole=$(grep -oE 'refs: +[0-9,]+' "$tmp/log-run" | tr -d ', ' | cut -d: -f2)
echo "paper-robustness: $runs runs, $((refs / runs)) instructions per run, $((refs / runs / steps)) per step ($steps steps); the whole run with its set-up $((whole / runs)) instructions"
