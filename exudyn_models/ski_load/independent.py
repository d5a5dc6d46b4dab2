"""An independent ski_load generator: a finite-difference beam on snow, for the diagnosis studies.

Written from the thesis's equations alone, without the project's ski, beam, snow or experiment
code (numpy and scipy only; the case files through analysis.cases.write_case in the format of
docs/cases.md, the noise from analysis.diagnosis.benchmark_noise):

- the ski is an Euler-Bernoulli beam (Sec. 5.2), (EI w'')'' = f, lying flat (edge angle 0) on
  the snow; its unloaded running surface is camber(x) above a flat surface, w(x) is its
  vertical displacement (up), and the penetration e = -(camber + w) (Eq. 5.7 at edge 0);
- loads: the skier's Fz as the line load Fz / (2a) over the boot region |x| <= a = 0.15 m,
  the dead load line_density g (Sec. 5.2), the snow's line load 2 half_width p(e) upwards;
- free ends: the discrete energy 1/2 sum EI_i h (w_{i+1} - 2 w_i + w_{i-1})^2 / h^4 over the
  interior nodes has the free-free beam's natural boundary conditions (no moment, no shear);
  equilibrium K w = F(w) is solved by Newton's method (banded) with an exact line search on the
  step's convex potential energy, on 241 nodes.

Snow laws (the ``effects`` of :func:`solve_cycle` / :func:`write_case`, name -> value):

- none: Eq. 5.6, p = k e for e > 0;
- ``nonlinear_snow`` (value a [Pa]): the penetration tests' p = a + b e (abstract 6.5), b = k, the
  threshold a spread linearly over the first THRESHOLD_RAMP = 1 mm of penetration (the
  parametrization of the library's effect);
- ``hypoplastic_snow`` (value: the unloading ratio r >= 1): the snow keeps its deformation
  (Eq. 5.6's "during unloading the snow remains in its deformed state", abstract 6.7).  Unloading
  from the deepest penetration e_max (pressure p_max of the first-loading law) follows a *curved*
  branch down to the permanent set e_p = e_max (1 - 1/r): p = p_max ((e - e_p) / (e_max - e_p))^m
  with m = 1 + 0.5 e_p / e_max, the power law of unloading curves in indentation tests (Oliver and
  Pharr 1992: m = 1 for an elastic contact, up to 1.5 for a plastic one; ``exponent`` fixes m instead).  The library's
  hypoplastic law unloads on a straight line instead: the two agree on the permanent set but
  differ in shape.  Reloading follows the same curve back to e_max, then the first-loading law.
  Every node keeps its own e_max;
- ``power_snow`` (value q >= 0, outside the library): p = k e_ref (e / e_ref)^(1 + q), e_ref = 2 mm,
  snow that stiffens with depth (q = 1: p = k e_ref (e / e_ref)^2);
- ``stiffness_scale`` (value s): the real ski's EI and GJ are s times the table's;
- ``binding_stiffening`` (value f >= 0, outside the library): EI times 1 + f over |x| < 0.25 m (a
  binding plate stiffening the ski under the boot); the table written is the nominal one.

Checks (tests/exudyn_models/ski_load/test_independent_generator.py): the static equilibrium of
every step to 1e-6 of the load (here), Hetényi's closed form of a uniform beam on a linear
foundation under a uniform load over the boot, and the Exudyn ski where both models agree.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_banded

from analysis.diagnosis.benchmark_noise import check_noise_kind, series_noise, true_sigma

G = 9.806             # m/s^2
BOOT_HALF = 0.15      # m (Sec. 5.2)
NODES = 241
MAX_UNLOADING_EXPONENT = 1.5
THRESHOLD_RAMP = 1e-3  # m
E_REF = 2e-3           # m
BINDING_HALF = 0.25    # m
LIBRARY = ("nonlinear_snow", "hypoplastic_snow", "stiffness_scale")
OUTSIDE = ("power_snow", "binding_stiffening")
NULL_VALUE = {"nonlinear_snow": 0.0, "hypoplastic_snow": 1.0, "stiffness_scale": 1.0, "power_snow": 0.0,
              "binding_stiffening": 0.0}


def ski_table(n: int = 35) -> dict[str, np.ndarray]:
    """A plain analytic ski (x from tail to shovel, binding at x = 0), SI units."""
    x = np.linspace(-0.75, 0.95, n)
    u = (x - 0.1) / 0.85
    return {"x": x, "half_width": 0.034 + 0.014 * u ** 2, "thickness": 0.02 - 0.01 * u ** 2,
            "camber": 0.004 * (1.0 - u ** 2), "EI": 30.0 + 700.0 * np.exp(-((x - 0.05) / 0.35) ** 2),
            "GJ": 40.0 + 800.0 * np.exp(-((x - 0.05) / 0.35) ** 2), "line_density": np.full(n, 2.2)}


# -- snow laws: pressure(e) -> (p [Pa], dp/de [Pa/m]) and commit(e) after a converged step ---------
class Elastic:
    """A snow law without memory: nothing to keep after a converged load step."""

    def commit(self, e):
        pass


@dataclass
class Linear(Elastic):
    """p = k e for e > 0 (Eq. 5.6)."""

    k: float

    def pressure(self, e):
        return self.k * np.maximum(e, 0.0), np.where(e > 0, self.k, 0.0)

@dataclass
class Threshold(Elastic):
    """p = a min(e / ramp, 1) + k e for e > 0 (abstract 6.5 with the threshold spread over ``ramp``)."""

    a: float
    k: float
    ramp: float = THRESHOLD_RAMP

    def pressure(self, e):
        s = np.clip(e / self.ramp, 0.0, 1.0)
        ds = np.where((e > 0) & (e < self.ramp), 1.0 / self.ramp, 0.0)
        return (np.where(e > 0, self.a * s + self.k * e, 0.0), np.where(e > 0, self.a * ds + self.k, 0.0))

@dataclass
class Power(Elastic):
    """p = k e_ref (e / e_ref)^n for e > 0."""

    k: float
    n: float
    e_ref: float = E_REF

    def pressure(self, e):
        u = np.maximum(e, 0.0) / self.e_ref
        return self.k * self.e_ref * u ** self.n, np.where(e > 0, self.k * self.n * u ** (self.n - 1.0), 0.0)

class CurvedUnloading:
    """The first-loading law ``virgin`` with the curved unloading branch of the module docstring
    (per-node memory of the deepest penetration)."""

    def __init__(self, virgin, ratio: float, nodes: int, exponent: float | None = None):
        if not ratio >= 1.0:
            raise ValueError(f"the unloading ratio must be >= 1, got {ratio}")
        self.virgin, self.ratio = virgin, float(ratio)
        self.exponent = (1.0 + (MAX_UNLOADING_EXPONENT - 1.0) * (1.0 - 1.0 / self.ratio) if exponent is None
                         else float(exponent))
        self.e_max = np.zeros(nodes)

    def pressure(self, e):
        m, emax = self.exponent, self.e_max
        p_max = self.virgin.pressure(emax)[0]
        e_p = emax * (1.0 - 1.0 / self.ratio)
        span = np.maximum(emax - e_p, 1e-15)
        s = np.clip((e - e_p) / span, 0.0, None)
        p_u, dp_u = p_max * s ** m, np.where(s > 0, p_max * m * s ** (m - 1) / span, 0.0)
        p_v, dp_v = self.virgin.pressure(e)
        virgin = e >= emax
        return np.where(virgin, p_v, p_u), np.where(virgin, dp_v, dp_u)

    def commit(self, e):
        self.e_max = np.maximum(self.e_max, e)


def snow_law(k: float, effects: dict, nodes: int, exponent: float | None = None):
    """The snow of base (stiffness k [N/m^3]) and ``effects`` (name -> value); ``exponent``: the
    unloading branch's m (None: 1 + 0.5 e_p / e_max)."""
    unknown = set(effects) - set(LIBRARY + OUTSIDE)
    if unknown:
        raise ValueError(f"unknown effect(s) {sorted(unknown)}; known: {LIBRARY + OUTSIDE}")
    if "nonlinear_snow" in effects and "power_snow" in effects:
        raise ValueError("nonlinear_snow and power_snow are two first-loading laws: give one")
    if effects.get("nonlinear_snow", 0.0) > 0:
        law = Threshold(float(effects["nonlinear_snow"]), k)
    elif effects.get("power_snow", 0.0) > 0:
        law = Power(k, 1.0 + float(effects["power_snow"]))
    else:
        law = Linear(k)
    if effects.get("hypoplastic_snow", 1.0) > 1.0:
        law = CurvedUnloading(law, float(effects["hypoplastic_snow"]), nodes, exponent)
    return law


