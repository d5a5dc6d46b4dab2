"""Benchmark points of the straight_run / traverse diagnosis: a case with a hidden effect from the
DAE truth, written, diagnosed from its folder with the ODE model, scored
(:mod:`analysis.diagnosis.benchmark`)."""
from __future__ import annotations

import functools
import time

from ..diagnosis.benchmark import DETECTABLE, diagnose_written, hidden_value, reported_limits, score_case
from .hidden_effects import (DESIGNS, LIBRARY, NULL_OF, PARAMETER_OF, base_misfit, noise_free, value_for_strength,
                             write_friction_case)


def distinguishable(effect: str, value: float, design) -> bool:
    """Does every other applicable library effect leave a detectable misfit on the noise-free data?"""
    return distinguishable_on(noise_free(effect, value, design), effect, design.sigma)


def distinguishable_on(exp, effect: str | None, sigma: float) -> bool:
    """benchmark.py's rule on the noise-free experiment ``exp``: every applicable library effect other
    than ``effect`` fitted to it leaves sum r^2 / sigma^2 >= DETECTABLE."""
    from .effects import EFFECTS
    from ..diagnosis.model_fit import evaluate_model

    start = exp.fit([]).values
    for other in LIBRARY:
        e = EFFECTS[other]
        if other == effect or exp.applicable(e):
            continue
        try:
            fit = evaluate_model(exp, [e], starts=[{**start, **s} for s in exp.effect_starts(e)]).fit
        except Exception:
            continue
        if fit.rss / sigma ** 2 < DETECTABLE:
            return False
    return True


def run_friction_case(point: dict) -> dict:
    """One case: ``effect`` (or None), ``strength`` (x noise) or ``value``, ``noise``, ``design``,
    ``seed``, ``sign`` (-1: a falling mu1 or n < 1) and ``known_sigma``."""
    effect = point.get("effect") or None
    design = DESIGNS[point.get("design", "hollow")]
    seed = int(point.get("seed", 0))
    t0 = time.perf_counter()
    value = hidden_value(point, lambda e, s: value_for_strength(e, s, design=design, sign=point.get("sign", 1)))
    rms, n = base_misfit(effect, value, design) if effect else base_misfit(None, 0.0, design)
    sep = distinguishable(effect, value, design) if effect else True
    setup = time.perf_counter() - t0
    d, t_base = diagnose_written(lambda folder: write_friction_case(
        folder, effect, value, design=design, noise=point.get("noise", "white"), seed=seed,
        known_sigma=bool(point.get("known_sigma", True))), time_base_fit=point.get("time_base_fit", True))
    return score_case(d, truth_effect=effect, in_library=effect in LIBRARY or effect is None,
                      parameter=PARAMETER_OF.get(effect), value=value, sigma=design.sigma,
                      strength=rms / design.sigma if effect else 0.0, n=n, distinguishable=sep,
                      extra={"kind": design.kind, "noise": point.get("noise", "white"), "design": design.name,
                             "seed": seed, "setup_seconds": setup, "base_fit_seconds": t_base,
                             "requested_strength": point.get("strength")})


