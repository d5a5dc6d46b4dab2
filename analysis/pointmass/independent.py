"""Straight runs and traverses from a second, plain implementation of the point mass (Mössner
Eq. 2.17-2.22), for the diagnosis studies: no import of the model it tests.

The fitted model (:mod:`.model`, :mod:`.runs`, :mod:`.solvers`) integrates the ODE in arc length
with variational equations on a quintic spline through the case's profile table.  Here instead:

- straight run: the point mass on an analytic fall-line profile y = h(x) whose slope angle falls
  smoothly from ``slope_start_deg`` to ``slope_end_deg`` (a logistic step in x); the state (x, v),
  dx/dt = v cos(alpha), tan(alpha) = h'(x) (Eq. 2.18), m dv/dt = -m g sin(alpha) - F_f - F_d with
  the normal force N = m g cos(alpha) + m kappa v^2, kappa = h'' / (1 + h'^2)^(3/2) (Eq. 2.19-2.21,
  the constraint force projected on the normal), photocell times from solve_ivp's event location;
  the case's profile table samples the analytic h;
- traverse: Eq. 2.22, s'' = g sin(slope) cos(traverse) - F_f / m - F_d / m on the plane, N = m g
  cos(slope); in closed form (:func:`traverse_closed_form`, the check of the integration) for every
  effect but the drag crisis.

The forces, written out below from the equations, not taken from :mod:`.forces`, with every effect
of the library (docs/cases.md) and three that it does not have (the keys of a truth dict):

- friction F_f = mu_eff N, mu_eff = (mu + mu1 v) (N / (m g))^(n - 1) (Eq. 2.1, 2.3; ``mu1``:
  velocity_friction, ``load_n``: load_friction);
- drag F_d = 0.5 rho CdA (1 - f S((u - v_crit) / w)) u |u| (Eq. 2.4 with a drag crisis as in
  Eq. 2.9/2.10, S(z) = (1 + tanh(z / 2)) / 2, w = 1 m/s; ``drag_drop``, ``v_crit``:
  reynolds_drag) on the air speed u = v + w_wind;
- outside the library: ``wind`` (head_wind: a constant head wind w_wind [m/s]), ``patch`` on
  ``patch_windows`` (snow_patch: mu (1 + a) on stretches of time, as the piecewise mu of Tab. 6.2),
  ``gust`` on ``gust_window`` (gust: CdA (1 + a) for a while); the integration restarts at the jumps.

Noise kinds: :mod:`analysis.diagnosis.benchmark_noise` (the "noise kind" column of docs/diagnosis.md;
numpy only, no model code).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from ..diagnosis.benchmark_noise import NOISE_KINDS, series_noise  # noqa: F401  (re-exported)

G = 9.806            # m/s^2 (the case default, docs/cases.md)
CRISIS_WIDTH = 1.0   # m/s


@dataclass(frozen=True)
class PlainRun:
    """A straight run or a traverse and the truth of its point mass (SI units)."""

    kind: str                                   # "straight_run" or "traverse"
    sigma: float                                # s (photocell times) or m (positions)
    mu: float = 0.02
    cda: float = 0.3                            # m^2
    v0: float = 2.0                             # m/s
    mass: float = 88.0                          # kg
    air_density: float = 1.05                   # kg/m^3
    # straight run
    length: float = 340.0                       # m, horizontal
    slope_start_deg: float = 20.0
    slope_end_deg: float = 6.0
    slope_centre: float = 170.0                 # m, where the slope angle is halfway
    slope_width: float = 40.0                   # m, of the logistic step
    photocells: tuple[float, ...] = field(default_factory=lambda: tuple(np.linspace(14.0, 330.0, 24).tolist()))
    table_spacing: float = 2.0                  # m, the case's profile table
    # traverse
    slope_deg: float = 25.0
    traverse_deg: float = 30.0
    duration: float = 6.0                       # s
    rate: float = 50.0                          # Hz

    # -- the fall-line profile (straight run) ------------------------------------------
    def slope_angle(self, x):
        """Downhill slope angle [rad] at x (positive downhill)."""
        z = (np.asarray(x, dtype=float) - self.slope_centre) / self.slope_width
        step = 0.5 * (1.0 + np.tanh(0.5 * z))
        return np.radians(self.slope_start_deg + (self.slope_end_deg - self.slope_start_deg) * step)

    def dh(self, x):
        """h'(x) = tan(alpha) (alpha < 0 downhill, Eq. 2.18) and h''(x)."""
        theta = self.slope_angle(x)
        z = (np.asarray(x, dtype=float) - self.slope_centre) / self.slope_width
        step = 0.5 * (1.0 + np.tanh(0.5 * z))
        dtheta = math.radians(self.slope_end_deg - self.slope_start_deg) * step * (1.0 - step) / self.slope_width
        return -np.tan(theta), -dtheta / np.cos(theta) ** 2

    def profile_table(self) -> tuple[np.ndarray, np.ndarray]:
        """(x, z) every ``table_spacing`` m, z = h(x) integrated by Simpson's rule on a 1 cm grid."""
        n = int(round(self.length / self.table_spacing))
        fine = np.linspace(0.0, self.length, 100 * n + 1)
        h1, _ = self.dh(fine)
        dx = fine[1] - fine[0]
        # cumulative Simpson over pairs of 1 cm steps (exact for cubics)
        z = np.zeros(fine.size)
        z[2::2] = np.cumsum(dx / 3.0 * (h1[0:-2:2] + 4.0 * h1[1:-1:2] + h1[2::2]))
        x = fine[::100]
        zt = z[::100]
        return x, zt - zt[-1]


