#!/usr/bin/env bash
# Shared by scripts/cpu-build.sh and scripts/check-cpu-build.sh (sourced): `v3_missing` holds the
# x86-64-v3 features this CPU lacks, from /proc/cpuinfo's flags (empty: the level is there).
v3_missing=""
if [[ "$(uname -m)" != x86_64 ]]; then
  v3_missing=" (not an x86_64 machine: $(uname -m))"
elif [[ -r /proc/cpuinfo ]]; then
  flags=" $(grep -m1 '^flags' /proc/cpuinfo | cut -d: -f2 || true) "
  # the CPU flags of x86-64-v2 and -v3 as Linux names them (`abm` is LZCNT, `pni` SSE3)
  for f in pni ssse3 cx16 sse4_1 sse4_2 popcnt lahf_lm fma movbe xsave avx f16c bmi1 avx2 bmi2 abm; do
    [[ "$flags" == *" $f "* ]] || v3_missing="$v3_missing $f"
  done
else
  v3_missing=" (no /proc/cpuinfo to read)"
fi
