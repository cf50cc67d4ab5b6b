#!/usr/bin/env python3
"""Time scipy's clamped degree-7 interpolating spline (the paper's minimum-snap system) on the
same cases as `benches/trajectory.rs`: 1-D, uniform dt = 0.01 s, random values, N = 1e3..1e6
waypoints, and the paper's 1000-waypoint case. Prints the minimum of `--repeat` runs per size.

    python3 scripts/bench_scipy_minsnap.py [--ns 1000 10000 100000 1000000] [--repeat 5]
    python3 scripts/bench_scipy_minsnap.py --pp     # also time the conversion to PPoly

scipy is not needed by CI; install it with `pip install scipy` (a venv is fine). Compare the
output with `cargo bench --bench trajectory` (group `solve_1d`, `paper_n1000`).
"""

import argparse
import platform
import sys
import time

try:
    import numpy as np
    import scipy
    from scipy.interpolate import PPoly, make_interp_spline
except ImportError:  # pragma: no cover
    sys.exit("scipy and numpy are required: pip install scipy")

BC = ([(1, 0.0), (2, 0.0), (3, 0.0)], [(1, 0.0), (2, 0.0), (3, 0.0)])


def best_of(fn, repeat):
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ns", type=int, nargs="+", default=[1000, 10_000, 100_000, 1_000_000])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--pp", action="store_true", help="also time spline -> PPoly (piecewise coefficients)")
    args = ap.parse_args()
    print(f"python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}")
    rng = np.random.default_rng(0)
    print(f"{'N':>9} {'make_interp_spline':>20} {'+ PPoly.from_spline':>20} {'per piece':>12}")
    for n in args.ns:
        t = np.arange(n) * 0.01
        y = rng.standard_normal(n)
        repeat = args.repeat if n < 1_000_000 else max(3, args.repeat // 2)
        ts = best_of(lambda: make_interp_spline(t, y, k=7, bc_type=BC), repeat)
        line = f"{n:>9} {ts * 1e3:>17.3f} ms"
        if args.pp:
            tp = best_of(lambda: PPoly.from_spline(make_interp_spline(t, y, k=7, bc_type=BC)), repeat)
            line += f" {tp * 1e3:>17.3f} ms"
        else:
            line += f" {'-':>20}"
        line += f" {ts / (n - 1) * 1e9:>9.1f} ns"
        print(line, flush=True)
    # sanity: the clamped ends hold
    s = make_interp_spline(np.arange(1000) * 0.01, rng.standard_normal(1000), k=7, bc_type=BC)
    ends = [abs(float(s(x, nu=d))) for x in (0.0, 9.99) for d in (1, 2, 3)]
    print(f"paper case N = 1000 above; end derivatives v, a, j at both ends: max {max(ends):.1e}")


if __name__ == "__main__":
    main()