# -- the truth's force laws, written out from the thesis's equations --------------------------
#: the library's effects (analysis/pointmass/effects.py, docs/cases.md) and the keys of a truth dict
LIBRARY_KEYS = {"velocity_friction": ("mu1",), "reynolds_drag": ("drag_drop", "v_crit"),
                "load_friction": ("load_n",)}
#: effects no library effect has, and their keys: a constant head wind w [m/s] (drag on the air speed
#: v + w), a patch of other snow (mu (1 + a) on time windows [s]), a gust (CdA (1 + a) on a time window [s])
OUTSIDE_KEYS = {"head_wind": ("wind",), "snow_patch": ("patch", "patch_windows"), "gust": ("gust", "gust_window")}
PATCHES = ((0.2, 0.35), (0.65, 0.8))   # snow_patch: fractions of the run's duration
GUST = ((0.4, 0.6),)                   # gust: fraction of the run's duration


def _inside(t: float, windows) -> bool:
    return any(a <= t < b for a, b in windows)


def friction_coefficient(run: PlainRun, v, truth: dict, t: float = 0.0, load: float = 1.0):
    """mu_eff = mu (1 + a on a snow patch) + mu1 v (Eq. 2.3), times (N / (m g))^(n - 1) (Eq. 2.1 with a load
    exponent n; ``load`` = N / (m g)); ``t`` [s] a time inside the current stretch of constant snow."""
    mu = run.mu * (1.0 + truth.get("patch", 0.0) if _inside(t, truth.get("patch_windows", ())) else 1.0)
    mu = mu + truth.get("mu1", 0.0) * v
    n = truth.get("load_n", 1.0)
    return mu if n == 1.0 or load <= 0.0 else mu * load ** (n - 1.0)


def drag_area(run: PlainRun, v, truth: dict, t: float = 0.0):
    """CdA (1 - f S((u - v_crit) / w)) (1 + a in a gust): a smooth drag crisis of depth f (Eq. 2.9/2.10) at
    the air speed u; ``t`` [s] a time inside the current stretch."""
    cda = run.cda * (1.0 + truth.get("gust", 0.0) if _inside(t, truth.get("gust_window", ())) else 1.0)
    f = truth.get("drag_drop", 0.0)
    if f == 0.0:
        return cda
    s = 0.5 * (1.0 + math.tanh(0.5 * (v - truth["v_crit"]) / CRISIS_WIDTH))
    return cda * (1.0 - f * s)


def drag_force(run: PlainRun, v, truth: dict, t: float = 0.0):
    """F_d = 1/2 rho CdA_eff u |u| (Eq. 2.4), u = v + w the air speed against a head wind w."""
    u = v + truth.get("wind", 0.0)
    return 0.5 * run.air_density * drag_area(run, u, truth, t) * u * abs(u)


def breaks_of(truth: dict) -> list[float]:
    """The times [s] where the snow or the drag area jump (the integration restarts there)."""
    return sorted({b for w in truth.get("patch_windows", ()) + truth.get("gust_window", ()) for b in w})


