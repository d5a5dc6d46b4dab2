"""Forces of a carved turn on a monoski (Mössner Eq. 4.1-4.4, 5.10, 5.11, 5.13).

Only gravity and the centrifugal force act (no friction, air drag, or forces
the skier generates).  With mass m, speed v, turn radius r, slope alpha and
traverse angle beta (between the ski's direction and the horizontal; 0 at the
start of a turn, 90 deg in the fall line, 180 deg at its end):

    N = m g cos(alpha)                                  (4.2, 5.10)
    L = m v^2 / r - m g sin(alpha) cos(beta)            (4.1, 5.10)
    T = R = sqrt(N^2 + L^2)                             (4.3, 5.13)
    tan(phi) = L / N                                    (5.11)

phi is the edging angle of the limiting case without angulation: the resultant
points at the loaded edge and acts normal to the running surface, so the skier's
inward lean is chi = pi/2 - phi.  SI units, angles in radians.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..constants import G
from ._checks import angle_array, nonnegative_array, positive_array

G_SEED = G
"""Gravitational acceleration used throughout the thesis [m/s^2] (Sec. 5.2)."""


@dataclass(frozen=True)
class TurnForces:
    """What the skier exerts on the snow in a carved turn [N, rad]."""

    normal: np.ndarray | float      # N, Eq. 5.10 / 4.2
    lateral: np.ndarray | float     # L, Eq. 5.10 / 4.1
    total: np.ndarray | float       # T = F_z, Eq. 5.13 / 4.3
    edge_angle: np.ndarray | float  # phi = atan(L / N), Eq. 5.11

    @property
    def edge_angle_deg(self):
        return np.degrees(self.edge_angle)

    @property
    def inner_lean(self):
        """The skier's inward lean chi = pi/2 - phi, tan(chi) = N / L [rad] (Sec. 4.2.3, 5.2)."""
        return np.pi / 2 - self.edge_angle


def _out(a):
    a = np.asarray(a, dtype=float)
    return float(a) if a.ndim == 0 else a


def normal_force(mass, slope, g: float = G_SEED):
    """N = m g cos(alpha) [N] (Eq. 4.2, 5.10)."""
    m = positive_array(mass, "mass")
    alpha = angle_array(slope, "slope", lower=0.0, upper=np.pi / 2)
    return _out(m * g * np.cos(alpha))


def lateral_force(mass, speed, radius, slope, traverse, g: float = G_SEED):
    """L = m v^2 / r - m g sin(alpha) cos(beta) [N] (Eq. 4.1, 5.10)."""
    m = positive_array(mass, "mass")
    v = nonnegative_array(speed, "speed")
    r = positive_array(radius, "radius")
    alpha = angle_array(slope, "slope", lower=0.0, upper=np.pi / 2)
    beta = angle_array(traverse, "traverse", lower=0.0, upper=np.pi)
    return _out(m * v ** 2 / r - m * g * np.sin(alpha) * np.cos(beta))


def turn_forces(mass, speed, radius, slope, traverse, g: float = G_SEED) -> TurnForces:
    """N, L, T and the edging angle phi of a carved turn of radius ``radius``
    (Eq. 4.1-4.3, 5.10, 5.11, 5.13); arrays broadcast."""
    N = np.asarray(normal_force(mass, slope, g))
    L = np.asarray(lateral_force(mass, speed, radius, slope, traverse, g))
    N = np.broadcast_to(N, np.broadcast(N, L).shape)
    return TurnForces(normal=_out(N), lateral=_out(L), total=_out(np.hypot(N, L)),
                      edge_angle=_out(np.arctan2(L, N)))


def lateral_to_normal_ratio(speed, radius, slope, traverse, g: float = G_SEED):
    """L / N = v^2 / (g r cos(alpha)) - tan(alpha) cos(beta), the left side of Eq. 4.4."""
    v = nonnegative_array(speed, "speed")
    r = positive_array(radius, "radius")
    alpha = angle_array(slope, "slope", lower=0.0, upper=np.pi / 2 - 1e-12)
    beta = angle_array(traverse, "traverse", lower=0.0, upper=np.pi)
    return _out(v ** 2 / (g * r * np.cos(alpha)) - np.tan(alpha) * np.cos(beta))


def sideslips(speed, radius, slope, traverse, edge_angle, g: float = G_SEED):
    """True where the ski slips sideways: L cos(theta) > N sin(theta), i.e.
    v^2 / (g r cos(alpha)) - tan(alpha) cos(beta) > tan(theta) (Eq. 4.4)."""
    theta = angle_array(edge_angle, "edge_angle", lower=0.0, upper=np.pi / 2)
    slips = np.asarray(lateral_to_normal_ratio(speed, radius, slope, traverse, g)) > np.tan(theta)
    return bool(slips) if slips.ndim == 0 else slips
