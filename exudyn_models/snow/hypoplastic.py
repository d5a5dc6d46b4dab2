"""Snow with memory: different loading and unloading response (abstract 6.7).

Compacted snow is not elastic: deformations remain.  On first loading the
pressure follows a virgin law p_v(e) (by default Eq. 5.6, p = k e); once the
snow point has been pressed to e_max with pressure p_max, unloading and
reloading follow the much steeper line p = p_max - k_u (e_max - e), down to
zero at the permanent set e_max - p_max/k_u, where the ski leaves its groove.
Loading beyond e_max continues on the virgin law.  This is the incremental,
direction-dependent stiffness of a hypoplastic law in its simplest form; the
limit k_u -> infinity is Eq. 5.6's "the snow remains in its deformed state".
"""
from __future__ import annotations

from dataclasses import dataclass

from analysis.knobs import Knob

from .base import SnowLaw
from .elastic import HARDNESS, SOFT_SNOW, ElasticSnow
from .registry import register_snow_law

#: k_u / k: unloading and reloading are this many times stiffer than first loading (abstract 6.7)
UNLOADING_RATIO = Knob("unloading_ratio", 10.0, "", lower=1.0,
                       description="unloading stiffness / loading stiffness (at least 1)",
                       reference="Mössner, abstract 6.7")


@dataclass
class SnowMemory:
    """Per-point history: deepest penetration e_max [m] and its pressure p_max [Pa]."""

    e_max: np.ndarray
    p_max: np.ndarray

    def copy(self) -> "SnowMemory":
        return SnowMemory(self.e_max.copy(), self.p_max.copy())


@register_snow_law
class HypoplasticSnow(SnowLaw):
    """Virgin loading on ``virgin`` (default ElasticSnow(k)), unloading with stiffness
    ``unloading_ratio`` times the virgin stiffness at e_max [Pa/m]."""

    name = "hypoplastic"
    constants = (HARDNESS, UNLOADING_RATIO)
    has_memory = True

    def __init__(self, k: float = SOFT_SNOW, *, unloading_ratio: float = UNLOADING_RATIO.default,
                 virgin: SnowLaw | None = None):
        self.virgin = virgin if virgin is not None else ElasticSnow(k)
        if self.virgin.has_memory or self.virgin.two_sided:
            raise ValueError("HypoplasticSnow: the virgin law must be a memoryless, contact-only law")
        if isinstance(unloading_ratio, (int, float)) and 0 < unloading_ratio < 1:
            raise ValueError(f"HypoplasticSnow: unloading must be at least as stiff as loading, "
                             f"got unloading_ratio = {unloading_ratio} (Mössner, abstract 6.7)")
        self.unloading_ratio = self.checked("unloading_ratio", unloading_ratio)

    @property
    def linear(self) -> bool:
        """First loading is the virgin law: linear when that is (Eq. 5.6)."""
        return self.virgin.linear

    def stiffness(self) -> float:
        return self.virgin.stiffness()

    def initial_state(self, shape):
        import numpy as np

        return SnowMemory(np.zeros(shape), np.zeros(shape))

    def _unloading_stiffness(self, state: SnowMemory) -> np.ndarray:
        import numpy as np

        _, dp = self.virgin.pressure(np.maximum(state.e_max, 1e-9))
        return self.unloading_ratio * np.maximum(dp, 1e-12)

    def pressure(self, e, state=None):
        import numpy as np

        e = np.asarray(e, dtype=float)
        p_v, dp_v = self.virgin.pressure(e)
        if state is None:
            return p_v, dp_v
        ku = self._unloading_stiffness(state)
        p_u = state.p_max - ku * (state.e_max - e)
        on_virgin = e >= state.e_max
        unloading = ~on_virgin & (p_u > 0)
        p = np.where(on_virgin, p_v, np.where(unloading, p_u, 0.0))
        dp = np.where(on_virgin, dp_v, np.where(unloading, ku, 0.0))
        return p, dp

    def updated_state(self, e, state):
        import numpy as np

        e = np.asarray(e, dtype=float)
        deeper = e > state.e_max
        p_v, _ = self.virgin.pressure(e)
        return SnowMemory(np.where(deeper, e, state.e_max), np.where(deeper, p_v, state.p_max))

    def permanent_set(self, state: SnowMemory) -> np.ndarray:
        """Depth of the groove the snow keeps, e_max - p_max / k_u [m]."""
        import numpy as np

        return np.maximum(state.e_max - state.p_max / self._unloading_stiffness(state), 0.0)

    def parameters(self):
        params = {f"virgin_{k}": v for k, v in self.virgin.parameters().items()}
        params["unloading_ratio"] = self.unloading_ratio
        return params