def _piecewise(make_rhs, y0, t_end, breaks, *, events=(), t_eval=None):
    """solve_ivp stretch by stretch between the jumps of ``breaks``; ``make_rhs(tw)`` is the right-hand side
    of the stretch that contains the time tw.  Returns (t, y at t_eval, event times per event)."""
    edges = [0.0] + [b for b in breaks if 0.0 < b < t_end] + [t_end]
    y = np.asarray(y0, dtype=float)
    hits = [[] for _ in events]
    out_t, out_y = [], []
    for k, (a, b) in enumerate(zip(edges[:-1], edges[1:])):
        te = None
        if t_eval is not None:
            last = k == len(edges) - 2
            te = t_eval[(t_eval >= a) & ((t_eval <= b) if last else (t_eval < b))]
        # the stretch's end is kept among the output times: the next stretch starts from it
        sol = solve_ivp(make_rhs(0.5 * (a + b)), (a, b), y, events=list(events) or None,
                        t_eval=None if te is None else np.append(te, b) if not te.size or te[-1] < b else te, rtol=1e-12, atol=1e-12, method="DOP853")
        if sol.status == -1:
            raise RuntimeError(f"plain point-mass integration failed: {sol.message}")
        for h, found in zip(hits, sol.t_events or []):
            h.extend(found.tolist())
        if te is not None:
            out_t.append(sol.t[:te.size])
            out_y.append(sol.y[:, :te.size])
        if sol.status == 1:        # a terminal event
            break
        y = sol.y[:, -1]
    t = np.concatenate(out_t) if out_t else np.zeros(0)
    return t, (np.concatenate(out_y, axis=1) if out_y else np.zeros((len(y), 0))), hits


def _straight_rhs(run: PlainRun, truth: dict, tw: float = 0.0):
    m = run.mass

    def rhs(t, y):
        x, v = y
        h1, h2 = run.dh(x)
        c = 1.0 / math.sqrt(1.0 + h1 * h1)            # cos(alpha)
        s = h1 * c                                     # sin(alpha), < 0 downhill
        kappa = h2 * c ** 3
        normal = m * (G * c + kappa * v * v)
        friction = friction_coefficient(run, v, truth, tw, normal / (m * G)) * normal
        return [v * c, -G * s - (friction + drag_force(run, v, truth, tw)) / m]
    return rhs


def straight_run_times(run: PlainRun, truth: dict | None = None) -> np.ndarray:
    """Exact photocell times [s] of the truth (mu, cda, v0 of ``run``, effects in ``truth``)."""
    truth = dict(truth or {})
    events = []
    for xc in run.photocells:
        ev = (lambda xc: lambda t, y: y[0] - xc)(xc)
        ev.direction = 1.0
        events.append(ev)
    stop = lambda t, y: y[1] - 0.05  # noqa: E731  (the skier stops: no crossing follows)
    stop.terminal = True
    _, _, hits = _piecewise(lambda tw: _straight_rhs(run, truth, tw), [0.0, run.v0], 600.0, breaks_of(truth),
                            events=events + [stop])
    times = []
    for xc, te in zip(run.photocells, hits[:-1]):
        if not te:
            raise ValueError(f"the skier does not reach the photocell at x = {xc} m")
        times.append(float(te[0]))
    return np.asarray(times)


def _traverse_terms(run: PlainRun):
    """(downhill pull along the traverse [m/s^2], N / m [m/s^2]) of Eq. 2.22 on the plane."""
    slope, trav = math.radians(run.slope_deg), math.radians(run.traverse_deg)
    return G * math.sin(slope) * math.cos(trav), G * math.cos(slope)


