"""Nonlinear snow from the penetration tests of abstract 6.5: p = a + b e.

a = c1 beta + c2 H + c3 beta^2 H and b = c4 H, with the edge angle beta of the
tool (the ski) and the snow hardness H.  The seed's coefficients (10 %
confidence) are c1 = 0.45 +- 0.14, c2 = 0.06 +- 0.02, c3 = 0.20 +- 0.07,
c4 = 0.45 +- 0.18; the units are those of the penetration-test fit (see
``analysis.material`` and docs/material.md): here the law is held in SI, a [Pa]
and b [Pa/m].
"""
from __future__ import annotations

import numpy as np

from .base import SnowLaw, check_positive


class NonlinearSnow(SnowLaw):
    """p = a + b e for e > 0, zero otherwise (abstract 6.5); a [Pa], b [Pa/m].

    The threshold a makes the pressure jump at first contact.  ``ramp`` [m]
    spreads that jump linearly over a small penetration (default 0.1 mm), a
    numerical regularization that keeps the line load of a flat ski continuous;
    ``ramp=0`` gives the law as printed.
    """

    name = "nonlinear"
    quadrature_points = 2

    def __init__(self, a: float, b: float, *, ramp: float = 1e-4):
        self.a = float(a)
        if not (self.a >= 0 and np.isfinite(self.a)):
            raise ValueError(f"NonlinearSnow: a must be >= 0, got {a}")
        self.b = check_positive("b", b, "NonlinearSnow")
        self.ramp = float(ramp)
        if self.ramp < 0:
            raise ValueError(f"NonlinearSnow: ramp must be >= 0, got {ramp}")

    @classmethod
    def from_coefficients(cls, c1: float, c2: float, c3: float, c4: float, *,
                          hardness: float, edge_angle: float, ramp: float = 1e-4) -> "NonlinearSnow":
        """From the seed's regression (abstract 6.5), all arguments in consistent SI units:
        hardness H [N/m^3], edge angle beta [rad], c1 [Pa/rad], c2 [m], c3 [m/rad^2], c4 [-]."""
        a = c1 * edge_angle + c2 * hardness + c3 * edge_angle ** 2 * hardness
        return cls(a=a, b=c4 * hardness, ramp=ramp)

    def pressure(self, e, state=None):
        e = np.asarray(e, dtype=float)
        inside = e > 0
        if self.ramp > 0:
            s = np.clip(e / self.ramp, 0.0, 1.0)
            ds = np.where((e > 0) & (e < self.ramp), 1.0 / self.ramp, 0.0)
        else:
            s, ds = inside.astype(float), np.zeros_like(e)
        p = np.where(inside, self.a * s + self.b * e, 0.0)
        dp = np.where(inside, self.a * ds + self.b, 0.0)
        return p, dp

    def breakpoints(self):
        return (self.ramp,) if self.ramp > 0 else ()

    def contact_pressure(self, state=None):
        return 0.0 if self.ramp > 0 else self.a

    def parameters(self):
        return {"a": self.a, "b": self.b, "ramp": self.ramp}
