"""The hidden-effect benchmark of the diagnosis, on analysis.studies.run_points.

    python benchmarks/bench_diagnosis.py [--workers 2] [--only KIND ...] [--out DIR]
    python benchmarks/bench_diagnosis.py --noise-study 50 [--workers 2]
    python benchmarks/bench_diagnosis.py --detection 10 [--workers 2]
    python benchmarks/bench_diagnosis.py --two-effects 10 [--noise-kinds white ar outliers misdeclared] [--workers 2]
    python benchmarks/bench_diagnosis.py --independent 1 [--workers 2] [--only KIND ...]
    python benchmarks/bench_diagnosis.py --table RECORDS.json [RECORDS.json ...]

Generates cases of all five kinds with finer numerics than the fitted models:
36 turn_track cases (the three library effects at 0.3, 1, 3 and 10 x the noise with
white, correlated and outlier noise, three designs, 13 no-effect cases, three effects
outside the library at 3 and 10 x; closed-form circles and solve_ivp tracks), 14
ski_load cases (a 64-element ski against the fitted 24-element one), 25 straight_run
and traverse cases (the DAE at 1e-12 on a 0.2 m profile against the fitted ODE at 1e-8
on the case's 2 m table; the three friction effects at 1, 3 and 10 x, two designs that
cannot tell load from speed, six no-effect cases, two effects outside the library) and
28 dlt cases (pinhole cameras and a distorting lens computed in the camera frame; lens
distortion and a wrong control point at 0.1, 0.3 and 1 x, smooth camera motion, three
no-effect cases with hand-held cameras, three effects outside the library; the series of
distortion strengths k1 = -0.005 .. -0.3 and of camera time offsets 0.5 .. 8 ms, printed
as a table: where detection starts).  Every case
is written as a case folder and diagnosed from it.  Prints the benchmark's figures, the
confusion matrix and the time per case, also as a ratio to the time of one base-model
fit of the same case measured in the same run; writes every record to OUT/records.json.

``--noise-study N``: the false-positive study instead: N no-effect cases per kind of case and of
noise (white; AR(1) rho 0.6; 3 outliers at 10 sigma; white noise twice the sigma case.toml declares)
for turn_track (closed-form circles of Howe's r = R cos(edge), Eq. 4.10: analysis.track.synthetic),
dlt (pinhole cameras with a Brown-Conrady lens: analysis.dlt.independent), straight_run and traverse (the
plain ODE of Eq. 2.17-2.22: analysis.pointmass.independent) and ski_load (a finite-difference beam on
snow, Sec. 5.2 and Eq. 5.6: exudyn_models.ski_load.independent; no
generator imports the model it tests), with the rate of named effects and of ``noise_misdeclared``
per noise kind (the "noise kind" column of docs/diagnosis.md); ``--only`` picks kinds; records
to OUT/noise_study_SEED.json.

``--detection N``: the detection limits ("not found" against "too weak to see"): each effect's limit
as the diagnosis of a no-effect case reports it, then N cases with the effect at 0.5, 1 and 2 x that
limit: turn_track penetration, effective_radius and sideslip (closed-form circles); velocity_friction,
reynolds_drag and load_friction in the plain straight run, velocity_friction and reynolds_drag in the
plain traverse (``--traverse-run long_traverse``: filmed for 10 s instead of 6 s); nonlinear_snow,
hypoplastic_snow and stiffness_scale in the finite-difference beam on snow; and dlt's camera_sync,
lens_distortion and control_point_error (pinhole cameras), whose fit gives no Jacobian: there the limit
is the value at which the noise-free base misfit of each recording reaches the likelihood ratio the
engine needs.  How often it is significant, named, anything named; ``--effects`` picks effects;
OUT/detection_SEED.json.

``--two-effects N``: N cases with two hidden effects (penetration and sideslip in one turn track; a
speed-growing friction and a drag crisis in one 10 s traverse, N per noise kind of ``--noise-kinds``,
e.g. ``--noise-kinds white ar outliers misdeclared``): both found, the stronger first, every
interval covering the truth; OUT/two_effects_SEED.json.

``--independent N``: the hidden-effect cases again, from the generators that import no model code
(:func:`independent_jobs`: turn tracks of closed-form circles, analysis.track.synthetic; straight runs and
traverses from the plain ODE of Eq. 2.17-2.22, analysis.pointmass.independent; dlt from pinhole cameras
P = K R [I | -C] with a Brown-Conrady lens, analysis.dlt.independent; ski_load from a finite-difference
beam on snow, exudyn_models.ski_load.independent), every library and outside
effect at 3 and 10 x the noise under each kind of noise, N seeds each; OUT/independent_SEED.json.

``--table FILE ...``: the goal table of docs/diagnosis.md (generator x kind of noise: right top-1, both of
two, false positives, outside-library flagged, final error / noise) over the records of any of the runs
above, also by kind of case, and the cases that miss a goal.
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
from analysis.diagnosis.benchmark_noise import NOISE_KINDS  # noqa: E402


KINDS = ("turn_track", "ski_load", "straight_run", "traverse", "dlt")


def benchmark_jobs(full: bool = True) -> list:
    """(name, point function, points) of every kind (straight runs and traverses share one job)."""
    from analysis.dlt.benchmark_cases import dlt_points, run_dlt_case
    from analysis.pointmass.benchmark_cases import friction_points, run_friction_case
    from analysis.track.benchmark_cases import run_turn_case, turn_points
    from exudyn_models.ski_load.benchmark_cases import run_ski_load_case, ski_load_points

    return [("turn_track", run_turn_case, turn_points(full=full)),
            ("ski_load", run_ski_load_case, ski_load_points(full=full)),
            ("friction", run_friction_case, friction_points(full=full)),
            ("dlt", run_dlt_case, dlt_points(full=full))]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--workers", type=int, default=2, help="local Dask workers (0: in this process)")
    p.add_argument("--only", nargs="+", choices=KINDS, help="only these kinds of case")
    p.add_argument("--out", default="skisnow-output/bench_diagnosis", help="folder of records.json")
    p.add_argument("--noise-study", type=int, metavar="N", help="the false-positive study: N no-effect cases "
                   "per kind of noise")
    p.add_argument("--seed", type=int, default=5000, help="first random seed of the noise study's cases")
    p.add_argument("--store", help="keep the studies' records in this folder as they finish (an interrupted "
                   "study resumes there)")
    p.add_argument("--detection", type=int, metavar="N", help="the detection-limit study: N cases per effect "
                   "and multiple of its limit")
    p.add_argument("--effects", nargs="+", metavar="EFFECT", help="the detection study: only these effects")
    p.add_argument("--traverse-run", choices=("traverse", "long_traverse"), default="traverse",
                   help="the detection study's traverse: 6 s at 50 Hz (default) or 10 s at 25 Hz")
    p.add_argument("--two-effects", type=int, metavar="N", help="N cases with two hidden effects per kind "
                   "and kind of noise")
    p.add_argument("--noise-kinds", nargs="+", choices=NOISE_KINDS, default=["white"],
                   help="kinds of noise of the two-effect cases (default: white)")
    p.add_argument("--independent", type=int, metavar="N", help="the hidden-effect cases from the independent "
                   "generators, N seeds per effect, strength and kind of noise")
    p.add_argument("--table", nargs="+", metavar="RECORDS", help="the goal table over these records files")
    args = p.parse_args(argv)
    if args.table:
        return goal_tables(args.table)
    if args.independent:
        return independent_study(args)
    if args.noise_study:
        return noise_study(args)
    if args.detection:
        return detection_study(args)
    if args.two_effects:
        return two_effect_study(args)
    jobs = [job for job in benchmark_jobs(full=True) if args.only is None or job[0] in args.only
            or (job[0] == "friction" and {"straight_run", "traverse"} & set(args.only))]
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
    print()
    for kind in KINDS:
        rs = [r for r in records if r["kind"] == kind]
        if rs:
            k = summarize(rs)
            cells = [f"{name} {k[key][0]}/{k[key][1]}" for name, key in (
                ("right first", "right_effect_first"), ("none named", "no_effect_named_in_no_effect_cases"),
                ("outside unexplained", "outside_library_unexplained"), ("rms <= 1.2", "final_rms_within_1.2_noise"),
                ("covered", "parameter_covered"))]
            print(f"{kind:<12s} {len(rs):3d} cases: " + ", ".join(cells))
    series_table(records)
    print(f"wall time {wall:.0f} s for {len(records)} cases; {len(failures)} case(s) failed to run")
    for kind, i, reason in failures:
        print(f"  failed: {kind} point {i}: {reason}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "records.json").write_text(json.dumps({"summary": summary, "records": records}, indent=1, default=str))
    print(f"records: {out / 'records.json'}")
    return 0


def noise_study(args) -> int:
    """N null cases per kind of noise; the false-positive table."""
    from analysis.diagnosis.benchmark import false_positive_table
    from analysis.pointmass.benchmark_cases import plain_null_points, run_plain_null_case
    from analysis.track.benchmark_cases import run_turn_null_case, turn_null_points

    kinds = [k for k in ("straight_run", "traverse", "turn_track", "dlt", "ski_load") if args.only is None or k in args.only]
    jobs = []
    plain = [k for k in kinds if k not in ("turn_track", "dlt", "ski_load")]
    if plain:
        jobs.append((", ".join(plain), run_plain_null_case,
                     plain_null_points(plain, per_kind=args.noise_study, seed=args.seed)))
    if "turn_track" in kinds:
        jobs.append(("turn_track", run_turn_null_case, turn_null_points(per_kind=args.noise_study, seed=args.seed)))
    if "dlt" in kinds:
        from analysis.dlt.benchmark_cases import independent_null_points, run_independent_null_case

        jobs.append(("dlt", run_independent_null_case, independent_null_points(per_kind=args.noise_study,
                                                                               seed=args.seed)))
    if "ski_load" in kinds:
        from exudyn_models.ski_load.benchmark_cases import independent_null_points, run_independent_null_case

        jobs.append(("ski_load", run_independent_null_case,
                     independent_null_points(per_kind=args.noise_study, seed=args.seed)))
    t0 = time.perf_counter()
    records, failures = _run_jobs(jobs, args, prefix="noise_")
    print(false_positive_table(records))
    _write(args, "noise_study", records, failures, t0)
    return 0


def _run_jobs(jobs, args, prefix: str = ""):
    """Run each (name, function, points) job on the workers; the records and (name, point, reason) failures.
    With ``--store`` each job's records are kept as they finish in STORE/<prefix><name>_<seed>."""
    records, failures = [], []
    for name, function, points in jobs:
        print(f"{prefix.rstrip('_').replace('_', ' ')} {name}: {len(points)} cases on {args.workers} worker(s)".lstrip(),
              file=sys.stderr)
        store = None if not args.store else Path(args.store) / f"{prefix}{name.replace(', ', '_').replace(' ', '_')}_{args.seed}"
        recs, fails, run = run_benchmark(function, points, workers=args.workers, progress=True, folder=store)
        records += recs
        failures += [(name, i, reason) for i, reason in fails]
    return records, failures