def traverse_positions(run: PlainRun, truth: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(t, s): exact positions [m] along the traverse at the frame times (Eq. 2.22)."""
    truth = dict(truth or {})
    a_slope, n_over_m = _traverse_terms(run)
    load = n_over_m / G

    def make_rhs(tw):
        def rhs(t, y):
            v = y[1]
            return [v, a_slope - friction_coefficient(run, v, truth, tw, load) * n_over_m
                    - drag_force(run, v, truth, tw) / run.mass]
        return rhs

    t = np.arange(int(round(run.duration * run.rate)) + 1) / run.rate
    tt, y, _ = _piecewise(make_rhs, [0.0, run.v0], float(t[-1]), breaks_of(truth), t_eval=t)
    if tt.size != t.size:
        raise RuntimeError("traverse integration did not reach the last frame")
    return t, y[0]


def _riccati(a: float, b: float, u0: float, t):
    """(integral of u, u) over t >= 0 of u' = a + b u^2, a > 0 > b: u = u_inf tanh(c t + phi) below the
    terminal speed u_inf = sqrt(-a / b), u_inf coth(c t + phi) above it, c = sqrt(-a b)."""
    u_inf, c = math.sqrt(a / -b), math.sqrt(-a * b)
    t = np.asarray(t, dtype=float)
    if u0 < u_inf:
        phi = math.atanh(u0 / u_inf)
        return (np.log(np.cosh(c * t + phi)) - math.log(math.cosh(phi))) / -b, u_inf * np.tanh(c * t + phi)
    phi = math.atanh(u_inf / u0)        # coth(phi) = u0 / u_inf
    return (np.log(np.sinh(c * t + phi)) - math.log(math.sinh(phi))) / -b, u_inf / np.tanh(c * t + phi)


def traverse_closed_form(run: PlainRun, t, truth: dict | None = None) -> np.ndarray:
    """s(t) of Eq. 2.22 in closed form for the effects that keep s'' quadratic in v = s' on each stretch
    (mu1, load_n, wind, patch, gust; not a drag crisis; v + w > 0): s'' = A + B v + C v^2 with
    A = g sin(slope) cos(traverse) - mu L g cos(slope) - k w^2, B = -mu1 L g cos(slope) - 2 k w, C = -k,
    L = cos(slope)^(n-1), k = rho CdA / (2 m); u = v + B / (2 C) obeys u' = (A - B^2 / (4 C)) + C u^2
    (:func:`_riccati`), restarted at every jump of the snow or the drag area."""
    truth = dict(truth or {})
    if truth.get("drag_drop", 0.0):
        raise ValueError("a drag crisis has no closed form")
    pull, n_over_m = _traverse_terms(run)
    load = (n_over_m / G) ** (truth.get("load_n", 1.0) - 1.0)
    w, mu1 = truth.get("wind", 0.0), truth.get("mu1", 0.0)
    t = np.asarray(t, dtype=float)
    out = np.empty_like(t)
    edges = [0.0] + [b for b in breaks_of(truth) if 0.0 < b < t[-1]] + [math.inf]
    s0, v0 = 0.0, run.v0
    for a_, b_ in zip(edges[:-1], edges[1:]):
        tw = a_ + 0.5 * (min(b_, t[-1] + 1.0) - a_)
        mu = friction_coefficient(run, 0.0, {k: v for k, v in truth.items() if k != "mu1"}, tw)  # mu (1 + a)
        k = 0.5 * run.air_density * drag_area(run, 0.0, truth, tw) / run.mass
        A = pull - mu * load * n_over_m - k * w * w
        B = -mu1 * load * n_over_m - 2.0 * k * w
        C = -k
        shift = B / (2.0 * C)
        sel = (t >= a_) & (t < b_)
        integral, u = _riccati(A - B * B / (4.0 * C), C, v0 + shift, np.concatenate([t[sel] - a_, [b_ - a_]])
                               if math.isfinite(b_) else t[sel] - a_)
        out[sel] = s0 + integral[:sel.sum()] - shift * (t[sel] - a_)
        if math.isfinite(b_):
            s0, v0 = s0 + integral[-1] - shift * (b_ - a_), u[-1] - shift
    return out


def duration_of(run: PlainRun) -> float:
    """The duration [s] of the run without effects: the last photocell time, or the filmed time."""
    return float(straight_run_times(run)[-1]) if run.kind == "straight_run" else float(run.duration)


def effect_truth(run: PlainRun, effect: str | None, value: float, *, v_crit: float | None = None) -> dict:
    """The truth dict of one hidden effect at ``value`` (its first parameter: mu1 [s/m], drag_drop, load_n,
    wind [m/s], the patch's or the gust's fraction a); snow patches and the gust on the fractions
    :data:`PATCHES` and :data:`GUST` of the run's duration without effects."""
    if effect is None:
        return {}
    if effect == "velocity_friction":
        return {"mu1": value}
    if effect == "reynolds_drag":
        return {"drag_drop": value, "v_crit": float(v_crit if v_crit is not None else V_CRIT[run.kind])}
    if effect == "load_friction":
        return {"load_n": value}
    if effect == "head_wind":
        return {"wind": value}
    if effect == "snow_patch":
        T = duration_of(run)
        return {"patch": value, "patch_windows": tuple((a * T, b * T) for a, b in PATCHES)}
    if effect == "gust":
        T = duration_of(run)
        return {"gust": value, "gust_window": tuple((a * T, b * T) for a, b in GUST)}
    raise ValueError(f"unknown effect '{effect}'; known: {sorted(LIBRARY_KEYS) + sorted(OUTSIDE_KEYS)}")


#: critical speed of a hidden drag crisis [m/s], inside the speeds of each kind's run (2-27 m/s on the
#: straight run, 0.6-22 m/s in the 10 s traverse: a crisis in the 6 s traverse, 0.6-16 m/s, is absorbed by
#: CdA and mu to below 2 sigma at any depth)
V_CRIT = {"straight_run": 18.0, "traverse": 16.0}


def _noise(kind, n, sigma, rng):
    return (np.zeros(n), []) if kind is None else series_noise(kind, n, sigma, rng)


def _text(value) -> str:
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_text(v) for v in value) + "]"
    return f"{value:.4g}"


