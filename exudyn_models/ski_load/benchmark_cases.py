"""Benchmark points of the ski_load diagnosis: a case from the 64-element ski with a hidden effect,
diagnosed from its folder with the coarser fitted ski, scored (:mod:`analysis.diagnosis.benchmark`)."""
from __future__ import annotations

import time

from analysis.cases import load_case
from analysis.diagnosis.benchmark import DETECTABLE, diagnose_written, hidden_value, reported_limits, score_case

from .experiment import EFFECTS, SkiLoadExperiment
from .synthetic import (DESIGNS, LIBRARY, PARAMETER_OF, base_misfit, true_penetration,
                                 value_for_strength, write_ski_load_case)

SIGMA = 1e-4   # m: 0.1 mm penetration noise (the fitted 24-element ski is within 0.02 mm of the 64-element one)


def distinguishable(effect: str, value: float, design, elements: int, sigma: float) -> bool:
    """Does every other applicable library effect leave a detectable misfit on the noise-free data?"""
    ski, steps, pen = true_penetration(effect, value, design)
    exp = SkiLoadExperiment(ski, steps, pen, edge_deg=design.edge_deg, elements=elements)
    for other in LIBRARY:
        if other == effect or exp.applicable(EFFECTS[other]):
            continue
        fit = exp.fit([EFFECTS[other]])
        if fit.rss / sigma ** 2 < DETECTABLE:
            return False
    return True


def run_ski_load_case(point: dict) -> dict:
    """One case: ``effect``, ``strength`` (x noise) or ``value``, ``noise``, ``design``, ``seed``,
    ``elements`` (of the fitted ski; the data come from 64), ``sigma`` [m] (default SIGMA) and
    ``sign`` (-1: a stiffness scale below 1)."""
    effect = point.get("effect") or None
    sigma = float(point.get("sigma", SIGMA))
    design = DESIGNS[point.get("design", "cycle_edged")]
    seed = int(point.get("seed", 0))
    elements = int(point.get("elements", 24))
    t0 = time.perf_counter()
    value = hidden_value(point, lambda e, s: value_for_strength(e, s, design=design, sigma=sigma,
                                                               elements=elements))
    if effect == "stiffness_scale" and "value" not in point and point.get("sign", 1) < 0:
        value = max(1.0 / value, 0.5)
    n = design.stations * len(design.loads)
    floor = base_misfit(None, 0.0, design, elements=elements)
    rms = base_misfit(effect, value, design, elements=elements) if effect else floor
    real_strength = max(rms * rms - floor * floor, 0.0) ** 0.5 / sigma
    sep = distinguishable(effect, value, design, elements, sigma) if effect in LIBRARY else True
    setup = time.perf_counter() - t0
    made = {}

    def experiment(folder):
        made["exp"] = SkiLoadExperiment.from_case(load_case(folder), elements=elements)
        return made["exp"]

    d, t_base = diagnose_written(lambda folder: write_ski_load_case(
        folder, effect, value, design=design, sigma=sigma, noise=point.get("noise", "white"), seed=seed), experiment,
        time_base_fit=point.get("time_base_fit", True))
    return score_case(d, truth_effect=effect, in_library=effect in LIBRARY or effect is None,
                      parameter=PARAMETER_OF.get(effect), value=value, sigma=sigma, strength=real_strength,
                      n=n, distinguishable=sep,
                      extra={"kind": "ski_load", "noise": point.get("noise", "white"), "design": design.name,
                             "seed": seed, "elements": elements, "setup_seconds": setup,
                             "base_fit_seconds": t_base, "requested_strength": point.get("strength"),
                             "mesh_floor_sigma": floor / sigma, "failed_solves": made["exp"].failed_solves})


def ski_load_points(full: bool = True, elements: int = 24) -> list[dict]:
    """The benchmark's ski_load points (``full=False``: two cases for the tests: 12 elements, whose
    0.1 mm discretization error asks for 0.5 mm noise)."""
    if not full:
        return [{"effect": "hypoplastic_snow", "value": 3.0, "noise": "white", "design": "short_cycle",
                 "seed": 7, "elements": 12, "sigma": 5e-4},
                {"effect": None, "noise": "white", "design": "short_cycle", "seed": 8, "elements": 12,
                 "sigma": 5e-4}]
    pts, seed = [], 500
    for effect, design in (("hypoplastic_snow", "cycle_edged"), ("nonlinear_snow", "cycle_edged"),
                           ("stiffness_scale", "cycle_flat")):
        for strength, noise in ((1.0, "white"), (3.0, "correlated"), (10.0, "outliers")):
            seed += 1
            pts.append({"effect": effect, "strength": strength, "noise": noise, "design": design, "seed": seed,
                        "elements": elements, "sign": -1 if seed % 2 else 1})
    for noise, design in (("white", "cycle_edged"), ("correlated", "cycle_flat"), ("outliers", "loading_edged")):
        seed += 1
        pts.append({"effect": None, "noise": noise, "design": design, "seed": seed, "elements": elements})
    for effect in ("power_snow", "soft_shovel"):
        seed += 1
        pts.append({"effect": effect, "strength": 10.0, "noise": "white", "design": "cycle_edged", "seed": seed,
                    "elements": elements})
    return pts


