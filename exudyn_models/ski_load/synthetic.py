"""Synthetic ski_load cases with a known hidden effect, for tests and the benchmark.

The "measurements" come from the same flexible-ski model with finer numerics
than the fitted one (64 beam elements against the fitted model's 24 or fewer),
noise added to the penetration.  Hidden effects: the library's
``nonlinear_snow`` (a), ``hypoplastic_snow`` (unloading ratio) and
``stiffness_scale``; outside the library ``power_snow`` (p = k e_ref (e/e_ref)^n,
snow that stiffens with depth, n = 1 + value) and ``soft_shovel`` (EI and GJ of
the front half of the ski, x > 0.3 m, times 1 - value).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from analysis.cases import write_case

from ..ski import Ski, preset
from ..snow import SnowLaw
from .effects import EFFECTS, SkiLoadEffect
from .experiment import LoadStep, SkiLoadExperiment

LIBRARY = ("nonlinear_snow", "hypoplastic_snow", "stiffness_scale")
OUTSIDE = ("power_snow", "soft_shovel")
NOISE_TYPES = ("white", "correlated", "outliers")
FINE_ELEMENTS = 64
E_REF = 2e-3   # m


class PowerSnow(SnowLaw):
    """p = k e_ref (e / e_ref)^n for e > 0 (not in the library: snow that stiffens with depth)."""

    name = "power"

    def __init__(self, k: float, n: float, e_ref: float = E_REF):
        self.k, self.n, self.e_ref = float(k), float(n), float(e_ref)

    def pressure(self, e, state=None):
        e = np.asarray(e, dtype=float)
        u = np.maximum(e, 0.0) / self.e_ref
        p = self.k * self.e_ref * u ** self.n
        dp = np.where(e > 0, self.k * self.n * u ** (self.n - 1.0), 0.0)
        return p, dp

    def parameters(self):
        return {"k": self.k, "n": self.n}


@dataclass(frozen=True)
class SkiLoadDesign:
    ski: str = "A"
    edge_deg: float = 15.0
    loads: tuple[float, ...] = (200.0, 450.0, 700.0, 950.0, 700.0, 450.0, 200.0)
    My: float = 0.0
    stations: int = 14
    k: float = 1.5e7          # true snow stiffness [N/m^3]
    name: str = "cycle_edged"


DESIGNS = {
    "cycle_edged": SkiLoadDesign(),
    "cycle_flat": SkiLoadDesign(edge_deg=0.0, k=1.0e7, name="cycle_flat"),
    "loading_edged": SkiLoadDesign(loads=(200.0, 450.0, 700.0, 950.0), name="loading_edged"),
    "short_cycle": SkiLoadDesign(loads=(300.0, 900.0, 300.0), stations=10, name="short_cycle"),
}

PARAMETER_OF = {"nonlinear_snow": "a", "hypoplastic_snow": "unloading_ratio", "stiffness_scale": "stiffness_scale"}
NULL_OF = {"nonlinear_snow": 0.0, "hypoplastic_snow": 1.0, "stiffness_scale": 1.0, "power_snow": 0.0,
           "soft_shovel": 0.0}


@dataclass(frozen=True)
class SkiLoadTruth:
    effect: str | None
    value: float
    design: SkiLoadDesign
    sigma: float
    noise: str
    parameter: str | None
    k: float
    rho: float = 0.0
    outliers: tuple[int, ...] = ()
    seed: int = 0
    extra: dict = field(default_factory=dict)


@dataclass(frozen=True)
class _PowerSnowEffect(SkiLoadEffect):
    def apply(self, values, model):
        return replace(model, law=lambda m: PowerSnow(m.k, 1.0 + values["power"]))


POWER = _PowerSnowEffect(id="power_snow", experiments=("ski_load",))


def _soft_shovel(ski: Ski, value: float) -> Ski:
    f = np.where(ski.x > 0.3, 1.0 - value, 1.0)
    return replace(ski, EI=ski.EI * f, GJ=ski.GJ * f, name=f"{ski.name} (soft shovel)")


def design_steps(design: SkiLoadDesign) -> list[LoadStep]:
    return [LoadStep(i + 1, float(F), 0.0, design.My) for i, F in enumerate(design.loads)]


def design_stations(ski: Ski, design: SkiLoadDesign) -> np.ndarray:
    return np.linspace(ski.x_tail + 0.12, ski.x_shovel - 0.12, design.stations)


def true_penetration(effect: str | None, value: float, design: SkiLoadDesign, *,
                     elements: int = FINE_ELEMENTS) -> tuple[Ski, list[LoadStep], dict[int, tuple]]:
    """(ski, load steps, {load: (x, e)}) of the noise-free measurement."""
    ski = preset(design.ski)
    steps = design_steps(design)
    x = design_stations(ski, design)
    zeros = {s.load: (x, np.zeros_like(x)) for s in steps}
    true_ski = _soft_shovel(ski, value) if effect == "soft_shovel" else ski
    exp = SkiLoadExperiment(true_ski, steps, zeros, edge_deg=design.edge_deg, elements=elements)
    values = {"k": design.k}
    effects = []
    if effect in LIBRARY:
        values[PARAMETER_OF[effect]] = value
        effects = [EFFECTS[effect]]
    elif effect == "power_snow":
        values["power"] = value
        effects = [POWER]
    elif effect not in (None, "soft_shovel"):
        raise ValueError(f"unknown hidden effect '{effect}'; known: {LIBRARY + OUTSIDE}")
    e = exp.predict(values, effects)
    pen, i = {}, 0
    for s in steps:
        pen[s.load] = (x, e[i:i + x.size])
        i += x.size
    return ski, steps, pen


def ski_load_data(effect: str | None = None, value: float = 0.0, *, design: SkiLoadDesign = DESIGNS["cycle_edged"],
                  sigma: float = 1e-4, noise: str = "white", rho: float = 0.7, n_outliers: int = 2, seed: int = 0,
                  elements: int = FINE_ELEMENTS):
    """(ski, steps, penetration with noise, truth)."""
    if noise not in NOISE_TYPES:
        raise ValueError(f"unknown noise type '{noise}'; known: {NOISE_TYPES}")
    rng = np.random.default_rng(seed)
    ski, steps, pen = true_penetration(effect, value, design, elements=elements)
    out, outliers, offset = {}, [], 0
    for s in steps:
        x, e = pen[s.load]
        if noise == "correlated":
            z = np.empty(x.size)
            z[0] = rng.standard_normal()
            for t in range(1, x.size):
                z[t] = rho * z[t - 1] + math.sqrt(1 - rho * rho) * rng.standard_normal()
        else:
            z = rng.standard_normal(x.size)
        out[s.load] = (x, e + sigma * z)
        offset += x.size
    if noise == "outliers" and n_outliers:
        total = offset
        for k in sorted(rng.choice(np.arange(total), size=min(n_outliers, total), replace=False).tolist()):
            load = steps[k // design.stations].load
            x, e = out[load]
            e = e.copy()
            e[k % design.stations] += rng.choice([-1.0, 1.0]) * rng.uniform(8, 15) * sigma
            out[load] = (x, e)
            outliers.append(k)
    truth = SkiLoadTruth(effect=effect, value=value, design=design, sigma=sigma, noise=noise,
                         parameter=PARAMETER_OF.get(effect), k=design.k,
                         rho=rho if noise == "correlated" else 0.0, outliers=tuple(outliers), seed=seed)
    return ski, steps, out, truth


def write_ski_load_case(folder, effect: str | None = None, value: float = 0.0, *,
                        design: SkiLoadDesign = DESIGNS["cycle_edged"], sigma: float = 1e-4, noise: str = "white",
                        rho: float = 0.7, n_outliers: int = 2, known_sigma: bool = True, seed: int = 0,
                        title: str | None = None, overwrite: bool = False) -> SkiLoadTruth:
    """Write a ski_load case folder (docs/cases.md) and return its truth."""
    ski, steps, pen, truth = ski_load_data(effect, value, design=design, sigma=sigma, noise=noise, rho=rho,
                                           n_outliers=n_outliers, seed=seed)
    from ..ski import COLUMNS
    ski_cols = {c: [float(v) for v in getattr(ski, c)] for c in COLUMNS}
    loads = {"load": [s.load for s in steps], "Fz": [s.Fz for s in steps], "Mx": [0.0 for _ in steps],
             "My": [s.My for s in steps]}
    pcols = {"load": [], "x": [], "e": []}
    for s in steps:
        x, e = pen[s.load]
        pcols["load"] += [s.load] * x.size
        pcols["x"] += [float(v) for v in x]
        pcols["e"] += [float(v) for v in e]
    write_case(folder, "ski_load", {"ski": ski_cols, "loads": loads, "penetration": pcols},
               known={"edge_deg": design.edge_deg}, noise={"sigma_e": sigma} if known_sigma else None,
               title=title or f"synthetic ski load: {effect or 'no hidden effect'} ({noise} noise, {design.name})",
               comments=[f"generated by exudyn_models.ski_load.synthetic (seed {seed}, "
                         f"{FINE_ELEMENTS} elements); hidden effect {effect or 'none'} = {value:g}; Mx not "
                         "measured (0): the model's edging torque is the reaction of the edge angle"],
               overwrite=overwrite)
    return truth


def base_misfit(effect: str | None, value: float, design: SkiLoadDesign, *, elements: int = 16) -> float:
    """rms of the base model (``elements``) fitted to the noise-free data: the effect's signature size."""
    ski, steps, pen = true_penetration(effect, value, design)
    exp = SkiLoadExperiment(ski, steps, pen, edge_deg=design.edge_deg, elements=elements)
    return exp.fit([]).rms


