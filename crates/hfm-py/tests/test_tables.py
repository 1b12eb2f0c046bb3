"""The tables of `hfm design -o` and `hfm reach --targets -o` (CSV and Parquet,
read by an independent reader, pyarrow) are the same rows, every number to
the bit, as the JSON summary and as Python's `hfm.design` and `hfm.reach_batch`."""

import csv
import json
import os
import subprocess

import pytest

pq = pytest.importorskip("pyarrow.parquet")


def hfm_cli(*args):
    binary = os.environ.get("HFM_BIN")
    if not binary:
        pytest.skip("no hfm binary: set HFM_BIN")
    out = subprocess.run([binary, *args], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def cell(text, like):
    """A CSV cell as the Parquet column's Python type."""
    if text == "":
        return None
    if isinstance(like, bool):
        return text == "true"
    if isinstance(like, int):
        return int(text)
    if isinstance(like, float):
        return float(text)
    return text


def same_rows(parquet_rows, csv_path):
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(parquet_rows)
    for p, c in zip(parquet_rows, rows):
        assert list(p) == list(c)
        for k, v in p.items():
            like = next((r[k] for r in parquet_rows if r[k] is not None), None)
            assert v == cell(c[k], like), k


def test_the_design_table_as_parquet_is_the_csv_and_the_summary(tmp_path):
    args = ["design", "--links", "2,3", "--profile", "uniform,tip-heavy", "--runs", "4",
            "--coverage-grid", "40", "--target", "0.1,0", "--json"]
    summary = hfm_cli(*args, "-o", str(tmp_path / "d.parquet"))
    hfm_cli(*args, "-o", str(tmp_path / "d.csv"))
    table = pq.read_table(tmp_path / "d.parquet")
    assert str(table.schema.field("links").type) == "int64"
    assert str(table.schema.field("profile").type) == "string"
    assert str(table.schema.field("pareto").type) == "bool"
    rows = table.to_pylist()
    same_rows(rows, tmp_path / "d.csv")
    for row, r in zip(rows, summary["rows"]):
        for k, v in r.items():
            if k in row:
                assert row[k] == v, k


def test_a_batch_of_targets_as_parquet_is_the_csv(tmp_path):
    (tmp_path / "t.csv").write_text("x,y\n0.05,-0.1\n0.05,0.1\n0.6,0\n-0.1,-0.05\n")
    args = ["reach", "--targets", str(tmp_path / "t.csv"), "--json"]
    summary = hfm_cli(*args, "-o", str(tmp_path / "a.parquet"))
    hfm_cli(*args, "-o", str(tmp_path / "a.csv"))
    rows = pq.read_table(tmp_path / "a.parquet").to_pylist()
    same_rows(rows, tmp_path / "a.csv")
    assert [r["reachable"] for r in rows] == [t["reachable"] for t in summary["targets"]]
    for row, t in zip(rows, summary["targets"]):
        if t["chosen"]:
            assert row["torque"] == t["chosen"]["torque"]


def test_a_batch_of_targets_in_python_is_the_cli_table_and_its_parts_merge(tmp_path):
    import hfm

    targets = [(0.05, -0.1), (0.05, 0.1), (0.6, 0.0), (-0.1, -0.05)]
    (tmp_path / "t.csv").write_text("x,y\n" + "".join(f"{x},{y}\n" for x, y in targets))
    hfm_cli("reach", "--targets", str(tmp_path / "t.csv"), "-o", str(tmp_path / "a.parquet"), "--json")
    cli = pq.read_table(tmp_path / "a.parquet").to_pylist()
    chain = hfm.Chain(links=3)
    py = hfm.reach_batch(chain, targets)
    assert py["count"] == 4 and py["reached"] == sum(r["reachable"] for r in cli)
    assert py["rows"] == cli
    parts = [json.loads(json.dumps(hfm.reach_batch(chain, targets, shard=(i, 3)))) for i in range(3)]
    assert hfm.reach_batch(chain, targets, parts=parts[::-1]) == py
    with pytest.raises(ValueError, match="shards is missing: 2/3"):
        hfm.reach_batch(chain, targets, parts=parts[:2])
