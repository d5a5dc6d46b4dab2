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
  cos(slope); without effects also in closed form (:func:`traverse_closed_form`, the check of the
  integration).

Friction F_f = (mu + mu1 v) N (Eq. 2.1, 2.3); drag F_d = 0.5 rho CdA (1 - f S((v - v_crit) / w)) v^2
(Eq. 2.4 with a drag crisis as in Eq. 2.9/2.10, S(z) = (1 + tanh(z / 2)) / 2, w = 1 m/s).  Both are
written out below from the equations, not taken from :mod:`.forces`.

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


def friction_coefficient(run: PlainRun, v, truth: dict):
    """mu + mu1 v (Eq. 2.3)."""
    return run.mu + truth.get("mu1", 0.0) * v


def drag_area(run: PlainRun, v, truth: dict):
    """CdA (1 - f S((v - v_crit) / w)): a smooth drag crisis of depth f (Eq. 2.9/2.10)."""
    f = truth.get("drag_drop", 0.0)
    if f == 0.0:
        return run.cda
    s = 0.5 * (1.0 + math.tanh(0.5 * (v - truth["v_crit"]) / CRISIS_WIDTH))
    return run.cda * (1.0 - f * s)


def _straight_rhs(run: PlainRun, truth: dict):
    m, rho = run.mass, run.air_density

    def rhs(t, y):
        x, v = y
        h1, h2 = run.dh(x)
        c = 1.0 / math.sqrt(1.0 + h1 * h1)            # cos(alpha)
        s = h1 * c                                     # sin(alpha), < 0 downhill
        kappa = h2 * c ** 3
        normal = m * (G * c + kappa * v * v)
        friction = friction_coefficient(run, v, truth) * normal
        drag = 0.5 * rho * drag_area(run, v, truth) * v * v
        return [v * c, -G * s - (friction + drag) / m]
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
    sol = solve_ivp(_straight_rhs(run, truth), (0.0, 600.0), [0.0, run.v0], events=events + [stop],
                    rtol=1e-12, atol=1e-12, method="DOP853")
    times = []
    for xc, te in zip(run.photocells, sol.t_events[:-1]):
        if te.size == 0:
            raise ValueError(f"the skier does not reach the photocell at x = {xc} m")
        times.append(float(te[0]))
    return np.asarray(times)


def traverse_positions(run: PlainRun, truth: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(t, s): exact positions [m] along the traverse at the frame times (Eq. 2.22)."""
    truth = dict(truth or {})
    a_slope = G * math.sin(math.radians(run.slope_deg)) * math.cos(math.radians(run.traverse_deg))
    n_over_m = G * math.cos(math.radians(run.slope_deg))
    k = 0.5 * run.air_density / run.mass

    def rhs(t, y):
        v = y[1]
        return [v, a_slope - friction_coefficient(run, v, truth) * n_over_m - k * drag_area(run, v, truth) * v * v]

    t = np.arange(int(round(run.duration * run.rate)) + 1) / run.rate
    sol = solve_ivp(rhs, (0.0, float(t[-1])), [0.0, run.v0], t_eval=t, rtol=1e-12, atol=1e-12, method="DOP853")
    if not sol.success:
        raise RuntimeError(f"traverse integration failed: {sol.message}")
    return t, sol.y[0]


def traverse_closed_form(run: PlainRun, t) -> np.ndarray:
    """s(t) of Eq. 2.22 without effects: s'' = a + b s'^2, a > 0 > b, v0 below the terminal speed:
    s = ln(cosh(c t + phi0) / cosh(phi0)) / (-b), c = sqrt(-a b), phi0 = artanh(v0 / v_inf)."""
    a = G * (math.sin(math.radians(run.slope_deg)) * math.cos(math.radians(run.traverse_deg))
             - run.mu * math.cos(math.radians(run.slope_deg)))
    b = -0.5 * run.air_density * run.cda / run.mass
    v_inf = math.sqrt(a / -b)
    c = math.sqrt(-a * b)
    phi0 = math.atanh(run.v0 / v_inf)
    t = np.asarray(t, dtype=float)
    return (np.log(np.cosh(c * t + phi0)) - math.log(math.cosh(phi0))) / -b


def write_plain_case(folder, run: PlainRun, truth: dict | None = None, *, noise_kind: str = "white",
                     seed: int = 0, overwrite: bool = False):
    """Write a straight_run or traverse case folder (docs/cases.md) of the truth plus noise; returns
    the folder.  case.toml declares ``run.sigma`` whatever the noise kind."""
    from ..cases import write_case

    rng = np.random.default_rng(seed)
    truth = dict(truth or {})
    hidden = ", ".join(f"{k} = {v:g}" for k, v in truth.items()) or "none"
    known = {"mass": run.mass, "air_density": run.air_density}
    if run.kind == "straight_run":
        exact = straight_run_times(run, truth)
        e, outliers = series_noise(noise_kind, exact.size, run.sigma, rng)
        data = exact + e
        if np.any(np.diff(data) <= 0):
            raise ValueError("noise made the photocell times non-increasing; use another random seed")
        x, z = run.profile_table()
        tables = {"profile": {"x": x.tolist(), "z": z.tolist()},
                  "times": {"x": list(run.photocells), "t": data.tolist()}}
        noise_key = {"sigma_t": run.sigma}
    elif run.kind == "traverse":
        t, exact = traverse_positions(run, truth)
        e, outliers = series_noise(noise_kind, exact.size, run.sigma, rng)
        tables = {"positions": {"t": t.tolist(), "s": (exact + e).tolist()}}
        known.update(slope_deg=run.slope_deg, traverse_deg=run.traverse_deg)
        noise_key = {"sigma_s": run.sigma}
    else:
        raise ValueError(f"kind must be 'straight_run' or 'traverse', got {run.kind!r}")
    comments = [f"SYNTHETIC DATA (analysis.pointmass.independent, seed {seed}): plain point-mass ODE, "
                f"mu {run.mu:g}, CdA {run.cda:g} m^2, v0 {run.v0:g} m/s; hidden: {hidden}; {noise_kind} noise"
                + (f", outliers at rows {[k + 1 for k in outliers]}" if outliers else "")]
    return write_case(folder, run.kind, tables, known=known, noise=noise_key, comments=comments,
                      title=f"SYNTHETIC {run.kind} (plain ODE): hidden {hidden}, {noise_kind} noise",
                      overwrite=overwrite)


RUNS = {
    "straight_run": PlainRun("straight_run", sigma=1e-4),
    "traverse": PlainRun("traverse", sigma=0.02, mu=0.064, cda=0.65, v0=0.6),
    # filmed for 10 s: 0.6 -> 22 m/s, long below and long above a drag crisis near 8 m/s, so that a
    # friction growing with speed and a drop of the drag area part (the two-effect cases)
    "long_traverse": PlainRun("traverse", sigma=0.02, mu=0.064, cda=0.65, v0=0.6, duration=10.0, rate=25.0),
}