def ei_factor(x: np.ndarray, effects: dict) -> np.ndarray:
    """The real ski's EI over the table's at the nodes ``x`` [m]."""
    f = np.full(np.shape(x), float(effects.get("stiffness_scale", 1.0)))
    return f * np.where(np.abs(x) < BINDING_HALF, 1.0 + float(effects.get("binding_stiffening", 0.0)), 1.0)


def _banded(K: np.ndarray, diag: np.ndarray) -> np.ndarray:
    n = K.shape[0]
    ab = np.zeros((5, n))
    for d in range(-2, 3):
        ab[2 - d, max(d, 0):n + min(d, 0)] = np.diagonal(K, d)
    ab[2] += diag
    return ab


def _line_search(slope) -> float:
    """The step t in (0, 1] along a Newton direction: the zero of ``slope(t)``, the derivative of the
    step's potential energy along it (1/2 w K w - f w + the snow's energy, convex because every law's p(e)
    rises with e within a step), by bisection when the full step overshoots (contact edges and the
    threshold's kinks make Newton overshoot)."""
    if slope(1.0) <= 0.0:
        return 1.0
    lo, hi = 0.0, 1.0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if slope(mid) > 0.0:
            hi = mid
        else:
            lo = mid
    return max(lo, 1e-12) if lo > 0 else 0.5 * hi


