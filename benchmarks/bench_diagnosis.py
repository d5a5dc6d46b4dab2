"""The hidden-effect benchmark of the diagnosis (issue 8), on analysis.studies.run_points.

    python benchmarks/bench_diagnosis.py [--workers 2] [--only turn_track|ski_load] [--out DIR]

Generates 36 turn_track cases (the three library effects at 0.3, 1, 3 and 10 x the
noise with white, correlated and outlier noise, three designs, 13 no-effect cases,
three effects outside the library at 3 and 10 x) and 14 ski_load cases (the three
library effects at 1, 3 and 10 x, three no-effect cases, two effects outside the
library), with finer numerics than the fitted models (closed-form circles and
solve_ivp tracks; a 64-element ski against the fitted 24-element one).  Every
case is written as a case folder and diagnosed from it.  Prints the issue's
figures, the confusion matrix and the time per case, also as a ratio to the time
of one base-model fit of the same case measured in the same run; writes every
record to OUT/records.json.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from analysis.diagnosis.benchmark import format_summary, run_benchmark, summarize  # noqa: E402


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--workers", type=int, default=2, help="local Dask workers (0: in this process)")
    p.add_argument("--only", choices=("turn_track", "ski_load"), help="one kind of case")
    p.add_argument("--out", default="skisnow-output/bench_diagnosis", help="folder of records.json")
    args = p.parse_args(argv)
    from analysis.track.benchmark_cases import run_turn_case, turn_points

    jobs = []
    if args.only in (None, "turn_track"):
        jobs.append(("turn_track", run_turn_case, turn_points(full=True)))
    if args.only in (None, "ski_load"):
        from exudyn_models.experiments.ski_load_benchmark_cases import run_ski_load_case, ski_load_points
        jobs.append(("ski_load", run_ski_load_case, ski_load_points(full=True)))
    records, failures = [], []
    t0 = time.perf_counter()
    for kind, function, points in jobs:
        print(f"{kind}: {len(points)} cases on {args.workers} worker(s)", file=sys.stderr)
        recs, fails, run = run_benchmark(function, points, workers=args.workers, progress=True)
        records += recs
        failures += [(kind, i, reason) for i, reason in fails]
        print(f"{kind}: {run.summary()}", file=sys.stderr)
    wall = time.perf_counter() - t0
    summary = summarize(records)
    print(format_summary(summary))
    print()
    for kind in sorted({r["kind"] for r in records}):
        rs = [r for r in records if r["kind"] == kind]
        ratio = sum(r["seconds"] for r in rs) / max(sum(r["base_fit_seconds"] for r in rs), 1e-9)
        print(f"{kind}: a diagnosis costs {ratio:.0f} base-model fits of the same case "
              f"(mean base fit {sum(r['base_fit_seconds'] for r in rs) / len(rs):.2f} s, "
              f"mean case generation {sum(r['setup_seconds'] for r in rs) / len(rs):.1f} s)")
    print(f"wall time {wall:.0f} s for {len(records)} cases; {len(failures)} case(s) failed to run")
    for kind, i, reason in failures:
        print(f"  failed: {kind} point {i}: {reason}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "records.json").write_text(json.dumps({"summary": summary, "records": records}, indent=1, default=str))
    print(f"records: {out / 'records.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
