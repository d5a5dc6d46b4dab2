"""Benchmark points of the turn_track diagnosis: generate a case with a hidden effect, write it,
diagnose it from its folder, score it (:mod:`analysis.diagnosis.benchmark`)."""
from __future__ import annotations

import time

from ..diagnosis.benchmark_noise import AR_RHO, NOISE_KINDS, OUTLIER_SIGMAS, OUTLIERS, check_noise_kind, true_sigma
from ..diagnosis.benchmark import DETECTABLE, diagnose_written, hidden_value, reported_limits, score_case
from .synthetic import (DESIGNS, LIBRARY, OUTSIDE, PARAMETER_OF, base_misfit, noise_free, value_for_strength,
                        write_turn_case)

SIGMA = 0.02   # m, the survey noise of every benchmark case (as case.toml declares it)
NOISE_OPTION = {"white": "white", "ar": "correlated", "outliers": "outliers", "misdeclared": "white"}


def write_noisy_case(folder, effect, value, *, design, kind: str, seed: int, combined: dict | None = None):
    """Write a case of analysis.track.synthetic under one of the benchmark's noise kinds
    (:mod:`analysis.diagnosis.benchmark_noise`), case.toml declaring :data:`SIGMA` whatever was drawn."""
    kind = check_noise_kind(kind)
    return write_turn_case(folder, effect, value, design=design, sigma=true_sigma(kind, SIGMA),
                           noise=NOISE_OPTION[kind], rho=AR_RHO, n_outliers=OUTLIERS,
                           outlier_sigmas=(OUTLIER_SIGMAS,) * 2, seed=seed, declared_sigma=SIGMA, combined=combined)


def distinguishable(effect: str, value: float, design, seed: int, sigma: float) -> bool:
    """Does every other library effect leave a detectable misfit on the noise-free data?  (For an effect
    outside the library: every library effect; otherwise it is mimicked by design.)"""
    from .effects import EFFECTS

    exp = noise_free(effect, value, design, seed)
    for other in LIBRARY:
        if other == effect:
            continue
        fit = exp.fit([EFFECTS[other]], start={p.name: p.start for p in EFFECTS[other].parameters})
        if fit.rss / sigma ** 2 < DETECTABLE:
            return False
    return True


def run_turn_case(point: dict) -> dict:
    """One benchmark case: ``effect`` (or None), ``strength`` (x noise) or ``value``, ``noise``,
    ``design``, ``seed``, ``known_sigma`` and ``sign`` (-1: a radius scale below 1)."""
    effect = point.get("effect") or None
    design = DESIGNS[point.get("design", "sweep")]
    seed = int(point.get("seed", 0))
    t0 = time.perf_counter()
    value = hidden_value(point, lambda e, s: value_for_strength(e, s, design=design, sigma=SIGMA, seed=seed))
    if effect == "effective_radius" and "value" not in point and point.get("sign", 1) < 0:
        value = 2.0 - value
    rms, n = base_misfit(effect, value, design, seed) if effect else (0.0, design.points * len(design.edges_deg))
    sep = distinguishable(effect, value, design, seed, SIGMA) if effect in LIBRARY else True
    setup = time.perf_counter() - t0
    d, t_base = diagnose_written(lambda folder: write_turn_case(
        folder, effect, value, design=design, sigma=SIGMA, noise=point.get("noise", "white"),
        known_sigma=bool(point.get("known_sigma", True)), seed=seed), time_base_fit=point.get("time_base_fit", True))
    return score_case(d, truth_effect=effect, in_library=effect in LIBRARY or effect is None,
                      parameter=PARAMETER_OF.get(effect), value=value, sigma=SIGMA, strength=rms / SIGMA,
                      n=n, distinguishable=sep,
                      extra={"kind": "turn_track", "noise": point.get("noise", "white"), "design": design.name,
                             "seed": seed, "setup_seconds": setup, "base_fit_seconds": t_base,
                             "requested_strength": point.get("strength")})


