#!/usr/bin/env bash
# Build hauv for x86-64-v3 CPUs (AVX2, BMI2, FMA and the rest: Intel Haswell of 2013, AMD
# Excavator of 2015 and later) into target/x86-64-v3/release/hauv and print its path. Its results
# are bit for bit the default build's (scripts/check-cpu-build.sh compares them) and its campaigns
# run faster (README, "Campaigns" and "Scale"). On a CPU without those features the binary stops
# with one error line (exit 1) instead of an illegal instruction (src/cli/cpu_level.rs).
# Usage: scripts/cpu-build.sh   (exit 3 when this CPU lacks a feature: build and run it on one that has them)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/cpu-level.sh
if [[ -n "$v3_missing" ]]; then
  echo "cpu-build: this CPU lacks the x86-64-v3 features:$v3_missing; use the default build (cargo build --release)" >&2
  exit 3
fi
RUSTFLAGS="-C target-cpu=x86-64-v3" CARGO_TARGET_DIR=target/x86-64-v3 cargo build --release --quiet --bin hauv
echo "target/x86-64-v3/release/hauv"
