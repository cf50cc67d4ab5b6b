"""hauv.run: numpy dtypes and shapes, parity with `hauv run` (timeseries.csv to the last digit,
summary.json, the plots), record_every, to_pandas, and the GIL released during the run."""

from __future__ import annotations

import csv
import json
import threading

import numpy as np
import pytest

import hauv


def read_csv_exact(path):
    """Columns of a CSV as float64, each value parsed by Python's correctly rounded float()."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    names = rows[0]
    cols = {n: np.array([float(r[j]) for r in rows[1:]], dtype=np.float64) for j, n in enumerate(names)}
    return names, cols


@pytest.fixture(scope="module")
def default_run():
    return hauv.run(hauv.Scenario.default())


@pytest.fixture(scope="module")
def cli_default(tmp_path_factory, cli):
    out = tmp_path_factory.mktemp("cli") / "run"
    cli("run", "--out", out, "--quiet")
    return out


def test_dtypes_and_shapes(default_run):
    ts = default_run.timeseries
    s = hauv.Scenario.default()
    assert list(ts) == s.columns == default_run.columns
    for name, a in ts.items():
        assert isinstance(a, np.ndarray) and a.dtype == np.float64, name
        assert a.shape == (s.steps + 1,), name
        assert a.flags["C_CONTIGUOUS"], name
    assert ts["t"][0] == 0.0 and ts["t"][-1] == 40.0
    assert default_run.passed is True
    req = default_run.requirements
    assert set(req) == {"connection_intact", "tracking_within_tolerance", "attitude_stable", "submerged"}
    assert all(v["pass"] is True for v in req.values())
    assert default_run.summary["requirements"] is not None


def test_time_series_equals_the_cli_csv_to_the_last_digit(default_run, cli_default):
    names, cols = read_csv_exact(cli_default / "timeseries.csv")
    ts = default_run.timeseries
    assert names == list(ts)
    for n in names:
        a, b = ts[n], cols[n]
        assert a.shape == b.shape, n
        # bit for bit (the CSV holds the shortest text that reads back to the same f64)
        assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), (n, np.flatnonzero(a != b)[:5])


def test_summary_equals_summary_json(default_run, cli_default):
    want = json.loads((cli_default / "summary.json").read_text())
    got = default_run.summary
    # the start time of each run differs; nothing else may
    assert want["provenance"].pop("run_at_utc") and got["provenance"]["run_at_utc"]
    got = dict(got, provenance={k: v for k, v in got["provenance"].items() if k != "run_at_utc"})
    assert got == want
    assert json.loads(json.dumps(got)) == got


def test_plots_and_report_are_the_cli_s(default_run, cli_default, tmp_path):
    paths = default_run.plots(tmp_path / "plots")
    svgs = sorted(p.name for p in paths if p.suffix == ".svg")
    want = sorted(p.name for p in (cli_default / "plots").glob("*.svg"))
    assert svgs == want and len(svgs) >= 6
    for name in svgs:
        assert (tmp_path / "plots" / name).read_bytes() == (cli_default / "plots" / name).read_bytes(), name
    report = default_run.report(tmp_path / "report.html")
    html = report.read_text()
    cli_html = (cli_default / "report.html").read_text()
    strip = lambda t: "\n".join(line for line in t.splitlines() if "Z<" not in line and "run_at" not in line)  # noqa: E731
    assert len(html) == len(cli_html)
    assert strip(html).count("<svg") == strip(cli_html).count("<svg")


def test_record_every_matches_the_cli(cli, tmp_path):
    s = hauv.Scenario.default().with_("simulation.duration=10.0", "trajectory.waypoints[1].duration=0.5",
                                      "trajectory.waypoints[2].duration=0.5")
    out = tmp_path / "every"
    cli("run", "--set", "simulation.duration=10.0", "--set", "trajectory.waypoints[1].duration=0.5",
        "--set", "trajectory.waypoints[2].duration=0.5", "--record-every", "7", "--no-plots", "--quiet",
        "--allow-infeasible", "--out", out)
    r = hauv.run(s, record_every=7, allow_infeasible=True)
    names, cols = read_csv_exact(out / "timeseries.csv")
    assert len(cols["t"]) == 1000 // 7 + 2  # every 7th of 1000 steps, the first and the last
    for n in names:
        assert np.array_equal(r.timeseries[n], cols[n]), n
    assert r.summary["provenance"]["record_every"] == 7


def test_without_recording_and_to_pandas(default_run):
    r = hauv.run(hauv.Scenario.default(), record=False)
    assert r.timeseries is None and r.columns == []
    with pytest.raises(ValueError, match="not recorded"):
        r.plots("unused")
    # the same metrics whether or not the rows are kept
    assert r.summary["metrics"] == default_run.summary["metrics"]
    df = default_run.to_pandas()
    assert list(df.columns) == default_run.columns and len(df) == 4001
    assert (df.dtypes == np.float64).all()
    assert np.array_equal(df["x"].to_numpy(), default_run.timeseries["x"])


def test_open_loop_has_no_requirements(root):
    r = hauv.run(hauv.Scenario.load(root / "scenarios" / "open-loop-explicit.toml"))
    assert r.requirements is None and r.passed is None
    assert "X" in r.timeseries and "x_d" not in r.timeseries


def test_schema_names_every_column_with_its_unit(default_run):
    cols = default_run.schema["columns"]
    assert [c["name"] for c in cols] == default_run.columns
    assert {c["name"]: c["unit"] for c in cols}["arm1.Mx"] == "N m"


def test_the_gil_is_released_during_a_run():
    """While a run goes on in a thread, the main thread keeps executing Python."""
    # a run long enough (about 0.1 s natively on 2 cores; 120 s of mission took 20 ms) that a
    # held GIL would show in the count below
    s = hauv.Scenario.default().with_("simulation.duration=600.0", "trajectory.waypoints[2].duration=570.0")
    native = min(hauv._hauv.run_native_seconds(s, False, 1))
    done = threading.Event()
    ticks = 0

    def work():
        hauv.run(s, record=False)
        done.set()

    th = threading.Thread(target=work)
    th.start()
    while not done.is_set():
        ticks += 1
    th.join()
    # a held GIL would leave the loop only the interpreter's switch windows before the call
    assert native > 0.04, native
    assert ticks > 20000, (ticks, native)


def test_threads_give_identical_runs():
    s = hauv.Scenario.default()
    results = [None] * 3

    def work(i):
        results[i] = hauv.run(s)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results[1:]:
        assert np.array_equal(r.timeseries["e_z"], results[0].timeseries["e_z"])