def friction_points(full: bool = True) -> list[dict]:
    """The benchmark's straight_run and traverse points (``full=False``: the tests' subset)."""
    if not full:
        return [{"effect": "load_friction", "strength": 5.0, "noise": "white", "design": "hollow", "seed": 700},
                {"effect": "reynolds_drag", "strength": 2.0, "noise": "white", "design": "upright", "seed": 701}]
    pts, seed = [], 600
    noises = ("white", "correlated", "outliers")
    for effect in LIBRARY:
        for k, strength in enumerate((1.0, 3.0, 10.0)):
            seed += 1
            pts.append({"effect": effect, "strength": strength, "noise": noises[k], "design": "hollow",
                        "seed": seed, "sign": -1 if (seed % 2 and effect != "reynolds_drag") else 1})
    for effect in ("velocity_friction", "load_friction"):
        seed += 1
        pts.append({"effect": effect, "strength": 4.0, "noise": "white", "design": "dense", "seed": seed})
    for k in range(2):    # the trap: speed and normal force rise together, n < 1 looks like mu1 < 0
        seed += 1
        pts.append({"effect": "load_friction", "value": 0.5, "noise": "white", "design": "bowl", "seed": seed})
    for noise, design in (("white", "seed"), ("correlated", "dense"), ("white", "hollow"), ("outliers", "hollow")):
        seed += 1
        pts.append({"effect": None, "noise": noise, "design": design, "seed": seed})
    for effect, design in (("snow_patch", "dense"), ("gust", "hollow")):
        seed += 1
        pts.append({"effect": effect, "strength": 10.0, "noise": "white", "design": design, "seed": seed})
    for effect in ("velocity_friction", "reynolds_drag"):
        for strength, noise in ((1.0, "white"), (3.0, "correlated")):
            seed += 1
            pts.append({"effect": effect, "strength": strength, "noise": noise, "design": "upright", "seed": seed})
    for noise, design in (("white", "upright"), ("correlated", "short")):
        seed += 1
        pts.append({"effect": None, "noise": noise, "design": design, "seed": seed})
    for effect in ("snow_patch", "gust"):
        seed += 1
        pts.append({"effect": effect, "strength": 3.0, "noise": "white", "design": "upright", "seed": seed})
    return pts


def run_plain_null_case(point: dict) -> dict:
    """A no-effect straight run or traverse from the plain ODE (:mod:`.independent`) under one kind of
    noise (``noise_kind``, :data:`analysis.diagnosis.benchmark_noise.NOISE_KINDS`); scored as a false positive when an effect
    is named."""
    from ..diagnosis.benchmark_noise import check_noise_kind, true_sigma
    from .independent import RUNS, write_plain_case

    kind, noise_kind = point["kind"], check_noise_kind(point["noise_kind"])
    run = RUNS[kind]
    seed = int(point.get("seed", 0))
    sigma = true_sigma(noise_kind, run.sigma)
    n = len(run.photocells) if kind == "straight_run" else int(round(run.duration * run.rate)) + 1
    d, t_base = diagnose_written(lambda folder: write_plain_case(folder, run, noise_kind=noise_kind, seed=seed))
    return score_case(d, truth_effect=None, in_library=True, parameter=None, value=0.0, sigma=sigma, strength=0.0,
                      n=n, extra={"kind": kind, "noise_kind": noise_kind, "generator": "independent",
                                  "design": "plain", "seed": seed, "setup_seconds": 0.0,
                                  "base_fit_seconds": t_base, "estimated_sigma": d.noise_rms,
                                  "true_sigma": sigma, "role": "none", "reported_limit": None})


def plain_null_points(kinds=("straight_run", "traverse"), per_kind: int = 50, seed: int = 5000) -> list[dict]:
    """``per_kind`` no-effect cases of each kind under each kind of noise (the false-positive study),
    the kinds of noise taking turns (a study cut short has as many cases of each)."""
    from ..diagnosis.benchmark_noise import NOISE_KINDS

    return [{"kind": kind, "noise_kind": nk, "seed": seed + 1000 * k + i}
            for i in range(per_kind) for kind in kinds for k, nk in enumerate(NOISE_KINDS)]


def independent_null_points(per_kind: int = 50, seed: int = 5000) -> list[dict]:
    """The no-effect cases of the benchmark on the independent generator (:func:`plain_null_points` of both
    kinds; run them with :func:`run_independent_null_case`)."""
    return plain_null_points(per_kind=per_kind, seed=seed)


def run_independent_null_case(point: dict) -> dict:
    """One case of :func:`independent_null_points` (:func:`run_plain_null_case`)."""
    return run_plain_null_case(point)


# -- detection limits and two effects at once (the plain ODE) ---------------------------------
#: the library effects of each kind (load_friction needs a normal force that varies: not on a traverse)
DETECTION_EFFECTS = {"straight_run": ("velocity_friction", "reynolds_drag", "load_friction"),
                     "traverse": ("velocity_friction", "reynolds_drag")}