def _write(args, name, records, failures, t0) -> None:
    print(f"wall time {time.perf_counter() - t0:.0f} s for {len(records)} cases; {len(failures)} failed")
    for job, i, reason in failures:
        print(f"  failed: {job} point {i}: {reason}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / f"{name}_{args.seed}.json").write_text(json.dumps({"records": records}, indent=1, default=str))


#: the library effects of the detection study per kind (camera_motion, a restriction, has no strength)
DETECTION_EFFECTS = {"turn_track": ("penetration", "effective_radius", "sideslip"),
                     "straight_run": ("velocity_friction", "reynolds_drag", "load_friction"),
                     "traverse": ("velocity_friction", "reynolds_drag"),
                     "ski_load": ("nonlinear_snow", "hypoplastic_snow", "stiffness_scale"),
                     "dlt": ("camera_sync", "lens_distortion", "control_point_error")}
DETECTION_FACTORS = (0.5, 1.0, 2.0)


def detection_jobs(n: int, seed: int = 5000, kinds=None, effects=None, traverse_run: str = "traverse") -> list:
    """(name, point function, points) of the detection study: each effect's limit as the diagnosis of one
    no-effect case of the design reports it (seed ``seed``), then ``n`` cases at 0.5, 1 and 2 x that limit
    (seeds seed + 1 + 100 k + i).  dlt reports no limit (its fit gives no Jacobian): there the limit is the
    value whose noise-free base misfit on each case's recording reaches lambda = c, the likelihood ratio the
    engine needs, read off the no-effect case's ranking.  ``kinds`` / ``effects``: only these; ``traverse_run``:
    the traverse's run (analysis.pointmass.independent.RUNS: "traverse", 6 s at 50 Hz, or "long_traverse",
    10 s at 25 Hz)."""
    from analysis.pointmass.benchmark_cases import plain_detection_limits, run_plain_detection_case
    from analysis.track.benchmark_cases import run_turn_detection_case, turn_detection_limit
    from analysis.dlt.benchmark_cases import (INDEPENDENT_DESIGN, independent_detection_thresholds,
                                              run_independent_detection_case)
    from exudyn_models.ski_load.benchmark_cases import ski_load_detection_limits, run_ski_load_detection_case

    kinds = [k for k in DETECTION_EFFECTS if kinds is None or k in kinds]
    chosen = {k: [e for e in DETECTION_EFFECTS[k] if effects is None or e in effects] for k in kinds}

    def cells(base: dict, limit: dict) -> list[dict]:
        return [{**base, "factor": f, "limit": limit["limit"], "seed": seed + 1 + 100 * k + i,
                 **({"at": limit["at"]} if limit.get("at") else {})}
                for k, f in enumerate(DETECTION_FACTORS) for i in range(n)]

    jobs = []
    for effect in chosen.get("turn_track", ()):
        jobs.append((f"turn_track detection {effect}", run_turn_detection_case,
                     cells({"effect": effect}, {"limit": turn_detection_limit(effect, seed=seed)})))
    for kind in ("straight_run", "traverse"):
        if chosen.get(kind):
            run = traverse_run if kind == "traverse" else kind
            limits = plain_detection_limits(run, seed=seed)
            for effect in chosen[kind]:
                base = {"kind": kind, "effect": effect} if run == kind else {"kind": kind, "run": run, "effect": effect}
                jobs.append((f"{kind} detection {effect}" + ("" if run == kind else f" {run}"),
                             run_plain_detection_case, cells(base, limits[effect])))
    if chosen.get("ski_load"):
        limits = ski_load_detection_limits("fd_cycle", seed=seed)
        for effect in chosen["ski_load"]:
            jobs.append((f"ski_load detection {effect}", run_ski_load_detection_case,
                         cells({"effect": effect, "design": "fd_cycle"}, limits[effect])))
    thresholds = {}
    for effect in chosen.get("dlt", ()):
        design = INDEPENDENT_DESIGN.get(effect, "standard")
        if design not in thresholds:
            thresholds[design] = independent_detection_thresholds(design, seed=seed)
        pts = [{"effect": effect, "design": design, "factor": f, "c": thresholds[design][effect],
                "seed": seed + 1 + 100 * k + i} for k, f in enumerate(DETECTION_FACTORS) for i in range(n)]
        jobs.append((f"dlt detection {effect}", run_independent_detection_case, pts))
    return jobs


def detection_study(args) -> int:
    """Each effect at 0.5, 1 and 2 x the detection limit its no-effect case reports."""
    from analysis.diagnosis.benchmark import detection_table

    known = sorted({e for effects in DETECTION_EFFECTS.values() for e in effects})
    unknown = sorted(set(args.effects or ()) - set(known))
    if unknown:
        print(f"bench_diagnosis: --effects {' '.join(unknown)}: not in the detection study; known: {', '.join(known)}",
              file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    jobs = detection_jobs(args.detection, args.seed, kinds=args.only, effects=args.effects,
                          traverse_run=args.traverse_run)
    records, failures = _run_jobs(jobs, args)
    print(detection_table(records))
    _write(args, "detection", records, failures, t0)
    return 0


def two_effect_study(args) -> int:
    """N cases with two hidden effects per kind."""
    from analysis.diagnosis.benchmark import two_effect_table
    from analysis.pointmass.benchmark_cases import plain_two_points, run_plain_two_case
    from analysis.track.benchmark_cases import run_turn_two_case

    t0 = time.perf_counter()
    points = [{"seed": args.seed + i, "noise_kind": kind} for kind in args.noise_kinds for i in range(args.two_effects)]
    jobs = []
    if args.only is None or "turn_track" in args.only:
        jobs.append(("turn_track two effects", run_turn_two_case, points))
    if args.only is None or "traverse" in args.only:
        jobs.append(("traverse two effects", run_plain_two_case,
                     plain_two_points(per_kind=args.two_effects, seed=args.seed, noise_kinds=args.noise_kinds)))
    records, failures = _run_jobs(jobs, args)
    print(two_effect_table(records))
    _write(args, "two_effects", records, failures, t0)
    return 0


# -- the independent side of the benchmark (generator "independent" of docs/diagnosis.md) -----------------
def independent_jobs(per_cell: int = 1, seed: int = 9000) -> list:
    """(name, point function, points) of the cases made by generators that import no model code of the kind
    they test: every library and outside effect at 3 and 10 x the noise under each kind of noise."""
    from analysis.dlt import benchmark_cases as dlt
    from analysis.pointmass import benchmark_cases as pointmass
    from analysis.track import benchmark_cases as track
    from exudyn_models.ski_load import benchmark_cases as ski_load

    return [("turn_track", track.run_independent_case, track.independent_points(per_cell=per_cell, seed=seed)),
            ("friction", pointmass.run_independent_case, pointmass.independent_points(per_cell=per_cell, seed=seed)),
            ("dlt", dlt.run_independent_case, dlt.independent_points(per_cell=per_cell, seed=seed)),
            ("ski_load", ski_load.run_independent_case, ski_load.independent_points(per_cell=per_cell, seed=seed))]


def independent_study(args) -> int:
    """Every library and outside effect at 3 and 10 x the noise, from the independent generators."""
    args.seed = 9000 if args.seed == 5000 else args.seed      # the independent cells' own default seed
    t0 = time.perf_counter()
    jobs = [(name, function, points) for name, function, points in independent_jobs(args.independent, args.seed)
            if args.only is None or name in args.only
            or (name == "friction" and {"straight_run", "traverse"} & set(args.only))]
    records, failures = _run_jobs(jobs, args, prefix="independent_")
    from analysis.diagnosis.benchmark_table import goal_table

    print(goal_table(records, by_kind=True))
    _write(args, "independent", records, failures, t0)
    return 0


def goal_tables(files) -> int:
    """The goal table over records files (each {"records": [...]}, as the runs above write them)."""
    from analysis.diagnosis.benchmark_table import goal_table, misses

    records = []
    for name in files:
        try:
            doc = json.loads(Path(name).read_text())
        except (OSError, ValueError) as exc:
            print(f"bench_diagnosis: cannot read records file {name}: {exc}", file=sys.stderr)
            return 2
        if not isinstance(doc, dict) or not isinstance(doc.get("records"), list):
            print(f"bench_diagnosis: {name} has no 'records' list (write it with --out of a run above)",
                  file=sys.stderr)
            return 2
        records += doc["records"]
    print(goal_table(records))
    print()
    print(goal_table(records, by_kind=True))
    missed = misses(records)
    print()
    print(f"{len(missed)} case(s) miss a goal" + (":" if missed else ""))
    for line in missed:
        print(f"  {line}")
    return 0


def series_table(records) -> None:
    """The strength series (records with a ``series``): value, lambda = n strength^2, verdict, estimate."""
    rows = sorted((r for r in records if r.get("series")), key=lambda r: (r["series"], abs(r["value"])))
    if not rows:
        return
    print()
    print("strength series (detectable: lambda = n strength^2 >= 16)")
    print(f"  {'series':6s} {'value':>9s} {'lambda':>8s}  {'verdict':18s} estimate [95 % interval]")
    for r in rows:
        est = ("-" if r.get("estimate") is None else
               f"{r['estimate']:.4g} [{r['ci95_low']:.4g}, {r['ci95_high']:.4g}]")
        print(f"  {r['series']:6s} {r['value']:9.4g} {r['lambda']:8.1f}  {r['verdict']:18s} {est}")


if __name__ == "__main__":
    raise SystemExit(main())