def write_plain_case(folder, run: PlainRun, truth: dict | None = None, *, noise_kind: str | None = "white",
                     seed: int = 0, overwrite: bool = False):
    """Write a straight_run or traverse case folder (docs/cases.md) of the truth plus noise; returns
    the folder.  case.toml declares ``run.sigma`` whatever the noise kind; ``noise_kind=None``: the
    noise-free data (the strength of an effect: the base model's misfit to them)."""
    from ..cases import write_case

    rng = np.random.default_rng(seed)
    truth = dict(truth or {})
    hidden = ", ".join(f"{k} = {_text(v)}" for k, v in truth.items()) or "none"
    known = {"mass": run.mass, "air_density": run.air_density}
    if run.kind == "straight_run":
        exact = straight_run_times(run, truth)
        e, outliers = _noise(noise_kind, exact.size, run.sigma, rng)
        data = exact + e
        if np.any(np.diff(data) <= 0):
            raise ValueError("noise made the photocell times non-increasing; use another random seed")
        x, z = run.profile_table()
        tables = {"profile": {"x": x.tolist(), "z": z.tolist()},
                  "times": {"x": list(run.photocells), "t": data.tolist()}}
        noise_key = {"sigma_t": run.sigma}
    elif run.kind == "traverse":
        t, exact = traverse_positions(run, truth)
        e, outliers = _noise(noise_kind, exact.size, run.sigma, rng)
        tables = {"positions": {"t": t.tolist(), "s": (exact + e).tolist()}}
        known.update(slope_deg=run.slope_deg, traverse_deg=run.traverse_deg)
        noise_key = {"sigma_s": run.sigma}
    else:
        raise ValueError(f"kind must be 'straight_run' or 'traverse', got {run.kind!r}")
    comments = [f"SYNTHETIC DATA (analysis.pointmass.independent, seed {seed}): plain point-mass ODE, "
                f"mu {run.mu:g}, CdA {run.cda:g} m^2, v0 {run.v0:g} m/s; hidden: {hidden}; {noise_kind or 'no'} noise"
                + (f", outliers at rows {[k + 1 for k in outliers]}" if outliers else "")]
    return write_case(folder, run.kind, tables, known=known, noise=noise_key, comments=comments,
                      title=f"SYNTHETIC {run.kind} (plain ODE): hidden {hidden}, {noise_kind or 'no'} noise",
                      overwrite=overwrite)


RUNS = {
    "straight_run": PlainRun("straight_run", sigma=1e-4),
    "traverse": PlainRun("traverse", sigma=0.02, mu=0.064, cda=0.65, v0=0.6),
    # filmed for 10 s: 0.6 -> 22 m/s, long below and long above a drag crisis near 8 m/s, so that a
    # friction growing with speed and a drop of the drag area part (the two-effect cases)
    "long_traverse": PlainRun("traverse", sigma=0.02, mu=0.064, cda=0.65, v0=0.6, duration=10.0, rate=25.0),
}
