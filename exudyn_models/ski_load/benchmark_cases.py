"""Benchmark points of the ski_load diagnosis: a case from the 64-element ski with a hidden effect,
diagnosed from its folder with the coarser fitted ski, scored (:mod:`analysis.diagnosis.benchmark`)."""
from __future__ import annotations

import time

from analysis.cases import load_case
from analysis.diagnosis.benchmark import DETECTABLE, diagnose_written, hidden_value, score_case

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
        folder, effect, value, design=design, sigma=sigma, noise=point.get("noise", "white"), seed=seed), experiment)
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
