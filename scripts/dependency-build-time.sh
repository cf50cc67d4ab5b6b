#!/usr/bin/env bash
# How long a dependency takes to build from clean, with its own dependencies, in release with
# this project's [profile.release] settings, on this machine: a throwaway crate (a mktemp folder
# with its own target directory, removed on exit) that depends on it alone. Pin the version
# the project's Cargo.lock resolves (`cargo tree -i NAME`) to measure what the project builds.
# Usage: scripts/dependency-build-time.sh 'parquet = { version = "=57.3.3", default-features = false }'
# Prints `wall W s, cpu C s` (C: the user + system time of cargo and everything it ran:
# compilers, build scripts, the linker). Needs GNU time (/usr/bin/time).
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -eq 1 ] || { echo "usage: $0 'name = \"version\" | { ... }'" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "dependency-build-time: /usr/bin/time (GNU time) is not installed" >&2; exit 2; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/hauv-dep-build.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
mkdir "$tmp/src"
{
  printf '[package]\nname = "dep-build-time"\nversion = "0.0.0"\nedition = "2024"\n\n[dependencies]\n%s\n\n' "$1"
  # the project's release profile (codegen units, debug info)
  awk '/^\[profile\.release\]/ { p = 1; print; next } /^\[/ { p = 0 } p' Cargo.toml
} > "$tmp/Cargo.toml"
echo 'fn main() {}' > "$tmp/src/main.rs"
export CARGO_TARGET_DIR="$tmp/target"
unset RUSTC_WRAPPER CARGO_BUILD_RUSTC_WRAPPER
(cd "$tmp" && cargo fetch --quiet)
/usr/bin/time -f "wall %e s, cpu %U+%S s" -o "$tmp/time" cargo build --quiet --release --manifest-path "$tmp/Cargo.toml"
awk '{ split($5, c, "+"); printf "wall %s s, cpu %.1f s\n", $2, c[1] + c[2] }' "$tmp/time"
