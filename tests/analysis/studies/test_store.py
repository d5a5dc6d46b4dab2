"""The run folder: refuses other runs and foreign files, resumes its own, survives a cut record."""
import csv

import pyarrow.parquet as pq
import pytest

from analysis.studies.store import (PointRecord, RunStore, StoreError, fingerprint, point_key,
                                    results_columns, write_results)

KEYS = [point_key({"x": float(i)}) for i in range(4)]


def manifest(keys=KEYS, function="m:f"):
    return {"fingerprint": fingerprint(function, keys), "function": function, "n_points": len(keys)}


def test_point_key_ignores_key_order_but_not_values():
    assert point_key({"a": 1.0, "b": "A"}) == point_key({"b": "A", "a": 1.0})
    assert point_key({"a": 1.0}) != point_key({"a": 1.0 + 1e-15})


def test_another_run_is_refused_and_nothing_is_touched(tmp_path, snapshot):
    with RunStore.open(tmp_path / "run", manifest()) as store:
        store.append([PointRecord(0, KEYS[0], "ok", {"y": 1.0})])
    before = snapshot(tmp_path / "run")
    for other in (manifest(KEYS[:3]), manifest(function="m:g")):
        with pytest.raises(StoreError, match="already holds the results of another run"):
            RunStore.open(tmp_path / "run", other)
    assert snapshot(tmp_path / "run") == before


def test_a_folder_with_foreign_files_is_refused(tmp_path, snapshot):
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "thesis.txt").write_text("do not touch")
    before = snapshot(folder)
    with pytest.raises(StoreError, match="already holds files and no run of skisnow"):
        RunStore.open(folder, manifest())
    assert snapshot(folder) == before


def test_the_same_run_resumes_and_a_record_cut_by_a_kill_is_dropped(tmp_path):
    with RunStore.open(tmp_path / "run", manifest()) as store:
        store.append([PointRecord(0, KEYS[0], "ok", {"y": 1.0}),
                      PointRecord(2, KEYS[2], "failed", None, "ValueError: no root")])
    with open(tmp_path / "run" / "points.jsonl", "a") as f:
        f.write('{"index": 1, "key": "')  # the process died in the middle of this line
    store = RunStore.open(tmp_path / "run", manifest())
    done = store.finished(KEYS)
    assert sorted(done) == [0, 2]
    assert done[2].reason == "ValueError: no root" and done[0].outputs == {"y": 1.0}
    store.append([PointRecord(1, KEYS[1], "ok", {"y": 2.0})])
    store.close()
    assert sorted(RunStore.open(tmp_path / "run", manifest()).finished(KEYS)) == [0, 1, 2]


def test_a_record_of_another_point_is_an_error(tmp_path):
    with RunStore.open(tmp_path / "run", manifest()) as store:
        store.append([PointRecord(1, KEYS[0], "ok", {"y": 1.0})])
    with pytest.raises(StoreError, match="line 1: record of point 1 does not belong"):
        RunStore.open(tmp_path / "run", manifest()).finished(KEYS)


def test_results_table_quotes_text_leaves_failed_outputs_empty_and_types_parquet(tmp_path):
    points = [{"ski": "A", "v": 8.0}, {"ski": "B", "v": 9.5}]
    records = [PointRecord(1, "k1", "failed", None, "NoRoot: v = 9.5, R = 20.9"),
               PointRecord(0, "k0", "ok", {"r": 12.25, "skid": True, "converged": True})]
    columns = results_columns(points, records, ["ski", "v"], ["r", "skid", "converged"])
    csv_path, parquet_path = write_results(tmp_path, columns, units={"v": "m/s", "r": "m"},
                                           types={"skid": "bool", "converged": "bool", "r": "float"})
    lines = csv_path.read_text().splitlines()
    assert lines[0] == "# units: v [m/s], r [m]"
    rows = list(csv.DictReader(lines[1:]))
    assert [r["index"] for r in rows] == ["0", "1"]
    assert rows[1]["reason"] == "NoRoot: v = 9.5, R = 20.9" and rows[1]["r"] == "" and rows[1]["skid"] == ""
    assert rows[1]["converged"] == "false" and rows[0]["skid"] == "true" and rows[0]["r"] == "12.25"
    table = pq.read_table(parquet_path)
    assert str(table.schema.field("skid").type) == "bool" and str(table.schema.field("v").type) == "double"
    assert table.column("r").to_pylist() == [12.25, None]
    assert table.column("converged").to_pylist() == [True, False]


def test_two_processes_cannot_write_one_folder_at_once(tmp_path):
    store = RunStore.open(tmp_path / "run", manifest())
    with pytest.raises(StoreError, match="another process is running this sweep"):
        RunStore.open(tmp_path / "run", manifest())
    store.close()
    RunStore.open(tmp_path / "run", manifest()).close()
