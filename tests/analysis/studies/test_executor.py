"""run_points: same records serially and on Dask, failures recorded, killed workers lose nothing."""
import json
import math
import os
import signal
import sys

import pytest

from analysis.studies import ExecutorError, connect, run_points
from analysis.studies.testing import SKIING_EQUATION_STANDIN, skiing_equation_point

BASE = SKIING_EQUATION_STANDIN.defaults()


def points(n=24, **extra):
    """Speeds from 4 to 15.5 m/s over three traverse angles: some fail in each way."""
    return [{**BASE, "speed": 4.0 + 0.5 * i, "traverse_deg": (45.0, 90.0, 135.0)[i % 3], **extra}
            for i in range(n)]


def signature(result):
    return [(r.index, r.key, r.status, r.outputs, r.reason) for r in result.records]


def logged(log, start):
    """Points evaluated since byte ``start`` of the evaluation log."""
    with open(log, "rb") as f:
        f.seek(start)
        return [json.loads(line) for line in f.read().decode().splitlines()]


def test_serial_and_two_workers_give_identical_records(client):
    pts = points()
    serial = run_points(skiing_equation_point, pts, workers=0, progress=False)
    dask = run_points(skiing_equation_point, pts, scheduler=client, progress=False)
    # by address, as `skisnow sweep --scheduler ADDRESS` connects
    batched = run_points(skiing_equation_point, pts, scheduler=client.scheduler.address, batch_size=5,
                         progress=False)
    assert signature(serial) == signature(dask) == signature(batched)
    assert [r.index for r in dask.records] == list(range(len(pts)))


def test_failures_are_recorded_with_their_reason_and_the_run_goes_on(client):
    result = run_points(skiing_equation_point, points(), scheduler=client, progress=False)
    reasons = {r.index: r.reason for r in result.records if not r.ok}
    # independent check of which points must fail: the discriminant of Eq 5.12 and the sign of L
    expected_raise, expected_not_converged = [], []
    for i, p in enumerate(points()):
        g, R = 9.81, 15.8
        al, be = math.radians(p["slope_deg"]), math.radians(p["traverse_deg"])
        a = math.cos(al) ** 2 + (math.sin(al) * math.cos(be)) ** 2
        b = -2 * p["speed"] ** 2 / g * math.sin(al) * math.cos(be)
        c = p["speed"] ** 4 / g ** 2 - (R * math.cos(al)) ** 2
        if b * b - 4 * a * c < 0:
            expected_raise.append(i)
        elif p["speed"] ** 2 / ((-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)) <= g * math.sin(al) * math.cos(be):
            expected_not_converged.append(i)
    assert expected_raise and expected_not_converged  # the design exercises both ways of failing
    assert sorted(reasons) == sorted(expected_raise + expected_not_converged)
    for i in expected_raise:
        assert reasons[i].startswith("NoCarvedSolution: Eq 5.12 has no real root")
    for i in expected_not_converged:
        assert reasons[i].startswith("not converged: lateral force L =")
    assert all(r.outputs is None for r in result.records if not r.ok)
    assert result.n_failed == len(reasons) and len(result.records) == 24


def test_a_stopped_run_resumes_without_recomputing(tmp_path, client, evaluation_log):
    pts = points(12)
    start = evaluation_log.stat().st_size

    def stop_after_five(record, seen=[]):
        seen.append(record.index)
        if len(seen) == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_points(skiing_equation_point, pts, folder=tmp_path / "run", workers=0, progress=False,
                   on_record=stop_after_five)
    assert len(logged(evaluation_log, start)) == 5
    middle = evaluation_log.stat().st_size
    resumed = run_points(skiing_equation_point, pts, folder=tmp_path / "run", scheduler=client, progress=False)
    second = logged(evaluation_log, middle)
    assert (resumed.resumed, resumed.computed) == (5, 7)
    assert len(second) == 7 and all(p in pts[5:] for p in second)  # only the missing points ran
    fresh = run_points(skiing_equation_point, pts, workers=0, progress=False)
    assert signature(resumed) == signature(fresh)