def turn_points(full: bool = True) -> list[dict]:
    """The benchmark's turn_track points (``full=False``: the fast subset of the tests)."""
    pts = []
    seed = 100
    strengths = (0.3, 1.0, 3.0, 10.0) if full else (3.0, 10.0)
    noises = ("white", "correlated", "outliers")
    for effect in LIBRARY:
        for k, strength in enumerate(strengths):
            noise = noises[(k + LIBRARY.index(effect)) % 3] if full else "white"
            seed += 1
            pts.append({"effect": effect, "strength": strength, "noise": noise, "design": "sweep", "seed": seed,
                        "sign": -1 if seed % 2 else 1})
    if full:
        for effect in LIBRARY:
            seed += 1
            pts.append({"effect": effect, "strength": 3.0, "noise": "white", "design": "sparse", "seed": seed})
        for effect in ("penetration", "effective_radius"):
            seed += 1
            pts.append({"effect": effect, "strength": 5.0, "noise": "white", "design": "single_edge", "seed": seed})
        for noise in noises:
            for design in ("sweep", "sparse"):
                for rep in range(2):
                    seed += 1
                    pts.append({"effect": None, "noise": noise, "design": design, "seed": seed})
        seed += 1
        pts.append({"effect": None, "noise": "white", "design": "sweep", "seed": seed, "known_sigma": False})
        for effect in ("shrinking", "wobble", "radius_scatter"):
            for strength in (3.0, 10.0):
                seed += 1
                pts.append({"effect": effect, "strength": strength, "noise": "white", "design": "sweep",
                            "seed": seed})
    else:
        pts += [{"effect": None, "noise": n, "design": "sweep", "seed": 900 + i} for i, n in enumerate(noises)]
        pts += [{"effect": "shrinking", "strength": 10.0, "noise": "white", "design": "sweep", "seed": 950},
                {"effect": "wobble", "strength": 5.0, "noise": "white", "design": "sweep", "seed": 951}]
    return pts


def run_turn_null_case(point: dict) -> dict:
    """A no-effect case under one kind of noise (``noise_kind``): "white"; "ar" (AR(1) along each track,
    rho 0.6); "outliers" (white plus 3 points 10 sigma off the track); "misdeclared" (white noise of
    2 sigma where case.toml says sigma).  Scored as a false positive when an effect is named."""
    kind = check_noise_kind(point["noise_kind"])
    design = DESIGNS[point.get("design", "sweep")]
    seed = int(point.get("seed", 0))
    sigma = true_sigma(kind, SIGMA)
    d, t_base = diagnose_written(lambda folder: write_noisy_case(folder, None, 0.0, design=design, kind=kind,
                                                                 seed=seed))
    return score_case(d, truth_effect=None, in_library=True, parameter=None, value=0.0, sigma=sigma, strength=0.0,
                      n=design.points * len(design.edges_deg),
                      extra={"kind": "turn_track", "noise_kind": kind, "generator": "independent", "role": "none",
                             "design": design.name, "seed": seed, "setup_seconds": 0.0, "base_fit_seconds": t_base,
                             "estimated_sigma": d.noise_rms, "true_sigma": sigma, "suspicious": bool(d.suspicions)})


def turn_null_points(per_kind: int = 50, seed: int = 5000) -> list[dict]:
    """``per_kind`` no-effect cases under each kind of noise (the false-positive study)."""
    return [{"noise_kind": kind, "design": "sweep", "seed": seed + 1000 * k + i}
            for k, kind in enumerate(NOISE_KINDS) for i in range(per_kind)]


# the no-effect cases of analysis.track.synthetic are already independent of the model (closed-form circles)
independent_null_points = turn_null_points
run_independent_null_case = run_turn_null_case


# -- the independent side of the benchmark (docs/diagnosis.md, generator "independent") ----------------
INDEPENDENT_STRENGTHS = (3.0, 10.0)


def independent_points(per_cell: int = 1, seed: int = 9000) -> list[dict]:
    """Every library effect and every effect outside the library at 3 and 10 x the noise, under each kind
    of noise, ``per_cell`` seeds each, on the "sweep" design (a radius scale below 1 on odd seeds)."""
    pts = []
    for effect in LIBRARY + OUTSIDE:
        for strength in INDEPENDENT_STRENGTHS:
            for kind in NOISE_KINDS:
                for _ in range(per_cell):
                    seed += 1
                    pts.append({"effect": effect, "strength": strength, "noise_kind": kind, "design": "sweep",
                                "seed": seed, "sign": -1 if seed % 2 else 1})
    return pts


