"""Elastic snow, Eq. 5.6: p = k e for e >= 0 and 0 otherwise."""
from __future__ import annotations

from analysis.knobs import Knob

from .base import SnowLaw
from .registry import register_snow_law

#: The snow hardness k of Eq. 5.6, declared once: the default is the thesis's "rather soft snow"
#: of Sec. 5.2 (Tab. 5.2-5.4); 5e6 to 1e11 N/m^3 are quoted as reasonable.
HARDNESS = Knob("k", 6.25e6, "N/m^3", lower=0.0, closed="right",
                description="snow hardness: pressure per penetration depth (5e6 to 1e11 reasonable)",
                reference="Mössner, Eq. 5.6, Sec. 5.2")
#: k of the thesis's soft snow [N/m^3] (Sec. 5.2): the default of every model on snow
SOFT_SNOW = HARDNESS.default


@register_snow_law
class ElasticSnow(SnowLaw):
    """p = k e for e >= 0, zero otherwise (Eq. 5.6); k [N/m^3] is the snow hardness.

    The thesis uses k = 6.25e6 N/m^3 ("rather soft snow") and quotes 5e6 to 1e11
    as reasonable.  The law is reversible: on unloading the pressure follows the
    same line back.  Eq. 5.6's remark that "the snow remains in its deformed
    state" during unloading is the memory of :class:`HypoplasticSnow`; under
    monotonic loading (the quasi-static turn) both give the same pressures.

    ``two_sided=True`` gives a Winkler foundation that also pulls (p = k e for
    all e): not snow, but the reference case of Hetényi's closed forms.
    """

    name = "elastic"
    constants = (HARDNESS,)
    linear = True
    quadrature_points = 2

    def __init__(self, k: float = SOFT_SNOW, *, two_sided: bool = False):
        self.k = self.checked("k", k)
        self.two_sided = bool(two_sided)

    def pressure(self, e, state=None):
        import numpy as np

        e = np.asarray(e, dtype=float)
        if self.two_sided:
            return self.k * e, np.full_like(e, self.k)
        inside = e > 0
        return np.where(inside, self.k * e, 0.0), np.where(inside, self.k, 0.0)

    def stiffness(self) -> float:
        return self.k
