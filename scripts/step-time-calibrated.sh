#!/usr/bin/env bash
# The closed-loop step time of the EKF modes on the criterion bench (benches/closed_loop.rs),
# expressed at the machine speed of the README's Performance table, with the instructions per
# step (scripts/step-cost.sh).
#
# This machine is a shared VM whose speed changes between sessions (2.5-4x). So this script
# times, interleaved in one session: the Performance table's reference row (the paper's
# 3000-step mission, `mission_3000_steps_paper`) built from the commit at which that row was
# measured (REF_COMMIT, then REF_MS ms), and the current build's closed-loop benches. The factor
# `f = reference now / REF_MS` is how much slower the machine runs now, and each current time
# divided by `f` is that time at the Performance table's speed. Each time is the best of the
# rounds' criterion estimates (a shared machine only ever slows a run down).
# Usage: scripts/step-time-calibrated.sh [--write] [ROUNDS]   (default 3 rounds; builds
# REF_COMMIT, ~10 min, in a temporary directory; with REF_TARGET_DIR the build is kept there,
# with its worktree at $REF_TARGET_DIR-src, as scripts/reference-speed.sh keeps it; needs valgrind). --write
# replaces the block between `<!-- BEGIN generated: ekf-step-time -->` and
# `<!-- END generated: ekf-step-time -->` in README.md.
set -euo pipefail
# absolute, from the caller's directory: cargo reads CARGO_TARGET_DIR relative to the one it builds in
[ -z "${REF_TARGET_DIR:-}" ] || REF_TARGET_DIR=$(realpath -m "$REF_TARGET_DIR")
cd "$(dirname "$0")/.."
write=0
if [ "${1:-}" = "--write" ]; then
  write=1
  shift
fi
rounds=${1:-3}
# the reference build: REF_COMMIT, REF_MS, tmp, ref_src, ref_bin
source scripts/reference-build.sh
cargo bench --quiet --bench closed_loop --no-run > /dev/null 2>&1
bench_bin() { find "$1/release/deps" -maxdepth 1 -type f -executable -name 'closed_loop-*' -printf '%T@ %p\n' | sort -n | tail -n 1 | cut -d' ' -f2; }
cur_bin=$(bench_bin target)
# instructions per step (callgrind; one quick timing round, unused)
scripts/step-cost.sh 1 > "$tmp/instr"
# criterion's point estimate (the middle of "time: [lo est hi]") in ms
estimate() {
  "$@" 2>&1 | awk '/time:/ { v = $4; u = $5; if (u == "µs" || u == "us") v /= 1000; if (u == "s") v *= 1000; print v; exit }'
}
args=(--bench --noplot --warm-up-time 1 --measurement-time 3)
load=$(cut -d' ' -f1 /proc/loadavg)
for r in $(seq 1 "$rounds"); do
  echo "reference $r $(cd "$ref_src" && estimate "$ref_bin" "${args[@]}" 'mission_3000_steps_paper$')"
  for b in paper ekf_ideal_link ekf_tether ekf_acoustic; do
    echo "$b $r $(estimate "$cur_bin" "${args[@]}" "mission_3000_steps_${b}\$")"
  done
done > "$tmp/times"
awk -v ref="$REF_MS" -v commit="$REF_COMMIT" -v load="$load" -v rounds="$rounds" '
  NR == FNR { if ($1 != "mode") instr[$1] = $2; next }
  { if (!($1 in best) || $3 < best[$1]) best[$1] = $3 }
  END {
    f = best["reference"] / ref
    print "| closed-loop step (criterion `benches/closed_loop.rs`, 3000 steps; the EKF rows fly `paper-trajectory-realistic`) | instructions per step | time per step now | at the Performance table'"'"'s speed | target |"
    print "|---|---|---|---|---|"
    n = split("paper ekf_ideal_link ekf_tether ekf_acoustic", b, " ")
    split("paper ideal tether acoustic", m, " ")
    split("the paper mission on the true state (`paper-trajectory.toml`, the reference row)|sensors and the EKF, ideal link|sensors and the EKF, tether|sensors and the EKF, acoustic link (`paper-trajectory-acoustic`)", label, "|")
    for (i = 1; i <= n; i++) {
      t = best[b[i]] / 3
      target = (b[i] == "ekf_ideal_link") ? ((t / f <= 5) ? "<= 5 us: **met**" : "<= 5 us: **not met**") : ""
      printf "| %s | %s | %.2f us | **%.2f us** | %s |\n", label[i], instr[m[i]], t, t / f, target
    }
    printf "\nThe reference build (%s, the Performance table'"'"'s commit) ran the paper mission in %.2f ms in the same session against %.2f ms when the table was measured: the machine ran %.2fx slower (best of %d interleaved rounds, load average %s on 2 cores). `scripts/step-time-calibrated.sh --write` regenerates this block.\n", commit, best["reference"], ref, f, rounds, load
  }' <(awk '$1 != "mode" { printf "%s %s\n", $1, $2 }' "$tmp/instr") "$tmp/times" > "$tmp/block"
cat "$tmp/block"
if [ "$write" = 1 ]; then
  python3 - "$tmp/block" << 'EOF'
import pathlib, re, sys
block = pathlib.Path(sys.argv[1]).read_text().rstrip("\n")
readme = pathlib.Path("README.md")
text = readme.read_text()
pattern = re.compile(r"(<!-- BEGIN generated: ekf-step-time -->\n).*?(<!-- END generated: ekf-step-time -->)", re.S)
if not pattern.search(text):
    sys.exit("README.md has no ekf-step-time block")
readme.write_text(pattern.sub(lambda m: m.group(1) + block + "\n" + m.group(2), text))
print("README.md: ekf-step-time block written")
EOF
fi
