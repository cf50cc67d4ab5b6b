#!/usr/bin/env bash
# How long a dependency takes to build from clean, with its own dependencies, in release on this
# machine: a throwaway crate (a mktemp folder, removed on exit) that depends on it alone.
# Usage: scripts/dependency-build-time.sh 'parquet = { version = "57", default-features = false }'
# Prints `wall W s, cpu C s` (C: user + system time of every compiler process).
set -euo pipefail
[ $# -eq 1 ] || { echo "usage: $0 'name = \"version\" | { ... }'" >&2; exit 2; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/hauv-dep-build.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
mkdir "$tmp/src"
printf '[package]\nname = "dep-build-time"\nversion = "0.0.0"\nedition = "2024"\n\n[dependencies]\n%s\n' "$1" > "$tmp/Cargo.toml"
echo 'fn main() {}' > "$tmp/src/main.rs"
(cd "$tmp" && cargo fetch --quiet)
/usr/bin/time -f "wall %e s, cpu %U+%S s" -o "$tmp/time" cargo build --quiet --release --manifest-path "$tmp/Cargo.toml"
awk '{ split($5, c, "+"); printf "wall %s s, cpu %.1f s\n", $2, c[1] + c[2] }' "$tmp/time"