def run_independent_case(point: dict) -> dict:
    """One case of analysis.track.synthetic (closed-form circles and solve_ivp tracks, no model code) with
    ``effect`` at ``strength`` x the true noise sigma under ``noise_kind``, diagnosed from its folder."""
    effect = point["effect"]
    kind = check_noise_kind(point.get("noise_kind", "white"))
    design = DESIGNS[point.get("design", "sweep")]
    seed = int(point.get("seed", 0))
    sigma = true_sigma(kind, SIGMA)
    t0 = time.perf_counter()
    value = hidden_value(point, lambda e, s: value_for_strength(e, s, design=design, sigma=sigma, seed=seed))
    if effect == "effective_radius" and "value" not in point and point.get("sign", 1) < 0:
        value = 2.0 - value
    rms, n = base_misfit(effect, value, design, seed)
    sep = distinguishable(effect, value, design, seed, sigma)
    setup = time.perf_counter() - t0
    d, t_base = diagnose_written(lambda folder: write_noisy_case(folder, effect, value, design=design, kind=kind,
                                                                 seed=seed))
    library = effect in LIBRARY
    own = reported_limits(d).get(effect) if library else None
    return score_case(d, truth_effect=effect, in_library=library, parameter=PARAMETER_OF.get(effect), value=value,
                      sigma=sigma, strength=rms / sigma, n=n, distinguishable=sep,
                      extra={"kind": "turn_track", "generator": "independent", "noise_kind": kind,
                             "design": design.name, "seed": seed, "setup_seconds": setup, "base_fit_seconds": t_base,
                             "estimated_sigma": d.noise_rms, "true_sigma": sigma,
                             "role": "library" if library else "outside",
                             "reported_limit": own["limit"] if own else None,
                             "requested_strength": point.get("strength"), "suspicious": bool(d.suspicions),
                             "structure": [s.to_dict() for s in d.structure[:3]]})


# -- detection limits and two effects at once ------------------------------------------
NULL_VALUE = {"penetration": 0.0, "effective_radius": 1.0, "sideslip": 0.0}


def turn_detection_limit(effect: str, design: str = "sweep", seed: int = 7000) -> float:
    """The detection limit of ``effect`` that the diagnosis of a no-effect case of ``design`` reports."""
    d, _ = diagnose_written(lambda folder: write_turn_case(folder, None, design=DESIGNS[design], sigma=SIGMA,
                                                           seed=seed), time_base_fit=False)
    (lim,) = [x for x in d.detection_limits if x.effect == effect]
    return lim.parameters[0].limit


def run_turn_detection_case(point: dict) -> dict:
    """``effect`` at ``factor`` x its detection ``limit`` (above the null value) on ``design``."""
    from ..diagnosis.benchmark import detection_record

    effect, factor, limit = point["effect"], float(point["factor"]), float(point["limit"])
    value = NULL_VALUE[effect] + factor * limit
    design = DESIGNS[point.get("design", "sweep")]
    d, _ = diagnose_written(lambda folder: write_turn_case(folder, effect, value, design=design, sigma=SIGMA,
                                                           seed=int(point["seed"])), time_base_fit=False)
    return detection_record(d, effect=effect, parameter=PARAMETER_OF[effect], value=value, limit=limit,
                            factor=factor, null=NULL_VALUE[effect],
                            extra={"kind": "turn_track", "design": design.name, "seed": point["seed"]})


TWO_EFFECTS = {"penetration": 2e-3, "sideslip": 1.5e-3}


def run_turn_two_case(point: dict) -> dict:
    """Penetration and sideslip in one case (:func:`analysis.track.synthetic.combined_radius`) under the
    noise kind ``noise_kind`` (default white)."""
    from ..diagnosis.benchmark import two_effect_record

    design = DESIGNS[point.get("design", "sweep")]
    truth = dict(point.get("truth", TWO_EFFECTS))
    seed = int(point["seed"])
    kind = check_noise_kind(point.get("noise_kind", "white"))
    sigma = true_sigma(kind, SIGMA)
    alone = {e: base_misfit(e, v, design, seed)[0] for e, v in truth.items()}
    d, _ = diagnose_written(lambda folder: write_noisy_case(folder, None, 0.0, design=design, kind=kind, seed=seed,
                                                            combined=truth), time_base_fit=False)
    return two_effect_record(d, truth={PARAMETER_OF[e]: v for e, v in truth.items()}, effects=list(truth),
                             stronger=max(alone, key=alone.get),
                             extra={"kind": "turn_track", "generator": "independent", "noise_kind": kind,
                                    "design": design.name, "seed": seed, "true_sigma": sigma,
                                    "estimated_sigma": d.noise_rms, "suspicious": bool(d.suspicions),
                                    "alone_rms_sigma": {e: m / sigma for e, m in alone.items()}})
