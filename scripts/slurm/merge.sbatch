#!/usr/bin/env bash
# Merge the shards of a `hauv campaign` that ran as a Slurm job array (scripts/slurm/campaign.sbatch)
# into "$OUT/merged" (runs.csv, runs.parquet, campaign.json). Submit it after the array:
#
#   sbatch --dependency=afterok:<array job id> --export=ALL,OUT=...,SHARDS=N scripts/slurm/merge.sbatch
#
# (scripts/slurm/submit.sh does both). afterok: it starts only when every array task succeeded.
#
# Environment:
#   OUT     the campaign output directory holding shard-0 ... shard-(N-1) (required)
#   SHARDS  N, the number of shards (optional but recommended: then every shard-K, K < N, must
#           exist and no other is merged; without it, every "$OUT"/shard-* is merged)
#   HAUV    the hauv binary (optional; default: `hauv` on PATH, else
#           "$SLURM_SUBMIT_DIR/target/release/hauv")
#
#SBATCH --job-name=hauv-campaign-merge
#SBATCH --output=hauv-campaign-merge-%j.out
#SBATCH --ntasks=1
set -euo pipefail

die() {
  echo "merge.sbatch: error: $*" >&2
  exit 2
}

[[ -n "${OUT:-}" ]] || die "OUT is not set (the campaign output directory; pass it with sbatch --export=ALL,OUT=...)"
[[ -d "$OUT" ]] || die "OUT=$OUT: no such directory on $(hostname)"

if [[ -n "${HAUV:-}" ]]; then
  hauv="$HAUV"
elif command -v hauv > /dev/null 2>&1; then
  hauv="$(command -v hauv)"
else
  hauv="${SLURM_SUBMIT_DIR:-.}/target/release/hauv"
fi
[[ -x "$hauv" ]] || die "the hauv binary '$hauv' is not executable on $(hostname) (set HAUV to its path)"

shards=()
if [[ -n "${SHARDS:-}" ]]; then
  [[ "$SHARDS" =~ ^[1-9][0-9]*$ ]] || die "SHARDS=$SHARDS is not a positive integer"
  for ((k = 0; k < SHARDS; k++)); do
    [[ -d "$OUT/shard-$k" ]] || die "$OUT/shard-$k is missing (SHARDS=$SHARDS)"
    shards+=("$OUT/shard-$k")
  done
else
  shopt -s nullglob
  shards=("$OUT"/shard-*)
  shopt -u nullglob
  ((${#shards[@]} > 0)) || die "no $OUT/shard-* directory to merge"
fi

echo "merge.sbatch: job ${SLURM_JOB_ID:-?} on $(hostname): merging ${#shards[@]} shard(s) -> $OUT/merged"
exec "$hauv" campaign merge "${shards[@]}" --out "$OUT/merged"