def plain_detection_limits(run: str, seed: int = 7000) -> dict[str, dict]:
    """{effect: {"limit", "at"}}: the detection limit of each library effect's first parameter (mu1 [s/m],
    drag_drop, load_n) that the diagnosis of a no-effect case of the plain run ``run`` (:data:`.independent.RUNS`)
    reports, and the values of parameters undefined at the null it was computed at (v_crit [m/s])."""
    from .independent import RUNS, write_plain_case

    d, _ = diagnose_written(lambda folder: write_plain_case(folder, RUNS[run], seed=seed), time_base_fit=False)
    return reported_limits(d)


def plain_detection_limit(kind: str, effect: str = "velocity_friction", seed: int = 7000) -> float:
    """The detection limit of ``effect`` that the diagnosis of a no-effect plain ``kind`` case reports."""
    return plain_detection_limits(kind, seed=seed)[effect]["limit"]


def run_plain_detection_case(point: dict) -> dict:
    """``effect`` (default velocity_friction) at ``factor`` x its detection ``limit`` above the null value
    (mu1, drag_drop at the limit's ``at`` v_crit, load_n > 1) in the plain ``run`` (default: ``kind``)."""
    from ..diagnosis.benchmark import detection_record
    from .independent import RUNS, effect_truth, write_plain_case

    kind, factor, limit = point["kind"], float(point["factor"]), float(point["limit"])
    effect = point.get("effect", "velocity_friction")
    run = point.get("run", kind)
    null = NULL_OF[effect]
    value = null + factor * limit
    truth = effect_truth(RUNS[run], effect, value, v_crit=(point.get("at") or {}).get("v_crit"))
    d, _ = diagnose_written(lambda folder: write_plain_case(folder, RUNS[run], truth, seed=int(point["seed"])),
                            time_base_fit=False)
    return detection_record(d, effect=effect, parameter=PARAMETER_OF[effect], value=value, limit=limit,
                            factor=factor, null=null,
                            extra={"kind": kind, "design": "plain" if run == kind else run, "seed": point["seed"],
                                   "truth_parameters": truth})


TWO_EFFECTS = {"mu1": 0.004, "drag_drop": 0.2, "v_crit": 13.0}


def _alone_misfit(run, truth) -> float:
    """rms [measurement units] of the base model fitted to the noise-free plain case of ``truth``."""
    import dataclasses
    import tempfile
    from pathlib import Path

    from ..diagnosis.engine import load_experiment
    from .independent import write_plain_case

    quiet = dataclasses.replace(run, sigma=1e-12)
    with tempfile.TemporaryDirectory(prefix="skisnow_bench_") as tmp:
        folder = write_plain_case(Path(tmp) / "case", quiet, truth)
        return float(load_experiment(folder).fit([]).rms)


def run_plain_two_case(point: dict) -> dict:
    """A speed-growing friction and a drag crisis in one 10 s traverse from the plain ODE, under the noise
    kind ``noise_kind`` (default white)."""
    from ..diagnosis.benchmark import two_effect_record
    from ..diagnosis.benchmark_noise import check_noise_kind, true_sigma
    from .independent import RUNS, write_plain_case

    run = RUNS[point.get("run", "long_traverse")]
    truth = dict(point.get("truth", TWO_EFFECTS))
    seed = int(point["seed"])
    noise_kind = check_noise_kind(point.get("noise_kind", "white"))
    sigma = true_sigma(noise_kind, run.sigma)
    alone = {"velocity_friction": _alone_misfit(run, {"mu1": truth["mu1"]}),
             "reynolds_drag": _alone_misfit(run, {k: truth[k] for k in ("drag_drop", "v_crit")})}
    d, t_base = diagnose_written(lambda folder: write_plain_case(folder, run, truth, noise_kind=noise_kind, seed=seed))
    return two_effect_record(d, truth=truth, effects=["velocity_friction", "reynolds_drag"],
                             stronger=max(alone, key=alone.get),
                             extra={"kind": run.kind, "noise_kind": noise_kind, "generator": "independent",
                                    "design": point.get("run", "long_traverse"), "seed": seed,
                                    "true_sigma": sigma, "estimated_sigma": d.noise_rms,
                                    "final_rms_true_sigma": d.final.rms / sigma, "base_fit_seconds": t_base,
                                    "alone_rms_sigma": {e: m / sigma for e, m in alone.items()}})