# -- the independent side: cases from the finite-difference beam on snow (independent.py) ---------------------
# The fitted ski: 24 elements.  On the generator's noise-free null data its base fit leaves 2.2 um rms (12
# elements: 7.9 um, 8: 14 um; the beam itself converges to 0.6 um at 241 nodes) and the mesh error the engine
# measures (twice the rms change to 48 elements) is about 3.5 um: both well below the noise of 0.02 mm, whose
# strength 10 (0.2 mm rms) the effects reach within their physical ranges (stiffness_scale at its 0.5 floor
# excepted).  A diagnosis of the 4-step cycle costs 3-7 CPU s.
INDEPENDENT_SIGMA = 2e-5       # m: declared penetration noise
INDEPENDENT_ELEMENTS = 24
INDEPENDENT_PARAMETER = {"nonlinear_snow": "a", "hypoplastic_snow": "unloading_ratio",
                         "stiffness_scale": "stiffness_scale"}


def _independent_value(effect: str, strength: float, sigma: float, design: str = "fd_cycle") -> float:
    from . import independent

    key = (effect, float(strength), float(sigma), design)
    if key not in _VALUES:
        _VALUES[key] = independent.value_for_strength(effect, strength, design=independent.DESIGNS[design],
                                                      sigma=sigma)
    return _VALUES[key]


_VALUES: dict = {}


def _independent_record(point: dict, effect: str | None, value: float) -> dict:
    """Write the case (independent.write_case), diagnose it with the fitted ski, score it."""
    from . import independent
    from analysis.diagnosis.benchmark_noise import check_noise_kind, true_sigma

    noise_kind = check_noise_kind(point.get("noise_kind", "white"))
    seed = int(point.get("seed", 0))
    elements = int(point.get("elements", INDEPENDENT_ELEMENTS))
    declared = float(point.get("sigma", INDEPENDENT_SIGMA))
    sigma = true_sigma(noise_kind, declared)
    design = independent.DESIGNS[point.get("design", "fd_cycle")]
    effects = {effect: value} if effect else {}
    made = {}
    t0 = time.perf_counter()

    def write(folder):
        made["clean"] = independent.write_case(folder, effects=effects, design=design, sigma=declared,
                                               noise_kind=noise_kind, seed=seed)[3]

    def experiment(folder):
        made["exp"] = SkiLoadExperiment.from_case(load_case(folder), elements=elements)
        return made["exp"]

    d, t_base = diagnose_written(write, experiment)
    exp = made["exp"]
    t1 = time.perf_counter()
    # strength and distinguishability on the noise-free data, with the fitted ski
    clean, pen, i = made["clean"], {}, 0
    for load in exp.measured_loads:
        x = exp.measured_at[load][0]
        pen[load] = (x, clean[i:i + x.size])
        i += x.size
    free = SkiLoadExperiment(exp.ski, exp.steps, pen, edge_deg=0.0, elements=elements)
    strength = free.fit([]).rms / sigma
    sep = True
    if effect is not None:
        for other in EFFECTS:
            if other == effect or free.applicable(EFFECTS[other]):
                continue
            if free.fit([EFFECTS[other]]).rss / sigma ** 2 < DETECTABLE:
                sep = False
    setup = time.perf_counter() - t1 + point.get("_calibration_seconds", 0.0)
    in_library = effect is None or effect in EFFECTS
    parameter = INDEPENDENT_PARAMETER.get(effect)
    own = reported_limits(d).get(effect) if parameter else None
    limit = own["limit"] if own else None
    check = d.noise_check
    return score_case(d, truth_effect=effect, in_library=in_library, parameter=parameter, value=value, sigma=sigma,
                      strength=strength, n=exp.data.size, distinguishable=sep,
                      extra={"kind": "ski_load", "generator": "independent", "noise_kind": noise_kind,
                             "design": design.name, "seed": seed, "elements": elements, "setup_seconds": setup,
                             "base_fit_seconds": t_base, "estimated_sigma": d.noise_rms,
                             "robust_sigma": check.robust if check is not None else None,
                             "final_noise_sigma": d.final.noise.sigma, "true_sigma": sigma,
                             "declared_sigma": declared,
                             "role": "none" if effect is None else ("library" if in_library else "outside"),
                             "reported_limit": limit, "requested_strength": point.get("strength"),
                             "suspicious": [s.reason for s in d.suspicions],
                             "structure": [s.to_dict() for s in d.structure[:3]],
                             "mesh_error": exp.numerical_error(d.final.values, list(d.final.effect_objects)),
                             "failed_solves": exp.failed_solves, "wall_seconds": time.perf_counter() - t0})