def solve_cycle(table: dict, loads, *, k: float, effects: dict | None = None, stations: np.ndarray,
                nodes: int = NODES, exponent: float | None = None) -> list[np.ndarray]:
    """Penetration e [m] at ``stations`` [m] after each load Fz [N] in ``loads`` (in order, the snow's
    memory kept) on snow of stiffness ``k`` [N/m^3] with ``effects`` (name -> value, module docstring;
    ``exponent``: the unloading branch's m, None: 1 + 0.5 e_p / e_max)."""
    effects = dict(effects or {})
    xs = np.asarray(table["x"], dtype=float)
    x = np.linspace(xs[0], xs[-1], nodes)
    h = x[1] - x[0]
    EI = np.interp(x, xs, table["EI"]) * ei_factor(x, effects)
    hw = np.interp(x, xs, table["half_width"])
    camber = np.interp(x, xs, table["camber"])
    rho = np.interp(x, xs, table["line_density"])
    weight = np.full(nodes, h)
    weight[[0, -1]] = 0.5 * h
    D2 = np.zeros((nodes - 2, nodes))
    for i in range(nodes - 2):
        D2[i, i:i + 3] = (1.0, -2.0, 1.0)
    D2 /= h * h
    K = D2.T @ (EI[1:-1, None] * h * D2)
    snow = snow_law(k, effects, nodes, exponent)
    # the boot's line load Fz / (2a) on each node's cell [x - h/2, x + h/2] (cut at the ends): its overlap
    cell_lo, cell_hi = np.maximum(x - 0.5 * h, x[0]), np.minimum(x + 0.5 * h, x[-1])
    boot = np.clip(np.minimum(cell_hi, BOOT_HALF) - np.maximum(cell_lo, -BOOT_HALF), 0.0, None) / (2 * BOOT_HALF)
    c = 2.0 * hw * weight
    reg = 1e-9 * float(np.max(c) * k)
    w = -camber.copy()                       # first guess: the ski pressed flat onto the surface
    out = []
    for Fz in loads:
        f_ext = -(weight * rho * G)
        f_ext -= Fz * boot
        for it in range(200):
            p, dp = snow.pressure(-(camber + w))
            R = K @ w - f_ext - c * p
            dw = -solve_banded((2, 2), _banded(K, c * dp + reg), R)
            step = _line_search(lambda t: float((K @ (w + t * dw) - f_ext
                                                 - c * snow.pressure(-(camber + w + t * dw))[0]) @ dw))
            w = w + step * dw
            if np.max(np.abs(step * dw)) < 1e-12:
                break
        else:
            raise RuntimeError(f"the beam on snow did not converge at Fz = {Fz} N")
        e = -(camber + w)
        force = float(np.sum(c * snow.pressure(e)[0]))
        total = Fz + float(np.sum(weight * rho * G))
        if abs(force - total) > 1e-6 * total:
            raise RuntimeError(f"equilibrium not met at Fz = {Fz} N: snow {force:.6g} N, load {total:.6g} N")
        snow.commit(e)
        out.append(np.interp(stations, x, e))
    return out


