"""The skier's loads on the boot region of a ski, following the ski as it moves (Sec. 5.2).

The loads are spread evenly over the boot region -a <= x <= a (a = 0.15 m), as
the thesis's f1 with My = 0, and turn with the running surface:

* ``normal`` [N]: along -n, pressing the ski into the snow;
* ``lateral`` [N]: across the ski in the plane of the running surface, toward
  the loaded edge (the y > 0 edge when ``side`` = +1);
* ``edging`` [N m]: about the ski's axis, rolling the ski onto its loaded edge.

A torque T about the axis t = ry x rz is, in the ANCF kinematics, the load
T n on the slope ry (a couple of forces along n across the section), so the
edging torque is the load -side T n / (2 a) per unit length on ry.
"""
from __future__ import annotations

import math

import numpy as np

from .flexible_ski import FlexibleSki


class BindingLoads:
    """Follower loads on the boot region of ``ski`` (global coordinate indices)."""

    def __init__(self, ski: FlexibleSki, n_coordinates: int, side: float = 1.0):
        self.maps = ski.boot_maps()
        self.length = float(np.sum(self.maps.weight))
        self.n_coordinates = n_coordinates
        self.side = 1.0 if side >= 0 else -1.0
        self.normal = self.lateral = self.edging = 0.0

    def set(self, normal: float = 0.0, lateral: float = 0.0, edging: float = 0.0) -> None:
        normal, lateral, edging = float(normal), float(lateral), float(edging)
        if not (math.isfinite(normal) and math.isfinite(lateral) and math.isfinite(edging)):
            name, value = next((n, v) for n, v in (("normal", normal), ("lateral", lateral), ("edging", edging))
                               if not math.isfinite(v))
            raise ValueError(f"binding load {name} must be finite, got {value!r}")
        self.normal, self.lateral, self.edging = normal, lateral, edging

    @property
    def active(self) -> bool:
        return bool(self.normal or self.lateral or self.edging)

    def _frame(self, q_abs):
        u = self.maps.evaluate(q_abs)
        rz, ry = u[:, 6:9], u[:, 3:6]
        Lz = np.sqrt(np.einsum("ni,ni->n", rz, rz))
        Ly = np.sqrt(np.einsum("ni,ni->n", ry, ry))
        return u, rz / Lz[:, None], ry / Ly[:, None], Lz, Ly

    def point_loads(self, q_abs, normal: float | None = None, lateral: float | None = None,
                    edging: float | None = None) -> np.ndarray:
        """(n, 6) loads per unit length: force at r0, moment on ry; of the set loads, or of those given."""
        normal = self.normal if normal is None else normal
        lateral = self.lateral if lateral is None else lateral
        edging = self.edging if edging is None else edging
        _, n, j, _, _ = self._frame(q_abs)
        per = 1.0 / self.length
        loads = np.zeros((n.shape[0], 6))
        loads[:, 0:3] = -normal * per * n + self.side * lateral * per * j
        loads[:, 3:6] = -self.side * edging * per * n
        return loads

    def generalized(self, q_abs, normal: float, lateral: float, edging: float) -> np.ndarray:
        """The generalized force of these loads [N, N, N m] at ``q_abs``, whatever is set."""
        return self.maps.generalized_loads(self.point_loads(q_abs, normal, lateral, edging), self.n_coordinates)

    def force(self, q_abs, q_t, t) -> np.ndarray:
        if not self.active:
            return np.zeros(self.n_coordinates)
        return self.maps.generalized_loads(self.point_loads(q_abs), self.n_coordinates)

    def jacobian(self, q_abs, q_t, t):
        if not self.active:
            return None, None
        _, n, j, Lz, Ly = self._frame(q_abs)
        eye = np.eye(3)[None]
        dn = (eye - n[:, :, None] * n[:, None, :]) / Lz[:, None, None]
        dj = (eye - j[:, :, None] * j[:, None, :]) / Ly[:, None, None]
        per = 1.0 / self.length
        A = np.zeros((n.shape[0], 6, 9))
        A[:, 0:3, 6:9] = -self.normal * per * dn
        A[:, 0:3, 3:6] = self.side * self.lateral * per * dj
        A[:, 3:6, 6:9] = -self.side * self.edging * per * dn
        return self.maps.triplets(A), None
