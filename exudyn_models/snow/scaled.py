"""A snow law scaled in stiffness, p = s p_law(e): the homotopy of the static solver on hard snow
and the sensitivity of a turn to the snow's stiffness (Eq. 5.6).

Newton's method from the rigid ski fails on hard snow (k of about 4e8 N/m^3 and
more; the thesis gives 5e6 to 1e11 N/m^3 as reasonable, Mössner Sec. 5.2, and
the penetration tests of abstract 6.5 reach 70 N/mm^3): the first step bends
the edged ski far into a snow that carries its load within a millimetre, and
the sections roll over the edge.  :func:`~exudyn_models.solvers.solve_static`
therefore solves on the same law made softer, ``ScaledSnow(law, s)`` with
s < 1, and raises s to 1 step by step, each solve starting from the last.
Only the last solve (on the law itself) is a result.
"""
from __future__ import annotations

import numpy as np

from .base import SnowLaw, check_positive

#: Penetration [m] at which :func:`secant_stiffness` measures a law: a centimetre, the
#: order of a ski's penetration into the soft snow of Sec. 5.2 (k = 6.25e6 N/m^3).
SECANT_DEPTH = 0.01


class ScaledSnow(SnowLaw):
    """``law`` with its pressure multiplied by ``scale`` (memoryless laws only)."""

    def __init__(self, law: SnowLaw, scale: float):
        if law.has_memory:
            raise ValueError(f"ScaledSnow: {law.describe()} has memory; only memoryless laws can be scaled")
        self.law = law
        self.scale = check_positive("scale", scale, "ScaledSnow")
        self.two_sided = law.two_sided
        self.linear = law.linear
        self.quadrature_points = law.quadrature_points
        self.name = f"{law.name} x {self.scale:.3g}"

    def pressure(self, e, state=None):
        p, dp = self.law.pressure(e, state)
        return self.scale * p, self.scale * dp

    def contact_pressure(self, state=None) -> float:
        return self.scale * self.law.contact_pressure(state)

    def at_edge_angle(self, edge_angle: float) -> "ScaledSnow":
        inner = self.law.at_edge_angle(edge_angle)
        return self if inner is self.law else ScaledSnow(inner, self.scale)

    def breakpoints(self):
        return self.law.breakpoints()

    def stiffness(self) -> float:
        return self.scale * self.law.stiffness()

    def parameters(self):
        return {**self.law.parameters(), "scale": self.scale}

    def describe(self) -> str:
        return f"ScaledSnow({self.law.describe()}, scale={self.scale:.4g})"


def secant_stiffness(law: SnowLaw, depth: float = SECANT_DEPTH) -> float:
    """p(depth) / depth [N/m^3] of a memoryless law: its stiffness at a soft snow's penetration."""
    p, _ = law.pressure(np.array([depth]))
    return float(p[0]) / depth