def test_killing_a_worker_during_a_run_loses_no_point(tmp_path, evaluation_log):
    pts = points(30, sleep_s=0.1)
    # the reference without the sleep: same results, 3 s faster
    reference = run_points(skiing_equation_point, points(30), workers=0, progress=False)
    with connect(workers=2) as own:
        pids = own.run(os.getpid)
        finished, victim = [], {}

        def kill_a_busy_worker(record):
            finished.append(record.index)
            if victim or len(finished) < 4:
                return
            busy = [w for w, keys in own.processing().items() if keys]
            if busy:  # a worker with points in flight or queued
                victim.update(address=busy[0], pid=pids[busy[0]])
                os.kill(victim["pid"], signal.SIGKILL)

        result = run_points(skiing_equation_point, pts, folder=tmp_path / "run", scheduler=own,
                            progress=False, on_record=kill_a_busy_worker)
        assert victim, "no worker was busy when the test tried to kill one"
        with pytest.raises(ProcessLookupError):
            os.kill(victim["pid"], 0)  # it is really gone
        assert victim["address"] not in own.scheduler_info()["workers"]
    def results(run):
        return [(r.index, r.status, r.outputs, r.reason) for r in run.records]

    assert results(result) == results(reference)  # every point, each once, same results
    stored = [json.loads(line)["index"] for line in (tmp_path / "run" / "points.jsonl").read_text().splitlines()]
    assert sorted(stored) == list(range(30))


def test_workers_that_cannot_import_the_function_are_a_clear_error(tmp_path, client):
    module = tmp_path / "only_here_mod.py"
    module.write_text("def f(point):\n    return {'y': 1.0}\n")
    sys.path.insert(0, str(tmp_path))  # after the cluster started: its workers do not see it
    try:
        import only_here_mod
        with pytest.raises(ExecutorError, match="cannot import the point function.*only_here_mod"):
            run_points(only_here_mod.f, [{"x": 1.0}], scheduler=client, progress=False)
    finally:
        sys.path.remove(str(tmp_path))
        sys.modules.pop("only_here_mod", None)


def test_bad_arguments():
    with pytest.raises(ValueError, match="either workers"):
        run_points(skiing_equation_point, [], workers=2, scheduler="tcp://127.0.0.1:1")
    with pytest.raises(ValueError, match="batch_size"):
        run_points(skiing_equation_point, [], batch_size=0)
    with pytest.raises(ExecutorError, match="cannot reach the Dask scheduler tcp://127.0.0.1:9"):
        with connect("tcp://127.0.0.1:9", timeout="0.5s"):
            pass


BROKEN = {"on": True}


def sometimes_broken(point: dict) -> dict:
    if BROKEN["on"] and point["x"] > 1:
        raise RuntimeError("cluster trouble")
    return {"y": 2 * point["x"]}


def test_retry_failed_recomputes_only_the_failed_points(tmp_path):
    pts = [{"x": float(i)} for i in range(4)]
    first = run_points(sometimes_broken, pts, folder=tmp_path / "run", workers=0, progress=False)
    assert [r.ok for r in first.records] == [True, True, False, False]
    BROKEN["on"] = False
    try:
        again = run_points(sometimes_broken, pts, folder=tmp_path / "run", workers=0, progress=False)
        assert again.computed == 0 and again.n_failed == 2  # plain resume keeps the stored failures
        retried = run_points(sometimes_broken, pts, folder=tmp_path / "run", workers=0, progress=False,
                             retry_failed=True)
        assert (retried.resumed, retried.computed, retried.n_failed) == (2, 2, 0)
        final = run_points(sometimes_broken, pts, folder=tmp_path / "run", workers=0, progress=False)
        assert [r.outputs["y"] for r in final.records] == [0.0, 2.0, 4.0, 6.0] and final.computed == 0
    finally:
        BROKEN["on"] = True
