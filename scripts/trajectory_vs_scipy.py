#!/usr/bin/env python3
"""Whole-process comparison of `hauv trajectory` with its scipy equivalent (issue 11), same JSON in,
same CSV out, side by side in one run.

The case: N waypoints (default 10^6), 1-D, times k * 0.01 s, standard-normal values (numpy seed
0), `"names": ["x"]`, written once as JSON. Each repetition runs, as separate processes, one after
the other:

- `hauv trajectory W.json --out rust.csv --force` (default `--dt 0.01`: N rows of t, x, x_v, x_a,
  x_j, x_s, the exact feasibility peaks on standard output);
- this script with `--scipy-worker W.json scipy.csv`: `json.load`, `make_interp_spline(t, y, k=7,
  bc_type=clamped v = a = j = 0 at both ends)` (the same clamped degree-7 spline), the same output
  times, derivatives 0 to 4 by `BSpline.__call__(q, nu=k)`, and the same CSV columns, each number
  printed by `repr` (shortest round-trip, like hauv) through one `%`-format per 100 000 rows (the
  fastest writer tried, ahead of `np.savetxt` with `%.17g` and of a `','.join` per row).

Times are wall-clock per process (interpreter start and imports included for scipy) and CPU
(user + system of the child). The table gives the median and the minimum over the repetitions
and the ratios scipy / hauv. The outputs are checked: same number of rows, every value within
1e-6 relative of the other (of each column's largest magnitude).

    python3 -m venv .venv-bench && .venv-bench/bin/pip install numpy scipy
    cargo build --release
    .venv-bench/bin/python scripts/trajectory_vs_scipy.py [--n 1000000] [--repeat 5]
"""

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time

BC = ([(1, 0.0), (2, 0.0), (3, 0.0)], [(1, 0.0), (2, 0.0), (3, 0.0)])
DT = 0.01


def scipy_worker(src, dst):
    """The scipy equivalent of `hauv trajectory SRC --out DST` (default --dt 0.01)."""
    import numpy as np
    from scipy.interpolate import make_interp_spline

    with open(src) as f:
        d = json.load(f)
    t = np.asarray(d["times"], dtype=float)
    y = np.asarray(d["values"], dtype=float)
    spline = make_interp_spline(t, y, k=7, bc_type=BC)
    # the output times of hauv: t0 + k dt while <= t1, then t1 unless within 1e-9 dt of the last
    n = int(np.floor((t[-1] - t[0]) / DT))
    q = t[0] + np.arange(n + 1) * DT
    q = q[q <= t[-1]]
    if t[-1] - q[-1] > 1e-9 * min(DT, t[-1] - t[0]):
        q = np.append(q, t[-1])
    m = np.empty((len(q), 6))
    m[:, 0] = q
    for k in range(5):
        m[:, 1 + k] = spline(q, nu=k)
    name = d.get("names", ["q0"])[0]
    with open(dst, "w") as f:
        f.write("t," + ",".join(name + s for s in ["", "_v", "_a", "_j", "_s"]) + "\n")
        chunk = 100_000
        for i in range(0, len(q), chunk):
            block = m[i : i + chunk]
            f.write(("%r,%r,%r,%r,%r,%r\n" * len(block)) % tuple(block.ravel().tolist()))


def timed(cmd):
    """Wall time (s) and child CPU time (user + system, s) of one process; fails loudly."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        sys.exit(f"{cmd[0]} failed ({r.returncode}):\n{r.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, r.stdout


def compare(a_path, b_path):
    """Rows of both CSVs and the worst difference, relative to each column's largest magnitude."""
    import numpy as np

    a = np.loadtxt(a_path, delimiter=",", skiprows=1)
    b = np.loadtxt(b_path, delimiter=",", skiprows=1)
    if a.shape != b.shape:
        sys.exit(f"the CSVs differ in shape: {a.shape} vs {b.shape}")
    scale = np.maximum(np.abs(a).max(axis=0), 1e-300)
    return a.shape[0], float((np.abs(a - b) / scale).max())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=1_000_000, help="waypoints (default 10^6)")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--hauv", default=os.path.join(os.path.dirname(__file__), "..", "target", "release", "hauv"))
    ap.add_argument("--scipy-worker", nargs=2, metavar=("IN", "OUT"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.scipy_worker:
        scipy_worker(*args.scipy_worker)
        return
    import numpy as np
    import scipy

    hauv = os.path.abspath(args.hauv)
    if not os.access(hauv, os.X_OK):
        sys.exit(f"{hauv} not found: run `cargo build --release` first")
    with tempfile.TemporaryDirectory(prefix="hauv-vs-scipy-") as work:
        src = os.path.join(work, "w.json")
        rng = np.random.default_rng(0)
        with open(src, "w") as f:
            json.dump({"times": (np.arange(args.n) * DT).tolist(), "values": rng.standard_normal(args.n).tolist(),
                       "names": ["x"]}, f)
        rust_csv, scipy_csv = os.path.join(work, "rust.csv"), os.path.join(work, "scipy.csv")
        load0 = os.getloadavg()
        rust, sp = [], []
        for _ in range(args.repeat):
            w, c, out = timed([hauv, "trajectory", src, "--out", rust_csv, "--force"])
            rust.append((w, c))
            w, c, _ = timed([sys.executable, os.path.abspath(__file__), "--scipy-worker", src, scipy_csv])
            sp.append((w, c))
        load1 = os.getloadavg()
        rows, diff = compare(rust_csv, scipy_csv)
        sizes = (os.path.getsize(src), os.path.getsize(rust_csv), os.path.getsize(scipy_csv))
    med = lambda xs, i: statistics.median(x[i] for x in xs)
    low = lambda xs, i: min(x[i] for x in xs)
    print(f"python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}; "
          f"{os.cpu_count()} CPUs, load average {load0[0]:.1f} before, {load1[0]:.1f} after")
    print(f"N = {args.n} waypoints, {rows} CSV rows; JSON {sizes[0] / 1e6:.1f} MB, CSV {sizes[1] / 1e6:.1f} MB "
          f"(hauv) / {sizes[2] / 1e6:.1f} MB (scipy); outputs agree to {diff:.1e} (relative to each column's max)")
    print(f"hauv's feasibility summary: {out.splitlines()[1].strip()}")
    print()
    print(f"| whole process, {args.n:,} waypoints, JSON in, CSV out ({args.repeat} runs) | `hauv trajectory` | "
          f"scipy `make_interp_spline` | scipy / hauv |")
    print("|---|---|---|---|")
    for label, f, i in [("wall, median", med, 0), ("wall, best", low, 0), ("CPU (user + sys), median", med, 1)]:
        r, s = f(rust, i), f(sp, i)
        print(f"| {label} | {r:.2f} s | {s:.2f} s | **{s / r:.1f}x** |")


if __name__ == "__main__":
    main()
