"""hauv: the hauv-transport simulator from Python.

Cooperative underwater transportation by several hovering AUVs rigidly carrying one payload,
simulated by the Rust library ``hauv-transport``: every number comes from it (this package only
converts its results to numpy arrays, Python dicts and pandas DataFrames).

Conventions (as everywhere in hauv): SI units (m, s, kg, N, N m, rad), NED earth frame (z down,
z = 0 at the free surface), body axes x forward, y starboard, z down, zyx Euler angles, SNAME
names and signs.

>>> import hauv
>>> s = hauv.Scenario.default().with_(**{"control.gains.x.kp": 1e4})
>>> r = hauv.run(s)
>>> r.summary["closed_loop"]["all_requirements_met"], r.timeseries["x"].dtype
(True, dtype('float64'))

Errors raise :class:`HauvError` subclasses whose text is what the ``hauv`` command prints after
``error:`` (file, key, reason); the GIL is released while the library works.
"""

from __future__ import annotations

import json
import os
from typing import Any, Sequence

import numpy as np

from . import _hauv
from ._hauv import (
    ConfigError,
    HauvError,
    ModelError,
    OutputError,
    RefusedError,
    Result,
    Scenario,
    SimulationError,
    __version__,
)

__all__ = [
    "Scenario",
    "Result",
    "run",
    "body",
    "allocation",
    "trajectory",
    "campaign",
    "merge",
    "read_runs",
    "design",
    "HauvError",
    "ConfigError",
    "ModelError",
    "SimulationError",
    "RefusedError",
    "OutputError",
    "__version__",
]


def run(scenario: Scenario, record: bool = True, *, allow_infeasible: bool = False, record_every: int = 1) -> Result:
    """Run ``scenario`` as ``hauv run`` does and return its :class:`Result`.

    A closed-loop mission the thrusters cannot fly is refused before the run
    (:class:`RefusedError`) unless ``allow_infeasible``. With ``record`` the time series is kept
    in memory (every ``record_every``-th step and the last, as ``--record-every``), one float64
    array per column of ``timeseries.csv``; without it only the summary is made (the metrics
    stream with the run). The GIL is released during the run, so runs in threads go in parallel.
    """
    return _hauv.run(scenario, record, allow_infeasible=allow_infeasible, record_every=record_every)


def _arrays(d: dict, keys: Sequence[str]) -> dict:
    for k in keys:
        if k in d:
            d[k] = np.array(d[k], dtype=np.float64)
    return d


def body(scenario: Scenario) -> dict[str, Any]:
    """The combined body a run of ``scenario`` uses: the document of ``hauv body --json``.

    ``M_RB``, ``M_A``, ``D_L``, ``D_Q`` are (6, 6) float64 arrays (body axes about O; ``M_A``,
    ``D_L``, ``D_Q`` with the positive left-hand-side sign of ``M nu_dot + C nu + D nu + g = tau``),
    ``r_bg`` and ``r_bb`` (3,) arrays (m, body axes); ``mass`` kg, ``weight`` and ``buoyancy`` N;
    ``parameters`` every parameter with unit, status and source; ``parts`` each part.
    """
    d = _hauv.body(scenario)
    _arrays(d, ["M_RB", "M_A", "D_L", "D_Q", "r_bg", "r_bb"])
    for p in d.get("parts", []):
        _arrays(p, ["position"])
    return d


def allocation(scenario: Scenario) -> dict[str, Any]:
    """The thrust allocation of ``scenario``: the document of ``hauv allocation --json``.

    ``T_a`` is a (6, n) float64 array (rows X, Y, Z in N and K, M, N in N m per newton of thrust,
    body axes about O; columns ``columns``, ``<vehicle>.<thruster>``), ``pseudo_inverse`` its
    (n, 6) Moore-Penrose inverse, ``rank`` an int, ``attainable`` six ``{min, max}`` (N, N m) and
    ``thrusters`` each with ``position`` and ``direction`` (3,) arrays in frame O and its limits
    ``min``, ``max`` (N).
    """
    d = _hauv.allocation(scenario)
    _arrays(d, ["T_a", "pseudo_inverse"])
    for t in d.get("thrusters", []):
        _arrays(t, ["position", "direction"])
    return d