def plain_two_points(per_kind: int = 5, seed: int = 8000, noise_kinds=None) -> list[dict]:
    """``per_kind`` two-effect traverses under each noise kind (default all four), the kinds taking turns."""
    from ..diagnosis.benchmark_noise import NOISE_KINDS, check_noise_kind

    kinds = [check_noise_kind(k) for k in (noise_kinds or NOISE_KINDS)]
    return [{"noise_kind": nk, "seed": seed + 100 * k + i} for i in range(per_kind) for k, nk in enumerate(kinds)]


# -- the benchmark on the plain ODE (analysis.pointmass.independent): every effect, every noise kind ----
#: the effects of each kind: the library's that apply (load_friction needs a normal force that varies:
#: not on a traverse, Eq. 2.22) and the three outside it
INDEPENDENT_EFFECTS = {
    "straight_run": ("velocity_friction", "reynolds_drag", "load_friction", "head_wind", "snow_patch", "gust"),
    "traverse": ("velocity_friction", "reynolds_drag", "head_wind", "snow_patch", "gust"),
}
#: first step of the strength secant, null value and physical limits of each effect's first parameter
#: (mu1 [s/m], drag_drop, load_n, head wind [m/s], the patch's and the gust's fraction)
INDEPENDENT_PROBE = {"velocity_friction": 2e-4, "reynolds_drag": 0.1, "load_friction": 0.3, "head_wind": 2.0,
                     "snow_patch": 0.2, "gust": 0.2}
INDEPENDENT_NULL = {"load_friction": 1.0}
#: the run of each kind (:data:`.independent.RUNS`): the traverse filmed for 10 s, long enough to pass a drag crisis
INDEPENDENT_RUN = {"straight_run": "straight_run", "traverse": "long_traverse"}
INDEPENDENT_LIMITS = {"velocity_friction": (-2.5e-4, 0.01), "reynolds_drag": (0.0, 0.8), "load_friction": (0.3, 2.5),
                      "head_wind": (-10.0, 15.0), "snow_patch": (-0.8, 3.0), "gust": (-0.8, 3.0)}


def independent_points(per_cell: int = 1, seed: int = 9000, kinds=("straight_run", "traverse"),
                       strengths=(3.0, 10.0), noise_kinds=None) -> list[dict]:
    """Every effect of :data:`INDEPENDENT_EFFECTS` at ``strengths`` (x the true noise) under every noise kind,
    ``per_cell`` seeds each; the noise kinds take turns (a study cut short has as many of each)."""
    from ..diagnosis.benchmark_noise import NOISE_KINDS, check_noise_kind

    nks = [check_noise_kind(k) for k in (noise_kinds or NOISE_KINDS)]
    cells = [(kind, effect, strength) for kind in kinds for effect in INDEPENDENT_EFFECTS[kind] for strength in strengths]
    pts = []
    for i in range(per_cell):
        for k, nk in enumerate(nks):
            for j, (kind, effect, strength) in enumerate(cells):
                pts.append({"kind": kind, "effect": effect, "strength": float(strength), "noise_kind": nk,
                            "seed": seed + 10000 * i + 1000 * k + j})
    return pts


def _noise_free_plain(design: str, truth: dict):
    """The diagnosis experiment of the noise-free plain case of the run ``design`` (read back from its
    written folder)."""
    import tempfile
    from pathlib import Path

    from ..diagnosis.engine import load_experiment
    from .independent import RUNS, write_plain_case

    with tempfile.TemporaryDirectory(prefix="skisnow_bench_") as tmp:
        return load_experiment(write_plain_case(Path(tmp) / "case", RUNS[design], truth, noise_kind=None))


