"""hauv.campaign, hauv.merge and hauv.distributed.map_shards: the runs table of `hauv campaign`,
identical for one process, shards merged, and shards on a dask LocalCluster."""

from __future__ import annotations

import csv
import json
import runpy

import numpy as np
import pandas as pd

import pytest

import hauv
from conftest import cli_error


def test_campaign_table_equals_the_cli_runs_csv(cli, data, tmp_path):
    f = data / "small-campaign.toml"
    df = hauv.campaign(f, tmp_path / "py", threads=2)
    cli("campaign", f, "--out", tmp_path / "cli", "--quiet", "--threads", "1")
    assert (tmp_path / "py" / "runs.csv").read_bytes() == (tmp_path / "cli" / "runs.csv").read_bytes()
    with open(tmp_path / "cli" / "runs.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert list(df.columns) == list(rows[0]) and len(df) == len(rows) == 6
    for col in ["max_error_x", "rms_error_z", "connection_utilisation", "limit_use", "control.gains.z.kp"]:
        # every number as Python's correctly rounded float() reads the CLI's text
        assert df[col].tolist() == [float(r[col]) for r in rows], col
    assert df["index"].tolist() == list(range(6)) and df["grid_point"].tolist() == [0, 0, 0, 1, 1, 1]
    assert df["max_error_x"].dtype == np.float64
    stats = json.loads((tmp_path / "cli" / "campaign.json").read_text())
    assert df.attrs["stats"] == stats and stats["runs"] == 6
    assert (tmp_path / "py" / "report.html").exists()


def test_runs_parquet_read_by_arrow_is_the_runs_csv_table_typed(data, tmp_path):
    # pyarrow's reader (Arrow's C++ Parquet implementation), not the writer's own crate
    import pyarrow as pa
    import pyarrow.parquet as pq

    f = data / "small-campaign.toml"
    hauv.campaign(f, tmp_path / "c", threads=2, report=False)
    with open(tmp_path / "c" / "runs.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    table = pq.read_table(tmp_path / "c" / "runs.parquet")
    assert table.column_names == list(rows[0]) and table.num_rows == len(rows) == 6
    texts = {"first_failing", "error"}
    for name in table.column_names:
        typ = table.schema.field(name).type
        if name in ("index", "grid_point"):
            assert typ == pa.int64() and not table.schema.field(name).nullable, name
        elif name == "pass" or name.startswith("req."):
            assert typ == pa.bool_(), (name, typ)
        elif name in texts:
            assert typ == pa.string(), (name, typ)
        else:
            assert typ == pa.float64(), (name, typ)
        for k, value in enumerate(table.column(name).to_pylist()):
            cell = rows[k][name]
            if cell == "":
                assert value is None, (name, k, value)
            elif typ == pa.bool_():
                assert value == (cell == "1"), (name, k)
            elif typ == pa.string():
                assert value == cell, (name, k)
            elif typ == pa.int64():
                assert value == int(cell), (name, k)
            else:
                # the float Python's correctly rounded float() reads from the text, bit for bit
                assert value == float(cell) and np.float64(value).tobytes() == np.float64(float(cell)).tobytes()
    # through pandas: the same table (numbers float64, index int64)
    df = hauv.read_runs(tmp_path / "c", source="parquet")
    assert list(df.columns) == table.column_names and df["index"].dtype == np.int64
    assert df["max_error_x"].tolist() == hauv.read_runs(tmp_path / "c")["max_error_x"].tolist()
    assert df.attrs["stats"]["runs"] == 6
    with pytest.raises(ValueError, match="source must be"):
        hauv.read_runs(tmp_path / "c", source="xlsx")


def test_shards_merge_to_the_single_process_table(data, tmp_path):
    f = data / "small-campaign.toml"
    one = hauv.campaign(f, tmp_path / "one", threads=1, report=False)
    dirs = [tmp_path / f"s{k}" for k in range(4)]
    for k, d in enumerate(dirs):
        part = hauv.campaign(f, d, shard=(k, 4), report=False)
        assert len(part) in (1, 2)
    merged = hauv.merge(dirs, tmp_path / "merged", report=False)
    pd.testing.assert_frame_equal(merged, one, check_exact=True)
    assert (tmp_path / "merged" / "runs.csv").read_bytes() == (tmp_path / "one" / "runs.csv").read_bytes()


def test_bad_campaign_input_is_the_cli_error(cli, data, tmp_path):
    with pytest.raises(hauv.ConfigError) as e:
        hauv.campaign(data / "small-campaign.toml", tmp_path / "x", shard="3/3")
    # the Python argument is `shard`, the option `--shard`
    msg = cli_error(cli("campaign", data / "small-campaign.toml", "--shard", "3/3", "--out", tmp_path / "y",
                        check=False))
    assert str(e.value) == msg.replace("--shard", "shard")
    bad = tmp_path / "bad.toml"
    bad.write_text((data / "small-campaign.toml").read_text().replace("runs = 3", "runs = 0")
                   .replace("../../../scenarios", str(data.parents[2] / "scenarios")))
    with pytest.raises(hauv.ConfigError) as e:
        hauv.campaign(bad, tmp_path / "z")
    assert str(e.value) == cli_error(cli("campaign", bad, "--out", tmp_path / "w", check=False))
    assert e.value.file == str(bad) and e.value.key == "runs"


def test_map_shards_on_a_dask_local_cluster(data, tmp_path):
    example = runpy.run_path(str(data.parents[1] / "examples" / "dask_map_shards.py"))
    runs = example["main"](data / "small-campaign.toml", tmp_path / "dask", shards=3, workers=2)
    one = hauv.campaign(data / "small-campaign.toml", tmp_path / "one", report=False)
    pd.testing.assert_frame_equal(runs.reset_index(drop=True), one, check_exact=True)
    assert sorted(p.name for p in (tmp_path / "dask").iterdir()) == ["merged", "shard-0", "shard-1", "shard-2"]