LIMITS = {"nonlinear_snow": (0.0, 4e4), "hypoplastic_snow": (1.0, 8.0), "stiffness_scale": (0.5, 2.0),
          "power_snow": (0.0, 1.0), "soft_shovel": (0.0, 0.7)}   # physically sensible ranges of the truth


def value_for_strength(effect: str, strength: float, *, design: SkiLoadDesign, sigma: float,
                       elements: int = 16) -> float:
    """The parameter whose noise-free base misfit is about ``strength`` x sigma (two secant steps),
    kept inside LIMITS (a strength beyond them is not reached: the caller measures what is)."""
    lo, hi = LIMITS[effect]
    null = NULL_OF[effect]
    probe = {"nonlinear_snow": 5e3, "hypoplastic_snow": 1.0, "stiffness_scale": 0.2, "power_snow": 0.3,
             "soft_shovel": 0.3}[effect]
    target = strength * sigma
    floor = base_misfit(None, 0.0, design, elements=elements)   # the coarse mesh's own misfit
    m = base_misfit(effect, null + probe, design, elements=elements)
    delta = probe * target / max(math.sqrt(max(m * m - floor * floor, 1e-30)), 1e-15)
    clip = lambda d: min(max(null + d, lo), hi) - null  # noqa: E731
    delta = clip(delta)
    for _ in range(2):
        m = base_misfit(effect, null + delta, design, elements=elements)
        signal = math.sqrt(max(m * m - floor * floor, 1e-30))
        if abs(signal - target) < 0.05 * target or null + delta in (lo, hi):
            break
        delta = clip(delta * target / signal)
    return null + delta