def _f64(name: str, a: Any, ndim: Sequence[int]) -> np.ndarray:
    try:
        arr = np.ascontiguousarray(a, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ConfigError(f"hauv.trajectory(): key `{name}`: not an array of numbers: {e}") from None
    if arr.ndim not in ndim:
        shapes = " or ".join({1: "(n,)", 2: "(n, dims)"}[n] for n in ndim)
        raise ConfigError(f"hauv.trajectory(): key `{name}`: an array of shape {arr.shape}: give {shapes}")
    return arr


def trajectory(times: Any, values: Any, query_times: Any, rest_at: Any = None) -> dict[str, np.ndarray]:
    """The minimum-snap trajectory of ``hauv trajectory`` through ``values`` at ``times``.

    ``times`` (s, strictly increasing, at least 2), ``values`` shaped (waypoints,) or
    (waypoints, dims) in the axes' own units, ``rest_at`` waypoint times (s) where the trajectory
    stops (v = a = j = 0; both ends always do). Sampled at ``query_times`` (s, within the first
    and last time; at a stop the piece that starts there is used). Returns ``{"t": (q,), "p",
    "v", "a", "j", "s": (q, dims)}``: the value and its first four time derivatives (float64;
    ``dims`` is 1 for 1-D ``values``). Bad input raises :class:`ConfigError` naming the argument
    like the command names the JSON key (``hauv.trajectory(): key `times[3]`: ...``).
    """
    t = _f64("times", times, (1,))
    v = _f64("values", values, (1, 2))
    q = _f64("query_times", query_times, (1,))
    r = None if rest_at is None else _f64("rest_at", rest_at, (1,))
    return _hauv.trajectory(t, v, q, r)


def _shard_text(shard: Any) -> str | None:
    if shard is None:
        return None
    if isinstance(shard, str):
        return shard
    k, n = shard
    return f"{int(k)}/{int(n)}"


def read_runs(directory: str | os.PathLike, *, source: str = "csv") -> "pandas.DataFrame":  # noqa: F821
    """The runs table of a campaign directory as a pandas DataFrame, with ``attrs["dir"]`` and,
    when present, ``attrs["stats"]`` (``campaign.json``) and ``attrs["manifest"]``
    (``manifest.json``).

    ``source="csv"`` reads ``runs.csv`` (every number read back to the same float64; an empty
    cell is NaN). ``source="parquet"`` reads ``runs.parquet``, the same table typed (needs
    ``pyarrow``, the ``parquet`` extra), as pandas converts it: ``index``, ``grid_point`` and
    integer draws int64 (float64 with NaN when a value is missing), numbers float64 (NaN where
    empty), ``pass`` bool, a ``req.*`` column bool (object with None where not judged), words
    strings (None where empty)."""
    import pandas as pd

    d = os.fspath(directory)
    if source == "parquet":
        df = pd.read_parquet(os.path.join(d, "runs.parquet"))
    elif source == "csv":
        # pandas 3 parses round-trip by default (and deprecates the argument); pandas 2 needs it
        exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
        df = pd.read_csv(os.path.join(d, "runs.csv"), keep_default_na=False, na_values=[""], **exact)
    else:
        raise ValueError(f"source must be \"csv\" or \"parquet\", got {source!r}")
    df.attrs["dir"] = d
    for key, name in (("stats", "campaign.json"), ("manifest", "manifest.json")):
        p = os.path.join(d, name)
        if os.path.exists(p):
            with open(p, encoding="utf-8") as f:
                df.attrs[key] = json.load(f)
    return df


def campaign(file: str | os.PathLike, out: str | os.PathLike, *, threads: int = 0, shard: Any = None,
             resume: bool = False, report: bool = True) -> "pandas.DataFrame":  # noqa: F821
    """Run the campaign file ``file`` into the directory ``out`` as ``hauv campaign FILE --out OUT``
    does, and return its runs table (``runs.csv``) as a pandas DataFrame (see :func:`read_runs`).

    ``threads`` workers (0: one per core), ``shard`` ``(k, n)`` or ``"k/n"`` to run only the k-th
    of n contiguous blocks of runs (join them with :func:`merge`), ``resume`` to finish an
    interrupted campaign, ``report`` to write ``report.html``. The GIL is released while it runs.
    """
    d = _hauv.campaign(file, out, threads=threads, shard=_shard_text(shard), resume=resume, report=report)
    return read_runs(d)


def merge(dirs: Sequence[str | os.PathLike], out: str | os.PathLike, *, report: bool = True) -> "pandas.DataFrame":  # noqa: F821
    """Join the shard directories ``dirs`` of one campaign into ``out`` as ``hauv campaign merge``
    does (the same files as the campaign run in one process) and return the runs table."""
    d = _hauv.merge([os.fspath(x) for x in dirs], out, report=report)
    return read_runs(d)


def design(file: str | os.PathLike, out: str | os.PathLike, *, force: bool = False, plots: bool = True) -> dict[str, Any]:
    """Design the fleet of the design file ``file`` into the directory ``out`` as ``hauv design
    FILE --out OUT`` does: the smallest number of vehicles (and arrangement) meeting every margin,
    its ``params.toml`` and ``scenario.toml``, the verification run, the short campaign, the plots
    and ``report.html``. Returns ``design.json`` as dicts (``result["chosen"]["n"]``, the
    ``candidates``, ``why_not_smaller``, ``verification``, ``campaign``). ``force`` replaces an
    existing ``out``; ``plots=False`` skips the figures. The GIL is released while it runs."""
    return json.loads(_hauv.design(file, out, force=force, plots=plots))