# -- a design, its base fit and the strength of an effect ------------------------------------------
@dataclass(frozen=True)
class Design:
    """A flat ski's loading-unloading cycle: loads [N], stations per step, true k [N/m^3]."""

    loads: tuple[float, ...] = (300.0, 900.0, 600.0, 300.0)
    stations: int = 12
    k: float = 1.0e7
    name: str = "fd_cycle"


DESIGNS = {"fd_cycle": Design(),
           # the thesis's softest snow (Sec. 5.2: k from 5e6 N/m^3): a threshold a shows only where the flat
           # ski's penetration passes the 1 mm ramp; on k = 1e7 it stays below 1.8 x 0.02 mm at any a
           "fd_cycle_soft": Design(k=5.0e6, name="fd_cycle_soft")}


def station_x(table: dict, stations: int) -> np.ndarray:
    return np.linspace(table["x"][0] + 0.12, table["x"][-1] - 0.12, stations)


def noise_free(design: Design, effects: dict | None = None, table: dict | None = None) -> np.ndarray:
    """The noise-free penetration [m] of ``design``, all steps concatenated."""
    table = table or ski_table()
    return np.concatenate(solve_cycle(table, design.loads, k=design.k, effects=effects,
                                      stations=station_x(table, design.stations)))


def base_rms(design: Design, data: np.ndarray, table: dict | None = None) -> float:
    """rms [m] of this generator's own base model (p = k e, nominal ski, k fitted) against ``data``."""
    from scipy.optimize import minimize_scalar

    table = table or ski_table()
    x = station_x(table, design.stations)

    def rss(logk):
        e = np.concatenate(solve_cycle(table, design.loads, k=float(np.exp(logk)), stations=x))
        return float(np.sum((data - e) ** 2))

    lk = np.log(design.k)
    best = minimize_scalar(rss, bracket=(lk - 0.3, lk + 0.3), options={"xtol": 1e-6})
    return float(np.sqrt(best.fun / data.size))


LIMITS = {"nonlinear_snow": (0.0, 4e4), "hypoplastic_snow": (1.0, 8.0), "stiffness_scale": (0.5, 1.0),
          "power_snow": (0.0, 1.0), "binding_stiffening": (0.0, 9.0)}   # the truth's sensible ranges
PROBE = {"nonlinear_snow": 5e3, "hypoplastic_snow": 0.2, "stiffness_scale": -0.1, "power_snow": 0.2,
         "binding_stiffening": 2.0}


