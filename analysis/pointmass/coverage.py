"""Monte-Carlo calibration of the fitted intervals on synthetic runs and traverses (tests 3-4).

The noise-free data are computed once with the DAE (the truth); every repetition
adds fresh noise (Gaussian; photocell times then rounded to the timer's
resolution), runs the full nonlinear fit, and records whether the 90 % and 95 %
intervals contain the truth, the z-scores (estimate - truth) / stderr, and the
likelihood-ratio statistic (RSS(truth) - RSS(fit)) / sigma^2 (chi-square with k
degrees of freedom for a calibrated fit).  Fits start from the default start
values, or, with ``warm_start=True``, from the noise-free optimum: the same local
minimum in a third of the iterations (the test suite uses this; the benchmark
runs both).  ``map`` may be any map-like callable (the builtin,
``concurrent.futures``' ``Executor.map``, or a dask client's map + gather), so the
study runs on a cluster unchanged.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

import numpy as np

from .runs import StraightRun, Traverse
from .geometry import InclinedPlane, Profile
from .synthetic import (STRAIGHT_RUN_TRUTH, TRAVERSE_ANGLE_DEG, TRAVERSE_SLOPE_DEG, TRAVERSE_TRUTH, add_noise,
                        exact_traverse_positions, straight_run_data)
from .model import PointMassModel


@dataclass
class Coverage:
    """Per parameter: fractions of repetitions whose intervals contain the truth, z-scores; LR statistics."""

    repetitions: int
    failed: int
    ci90: dict[str, float]
    ci95: dict[str, float]
    estimates: dict[str, np.ndarray] = field(repr=False, default_factory=dict)
    z: dict[str, np.ndarray] = field(repr=False, default_factory=dict)
    lr: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))

    def summary(self) -> str:
        lines = [f"{'parameter':<10}{'90 % cover':>12}{'95 % cover':>12}{'mean':>14}{'sd':>11}"
                 f"{'mean z':>9}{'sd z':>7}"]
        for name in self.ci90:
            est, z = self.estimates[name], self.z[name]
            lines.append(f"{name:<10}{self.ci90[name]:>12.3f}{self.ci95[name]:>12.3f}{np.mean(est):>14.6g}"
                         f"{np.std(est, ddof=1):>11.3g}{np.mean(z):>9.2f}{np.std(z, ddof=1):>7.2f}")
        lines.append(f"{self.repetitions} repetitions, {self.failed} failed fits; likelihood-ratio statistic "
                     f"at the truth: mean {np.mean(self.lr):.2f} (chi-square mean {len(self.ci90)})")
        return "\n".join(lines)


@dataclass
class NoisyStraightRun:
    """Makes a straight run with fresh timing noise on fixed noise-free photocell times."""

    x: np.ndarray
    z: np.ndarray
    photocells: np.ndarray
    exact: np.ndarray
    sigma: float
    resolution: float | None
    mass: float
    air_density: float

    def __call__(self, rng: np.random.Generator) -> StraightRun:
        times = add_noise(self.exact, self.sigma, rng, self.resolution)
        return StraightRun(Profile(self.x, self.z), self.photocells, times, mass=self.mass,
                           air_density=self.air_density, sigma_t=self.sigma)


@dataclass
class NoisyTraverse:
    """Makes a traverse with fresh position noise on fixed noise-free positions."""

    times: np.ndarray
    exact: np.ndarray
    slope_deg: float
    traverse_deg: float
    sigma: float
    mass: float
    air_density: float

    def __call__(self, rng: np.random.Generator) -> Traverse:
        plane = InclinedPlane.from_degrees(self.slope_deg, self.traverse_deg)
        return Traverse(plane, self.times, add_noise(self.exact, self.sigma, rng), mass=self.mass,
                        air_density=self.air_density, sigma_s=self.sigma)


def _repetition(args) -> dict | None:
    make, truth, fit_options, start, seed = args
    exp = make(np.random.default_rng(seed))
    try:
        fit = exp.fit(start=start, **fit_options)
    except Exception:   # a failed fit counts as a failure, never as coverage
        return None
    r = exp.residuals(fit.model, truth)
    return {"lr": (float(r @ r) - fit.rss) / exp.sigma ** 2,
            **{name: (est.value, est.stderr, est.ci90, est.ci95) for name, est in fit.parameters.items()}}


def coverage(make: Callable[[np.random.Generator], Any], truth: Mapping[str, float], repetitions: int, *,
             seed: int = 0, fit_options: Mapping[str, Any] | None = None, warm_start: bool = False,
             exact=None, map: Callable = map, progress: Callable[[str], None] | None = None) -> Coverage:
    """Fit ``repetitions`` noisy experiments ``make(rng)``; ``exact`` (noise-free experiment) for warm starts."""
    fit_options = dict(fit_options or {})
    start = exact.fit(**fit_options).values if warm_start else None
    seeds = np.random.SeedSequence(seed).generate_state(repetitions)
    jobs = [(make, dict(truth), fit_options, start, int(s)) for s in seeds]
    results = []
    for i, r in enumerate(map(_repetition, jobs)):
        results.append(r)
        if progress is not None and (i + 1) % 20 == 0:
            progress(f"coverage: {i + 1}/{repetitions} fits")
    good = [r for r in results if r is not None]
    names = list(truth)

    def frac(k):
        return {n: float(np.mean([r[n][k][0] <= truth[n] <= r[n][k][1] for r in good])) if good else np.nan
                for n in names}
    return Coverage(repetitions=repetitions, failed=len(results) - len(good), ci90=frac(2), ci95=frac(3),
                    estimates={n: np.array([r[n][0] for r in good]) for n in names},
                    z={n: np.array([(r[n][0] - truth[n]) / r[n][1] for r in good]) for n in names},
                    lr=np.array([r["lr"] for r in good]))


def straight_run_coverage(repetitions: int = 200, *, seed: int = 0, truth: Mapping[str, float] | None = None,
                          sigma_t: float = 1e-4, resolution: float = 1e-4, mass: float = 88.0,
                          air_density: float = 1.05, warm_start: bool = False, map: Callable = map,
                          progress: Callable[[str], None] | None = None) -> Coverage:
    """Coverage of mu, cda, v0 on the thesis's straight run (342 m, 9 photocells, 0.1 ms)."""
    truth = {**STRAIGHT_RUN_TRUTH, **(truth or {})}
    x, z, xp, t_exact = straight_run_data(values=truth, mass=mass, air_density=air_density)
    make = NoisyStraightRun(x, z, xp, t_exact, sigma_t, resolution, mass, air_density)
    exact = StraightRun(Profile(x, z), xp, t_exact, mass=mass, air_density=air_density, sigma_t=sigma_t)
    return coverage(make, truth, repetitions, seed=seed, warm_start=warm_start, exact=exact, map=map,
                    progress=progress)


