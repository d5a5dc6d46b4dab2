"""Straight runs and traverses with a hidden effect, for the diagnosis benchmark.

The truth is computed with finer numerics than the fitted model (as in :mod:`.synthetic`):
the index-reduced DAE in Cartesian coordinates at tolerance 1e-12 on a profile sampled
every 0.2 m, against the fitted ODE in arc length at 1e-9 on the case's 2 m table.

Hidden effects: the library's ``velocity_friction`` (mu1), ``reynolds_drag`` (the drop f
of a crisis at a fixed critical speed) and ``load_friction`` (n); outside the library
``snow_patch`` (mu times 1 + a on two stretches of other snow, 20-35 % and 65-80 % of
the run's duration: a piecewise-constant mu in time as in Tab. 6.2) and ``gust`` (the
drag area times 1 + a over 40-60 % of it: a gust of head wind).  Noise: ``white``, ``correlated`` (AR(1)
along the measurements, rho = 0.7) or ``outliers`` (white plus two measurements 8-15
sigma off).

Designs (:data:`DESIGNS`):

- ``seed``: Mössner's straight run (342 m, 73 m drop, 19 deg to 5 deg, :mod:`.synthetic`),
  9 photocells, 0.1 ms timing noise;
- ``dense``: the same run with 24 photocells;
- ``hollow``: a run with a compression into a flatter section, a roll over a crest and a
  final compression (24 photocells): the normal force rises and falls while the speed
  rises, so that load and speed do not go together;
- ``bowl``: a run that flattens all along (20 deg to 6 deg) with a curvature falling as
  1/sqrt(x + 40 m), 12 photocells: the normal force rises with the speed (the profile
  where load and speed friction look alike);
- ``upright``: the traverse of :mod:`.synthetic` (25 deg slope, 30 deg to the fall line,
  6 s at 50 Hz, 2 cm noise) with a constant drag area 0.65 m^2;
- ``short``: the same traverse filmed for 4 s at 25 Hz.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..cases import write_case
from ..diagnosis.whiteness import draw_noise
from .forces import PiecewiseDrag, PiecewiseFriction
from .geometry import InclinedPlane, Profile
from .model import PointMassModel
from .solvers import solve_dae
from .synthetic import PHOTOCELLS, RUN_LENGTH, run_profile_height

LIBRARY = ("velocity_friction", "reynolds_drag", "load_friction")
OUTSIDE = ("snow_patch", "gust")
NOISE_TYPES = ("white", "correlated", "outliers")
PARAMETER_OF = {"velocity_friction": "mu1", "reynolds_drag": "drag_drop", "load_friction": "load_n"}
NULL_OF = {"velocity_friction": 0.0, "reynolds_drag": 0.0, "load_friction": 1.0, "snow_patch": 0.0, "gust": 0.0}
PATCHES = (0.2, 0.35, 0.65, 0.8)   # snow_patch: mu up on 20-35 % and 65-80 % of the run's duration
GUST = (0.4, 0.6)                  # gust: the drag area up on 40-60 % of it
RHO = 0.7


def hollow_slope_deg(x):
    """Slope angle [deg] of the ``hollow`` run: 22 deg, compression to 6 deg around x = 90 m,
    roll to 18 deg over a crest around x = 200 m, compression to 4 deg around x = 320 m."""
    x = np.asarray(x, dtype=float)
    s = lambda c, w: 0.5 * (1.0 + np.tanh((x - c) / w))  # noqa: E731
    return 22.0 - 16.0 * s(90.0, 15.0) + 12.0 * s(200.0, 12.0) - 14.0 * s(320.0, 12.0)


HOLLOW_LENGTH = 345.0
BOWL_LENGTH = 340.0


def bowl_slope_deg(x):
    """Slope angle [deg] of the ``bowl`` run: 20 deg flattening along the whole run with a curvature
    that falls as 1/sqrt(x + 40 m), so that the compression's load m kappa v^2 grows about like the
    speed (speed and normal force rise together)."""
    x = np.asarray(x, dtype=float)
    return 20.0 - np.degrees(0.0015 * 2.0 * math.sqrt(40.0) * (np.sqrt(x + 40.0) - math.sqrt(40.0)))


def slope_profile(slope_deg, length: float, spacing: float) -> Profile:
    """A run of slope angle ``slope_deg(x)`` sampled every ``spacing`` metres (heights integrated on a
    1 cm grid)."""
    fine = np.linspace(0.0, length, int(round(length / 0.01)) + 1)
    dz = -np.tan(np.radians(slope_deg(fine)))
    z = np.concatenate([[0.0], np.cumsum(0.5 * (dz[1:] + dz[:-1]) * np.diff(fine))])
    z -= z[-1]
    n = int(round(length / spacing)) + 1
    x = np.linspace(0.0, length, n)
    return Profile(x, np.interp(x, fine, z))


def hollow_profile(spacing: float) -> Profile:
    """The ``hollow`` run sampled every ``spacing`` metres."""
    return slope_profile(hollow_slope_deg, HOLLOW_LENGTH, spacing)


def seed_profile(spacing: float) -> Profile:
    n = int(round(RUN_LENGTH / spacing)) + 1
    x = np.linspace(0.0, RUN_LENGTH, n)
    return Profile(x, run_profile_height(x))


@dataclass(frozen=True)
class RunDesign:
    """What was measured: a straight run's profile and photocells, or a traverse's plane and frames."""

    name: str
    kind: str                                  # "straight_run" or "traverse"
    sigma: float                               # s (photocells) or m (positions)
    truth: dict = field(default_factory=dict)  # base parameters of the truth
    profile: str = "seed"
    photocells: tuple[float, ...] = ()
    slope_deg: float = 25.0
    traverse_deg: float = 30.0
    duration: float = 6.0
    rate: float = 50.0
    v_crit: float = 12.0                       # critical speed of a hidden reynolds_drag [m/s]
    mass: float = 88.0
    air_density: float = 1.05

    def geometry(self, fine: bool):
        if self.kind == "traverse":
            return InclinedPlane.from_degrees(self.slope_deg, self.traverse_deg)
        spacing = 0.2 if fine else 2.0
        if self.profile == "bowl":
            return slope_profile(bowl_slope_deg, BOWL_LENGTH, spacing)
        return hollow_profile(spacing) if self.profile == "hollow" else seed_profile(spacing)


DESIGNS = {
    "seed": RunDesign("seed", "straight_run", 1e-4, {"mu": 0.0085, "cda": 0.22, "v0": 3.4},
                      photocells=PHOTOCELLS),
    "dense": RunDesign("dense", "straight_run", 1e-4, {"mu": 0.0085, "cda": 0.22, "v0": 3.4},
                       photocells=tuple(float(x) for x in np.linspace(14.0, 322.0, 24))),
    "hollow": RunDesign("hollow", "straight_run", 1e-4, {"mu": 0.02, "cda": 0.3, "v0": 2.0}, profile="hollow",
                        photocells=tuple(float(x) for x in np.linspace(14.0, 336.0, 24))),
    "bowl": RunDesign("bowl", "straight_run", 2e-5, {"mu": 0.02, "cda": 0.3, "v0": 2.0}, profile="bowl",
                      photocells=tuple(float(x) for x in np.linspace(14.0, 330.0, 12))),
    "upright": RunDesign("upright", "traverse", 0.02, {"mu": 0.064, "cda": 0.65, "v0": 0.6}, v_crit=10.5),
    "short": RunDesign("short", "traverse", 0.02, {"mu": 0.064, "cda": 0.65, "v0": 0.6}, duration=4.0, rate=25.0,
                       v_crit=8.0),
}


def _truth(design: RunDesign, effect: str | None, value: float, duration: float | None):
    """(model, parameter values) of the truth."""
    geo = design.geometry(fine=True)
    kw = dict(mass=design.mass, air_density=design.air_density)
    vals = dict(design.truth)
    if effect in (None, "velocity_friction", "reynolds_drag", "load_friction"):
        effects = [] if effect is None else [effect]
        model = PointMassModel(geo, effects=effects, **kw)
        if effect == "velocity_friction":
            vals["mu1"] = value
        elif effect == "reynolds_drag":
            vals.update(drag_drop=value, v_crit=design.v_crit)
        elif effect == "load_friction":
            vals["load_n"] = value
        return model, vals
    if effect not in OUTSIDE:
        raise ValueError(f"unknown hidden effect '{effect}'; known: {LIBRARY + OUTSIDE}")
    if effect == "snow_patch":
        model = PointMassModel(geo, friction=PiecewiseFriction(tuple(f * duration for f in PATCHES)), **kw)
        mu = vals.pop("mu")
        vals.update(mu_1=mu, mu_2=mu * (1.0 + value), mu_3=mu, mu_4=mu * (1.0 + value), mu_5=mu)
    else:
        model = PointMassModel(geo, drag=PiecewiseDrag(tuple(f * duration for f in GUST)), **kw)
        cda = vals.pop("cda")
        vals.update(cda_1=cda, cda_2=cda * (1.0 + value), cda_3=cda)
    return model, vals


def _solve(design: RunDesign, model, vals):
    p = model.vector(vals)
    if design.kind == "straight_run":
        x = list(design.photocells)
        sol = solve_dae(model, p, t_end=600.0, x_targets=x, x_stop=x[-1])
        missing = [a for a in x if a not in sol.crossings]
        if missing:
            raise ValueError(f"the hidden-effect skier ({design.name}) does not reach x = {missing[0]} m: "
                             f"{sol.stop.describe()}")
        return sol.crossing_times(x)
    times = np.arange(int(round(design.duration * design.rate)) + 1) / design.rate
    sol = solve_dae(model, p, t_end=float(times[-1]))
    if sol.stop.reason != "time":
        raise ValueError(f"the hidden-effect traverse ({design.name}) ends early: {sol.stop.describe()}")
    return sol.coordinate(times)


def exact_data(effect: str | None, value: float, design: RunDesign) -> np.ndarray:
    """Noise-free photocell times or positions of the truth (DAE at 1e-12, 0.2 m profile)."""
    duration = None
    if effect in OUTSIDE:
        base = _solve(design, *_truth(design, None, 0.0, None))
        duration = float(base[-1]) if design.kind == "straight_run" else design.duration
    return np.asarray(_solve(design, *_truth(design, effect, value, duration)), dtype=float)


def noisy(exact: np.ndarray, sigma: float, noise: str, rng) -> tuple[np.ndarray, list[int]]:
    """The data with noise of the given type; (values, indices of the outliers)."""
    if noise not in NOISE_TYPES:
        raise ValueError(f"unknown noise type '{noise}'; known: {NOISE_TYPES}")
    n = exact.size
    e = draw_noise(np.zeros(n, dtype=int), 1.0, RHO if noise == "correlated" else 0.0, rng)
    out = exact + sigma * e
    chosen: list[int] = []
    if noise == "outliers":
        chosen = sorted(rng.choice(np.arange(1, n - 1), size=2, replace=False).tolist())
        for k in chosen:
            out[k] += rng.uniform(8.0, 15.0) * sigma * rng.choice([-1.0, 1.0])
    return out, chosen


def write_friction_case(folder, effect: str | None = None, value: float = 0.0, *, design: RunDesign = DESIGNS["dense"],
                        noise: str = "white", seed: int = 0, known_sigma: bool = True,
                        overwrite: bool = False) -> Path:
    """Write a straight_run or traverse case with a hidden effect (docs/cases.md)."""
    rng = np.random.default_rng(seed)
    exact = exact_data(effect, value, design)
    data, outliers = noisy(exact, design.sigma, noise, rng)
    hidden = f"{effect or 'none'} = {value:g}"
    comments = [f"SYNTHETIC DATA with a hidden effect (analysis.pointmass.hidden_effects, seed {seed}): {hidden}; "
                f"base truth {design.truth}; {noise} noise sigma {design.sigma:g}"
                + (f", outliers at rows {[k + 1 for k in outliers]}" if outliers else "")]
    known = {"mass": design.mass, "air_density": design.air_density}
    title = f"SYNTHETIC {design.kind} ({design.name}): hidden {hidden}, {noise} noise"
    if design.kind == "straight_run":
        prof = design.geometry(fine=False)
        if np.any(np.diff(data) <= 0):
            raise ValueError("noise made the photocell times non-increasing; use another random seed")
        tables = {"profile": {"x": prof.x_table.tolist(), "z": prof.z_table.tolist()},
                  "times": {"x": list(design.photocells), "t": data.tolist()}}
        noise_key = {"sigma_t": design.sigma}
    else:
        times = np.arange(int(round(design.duration * design.rate)) + 1) / design.rate
        tables = {"positions": {"t": times.tolist(), "s": data.tolist()}}
        known.update(slope_deg=design.slope_deg, traverse_deg=design.traverse_deg)
        noise_key = {"sigma_s": design.sigma}
    return write_case(folder, design.kind, tables, known=known, noise=noise_key if known_sigma else None,
                      title=title, comments=comments, overwrite=overwrite)


def noise_free(effect: str | None, value: float, design: RunDesign):
    """The diagnosis experiment of the noise-free data (the case's 2 m table, the ODE)."""
    from .experiment import FrictionExperiment
    from .runs import StraightRun, Traverse

    exact = exact_data(effect, value, design)
    geo = design.geometry(fine=False)
    kw = dict(mass=design.mass, air_density=design.air_density, title=f"noise-free {design.name}")
    if design.kind == "straight_run":
        pm = StraightRun(geo, design.photocells, exact, sigma_t=design.sigma, **kw)
    else:
        times = np.arange(int(round(design.duration * design.rate)) + 1) / design.rate
        pm = Traverse(geo, times, exact, sigma_s=design.sigma, **kw)
    return FrictionExperiment(pm)


def base_misfit(effect: str | None, value: float, design: RunDesign) -> tuple[float, int]:
    """(rms, n) of the base model fitted to the noise-free data: the size of the effect's signature."""
    exp = noise_free(effect, value, design)
    fit = exp.fit([])
    return fit.rms, fit.n


PROBES = {"velocity_friction": 2e-4, "reynolds_drag": 0.1, "load_friction": 0.3, "snow_patch": 0.2, "gust": 0.2}
#: physical limits of the hidden parameters (mu + mu1 v stays >= 0 on the runs up to 30 m/s)
LIMITS = {"velocity_friction": (-2.5e-4, 0.01), "reynolds_drag": (0.0, 0.8), "load_friction": (0.3, 2.5),
          "snow_patch": (-0.8, 3.0), "gust": (-0.8, 3.0)}


def value_for_strength(effect: str, strength: float, *, design: RunDesign, sign: float = 1.0) -> float:
    """The hidden effect's parameter whose noise-free base misfit is ``strength`` x sigma (secant in the
    distance from the null value), capped at physical limits (the records carry the strength reached)."""
    null = NULL_OF[effect]
    lo, hi = LIMITS[effect]
    sign = 1.0 if effect == "reynolds_drag" else (1.0 if sign >= 0 else -1.0)
    target = strength * design.sigma
    delta = sign * PROBES[effect]
    for _ in range(4):
        value = min(max(null + delta, lo), hi)
        m, _ = base_misfit(effect, value, design)
        if m <= 0 or abs(m - target) < 0.03 * target:
            break
        delta = (value - null) * target / m
    return min(max(null + delta, lo), hi)
