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

import numpy as np

from .base import SnowLaw, check_positive
from .elastic import ElasticSnow


@dataclass
class SnowMemory:
    """Per-point history: deepest penetration e_max [m] and its pressure p_max [Pa]."""

    e_max: np.ndarray
    p_max: np.ndarray

    def copy(self) -> "SnowMemory":
        return SnowMemory(self.e_max.copy(), self.p_max.copy())


class HypoplasticSnow(SnowLaw):
    """Virgin loading on ``virgin`` (default ElasticSnow(k)), unloading with stiffness
    ``unloading_ratio`` times the virgin stiffness at e_max [Pa/m]."""

    name = "hypoplastic"
    has_memory = True

    def __init__(self, k: float = 6.25e6, *, unloading_ratio: float = 10.0,
                 virgin: SnowLaw | None = None):
        self.virgin = virgin if virgin is not None else ElasticSnow(k)
        if self.virgin.has_memory or self.virgin.two_sided:
            raise ValueError("HypoplasticSnow: the virgin law must be a memoryless, contact-only law")
        self.unloading_ratio = check_positive("unloading_ratio", unloading_ratio, "HypoplasticSnow")
        if self.unloading_ratio < 1:
            raise ValueError(f"HypoplasticSnow: unloading must be at least as stiff as loading, "
                             f"got unloading_ratio = {unloading_ratio}")

    def initial_state(self, shape):
        return SnowMemory(np.zeros(shape), np.zeros(shape))

    def _unloading_stiffness(self, state: SnowMemory) -> np.ndarray:
        _, dp = self.virgin.pressure(np.maximum(state.e_max, 1e-9))
        return self.unloading_ratio * np.maximum(dp, 1e-12)

    def pressure(self, e, state=None):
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
        e = np.asarray(e, dtype=float)
        deeper = e > state.e_max
        p_v, _ = self.virgin.pressure(e)
        return SnowMemory(np.where(deeper, e, state.e_max), np.where(deeper, p_v, state.p_max))

    def permanent_set(self, state: SnowMemory) -> np.ndarray:
        """Depth of the groove the snow keeps, e_max - p_max / k_u [m]."""
        return np.maximum(state.e_max - state.p_max / self._unloading_stiffness(state), 0.0)

    def parameters(self):
        params = {f"virgin_{k}": v for k, v in self.virgin.parameters().items()}
        params["unloading_ratio"] = self.unloading_ratio
        return params