@functools.lru_cache(maxsize=64)
def independent_calibration(kind: str, effect: str, strength: float, sigma: float) -> tuple[float, float, bool, int]:
    """(value, strength reached, distinguishable, n) of ``effect`` in the plain ``kind``: the first parameter
    whose noise-free base misfit is ``strength`` x ``sigma`` (a secant in the distance from the null value
    through the last two evaluations, the first step proportional; capped at :data:`INDEPENDENT_LIMITS`;
    the evaluated value nearest the target is kept: the base fit's misfit need not grow linearly), and
    benchmark.py's distinguishability at that value."""
    from .independent import RUNS, effect_truth

    design = INDEPENDENT_RUN[kind]
    run = RUNS[design]
    null = INDEPENDENT_NULL.get(effect, 0.0)
    lo, hi = INDEPENDENT_LIMITS[effect]
    target = strength * sigma
    tried: list[tuple[float, float]] = [(null, 0.0)]          # (value, misfit)
    value = null + INDEPENDENT_PROBE[effect]
    for _ in range(6):
        value = min(max(value, lo), hi)
        if any(v == value for v, _ in tried):
            break                                              # at a limit already tried
        m = _noise_free_plain(design, effect_truth(run, effect, value)).fit([]).rms
        tried.append((value, m))
        if abs(m - target) < 0.03 * target:
            break
        (v1, m1), (v2, m2) = tried[-2], tried[-1]
        value = v2 + (target - m2) * (v2 - v1) / (m2 - m1) if m2 != m1 else v2 * 2.0
    value = min(tried[1:], key=lambda vm: abs(vm[1] - target))[0]
    exp = _noise_free_plain(design, effect_truth(run, effect, value))
    fit = exp.fit([])
    return value, fit.rms / sigma, distinguishable_on(exp, effect, sigma), fit.n


def run_independent_case(point: dict) -> dict:
    """One case of :func:`independent_points`: ``kind``, ``effect``, ``strength`` (x the true noise),
    ``noise_kind``, ``seed``; the truth from the plain ODE (:mod:`.independent`), diagnosed from its folder."""
    from ..diagnosis.benchmark_noise import check_noise_kind, true_sigma
    from .independent import RUNS, effect_truth, write_plain_case

    kind, effect = point["kind"], point["effect"]
    noise_kind = check_noise_kind(point.get("noise_kind", "white"))
    seed = int(point.get("seed", 0))
    design = INDEPENDENT_RUN[kind]
    run = RUNS[design]
    sigma = true_sigma(noise_kind, run.sigma)
    t0 = time.perf_counter()
    value, strength, sep, n = independent_calibration(kind, effect, float(point["strength"]), sigma)
    truth = effect_truth(run, effect, value)
    setup = time.perf_counter() - t0
    d, t_base = diagnose_written(lambda folder: write_plain_case(folder, run, truth, noise_kind=noise_kind, seed=seed))
    library = effect in LIBRARY
    parameter = PARAMETER_OF.get(effect)
    own = reported_limits(d).get(effect) if library else None
    return score_case(d, truth_effect=effect, in_library=library, parameter=parameter, value=value, sigma=sigma,
                      strength=strength, n=n, distinguishable=sep,
                      extra={"kind": kind, "generator": "independent", "noise_kind": noise_kind, "design": design,
                             "seed": seed, "setup_seconds": setup, "base_fit_seconds": t_base,
                             "estimated_sigma": d.noise_rms, "true_sigma": sigma,
                             "role": "library" if library else "outside",
                             "reported_limit": own["limit"] if own else None,
                             "requested_strength": float(point["strength"]), "hidden_value": value,
                             "truth_parameters": {k: v for k, v in truth.items() if not isinstance(v, tuple)},
                             "suspicions": [s.to_dict() for s in d.suspicions],
                             "structure": [s.to_dict() for s in d.structure[:3]]})
