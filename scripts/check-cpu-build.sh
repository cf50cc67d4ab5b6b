#!/usr/bin/env bash
# The x86-64-v3 build (scripts/cpu-build.sh) gives bit for bit the default build's results: a
# 20-run paper-robustness campaign's runs.csv (every draw, metric and requirement of every run)
# and the full time series of four scenarios (the paper mission; a sea state with the free surface;
# navigation with sensors and an EKF; three vehicles) are compared byte for byte, and (with gdb) the
# binary's refusal of a CPU without the level is exercised. On a CPU without
# the x86-64-v3 features it says SKIPPED, and why, and exits 0 (the default build is then the only one).
# Usage: scripts/check-cpu-build.sh   (builds both; about 4 min on 2 cores the first time)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/cpu-level.sh
if [[ -n "$v3_missing" ]]; then
  echo "check-cpu-build: SKIPPED: this CPU lacks the x86-64-v3 features:$v3_missing"
  exit 0
fi
cargo build --release --quiet --bin hauv
v3=$(scripts/cpu-build.sh)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sed -e "s#^scenario = \"\.\./#scenario = \"$PWD/#" -e "s/^runs = .*/runs = 20/" campaigns/paper-robustness.toml > "$tmp/c.toml"
differ=0
for b in default v3; do
  bin=target/release/hauv
  [[ $b == v3 ]] && bin=$v3
  "$bin" campaign "$tmp/c.toml" --out "$tmp/$b/campaign" --threads 2 -q --no-report
  for s in paper-trajectory paper-trajectory-sea-state-4 paper-trajectory-realistic three-vehicles-box; do
    "$bin" run "scenarios/$s.toml" --out "$tmp/$b/$s" --quiet --no-plots --force
  done
done
for f in campaign/runs.csv paper-trajectory/timeseries.csv paper-trajectory-sea-state-4/timeseries.csv \
  paper-trajectory-realistic/timeseries.csv three-vehicles-box/timeseries.csv; do
  if cmp -s "$tmp/default/$f" "$tmp/v3/$f"; then
    echo "  identical: $f ($(wc -l < "$tmp/default/$f") lines)"
  else
    echo "  DIFFERENT: $f" >&2
    differ=1
  fi
done
[[ $differ == 0 ]] || { echo "check-cpu-build: the x86-64-v3 build's results differ from the default build's" >&2; exit 1; }
# each binary says which build it is
[[ "$("$v3" --version)" == *"(built for x86-64-v3 CPUs)" && "$(target/release/hauv --version)" != *x86-64-v3* ]] ||
  { echo "check-cpu-build: hauv --version does not tell the two builds apart" >&2; exit 1; }
echo "  --version: $("$v3" --version) / $(target/release/hauv --version)"
# the refusal of a CPU without the level: under gdb, the assembly check's answer is forced to
# "missing" where it is decided (before main, from .init_array); the binary must print its error
# line and exit 1 without reaching main (no version line)
if command -v gdb > /dev/null; then
  out=$(gdb -q -batch -ex 'break *hauv_cpu_v3_decided' -ex run -ex 'set $eax = 0' -ex continue --args "$v3" --version 2>&1)
  if grep -qiE 'ptrace: Operation not permitted|could not (trace|attach)' <<< "$out"; then
    echo "  (gdb may not trace processes here: the refusal path was not exercised)"
  elif grep -q '^error: this hauv was built for x86-64-v3 CPUs' <<< "$out" && grep -q 'exited with code 01' <<< "$out" &&
    ! grep -q '^hauv [0-9]' <<< "$out"; then
    echo "  refusal: with the check's answer forced to 'missing', the binary printed its error line and exited 1 before main"
  else
    echo "check-cpu-build: the forced refusal did not print the error line and exit 1 before main:" >&2
    echo "$out" >&2
    exit 1
  fi
else
  echo "  (no gdb here: the refusal path was not exercised)"
fi
echo "check-cpu-build: the x86-64-v3 build's results are the default build's, bit for bit"
