#!/usr/bin/env python3
"""Compare two `hauv campaign` output directories: runs.csv, campaign.json and the other results.

    python3 scripts/slurm/compare-campaign.py REFERENCE_DIR OTHER_DIR

Used by scripts/test-slurm.sh: REFERENCE_DIR is a single-process run, OTHER_DIR the merge of the
Slurm shards. They must hold the same records:

- runs.csv: the same header and the same rows, cell for cell (as text, so a float printed
  differently is a difference), compared by run index (the `index` column, else the first column),
  since shards and threads may finish runs in any order. No column is ignored: a run's record is
  deterministic.
- campaign.json: the same document, except for keys that would record how and when the campaign
  ran rather than what it found (VOLATILE_KEYS below: wall-clock times, rates, thread counts, shard
  lists, output paths). hauv keeps those in timing.json, which is not compared, so today no key
  of campaign.json is ignored; each ignored key that occurs is listed on stderr, so nothing is
  ignored silently.
- manifest.json, envelope.csv, series.csv, runs.parquet: byte for byte, when the reference has them (then the
  other must have them too).

Exit status: 0 identical, 1 different (every difference listed, up to 40), 2 a file is missing or
unreadable.
"""

import csv
import json
import re
import sys
from pathlib import Path

# Keys of campaign.json whose values depend on the execution (when, how fast, how split, where),
# matched against the key name anywhere in the document.
VOLATILE_KEYS = re.compile(
    r"""^(
        .*wall.* | .*elapsed.* | .*started.* | .*finished.* | .*_utc | utc_.* | utc | timestamp
      | .*per_second | runs_per_s | rate_hz_wall
      | threads | shard | shards | inputs | merged_from | out | output | out_dir | host | hostname
    )$""",
    re.VERBOSE,
)

MAX_REPORTED = 40

# Compared byte for byte when the reference directory has them (timing.json is not compared: it
# holds the wall time and rate of the run).
BYTE_EXACT = ["manifest.json", "envelope.csv", "series.csv", "runs.parquet"]


def die(message):
    print(f"compare-campaign: {message}", file=sys.stderr)
    sys.exit(2)


def read_runs(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        die(f"{path}: {e.strerror}")
    if not rows:
        die(f"{path}: empty (no header)")
    header, body = rows[0], rows[1:]
    key = header.index("index") if "index" in header else 0
    by_index = {}
    for line, row in enumerate(body, start=2):
        if len(row) != len(header):
            die(f"{path}:{line}: {len(row)} cells, the header has {len(header)}")
        if row[key] in by_index:
            die(f"{path}:{line}: run {header[key]}={row[key]} appears twice")
        by_index[row[key]] = row
    return header, key, by_index


def compare_runs(ref_path, other_path, differences):
    ref_header, key, ref = read_runs(ref_path)
    other_header, _, other = read_runs(other_path)
    if ref_header != other_header:
        differences.append(f"runs.csv: headers differ:\n  {ref_header}\n  {other_header}")
        return 0
    for index in sorted(set(ref) | set(other), key=sort_key):
        if index not in other:
            differences.append(f"runs.csv: run {index} only in {ref_path}")
        elif index not in ref:
            differences.append(f"runs.csv: run {index} only in {other_path}")
        else:
            for name, a, b in zip(ref_header, ref[index], other[index]):
                if a != b:
                    differences.append(f"runs.csv: run {index}, column {name}: {a!r} != {b!r}")
    return len(ref)


def sort_key(text):
    return (0, int(text), "") if text.isdigit() else (1, 0, text)


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        die(f"{path}: {e.strerror}")
    except json.JSONDecodeError as e:
        die(f"{path}: not JSON: {e}")


def compare_json(a, b, where, differences, ignored):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            here = f"{where}.{k}" if where else k
            if VOLATILE_KEYS.match(k):
                ignored.add(re.sub(r"\[\d+\]", "[]", here))
                continue
            if k not in b:
                differences.append(f"campaign.json: {here} only in the reference")
            elif k not in a:
                differences.append(f"campaign.json: {here} only in the other")
            else:
                compare_json(a[k], b[k], here, differences, ignored)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            differences.append(f"campaign.json: {where}: {len(a)} items != {len(b)}")
        for i, (x, y) in enumerate(zip(a, b)):
            compare_json(x, y, f"{where}[{i}]", differences, ignored)
    elif type(a) is not type(b) or a != b:
        differences.append(f"campaign.json: {where}: {json.dumps(a)} != {json.dumps(b)}")


def main():
    if len(sys.argv) != 3:
        die("usage: compare-campaign.py REFERENCE_DIR OTHER_DIR")
    ref_dir, other_dir = Path(sys.argv[1]), Path(sys.argv[2])
    differences = []
    runs = compare_runs(ref_dir / "runs.csv", other_dir / "runs.csv", differences)
    ignored = set()
    compared = ["runs.csv", "campaign.json"]
    compare_json(
        read_json(ref_dir / "campaign.json"),
        read_json(other_dir / "campaign.json"),
        "",
        differences,
        ignored,
    )
    for name in BYTE_EXACT:
        a, b = ref_dir / name, other_dir / name
        if not a.exists():
            continue
        if not b.exists():
            differences.append(f"{name}: only in {ref_dir}")
        elif a.read_bytes() != b.read_bytes():
            hint = f"cmp {a} {b}" if name.endswith(".parquet") else f"diff {a} {b}"
            differences.append(f"{name}: the files differ ({hint})")
        else:
            compared.append(name)
    if ignored:
        print("compare-campaign: ignored in campaign.json (execution, not results): "
              + ", ".join(sorted(ignored)), file=sys.stderr)
    if differences:
        for d in differences[:MAX_REPORTED]:
            print(f"compare-campaign: {d}", file=sys.stderr)
        if len(differences) > MAX_REPORTED:
            print(f"compare-campaign: ... {len(differences) - MAX_REPORTED} more", file=sys.stderr)
        print(f"compare-campaign: {other_dir} differs from {ref_dir}: {len(differences)} difference(s)",
              file=sys.stderr)
        return 1
    if runs == 0:
        print(f"compare-campaign: {ref_dir}/runs.csv has no run", file=sys.stderr)
        return 1
    print(f"compare-campaign: identical: {runs} runs; " + ", ".join(compared), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
