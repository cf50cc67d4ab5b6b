#!/usr/bin/env bash
# The Python package's tests: a fresh virtual environment (a mktemp folder, removed at the end),
# the test dependencies from PyPI, `pip install ./python` (maturin, release), then pytest over
# python/tests (API, errors and their text against the `hauv` binary, numpy dtypes and shapes,
# parity with the CLI's files, campaigns, dask map_shards on a LocalCluster, the paper notebook),
# then the timed benchmarks (reported, not asserted). Everything it started is stopped and removed
# on any exit. Exit status: pytest's (or the failing step's).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
venv=$(mktemp -d "${TMPDIR:-/tmp}/hauv-python-venv.XXXXXX")
cleanup() {
  local rc=$?
  # the dask LocalCluster and the notebook kernel are children of pytest: end any left behind
  pkill -P $$ 2>/dev/null || true
  rm -rf "$venv"
  exit $rc
}
trap cleanup EXIT INT TERM
start=$(date +%s)
python3 -m venv "$venv"
py="$venv/bin/python"
"$py" -m pip install --quiet --upgrade pip
"$py" -m pip install --quiet maturin numpy pandas matplotlib pytest nbclient nbformat ipykernel 'dask[distributed]' scipy pytest-benchmark pyarrow
echo "test-python: dependencies installed ($(( $(date +%s) - start )) s)"
# the command-line binary the tests compare against
cargo build --release --quiet
"$py" -m pip install --quiet ./python
echo "test-python: package built and installed ($(( $(date +%s) - start )) s)"
HAUV_BIN="$root/target/release/hauv" "$py" -m pytest -q -p no:cacheprovider python/tests
echo "test-python: tests done ($(( $(date +%s) - start )) s)"
"$py" python/bench/bench_python.py --repeat 3
echo "test-python: finished in $(( $(date +%s) - start )) s"
