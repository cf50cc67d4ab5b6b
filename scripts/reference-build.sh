# Sourced by scripts/reference-speed.sh and scripts/step-time-calibrated.sh (not run alone): the
# closed-loop bench of the commit at which the README's Performance table was measured, built
# once. Expects `set -euo pipefail`, the repository root as the working directory and REF_TARGET_DIR
# already absolute (or unset). Sets REF_COMMIT, REF_MS, tmp (a temporary directory, removed on
# exit), ref_src (the reference's worktree), ref_target and ref_bin (its bench binary).
# With REF_TARGET_DIR the build is kept there and its worktree at $REF_TARGET_DIR-src, for the
# next call (cargo rebuilds a crate whose path changed); otherwise both are temporary.

# the commit whose README measured the paper mission at 3.8-4.1 ms (the midpoint is the reference)
REF_COMMIT=cfe77d9
REF_MS=3.95
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
if [ -n "${REF_TARGET_DIR:-}" ]; then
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
if [ -z "$ref_bin" ]; then
  echo "$(basename "$0"): no closed_loop bench built from $REF_COMMIT in $ref_target" >&2
  exit 2
fi
