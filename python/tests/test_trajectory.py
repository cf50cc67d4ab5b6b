"""hauv.trajectory: shapes, the closed-form rest-to-rest septic, parity with `hauv trajectory`,
errors naming the argument, and the GIL released."""

from __future__ import annotations

import json
import threading

import numpy as np
import pytest

import hauv
from conftest import cli_error


def test_shapes_for_one_and_several_axes():
    q = np.linspace(0.0, 3.0, 31)
    one = hauv.trajectory([0.0, 1.0, 2.0, 3.0], [0.0, 1.0, -1.0, 0.5], q)
    assert set(one) == {"t", "p", "v", "a", "j", "s"}
    assert one["t"].shape == (31,) and np.array_equal(one["t"], q)
    for k in "pvajs":
        assert one[k].shape == (31, 1) and one[k].dtype == np.float64
    many = hauv.trajectory(np.arange(5.0), np.random.default_rng(1).normal(size=(5, 3)), q[:7])
    for k in "pvajs":
        assert many[k].shape == (7, 3)
    # interpolation: the value at every waypoint time
    vals = np.random.default_rng(2).normal(size=(6, 2))
    w = hauv.trajectory(np.arange(6.0) * 2.0, vals, np.arange(6.0) * 2.0)
    assert np.allclose(w["p"], vals, atol=1e-12)
    assert np.allclose(w["v"][[0, -1]], 0.0, atol=1e-12)


def test_strided_and_contiguous_inputs_give_identical_results():
    # strided views (gathered by numpy's iterator) and contiguous arrays: the same numbers
    rng = np.random.default_rng(3)
    wide_t = np.repeat(np.cumsum(rng.uniform(0.5, 1.5, size=40)), 2)
    wide_y = np.repeat(rng.normal(size=40), 2)
    t, y = wide_t[::2], wide_y[::2]
    assert not t.flags.c_contiguous and not y.flags.c_contiguous
    q = np.linspace(t[0], t[-1], 101)
    strided = hauv.trajectory(t, y, np.repeat(q, 2)[::2])
    packed = hauv.trajectory(np.ascontiguousarray(t), np.ascontiguousarray(y), q)
    for k in "tpvajs":
        assert np.array_equal(strided[k], packed[k]), k


def test_a_rest_to_rest_segment_is_the_closed_form_septic():
    # between two stops the minimum-snap piece is y0 + (y1 - y0)(35 s^4 - 84 s^5 + 70 s^6 - 20 s^7)
    T, y0, y1 = 10.0, 1.0, 3.0
    q = np.linspace(0.0, 2 * T, 201)
    r = hauv.trajectory([0.0, T, 2 * T], [y0, y1, y0], q, rest_at=[T])
    s = np.where(q <= T, q / T, (q - T) / T)
    a, b = np.where(q <= T, y0, y1), np.where(q <= T, y1, y0)
    poly = 35 * s**4 - 84 * s**5 + 70 * s**6 - 20 * s**7
    dpoly = (140 * s**3 - 420 * s**4 + 420 * s**5 - 140 * s**6) / T
    # at the stop the piece that starts there is used
    assert np.allclose(r["p"][:, 0], a + (b - a) * poly, atol=1e-12)
    assert np.allclose(r["v"][:, 0], (b - a) * dpoly, atol=1e-12)
    assert abs(r["v"][100, 0]) < 1e-12 and abs(r["a"][100, 0]) < 1e-10


def test_equals_the_cli_csv_to_the_last_digit(cli, tmp_path):
    rng = np.random.default_rng(5)
    times = np.cumsum(rng.uniform(0.5, 2.0, size=40))
    values = rng.normal(size=(40, 2))
    q = np.sort(rng.uniform(times[0], times[-1], size=300))
    rest = [times[10], times[25]]
    f = tmp_path / "w.json"
    f.write_text(json.dumps({"times": times.tolist(), "values": values.tolist(), "rest_at": rest,
                             "query_times": q.tolist(), "names": ["a", "b"]}))
    out = tmp_path / "w.csv"
    cli("trajectory", f, "--out", out)
    rows = [line.split(",") for line in out.read_text().splitlines()]
    header, body = rows[0], np.array([[float(x) for x in r] for r in rows[1:]])
    r = hauv.trajectory(times, values, q, rest_at=rest)
    assert np.array_equal(body[:, 0], r["t"])
    for axis, name in enumerate(["a", "b"]):
        for k, suffix in zip("pvajs", ["", "_v", "_a", "_j", "_s"]):
            j = header.index(name + suffix)
            assert np.array_equal(body[:, j], r[k][:, axis]), (name, k)


def test_errors_name_the_argument_like_the_cli_names_the_key(cli, tmp_path):
    cases = [
        ({"times": [0.0, 2.0, 1.0], "values": [0.0, 1.0, 2.0], "query_times": [0.5]}, "times[2]"),
        ({"times": [0.0, 1.0, 2.0], "values": [0.0, 1.0], "query_times": [0.5]}, "values"),
        ({"times": [0.0, 1.0, 2.0], "values": [0.0, 1.0, 2.0], "query_times": [0.5, 3.0]}, "query_times[1]"),
        ({"times": [0.0, 1.0, 2.0], "values": [0.0, 1.0, 2.0], "rest_at": [0.5], "query_times": [0.5]}, "rest_at[0]"),
        ({"times": [0.0, 1.0, 2.0], "values": [0.0, float("nan"), 2.0], "query_times": [0.5]}, "values[1]"),
    ]
    for i, (doc, key) in enumerate(cases):
        with pytest.raises(hauv.ConfigError) as e:
            hauv.trajectory(doc["times"], doc["values"], doc["query_times"], rest_at=doc.get("rest_at"))
        assert e.value.key == key, (doc, str(e.value))
        f = tmp_path / f"bad{i}.json"
        f.write_text(json.dumps(doc).replace("NaN", "1e999"))
        msg = cli_error(cli("trajectory", f, check=False))
        if key != "values[1]":  # JSON has no NaN: the file gives an infinity
            assert str(e.value) == msg.replace(str(f), "hauv.trajectory()"), (str(e.value), msg)
    with pytest.raises(hauv.ConfigError, match="shape"):
        hauv.trajectory([0.0, 1.0], np.zeros((2, 1, 1)), [0.5])
    with pytest.raises(hauv.ConfigError, match="query_times"):
        hauv.trajectory([0.0, 1.0], [0.0, 1.0], [])


def test_the_gil_is_released_during_a_large_trajectory():
    n = 2_000_000
    times = np.arange(n, dtype=np.float64)
    values = np.sin(times * 1e-3)
    done = threading.Event()
    ticks = 0

    def work():
        hauv.trajectory(times, values, times[::4])
        done.set()

    th = threading.Thread(target=work)
    th.start()
    while not done.is_set():
        ticks += 1
    th.join()
    assert ticks > 20000, ticks