def run_independent_null_case(point: dict) -> dict:
    """A no-effect case of the finite-difference beam on snow under ``noise_kind`` (white, ar, outliers,
    misdeclared: analysis.diagnosis.benchmark_noise), ``seed``; a false positive when an effect is named."""
    return _independent_record(point, None, 0.0)


def run_independent_case(point: dict) -> dict:
    """``effect`` (library: nonlinear_snow, hypoplastic_snow, stiffness_scale; outside: power_snow,
    binding_stiffening) at ``strength`` x the true noise (calibrated on the generator's own base model) or
    ``value``, under ``noise_kind``, ``seed``."""
    from analysis.diagnosis.benchmark_noise import true_sigma

    effect = point["effect"]
    t0 = time.perf_counter()
    sigma = true_sigma(point.get("noise_kind", "white"), float(point.get("sigma", INDEPENDENT_SIGMA)))
    value = (float(point["value"]) if "value" in point else
             _independent_value(effect, float(point["strength"]), sigma, point.get("design", "fd_cycle")))
    return _independent_record({**point, "_calibration_seconds": time.perf_counter() - t0}, effect, value)


def independent_null_points(per_kind: int = 50, seed: int = 5000) -> list[dict]:
    """``per_kind`` no-effect cases under each noise kind, the kinds taking turns (a study cut short keeps
    them balanced)."""
    from analysis.diagnosis.benchmark_noise import NOISE_KINDS

    return [{"noise_kind": kind, "seed": seed + 1000 * k + i} for i in range(per_kind)
            for k, kind in enumerate(NOISE_KINDS)]


def independent_points(per_cell: int = 1, seed: int = 9000) -> list[dict]:
    """Every library and outside effect of the generator at 3 and 10 x the noise under each noise kind,
    ``per_cell`` seeds each; nonlinear_snow on the softer snow of design fd_cycle_soft (independent.DESIGNS)."""
    from analysis.diagnosis.benchmark_noise import NOISE_KINDS

    from .independent import LIBRARY, OUTSIDE

    pts = []
    for effect in LIBRARY + OUTSIDE:
        for strength in (3.0, 10.0):
            for kind in NOISE_KINDS:
                for _ in range(per_cell):
                    seed += 1
                    pts.append({"effect": effect, "strength": strength, "noise_kind": kind, "seed": seed,
                                "design": "fd_cycle_soft" if effect == "nonlinear_snow" else "fd_cycle"})
    return pts


# -- detection limits (benchmarks/bench_diagnosis.py --detection): the beam on snow of design fd_cycle ------------
#: the side of the null value each effect's detection cases lie on: a threshold a > 0 and an unloading ratio
#: > 1 (the only sides: the null values are bounds), a ski softer than its table (the generator's range)
DETECTION_SIDE = {"nonlinear_snow": 1.0, "hypoplastic_snow": 1.0, "stiffness_scale": -1.0}


def ski_load_detection_limits(design: str = "fd_cycle", seed: int = 7000) -> dict[str, dict]:
    """{effect: {"limit", "at"}}: the detection limit of each library effect's parameter (a [Pa], the unloading
    ratio, the stiffness scale) that the diagnosis of a no-effect case of ``design`` (independent.DESIGNS,
    noise 0.02 mm) reports."""
    return reported_limits(_detection_diagnosis(None, 0.0, design, seed))


def _detection_diagnosis(effect: str | None, value: float, design: str, seed: int):
    """The diagnosis of a beam-on-snow case of ``design`` with ``effect`` at ``value`` (None: no effect)."""
    from . import independent

    def experiment(folder):
        return SkiLoadExperiment.from_case(load_case(folder), elements=INDEPENDENT_ELEMENTS)

    d, _ = diagnose_written(lambda folder: independent.write_case(
        folder, effects={effect: value} if effect else {}, design=independent.DESIGNS[design],
        sigma=INDEPENDENT_SIGMA, seed=seed), experiment, time_base_fit=False)
    return d


def run_ski_load_detection_case(point: dict) -> dict:
    """``effect`` at ``factor`` x its detection ``limit`` (on the side :data:`DETECTION_SIDE`) in the beam on
    snow of ``design`` (default fd_cycle), white noise of 0.02 mm, ``seed``."""
    from analysis.diagnosis.benchmark import detection_record

    from .independent import NULL_VALUE

    effect, factor, limit = point["effect"], float(point["factor"]), float(point["limit"])
    design = point.get("design", "fd_cycle")
    null = NULL_VALUE[effect]
    value = null + DETECTION_SIDE[effect] * factor * limit
    d = _detection_diagnosis(effect, value, design, int(point["seed"]))
    return detection_record(d, effect=effect, parameter=INDEPENDENT_PARAMETER[effect], value=value,
                            limit=limit, factor=factor, null=null,
                            extra={"kind": "ski_load", "design": design, "seed": point["seed"]})
