"""Monte-Carlo coverage of the fitted intervals on synthetic straight runs (issue 4, test 3).

One noise-free run is computed once with the DAE (the truth); every repetition
adds fresh timing noise (Gaussian, then rounded to the timer's resolution),
runs the full nonlinear fit, and records whether the 90 % and 95 % intervals
contain the truth.  The fit starts from the default start values, or, with
``warm_start=True``, from the noise-free optimum: the same local minimum is
reached in a third of the iterations (the test suite uses this; the benchmark
runs both and compares).  ``map`` may be any map-like
callable (the builtin, ``concurrent.futures`` or dask's ``Client.map`` +
gather), so the study runs on a cluster unchanged.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, field
from typing import Callable, Mapping

import numpy as np

from .experiments import StraightRun
from .geometry import Profile
from .synthetic import STRAIGHT_RUN_TRUTH, add_noise, straight_run_data


@dataclass
class Coverage:
    """Fractions of repetitions whose intervals contain the truth, per parameter."""

    repetitions: int
    failed: int
    ci90: dict[str, float]
    ci95: dict[str, float]
    estimates: dict[str, np.ndarray] = field(repr=False, default_factory=dict)

    def summary(self) -> str:
        lines = [f"{'parameter':<10}{'90 % coverage':>16}{'95 % coverage':>16}{'mean':>14}{'sd':>12}"]
        for name in self.ci90:
            est = self.estimates[name]
            lines.append(f"{name:<10}{self.ci90[name]:>16.3f}{self.ci95[name]:>16.3f}"
                         f"{np.mean(est):>14.6g}{np.std(est, ddof=1):>12.3g}")
        lines.append(f"{self.repetitions} repetitions, {self.failed} failed fits")
        return "\n".join(lines)


def _repetition(args) -> dict | None:
    x, z, xp, t_exact, truth, sigma_t, resolution, seed, mass, rho, start = args
    rng = np.random.default_rng(seed)
    times = add_noise(t_exact, sigma_t, rng, resolution)
    exp = StraightRun(Profile(x, z), xp, times, mass=mass, air_density=rho, sigma_t=sigma_t)
    try:
        fit = exp.fit(start=start)
    except Exception:   # a failed fit counts as a failure, never as coverage
        return None
    return {name: (est.value, est.ci90, est.ci95) for name, est in fit.parameters.items()}


def straight_run_coverage(repetitions: int = 200, *, seed: int = 0, truth: Mapping[str, float] | None = None,
                          sigma_t: float = 1e-4, resolution: float = 1e-4, mass: float = 88.0,
                          air_density: float = 1.05, warm_start: bool = False, map: Callable = map,
                          progress: bool = False) -> Coverage:
    """Coverage of the 90 % / 95 % intervals of mu, cda, v0 over ``repetitions`` noisy runs."""
    truth = {**STRAIGHT_RUN_TRUTH, **(truth or {})}
    x, z, xp, t_exact = straight_run_data(values=truth, mass=mass, air_density=air_density)
    seeds = np.random.SeedSequence(seed).generate_state(repetitions)
    start = None
    if warm_start:
        exact = StraightRun(Profile(x, z), xp, t_exact, mass=mass, air_density=air_density, sigma_t=sigma_t)
        start = exact.fit().values
    jobs = [(x, z, xp, t_exact, truth, sigma_t, resolution, int(s), mass, air_density, start) for s in seeds]
    results = []
    for i, r in enumerate(map(_repetition, jobs)):
        results.append(r)
        if progress and (i + 1) % 20 == 0:
            print(f"  coverage: {i + 1}/{repetitions} fits", file=sys.stderr, flush=True)
    good = [r for r in results if r is not None]
    names = list(truth)
    inside = {lvl: {n: np.mean([r[n][k][0] <= truth[n] <= r[n][k][1] for r in good]) if good else np.nan
                    for n in names} for lvl, k in (("90", 1), ("95", 2))}
    estimates = {n: np.array([r[n][0] for r in good]) for n in names}
    return Coverage(repetitions=repetitions, failed=len(results) - len(good), ci90=inside["90"],
                    ci95=inside["95"], estimates=estimates)