def value_for_strength(effect: str, strength: float, *, design: Design, sigma: float, grid: int = 8) -> float:
    """The effect's value whose noise-free misfit against this generator's base model is about
    ``strength`` x ``sigma``: the smallest of ``grid`` values over LIMITS that reaches it, refined by
    secant steps; the misfit need not grow with the value (a large threshold a lifts the ski into the
    ramp, where the law is linear again), so where no value reaches it the one of the largest misfit
    (the caller measures the strength reached)."""
    lo, hi = LIMITS[effect]
    null = NULL_VALUE[effect]
    target = strength * sigma
    far = hi if abs(hi - null) >= abs(lo - null) else lo
    values = [null + (far - null) * (j + 1) / grid for j in range(grid)]
    misfit = lambda v: base_rms(design, noise_free(design, {effect: v}))   # noqa: E731
    prev_v, prev_m = null, 0.0
    best = (0.0, values[0])
    for v in values:
        m = misfit(v)
        best = max(best, (m, v))
        if m >= target:
            for _ in range(3):      # secant between the bracketing values
                mid = prev_v + (v - prev_v) * (target - prev_m) / max(m - prev_m, 1e-300)
                mm = misfit(mid)
                if abs(mm - target) < 0.05 * target:
                    return mid
                if mm < target:
                    prev_v, prev_m = mid, mm
                else:
                    v, m = mid, mm
            return mid
        prev_v, prev_m = v, m
    return best[1]


# -- a case folder ---------------------------------------------------------------------------------
def write_case(folder, *, effects: dict | None = None, design: Design = Design(), sigma: float = 5e-5,
               noise_kind: str = "white", seed: int = 0, table: dict | None = None, title: str | None = None,
               exponent: float | None = None):
    """A ski_load case folder (docs/cases.md) of ``design`` with the hidden ``effects`` (name -> value)
    and noise of ``noise_kind`` (analysis.diagnosis.benchmark_noise; ``sigma`` [m] is the declared
    one: AR(1) along each load step, outliers and the others over the whole case; ``exponent``: the
    unloading branch's m, None: 1 + 0.5 e_p / e_max).  Returns (folder,
    noise-free penetration per step, station x, noise-free penetration concatenated)."""
    from analysis.cases import write_case as write

    check_noise_kind(noise_kind)
    table = table or ski_table()
    x = station_x(table, design.stations)
    profiles = solve_cycle(table, design.loads, k=design.k, effects=effects, stations=x, exponent=exponent)
    rng = np.random.default_rng(seed)
    clean = np.concatenate(profiles)
    if noise_kind == "ar":
        noise = np.concatenate([series_noise(noise_kind, x.size, sigma, rng)[0] for _ in profiles])
    else:
        noise = series_noise(noise_kind, clean.size, sigma, rng)[0]
    e = clean + noise
    cols = ("x", "half_width", "thickness", "camber", "EI", "GJ", "line_density")
    n = len(design.loads)
    effects_text = ", ".join(f"{k} = {v:g}" for k, v in (effects or {}).items()) or "none"
    write(folder, "ski_load",
          {"ski": {c: [float(v) for v in table[c]] for c in cols},
           "loads": {"load": list(range(1, n + 1)), "Fz": [float(F) for F in design.loads], "Mx": [0.0] * n,
                     "My": [0.0] * n},
           "penetration": {"load": [i + 1 for i in range(n) for _ in x], "x": [float(v) for v in x] * n,
                           "e": [float(v) for v in e]}},
          known={"edge_deg": 0.0}, noise={"sigma_e": float(sigma)},
          title=title or f"beam on snow (finite differences): {effects_text}, {noise_kind} noise",
          comments=[f"generated by exudyn_models.ski_load.independent (seed {seed}); hidden: {effects_text}; "
                    f"noise {noise_kind}, true sigma {true_sigma(noise_kind, sigma):g} m"])
    return folder, profiles, x, clean
