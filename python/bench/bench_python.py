"""Timed benchmarks of the Python package (reported, not asserted), measured in one process:

1. `hauv.run` overhead over the Rust run: `hauv.run(default)` (record=True: numpy columns and the
   summary dict) against `run_scenario` into the library's in-memory `TimeSeries`, timed in Rust
   (`hauv._hauv.run_native_seconds`); best of N interleaved repetitions each.
2. `hauv.trajectory` on 10^6 waypoints (1-D, sampled at 10^6 query times, derivatives 0-4)
   against scipy's `make_interp_spline(k=7)` with clamped v = a = j = 0 at both ends, then
   evaluated at the same times for derivatives 0-4; best of N interleaved repetitions each.

    python python/bench/bench_python.py [--repeat N] [--write]

`--write` replaces the block `<!-- BEGIN generated: python-performance -->` of README.md.

numpy's OpenBLAS is limited to one thread (`OPENBLAS_NUM_THREADS=1`, set before numpy is imported):
its idle worker threads otherwise spin on the second CPU of a 2-CPU machine during both sides of
every timing (neither side calls BLAS: scipy's banded solve and hauv are single-threaded).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import pathlib
import platform
import re
import time

import numpy as np
import scipy
from scipy.interpolate import make_interp_spline

import hauv

ROOT = pathlib.Path(__file__).resolve().parents[2]


def best(f, repeat):
    out = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        out.append(time.perf_counter() - t)
    return min(out)


def run_overhead(repeat):
    s = hauv.Scenario.default()
    py, native = [], []
    for _ in range(repeat):
        t = time.perf_counter()
        hauv.run(s)
        py.append(time.perf_counter() - t)
        native.extend(hauv._hauv.run_native_seconds(s, True, 1))
    return min(py), min(native)


def trajectory_speed(repeat, n=1_000_000):
    rng = np.random.default_rng(0)
    t = np.cumsum(rng.uniform(0.5, 1.5, size=n))
    y = np.sin(t * 1e-2) + 0.1 * rng.normal(size=n)
    q = np.linspace(t[0], t[-1], n)
    bc = ([(1, 0.0), (2, 0.0), (3, 0.0)], [(1, 0.0), (2, 0.0), (3, 0.0)])

    def ours():
        return hauv.trajectory(t, y, q)

    def theirs():
        spl = make_interp_spline(t, y, k=7, bc_type=bc)
        return [spl(q, nu) for nu in range(5)]

    a, b = ours(), theirs()
    scale = np.abs(b[0]).max()
    agree = float(np.abs(a["p"][:, 0] - b[0]).max() / scale)
    # interleaved, like the run pairs: a slow spell of a shared machine hits both sides
    h, sp = [], []
    for _ in range(repeat):
        h.append(best(ours, 1))
        sp.append(best(theirs, 1))
    return min(h), min(sp), agree


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--write", action="store_true")
    a = ap.parse_args()
    py, native = run_overhead(max(a.repeat, 5) * 6)
    h, sp, agree = trajectory_speed(a.repeat)
    load = os.getloadavg()[0]
    block = "\n".join([
        "| measured in one process (best of the repetitions) | hauv | reference | ratio |",
        "|---|---|---|---|",
        f"| `hauv.run(default)` (4000 steps, every column recorded into numpy, the summary as dicts) against `run_scenario` into the library's `TimeSeries`, timed in Rust | {py * 1e3:.1f} ms | {native * 1e3:.1f} ms | overhead **{(py / native - 1) * 100:+.1f}%** |",
        f"| `hauv.trajectory`, 10^6 waypoints, 10^6 query times, derivatives 0-4, against scipy `make_interp_spline(k=7)` clamped plus 5 evaluations (agreeing to {agree:.1e} of the range) | {h:.3f} s | {sp:.3f} s | **{sp / h:.1f}x** faster |",
        "",
        f"python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}; {os.cpu_count()} CPUs, load average {load:.1f}; `python python/bench/bench_python.py --write` ({a.repeat} repetitions).",
    ])
    print(block)
    if a.write:
        readme = ROOT / "README.md"
        text = readme.read_text()
        pat = re.compile(r"(<!-- BEGIN generated: python-performance -->\n).*?(<!-- END generated: python-performance -->)", re.S)
        if not pat.search(text):
            raise SystemExit("README.md has no python-performance block")
        readme.write_text(pat.sub(lambda m: m.group(1) + block + "\n" + m.group(2), text))


if __name__ == "__main__":
    main()
