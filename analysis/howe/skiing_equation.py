"""The skiing equation: the radius of a carved turn in equilibrium (Mössner Eq. 4.11, 4.12 = 5.12).

Eliminating the edging angle phi between Howe's hard-snow radius r = R cos(phi)
(Eq. 5.3) and the equilibrium tan(phi) = L / N (Eq. 5.11, forces of Eq. 5.10)
gives r^2 (N^2 + L^2) = R^2 N^2, i.e. the quadratic

    a r^2 + b r + c = 0,   a = cos^2(alpha) + sin^2(alpha) cos^2(beta),
                           b = -2 (v^2 / g) sin(alpha) cos(beta),
                           c = v^4 / g^2 - R^2 cos^2(alpha)             (5.12 = 4.12)

Which root.  Along phi in [0, pi/2) the speed that carves r = R cos(phi) is
v^2 = g R (A cos(phi) + B sin(phi)) with A = sin(alpha) cos(beta), B = cos(alpha).
Where this rises with phi (faster -> more edge -> tighter turn) lies the physical
branch, connected to slow skiing; it is always the larger root
r = (-b + sqrt(b^2 - 4 a c)) / (2 a).  When c < 0 (v^2 < g R cos(alpha)) it is the
only positive root; when c > 0 (possible in the uphill quadrant, A > 0) the
smaller positive root lies on the falling branch (phi beyond the maximum, more
speed -> less edge) and is not used.

When there is no carved turn.  The speed must lie in [v_min, v_max]:
v_min^2 = g R max(A, 0) (below it L < 0: gravity's lateral part exceeds the
centrifugal force and the ski would have to be edged the other way);
v_max^2 = g R sqrt(A^2 + B^2) for A >= 0 (the discriminant vanishes) and
g R cos(alpha) for A < 0 (phi -> 90 deg, r -> 0; both roots turn negative).
Outside that range the result says ``exists=False`` with the reason and the
limits, and carries no radius.

Eq. 4.11 adds the angulation gamma (the skier's lean minus the lower leg's lean,
Sec. 4.2.3): v^2 / (g r) - sin(alpha) cos(beta) = tan(arccos(r / r_S) - gamma) cos(alpha);
it is solved numerically on the same branch.  SI units, angles in radians.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from ._checks import angle_array, nonnegative_array, positive_array
from .forces import G_SEED


class NoCarvedTurnError(ValueError):
    """The skiing equation has no carved solution at this speed (see the message)."""


@dataclass(frozen=True)
class SkiingEquationSolution:
    """The carved-turn radius for one speed, or why there is none.

    ``radius`` [m] and ``edge_angle`` [rad] are None when ``exists`` is False;
    ``reason`` then says why.  ``min_speed`` / ``max_speed`` [m/s] bound the speeds
    with a carved solution for this ski radius, slope and traverse angle.
    ``roots`` are both roots of the quadratic 5.12 (None for Eq. 4.11 or when complex).
    """

    speed: float
    ski_radius: float
    slope: float
    traverse: float
    angulation: float
    exists: bool
    radius: float | None
    edge_angle: float | None
    min_speed: float
    max_speed: float
    reason: str = ""
    roots: tuple[float, float] | None = None

    @property
    def edge_angle_deg(self) -> float | None:
        return None if self.edge_angle is None else math.degrees(self.edge_angle)

    def require(self) -> float:
        """The radius [m]; raises :class:`NoCarvedTurnError` with the reason if there is none."""
        if not self.exists:
            raise NoCarvedTurnError(self.reason)
        return self.radius


def _inputs(speed, ski_radius, slope, traverse):
    v = float(nonnegative_array(speed, "speed"))
    R = float(positive_array(ski_radius, "ski_radius"))
    alpha = float(angle_array(slope, "slope", lower=0.0, upper=np.pi / 2 - 1e-9))
    beta = float(angle_array(traverse, "traverse", lower=0.0, upper=np.pi))
    return v, R, alpha, beta


def carving_speed_range(ski_radius, slope, traverse, g: float = G_SEED) -> tuple[float, float]:
    """(v_min, v_max) [m/s] between which Eq. 5.12 has a carved solution (no angulation)."""
    _, R, alpha, beta = _inputs(0.0, ski_radius, slope, traverse)
    A, B = math.sin(alpha) * math.cos(beta), math.cos(alpha)
    v_min = math.sqrt(g * R * max(A, 0.0))
    v_max = math.sqrt(g * R * (math.hypot(A, B) if A >= 0 else B))
    return v_min, v_max


def _no_turn_reason(v, R, v_min, v_max, equation):
    if v > v_max:
        return (f"no carved turn at v = {v:.4g} m/s on ski radius R = {R:.4g} m: {equation} has no "
                f"solution above the limiting speed v_max = {v_max:.4g} m/s (the edging angle would "
                "have to pass its maximum or reach 90 deg)")
    return (f"no carved turn at v = {v:.4g} m/s on ski radius R = {R:.4g} m: below v_min = "
            f"{v_min:.4g} m/s the lateral force L is negative (gravity's lateral part exceeds the "
            "centrifugal force), the ski would have to be edged the other way")


def solve_skiing_equation(speed, ski_radius, slope, traverse, g: float = G_SEED) -> SkiingEquationSolution:
    """Turn radius r of Eq. 5.12 (= 4.12, angulation 0) by the closed form, larger root."""
    v, R, alpha, beta = _inputs(speed, ski_radius, slope, traverse)
    ca, sa, cb = math.cos(alpha), math.sin(alpha), math.cos(beta)
    a = ca ** 2 + sa ** 2 * cb ** 2
    b = -2.0 * v ** 2 / g * sa * cb
    c = v ** 4 / g ** 2 - R ** 2 * ca ** 2
    v_min, v_max = carving_speed_range(R, alpha, beta, g)
    disc = b * b - 4.0 * a * c
    roots = None
    if disc >= 0:
        q = math.sqrt(disc)
        roots = ((-b + q) / (2 * a), (-b - q) / (2 * a))
    common = dict(speed=v, ski_radius=R, slope=alpha, traverse=beta, angulation=0.0,
                  min_speed=v_min, max_speed=v_max, roots=roots)
    if roots is not None and roots[0] > 0:
        r = roots[0]
        L_over_N = (v ** 2 / (g * r) - sa * cb) / ca
        if L_over_N >= 0:
            return SkiingEquationSolution(exists=True, radius=r, edge_angle=math.atan(L_over_N), **common)
    return SkiingEquationSolution(exists=False, radius=None, edge_angle=None,
                                  reason=_no_turn_reason(v, R, v_min, v_max, "the skiing equation (5.12)"),
                                  **common)


def solve_skiing_equation_angulation(speed, ski_radius, slope, traverse, angulation,
                                     g: float = G_SEED, *, grid: int = 2001) -> SkiingEquationSolution:
    """Turn radius r of Eq. 4.11 with angulation gamma [rad], solved numerically.

    Written in the edging angle theta = arccos(r / r_S), the speed that carves
    theta is v^2 = g r_S cos(theta) (A + B tan(theta - gamma)).  The solution is
    the smallest theta >= max(0, gamma) (L >= 0) on the rising part of this curve,
    the branch that gamma = 0 reduces to the larger root of Eq. 5.12.
    """
    v, R, alpha, beta = _inputs(speed, ski_radius, slope, traverse)
    gamma = float(angle_array(angulation, "angulation", lower=-np.pi / 2, upper=np.pi / 2))
    A, B = math.sin(alpha) * math.cos(beta), math.cos(alpha)
    lo = max(0.0, gamma)
    hi = min(np.pi / 2, np.pi / 2 + gamma)
    eps = 1e-12

    def speed2(theta):
        return g * R * np.cos(theta) * (A + B * np.tan(theta - gamma))

    thetas = np.linspace(lo, hi - eps, grid)
    values = speed2(thetas)
    rising = np.flatnonzero(np.diff(values) < 0)
    if rising.size == 0:            # rises to the upper end: unbounded for gamma < 0 (tan -> inf),
        theta_peak = hi             # g R cos(alpha) for gamma = 0 (phi -> 90 deg, not attained)
        v2_peak = math.inf if gamma < 0 else float(speed2(hi - eps))
    else:
        k = int(rising[0])
        left, right = thetas[max(k - 1, 0)], thetas[min(k + 1, grid - 1)]
        res = minimize_scalar(lambda t: -speed2(t), bounds=(left, right), method="bounded",
                              options={"xatol": 1e-13})
        theta_peak, v2_peak = float(res.x), float(-res.fun)
    v_min = math.sqrt(max(float(values[0]), 0.0))
    v_max = math.sqrt(v2_peak) if math.isfinite(v2_peak) else math.inf
    common = dict(speed=v, ski_radius=R, slope=alpha, traverse=beta, angulation=gamma,
                  min_speed=v_min, max_speed=v_max)
    if not (values[0] <= v ** 2 <= v2_peak):
        return SkiingEquationSolution(exists=False, radius=None, edge_angle=None,
                                      reason=_no_turn_reason(v, R, v_min, v_max, "Eq. 4.11"), **common)
    upper = min(theta_peak, hi - eps)
    if v ** 2 == values[0]:
        theta = lo
    else:
        theta = brentq(lambda t: speed2(t) - v ** 2, lo, upper, xtol=1e-14, rtol=1e-14)
    return SkiingEquationSolution(exists=True, radius=R * math.cos(theta), edge_angle=theta, **common)
