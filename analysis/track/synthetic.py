"""Synthetic turn_track cases with a known hidden effect, for tests, the demo and the benchmark.

The true tracks are built with finer numerics than the fitted model uses: a
closed-form circle where the radius is constant, else the ODE
(x, y, theta)' = (cos theta, sin theta, kappa(s)) integrated by scipy's
solve_ivp at rtol 1e-11 (the fitted model integrates arc by arc on a 4 cm grid).
Survey points sit at jittered arc lengths; noise is added to x and y.

Hidden effects: the library's ``penetration`` (e, Eq. 5.4), ``effective_radius``
(f R) and ``sideslip`` (r (1 + g s)); outside the library ``shrinking`` (the
radius falls along the track, r / (1 + g s), as when the skier edges more:
Mössner Sec. 4.4.2), ``wobble`` (the track follows terrain waves: a sine of
amplitude A and wavelength 6 m along the normal), ``radius_scatter`` (every
run's radius off by its own random factor, spread A) and ``rotated_survey`` (a mis-surveyed frame:
the slope-plane points p seen as k Rz(beta) Rz(alpha) diag(1, cos t) Rz(-alpha) p, a survey plane
tilted by t about a horizontal axis at azimuth alpha, turned by beta about the vertical, its scale
k set with a tape laid at 45 deg to the tilt axis, k = 1 / sqrt((1 + cos^2 t) / 2); alpha and beta
drawn per case; the circles become ellipses about the survey's origin).  Noise: ``white``,
``correlated`` (AR(1) along the points, rho) or ``outliers`` (white plus a few
points off by 8-15 sigma).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from ..cases import write_case

LIBRARY = ("penetration", "effective_radius", "sideslip")
OUTSIDE = ("shrinking", "wobble", "radius_scatter", "rotated_survey")
NOISE_TYPES = ("white", "correlated", "outliers")
WOBBLE_WAVELENGTH = 6.0   # m
SURVEY_TURN = math.radians(5.0)   # rad, the largest turn beta of a rotated survey about the vertical


@dataclass(frozen=True)
class TurnDesign:
    """What was measured: edge angles of the runs, points per run, surveyed arc length."""

    edges_deg: tuple[float, ...] = (12.0, 18.0, 25.0, 32.0, 40.0)
    points: int = 30
    length: float = 30.0                 # m of surveyed track per run
    sidecut_radius: float = 15.8         # m (ski A of Tab. 5.1)
    sidecut_depth: float | None = 0.02025  # m (D = L^2 / (8 R), L = 1.60 m)
    slope_deg: float = 13.0
    speeds: tuple[float, ...] | None = None
    name: str = "sweep"


DESIGNS = {
    "sweep": TurnDesign(),
    "single_edge": TurnDesign(edges_deg=(18.0, 18.0, 18.0, 18.0), name="single_edge"),
    "sparse": TurnDesign(edges_deg=(15.0, 25.0, 35.0), points=12, length=18.0, name="sparse"),
}


@dataclass(frozen=True)
class TurnTruth:
    effect: str | None
    value: float
    design: TurnDesign
    sigma: float
    noise: str
    rho: float = 0.0
    outliers: tuple[int, ...] = ()
    parameter: str | None = None
    seed: int = 0
    extra: dict = field(default_factory=dict)


PARAMETER_OF = {"penetration": "e", "effective_radius": "radius_scale", "sideslip": "radius_growth"}
NULL_OF = {"penetration": 0.0, "effective_radius": 1.0, "sideslip": 0.0, "shrinking": 0.0, "wobble": 0.0,
           "radius_scatter": 0.0, "rotated_survey": 0.0}
MISFIT_POWER = {"rotated_survey": 2}   # the base misfit grows like value^p (1 - cos t ~ t^2 / 2); else p = 1


def true_radius(effect: str | None, value: float, design: TurnDesign, edge: float, run_factor: float = 1.0):
    """r(s) [m] of the true track of one run (edge in rad)."""
    R, D = design.sidecut_radius, design.sidecut_depth
    howe = R * math.cos(edge)
    if effect == "penetration":
        r0 = howe / (1.0 + value / D * math.sin(edge) * math.cos(edge))
        return lambda s: np.full_like(np.asarray(s, dtype=float), r0)
    if effect == "effective_radius":
        return lambda s: np.full_like(np.asarray(s, dtype=float), value * howe)
    if effect == "sideslip":
        return lambda s: howe * (1.0 + value * np.asarray(s, dtype=float))
    if effect == "shrinking":
        return lambda s: howe / (1.0 + value * np.asarray(s, dtype=float))
    if effect == "radius_scatter":
        return lambda s: np.full_like(np.asarray(s, dtype=float), howe * run_factor)
    return lambda s: np.full_like(np.asarray(s, dtype=float), howe)


def combined_radius(truth, design: TurnDesign, edge: float):
    """r(s) [m] of a run with several library effects at once (``truth``: {effect id: value}): Howe's
    radius on soft snow (Eq. 5.4, penetration e) times a factor on R (effective_radius) times the
    growth 1 + g s along the track (sideslip)."""
    unknown = set(truth) - set(LIBRARY)
    if unknown:
        raise ValueError(f"combined truths take library effects {LIBRARY}, not {sorted(unknown)}")
    R, D = design.sidecut_radius, design.sidecut_depth
    e = truth.get("penetration", 0.0)
    r0 = truth.get("effective_radius", 1.0) * R * math.cos(edge) / (1.0 + e / D * math.sin(edge) * math.cos(edge))
    g = truth.get("sideslip", 0.0)
    return lambda s: r0 * (1.0 + g * np.asarray(s, dtype=float))


def true_track(radius, s: np.ndarray, direction: float, heading: float, start=(0.0, 0.0)):
    """Exact positions and headings at arc lengths ``s`` of the curve with radius r(s)."""
    s = np.asarray(s, dtype=float)
    r0 = radius(np.array([0.0]))[0]
    probe = radius(np.linspace(0.0, float(s.max()), 7))
    if np.allclose(probe, r0, rtol=0, atol=1e-15):
        th = heading + direction * s / r0
        cx = start[0] - direction * r0 * math.sin(heading)
        cy = start[1] + direction * r0 * math.cos(heading)
        x = cx + direction * r0 * np.sin(th)
        y = cy - direction * r0 * np.cos(th)
        return x, y, th

    def rhs(t, q):
        return [math.cos(q[2]), math.sin(q[2]), direction / float(radius(np.array([t]))[0])]

    sol = solve_ivp(rhs, (0.0, float(s.max())), [start[0], start[1], heading], t_eval=s, rtol=1e-11,
                    atol=1e-12, method="DOP853")
    if not sol.success:
        raise RuntimeError(f"true track integration failed: {sol.message}")
    return sol.y[0], sol.y[1], sol.y[2]


def survey_map(tilt: float, azimuth: float, turn: float) -> np.ndarray:
    """The 2 x 2 map of slope-plane points to a mis-surveyed frame (module docstring, ``rotated_survey``):
    tilt [rad] about the horizontal axis at ``azimuth`` [rad], turned by ``turn`` [rad] about the vertical,
    scale k = 1 / sqrt((1 + cos^2 tilt) / 2)."""
    def rot(a):
        return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])

    k = 1.0 / math.sqrt(0.5 * (1.0 + math.cos(tilt) ** 2))
    return k * rot(turn) @ rot(azimuth) @ np.diag([1.0, math.cos(tilt)]) @ rot(-azimuth)


def _ar1(n: int, rho: float, rng) -> np.ndarray:
    e = rng.standard_normal(n)
    x = np.empty(n)
    x[0] = e[0]
    for t in range(1, n):
        x[t] = rho * x[t - 1] + math.sqrt(1 - rho * rho) * e[t]
    return x


def turn_tracks(effect: str | None = None, value: float = 0.0, *, design: TurnDesign = DESIGNS["sweep"],
                sigma: float = 0.02, noise: str = "white", rho: float = 0.7, n_outliers: int = 2,
                seed: int = 0, outlier_sigmas: tuple[float, float] = (8.0, 15.0),
                combined: dict | None = None) -> tuple[list[dict], dict, TurnTruth]:
    """(runs rows, tracks {run: (x, y)}, truth) of one synthetic case; outliers ``outlier_sigmas``
    (a range of noise sigmas, drawn uniformly) off the track; ``combined`` ({effect id: value}, with
    ``effect`` None): several library effects at once (:func:`combined_radius`)."""
    if combined and effect is not None:
        raise ValueError("give either one hidden effect or a combined truth, not both")
    if effect is not None and effect not in LIBRARY + OUTSIDE:
        raise ValueError(f"unknown hidden effect '{effect}'; known: {LIBRARY + OUTSIDE}")
    if noise not in NOISE_TYPES:
        raise ValueError(f"unknown noise type '{noise}'; known: {NOISE_TYPES}")
    rng = np.random.default_rng(seed)
    runs, tracks, outliers, headings = [], {}, [], {}
    frame = None
    if effect == "rotated_survey":
        azimuth, turn = float(rng.uniform(0.0, math.pi)), float(rng.uniform(-SURVEY_TURN, SURVEY_TURN))
        frame = survey_map(value, azimuth, turn)
    for i, edge_deg in enumerate(design.edges_deg):
        run = i + 1
        edge = math.radians(edge_deg)
        factor = float(np.exp(value * rng.standard_normal())) if effect == "radius_scatter" else 1.0
        radius = (combined_radius(combined, design, edge) if combined
                  else true_radius(effect, value, design, edge, factor))
        spacing = design.length / (design.points - 1)
        s = np.linspace(0.0, design.length, design.points)
        s[1:-1] += rng.uniform(-0.3, 0.3, design.points - 2) * spacing
        direction = 1.0 if i % 2 == 0 else -1.0
        heading = float(rng.uniform(-math.pi, math.pi))
        start = (float(rng.uniform(-50, 50)), float(rng.uniform(-50, 50)))
        x, y, th = true_track(radius, s, direction, heading, start)
        headings[run] = th
        if effect == "wobble":
            phase = rng.uniform(0, 2 * math.pi)
            w = value * np.sin(2 * math.pi * s / WOBBLE_WAVELENGTH + phase)
            x, y = x - w * np.sin(th), y + w * np.cos(th)
        if frame is not None:
            x, y = frame @ np.vstack([x, y])
            tangent = frame @ np.vstack([np.cos(th), np.sin(th)])
            th = np.arctan2(tangent[1], tangent[0])
            headings[run] = th
        if noise == "correlated":
            nx, ny = _ar1(s.size, rho, rng), _ar1(s.size, rho, rng)
        else:
            nx, ny = rng.standard_normal(s.size), rng.standard_normal(s.size)
        x, y = x + sigma * nx, y + sigma * ny
        row = {"run": run, "edge_deg": edge_deg}
        if design.speeds is not None:
            row["speed"] = design.speeds[i % len(design.speeds)]
        runs.append(row)
        tracks[run] = (x, y)
    if noise == "outliers" and n_outliers:
        total = sum(len(t[0]) for t in tracks.values())
        chosen = sorted(rng.choice(np.arange(total), size=min(n_outliers, total), replace=False).tolist())
        flat = [(run, j) for run in tracks for j in range(len(tracks[run][0]))]
        for k in chosen:
            run, j = flat[k]
            size = rng.uniform(*outlier_sigmas) * sigma * rng.choice([-1.0, 1.0])
            x, y = (np.array(a, dtype=float) for a in tracks[run])
            th = headings[run][j]
            x[j] -= size * math.sin(th)          # off the track along its normal
            y[j] += size * math.cos(th)
            tracks[run] = (x, y)
            outliers.append(k)
    truth = TurnTruth(effect=effect, value=value, design=design, sigma=sigma, noise=noise,
                      rho=rho if noise == "correlated" else 0.0, outliers=tuple(outliers),
                      parameter=PARAMETER_OF.get(effect), seed=seed, extra=dict(combined or {}))
    return runs, tracks, truth


def write_turn_case(folder, effect: str | None = None, value: float = 0.0, *, design: TurnDesign = DESIGNS["sweep"],
                    sigma: float = 0.02, noise: str = "white", rho: float = 0.7, n_outliers: int = 2,
                    known_sigma: bool = True, seed: int = 0, title: str | None = None,
                    overwrite: bool = False, declared_sigma: float | None = None,
                    outlier_sigmas: tuple[float, float] = (8.0, 15.0), combined: dict | None = None) -> TurnTruth:
    """Write a turn_track case folder (docs/cases.md) and return its truth; ``declared_sigma``: the
    noise level case.toml states (default the true ``sigma``; another value makes a misdeclared case)."""
    runs, tracks, truth = turn_tracks(effect, value, design=design, sigma=sigma, noise=noise, rho=rho,
                                      n_outliers=n_outliers, seed=seed, outlier_sigmas=outlier_sigmas,
                                      combined=combined)
    hidden = (", ".join(f"{k} = {v:g}" for k, v in combined.items()) if combined
              else f"{effect or 'none'} = {value:g}")
    run_cols = {"run": [r["run"] for r in runs], "edge_deg": [r["edge_deg"] for r in runs]}
    if design.speeds is not None:
        run_cols["speed"] = [r["speed"] for r in runs]
    track_cols = {"run": [], "x": [], "y": []}
    for r in runs:
        x, y = tracks[r["run"]]
        track_cols["run"] += [r["run"]] * len(x)
        track_cols["x"] += [float(v) for v in x]
        track_cols["y"] += [float(v) for v in y]
    known = {"sidecut_radius": design.sidecut_radius, "slope_deg": design.slope_deg}
    if design.sidecut_depth is not None:
        known["sidecut_depth"] = design.sidecut_depth
    write_case(folder, "turn_track", {"runs": run_cols, "tracks": track_cols}, known=known,
               noise={"sigma_xy": sigma if declared_sigma is None else declared_sigma} if known_sigma else None,
               title=title or f"synthetic turn tracks: {hidden if combined else effect or 'no hidden effect'} "
                              f"({noise} noise, {design.name})",
               comments=[f"generated by analysis.track.synthetic (seed {seed}); hidden: {hidden}"], overwrite=overwrite)
    return truth


def noise_free(effect: str | None, value: float, design: TurnDesign, seed: int = 0):
    """The experiment of the noise-free tracks (same geometry as ``turn_tracks`` with this seed)."""
    from .experiment import TurnTrackExperiment

    runs, tracks, _ = turn_tracks(effect, value, design=design, sigma=0.0, noise="white", seed=seed)
    return TurnTrackExperiment(runs, tracks, sidecut_radius=design.sidecut_radius,
                               sidecut_depth=design.sidecut_depth, title="noise-free")


def base_misfit(effect: str | None, value: float, design: TurnDesign, seed: int = 0) -> tuple[float, int]:
    """(rms, n) of the base model fitted to the noise-free tracks: the size of the effect's signature."""
    exp = noise_free(effect, value, design, seed)
    fit = exp.fit([])
    return fit.rms, fit.n


def value_for_strength(effect: str, strength: float, *, design: TurnDesign, sigma: float, seed: int = 0) -> float:
    """The effect's parameter whose noise-free base misfit is ``strength`` x sigma (secant in the
    distance from the null value; the misfit grows about like its power :data:`MISFIT_POWER`)."""
    null = NULL_OF[effect]
    probe = {"penetration": 0.005, "effective_radius": 0.05, "sideslip": 0.005, "shrinking": 0.005,
             "wobble": sigma, "radius_scatter": 0.02, "rotated_survey": 0.1}[effect]
    power = MISFIT_POWER.get(effect, 1)
    target = strength * sigma
    m1, _ = base_misfit(effect, null + probe, design, seed)
    delta = probe * (target / max(m1, 1e-12)) ** (1.0 / power)
    for _ in range(3):
        m, _ = base_misfit(effect, null + delta, design, seed)
        if m <= 0 or abs(m - target) < 0.02 * target:
            break
        delta *= (target / m) ** (1.0 / power)
    return null + delta
