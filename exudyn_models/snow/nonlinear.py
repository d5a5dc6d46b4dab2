"""Nonlinear snow from the penetration tests of abstract 6.5: p = a + b e.

a = c1 beta + c2 H + c3 beta^2 H and b = c4 H, with the edge angle beta of the
tool (the ski) and the snow hardness H.  The thesis's coefficients (10 %
confidence) are c1 = 0.45 +- 0.14, c2 = 0.06 +- 0.02, c3 = 0.20 +- 0.07,
c4 = 0.45 +- 0.18; the units are those of the penetration-test fit (see
``analysis.material`` and docs/material.md): here the law is held in SI, a [Pa]
and b [Pa/m].
"""
from __future__ import annotations


from analysis.knobs import Knob

from .base import SnowLaw
from .elastic import SOFT_SNOW
from .registry import register_snow_law

THRESHOLD = Knob("a", 2.0e4, "Pa", lower=0.0, description="threshold pressure at first contact",
                 reference="Mössner, abstract 6.5")
SLOPE = Knob("b", SOFT_SNOW, "Pa/m", lower=0.0, closed="right", description="stiffness beyond the threshold",
             reference="Mössner, abstract 6.5")
RAMP = Knob("ramp", 1e-4, "m", lower=0.0, description="penetration over which the threshold is spread "
            "(numerical; 0: the law as printed)", reference="docs/ski.md")


@register_snow_law
class NonlinearSnow(SnowLaw):
    """p = a + b e for e > 0, zero otherwise (abstract 6.5); a [Pa], b [Pa/m].

    The threshold a makes the pressure jump at first contact.  ``ramp`` [m]
    spreads that jump linearly over a small penetration (default 0.1 mm), a
    numerical regularization that keeps the line load of a flat ski continuous;
    ``ramp=0`` gives the law as printed.
    """

    name = "nonlinear"
    constants = (THRESHOLD, SLOPE, RAMP)
    quadrature_points = 2

    def __init__(self, a: float = THRESHOLD.default, b: float = SLOPE.default, *, ramp: float = RAMP.default,
                 coefficients: dict | None = None):
        self.a = self.checked("a", a)
        self.b = self.checked("b", b)
        self.ramp = self.checked("ramp", ramp)
        self.coefficients = coefficients   # c1..c4, hardness: then a follows the edge angle

    @classmethod
    def from_document(cls, doc: dict) -> "NonlinearSnow":
        """``{"law": "nonlinear", "a": ..., "b": ...}`` or a penetration-test fit (keys c1..c4)."""
        return cls.from_fit(doc) if "c1" in doc else super().from_document(doc)

    def stiffness(self) -> float:
        return self.b

    @classmethod
    def from_coefficients(cls, c1: float, c2: float, c3: float, c4: float, *,
                          hardness: float, edge_angle: float, ramp: float = 1e-4) -> "NonlinearSnow":
        """From the thesis's regression (abstract 6.5), all arguments in consistent SI units:
        hardness H [N/m^3], edge angle beta [rad], c1 [Pa/rad], c2 [m], c3 [m/rad^2], c4 [-]."""
        a = c1 * edge_angle + c2 * hardness + c3 * edge_angle ** 2 * hardness
        coefficients = dict(c1=c1, c2=c2, c3=c3, c4=c4, hardness=hardness)
        return cls(a=max(a, 0.0), b=c4 * hardness, ramp=ramp, coefficients=coefficients)

    @classmethod
    def from_fit(cls, fit, *, edge_angle: float = 0.0, hardness: float | None = None,
                 ramp: float = 1e-4) -> "NonlinearSnow":
        """From a penetration-test fit (``analysis.material.snow_penetration.SnowLawFit`` or its
        ``to_dict()`` / JSON: keys c1..c4 in SI, ``hardness`` [N/m^3], ``extra_terms``)."""
        d = fit.to_dict() if hasattr(fit, "to_dict") else dict(fit)
        if d.get("law") not in (None, "nonlinear"):
            raise ValueError(f"not a nonlinear snow law: law = {d.get('law')!r}")
        extra = d.get("extra_terms") or {}
        if extra:
            raise ValueError(f"the fit has terms beyond p = a + b e ({sorted(extra)}); "
                             "NonlinearSnow holds only c1..c4")
        missing = [k for k in ("c1", "c2", "c3", "c4") if k not in d]
        if missing:
            raise ValueError(f"the snow-law file lacks {missing}")
        H = d.get("hardness") if hardness is None else hardness
        if H is None:
            raise ValueError("the snow hardness H [N/m^3] is needed (give hardness=...)")
        return cls.from_coefficients(d["c1"], d["c2"], d["c3"], d["c4"], hardness=float(H),
                                     edge_angle=edge_angle, ramp=ramp)

    def at_edge_angle(self, edge_angle: float) -> "NonlinearSnow":
        if self.coefficients is None:
            return self
        c = self.coefficients
        return NonlinearSnow.from_coefficients(c["c1"], c["c2"], c["c3"], c["c4"], hardness=c["hardness"],
                                               edge_angle=abs(edge_angle), ramp=self.ramp)

    def pressure(self, e, state=None):
        import numpy as np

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

