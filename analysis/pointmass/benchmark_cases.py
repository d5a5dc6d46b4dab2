"""Benchmark points of the straight_run / traverse diagnosis: a case with a hidden effect from the
DAE truth, written, diagnosed from its folder with the ODE model, scored
(:mod:`analysis.diagnosis.benchmark`)."""
from __future__ import annotations

import time

from ..diagnosis.benchmark import DETECTABLE, diagnose_written, hidden_value, score_case
from .hidden_effects import (DESIGNS, LIBRARY, PARAMETER_OF, base_misfit, noise_free, value_for_strength,
                             write_friction_case)


def distinguishable(effect: str, value: float, design) -> bool:
    """Does every other applicable library effect leave a detectable misfit on the noise-free data?"""
    from .effects import EFFECTS
    from ..diagnosis.model_fit import evaluate_model

    exp = noise_free(effect, value, design)
    base = exp.fit([])
    start = base.values
    for other in LIBRARY:
        e = EFFECTS[other]
        if other == effect or exp.applicable(e):
            continue
        try:
            fit = evaluate_model(exp, [e], starts=[{**start, **s} for s in exp.effect_starts(e)]).fit
        except Exception:
            continue
        if fit.rss / design.sigma ** 2 < DETECTABLE:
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
        known_sigma=bool(point.get("known_sigma", True))))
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
                                  "true_sigma": sigma})


def plain_null_points(kinds=("straight_run", "traverse"), per_kind: int = 50, seed: int = 5000) -> list[dict]:
    """``per_kind`` no-effect cases of each kind under each kind of noise (the false-positive study),
    the kinds of noise taking turns (a study cut short has as many cases of each)."""
    from ..diagnosis.benchmark_noise import NOISE_KINDS

    return [{"kind": kind, "noise_kind": nk, "seed": seed + 1000 * k + i}
            for i in range(per_kind) for kind in kinds for k, nk in enumerate(NOISE_KINDS)]


# -- detection limits and two effects at once (the plain ODE) ---------------------------------
def plain_detection_limit(kind: str, effect: str = "velocity_friction", seed: int = 7000) -> float:
    """The detection limit of ``effect`` that the diagnosis of a no-effect plain ``kind`` case reports."""
    from .independent import RUNS, write_plain_case

    d, _ = diagnose_written(lambda folder: write_plain_case(folder, RUNS[kind], seed=seed))
    (lim,) = [x for x in d.detection_limits if x.effect == effect]
    return lim.parameters[0].limit


def run_plain_detection_case(point: dict) -> dict:
    """velocity_friction at ``factor`` x its detection ``limit`` in a plain straight run or traverse."""
    from ..diagnosis.benchmark import detection_record
    from .independent import RUNS, write_plain_case

    kind, factor, limit = point["kind"], float(point["factor"]), float(point["limit"])
    value = factor * limit
    d, _ = diagnose_written(lambda folder: write_plain_case(folder, RUNS[kind], {"mu1": value},
                                                            seed=int(point["seed"])))
    return detection_record(d, effect="velocity_friction", parameter="mu1", value=value, limit=limit, factor=factor,
                            extra={"kind": kind, "design": "plain", "seed": point["seed"]})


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
    """A speed-growing friction and a drag crisis in one 10 s traverse from the plain ODE."""
    from ..diagnosis.benchmark import two_effect_record
    from .independent import RUNS, write_plain_case

    run = RUNS[point.get("run", "long_traverse")]
    truth = dict(point.get("truth", TWO_EFFECTS))
    seed = int(point["seed"])
    alone = {"velocity_friction": _alone_misfit(run, {"mu1": truth["mu1"]}),
             "reynolds_drag": _alone_misfit(run, {k: truth[k] for k in ("drag_drop", "v_crit")})}
    d, _ = diagnose_written(lambda folder: write_plain_case(folder, run, truth, seed=seed))
    return two_effect_record(d, truth=truth, effects=["velocity_friction", "reynolds_drag"],
                             stronger=max(alone, key=alone.get),
                             extra={"kind": run.kind, "design": point.get("run", "long_traverse"), "seed": seed,
                                    "alone_rms_sigma": {e: m / run.sigma for e, m in alone.items()}})
