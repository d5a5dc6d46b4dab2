"""Whole sweeps: identical tables serially and on two workers; a killed sweep resumes exactly."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from analysis.studies import load_spec, run_sweep
from analysis.studies.store import point_key

ROOT = Path(__file__).resolve().parents[3]

LHS_SPEC = """
[sweep]
model = "analysis.studies.testing:SKIING_EQUATION_STANDIN"
design = "lhs"
samples = 40
seed = 11
outputs = ["r", "phi_deg", "Fz", "skid", "converged"]

[parameters]
speed = { range = [4.0, 16.0] }
traverse_deg = { range = [30.0, 150.0] }
ski = ["A", "B"]

[fixed]
slope_deg = 25.0
"""

KILL_SPEC = """
[sweep]
model = "analysis.studies.testing:SKIING_EQUATION_STANDIN"
design = "grid"
out = "out"

[parameters]
speed = { range = [6.0, 15.0], steps = 6 }
traverse_deg = { range = [45.0, 135.0], steps = 5 }

[fixed]
sleep_s = 0.08
"""


def write(folder, text):
    path = folder / "spec.toml"
    path.write_text(text)
    return path


def test_serial_and_two_workers_give_identical_tables(tmp_path, client):
    spec = load_spec(write(tmp_path, LHS_SPEC))
    serial = run_sweep(spec, out=tmp_path / "serial", workers=0, progress=False, draw_plots=False)
    dask = run_sweep(spec, out=tmp_path / "dask", scheduler=client, progress=False, draw_plots=False)
    assert 0 < serial.run.n_failed < 40  # failures are part of the comparison
    assert (tmp_path / "serial" / "results.csv").read_bytes() == (tmp_path / "dask" / "results.csv").read_bytes()
    assert pq.read_table(tmp_path / "serial" / "results.parquet").equals(
        pq.read_table(tmp_path / "dask" / "results.parquet"))
    header = (tmp_path / "dask" / "results.csv").read_text().splitlines()[1].split(",")
    assert header == ["index", *spec.model.parameter_names, *spec.outputs, "status", "reason"]


def _stored_indices(path):
    text = path.read_text() if path.exists() else ""
    lines = text.splitlines(keepends=True)
    return [json.loads(line)["index"] for line in lines if line.endswith("\n")]


def test_a_killed_sweep_resumes_without_recomputing_and_gives_the_same_table(tmp_path, client, evaluation_log):
    spec_path = write(tmp_path, KILL_SPEC)
    records = tmp_path / "out" / "points.jsonl"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-m", "skisnow", "sweep", str(spec_path), "--workers", "2",
                             "--quiet"], cwd=tmp_path, env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 60
        while len(_stored_indices(records)) < 10:
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "the sweep did not start"
            time.sleep(0.02)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the command and its local cluster, no clean-up
        proc.wait()
        proc.stderr.close()
    first = _stored_indices(records)
    spec = load_spec(spec_path)
    n = 30
    assert 10 <= len(first) < n, "the sweep was not stopped halfway"

    start = evaluation_log.stat().st_size
    resumed = run_sweep(spec, scheduler=client, progress=False, draw_plots=False)
    with open(evaluation_log, "rb") as f:
        f.seek(start)
        evaluated = [point_key(json.loads(line)) for line in f.read().decode().splitlines()]
    from analysis.studies import design_points
    keys = [point_key(p) for p in design_points(spec)]
    assert (resumed.run.resumed, resumed.run.computed) == (len(first), n - len(first))
    # counted by the model itself, independently of the executor's bookkeeping:
    assert sorted(evaluated) == sorted(keys[i] for i in range(n) if i not in first)

    reference = run_sweep(spec, out=tmp_path / "reference", scheduler=client, progress=False, draw_plots=False)
    assert reference.run.computed == n
    assert (tmp_path / "out" / "results.csv").read_bytes() == (tmp_path / "reference" / "results.csv").read_bytes()
    assert pq.read_table(tmp_path / "out" / "results.parquet").equals(
        pq.read_table(tmp_path / "reference" / "results.parquet"))