def traverse_coverage(repetitions: int = 100, *, seed: int = 0, truth: Mapping[str, float] | None = None,
                      sigma_s: float = 0.02, rate: float = 100.0, duration: float = 6.0, mass: float = 88.0,
                      air_density: float = 1.05, effects=("reynolds_drag",), warm_start: bool = False,
                      map: Callable = map, progress: Callable[[str], None] | None = None) -> Coverage:
    """Coverage on the synthetic upright traverse (drag crisis truth) fitted with ``effects``."""
    truth = {**TRAVERSE_TRUTH, **(truth or {})}
    plane = InclinedPlane.from_degrees(TRAVERSE_SLOPE_DEG, TRAVERSE_ANGLE_DEG)
    truth_model = PointMassModel(plane, mass=mass, air_density=air_density, drag="crisis")
    times = np.arange(int(round(duration * rate)) + 1) / rate
    s_exact = exact_traverse_positions(truth_model, truth, times)
    make = NoisyTraverse(times, s_exact, TRAVERSE_SLOPE_DEG, TRAVERSE_ANGLE_DEG, sigma_s, mass, air_density)
    exact = Traverse(plane, times, s_exact, mass=mass, air_density=air_density, sigma_s=sigma_s)
    return coverage(make, truth, repetitions, seed=seed, fit_options={"effects": list(effects)},
                    warm_start=warm_start, exact=exact, map=map, progress=progress)
