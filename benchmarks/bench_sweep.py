"""Speed of the sweep executor (analysis.studies): scaling over workers and per-point overhead.

    python benchmarks/bench_sweep.py [--points 200] [--cpu-ms 20]

1. A CPU-bound sweep of ``--points`` points on a LocalCluster of one worker
   against two workers (target on a 2-core machine: >= 1.7x).  The points are
   carved-turn solves when a study model named ``carved_turn`` is registered
   (exudyn_models), otherwise the skiing-equation test double burning
   ``--cpu-ms`` of CPU per point.  It prints which.
2. The executor's overhead per point against a plain Python loop, for a point
   function that does nothing: in this process (workers=0, with and without a
   results folder) and on a one-worker cluster (one task per point, and 25
   points per task).

Cluster start-up is timed apart and not included in the sweep times.  The
sweep times are the best of two runs (the machine is shared).
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from analysis.studies import connect, get_model, model_names, run_points  # noqa: E402
from analysis.studies.testing import SKIING_EQUATION_STANDIN  # noqa: E402

# Swept for the carved turn, if its model has these parameters (LHS inside their valid ranges).
CARVED_AXES = {"speed": (8.0, 12.0), "traverse_deg": (45.0, 135.0)}


def workload(n: int, cpu_ms: float):
    """(model, points, description) of the CPU-bound sweep."""
    from skisnow.commands.sweep import load_study_models

    load_study_models()
    if "carved_turn" in model_names():
        from scipy.stats import qmc

        model = get_model("carved_turn")
        axes = {k: v for k, v in CARVED_AXES.items() if k in model.parameter_names}
        u = qmc.LatinHypercube(len(axes), rng=1).random(n)
        points = [{**model.defaults(), **{k: lo + ui * (hi - lo) for (k, (lo, hi)), ui in zip(axes.items(), row)}}
                  for row in u]
        return model, points, f"carved_turn (exudyn_models), LHS over {sorted(axes)}"
    model = SKIING_EQUATION_STANDIN
    base = {**model.defaults(), "busy_s": cpu_ms / 1000.0}
    points = [{**base, "speed": 6.0 + 6.0 * i / n, "traverse_deg": 45.0 + 90.0 * (i % 7) / 6} for i in range(n)]
    return model, points, (f"carved_turn is not registered: CPU-bound stand-in "
                           f"(skiing-equation test double burning {cpu_ms:g} ms CPU per point)")


def noop(point: dict) -> dict:
    return {"y": point["x"]}


REPEAT = 2  # best of: the machine is shared, other processes only ever slow a run down


def timed(f, repeat: int = 1):
    best, value = float("inf"), None
    for _ in range(repeat):
        start = time.perf_counter()
        value = f()
        best = min(best, time.perf_counter() - start)
    return best, value


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=200)
    parser.add_argument("--cpu-ms", type=float, default=20.0)
    parser.add_argument("--overhead-points", type=int, default=1000)
    args = parser.parse_args()

    model, points, what = workload(args.points, args.cpu_ms)
    print(f"point function: {what}")
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at start")

    t_loop, _ = timed(lambda: [model.evaluate(dict(p)) for p in points], REPEAT)
    print(f"\n1) CPU-bound sweep of {len(points)} points")
    print(f"   plain loop in this process        {t_loop:8.2f} s")
    times = {}
    for n in (1, 2):
        begin = time.perf_counter()
        with connect(workers=n) as client:
            t_start = time.perf_counter() - begin
            t, result = timed(lambda: run_points(model.evaluate, points, scheduler=client, progress=False),
                              REPEAT)
            if n == 2:
                t_batched, _ = timed(lambda: run_points(model.evaluate, points, scheduler=client, batch_size=5,
                                                        progress=False), REPEAT)
        times[n] = t
        print(f"   LocalCluster, {n} worker(s)         {t:8.2f} s  ({result.n_failed} failed points; "
              f"cluster start {t_start:.2f} s)")
    print(f"   speed-up 2 workers / 1 worker     {times[1] / times[2]:8.2f} x   (target >= 1.7)")
    print(f"   1 worker / plain loop             {times[1] / t_loop:8.2f}")
    print(f"   2 workers, 5 points per task      {t_batched:8.2f} s  (plain loop / this: "
          f"{t_loop / t_batched:.2f} x)")

    n = args.overhead_points
    trivial = [{"x": float(i)} for i in range(n)]
    t_plain, _ = timed(lambda: [noop(p) for p in trivial])
    rows = []
    t, _ = timed(lambda: run_points(noop, trivial, workers=0, progress=False))
    rows.append(("in this process (workers=0)", t))
    with tempfile.TemporaryDirectory() as tmp:
        t, _ = timed(lambda: run_points(noop, trivial, workers=0, folder=Path(tmp) / "run", progress=False))
    rows.append(("in this process, stored in a folder", t))
    with connect(workers=1) as client:
        run_points(noop, trivial[:20], scheduler=client, progress=False)  # warm up the worker
        t, _ = timed(lambda: run_points(noop, trivial, scheduler=client, progress=False))
        rows.append(("1-worker cluster, 1 point per task", t))
        t, _ = timed(lambda: run_points(noop, trivial, scheduler=client, batch_size=25, progress=False))
        rows.append(("1-worker cluster, 25 points per task", t))
    print(f"\n2) executor overhead per point ({n} points of a function that does nothing; "
          f"plain loop {1e6 * t_plain / n:.2f} us per point)")
    for label, t in rows:
        per = (t - t_plain) / n
        print(f"   {label:40s} {1e3 * per:8.3f} ms per point  ({100 * per / (args.cpu_ms / 1000):5.1f} % of a "
              f"{args.cpu_ms:g} ms point)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
