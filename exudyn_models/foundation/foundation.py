"""The snow foundation: the one place where the ski meets the snow.

At every integration point along the ski the running surface is the line
r0 + y ry (-w <= y <= w) offset by the camber c along the section normal
n = rz/|rz|.  The undisturbed snow surface is the plane z = 0.  The penetration
measured normal to the running surface (Eq. 5.7) is linear across the width,

    e(y) = e0 - t y,   e0 = -r0_z / n_z - c,   t = ry_z / n_z  (= tan phi),

the snow pressure p(e) acts along n, and its width integrals F (line force) and
M (line torque, see :mod:`.width`) give the generalized force

    Q = sum_g W_g B_g^T (F_g n_g, M_g n_g)

with its analytic Jacobian.  Everything is vectorized over the points: one call
for the whole ski, which is what makes the Exudyn path fast (a Python callback
per point with numerical Jacobians ran at 0.001 x real time).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..ski import Ski
from ..snow.base import SnowLaw
from .kinematics import PointMaps
from .width import WidthIntegral, contact_segment_integral, fixed_points_integral

EZ = np.array([0.0, 0.0, 1.0])


@dataclass
class SurfaceState:
    """Running-surface quantities at the points of a :class:`PointMaps`."""

    u: np.ndarray          # (n, 9) r0, ry, rz
    normal: np.ndarray     # (n, 3) unit normal of the running surface
    rz_length: np.ndarray  # (n,)
    e0: np.ndarray         # (n,) penetration at the axis [m]
    t: np.ndarray          # (n,) tan of the edge angle relative to the snow
    w: np.ndarray          # (n,) half width [m]
    c: np.ndarray          # (n,) camber [m]
    integral: WidthIntegral
    strip_e: np.ndarray | None = None  # (n, strips) penetration at fixed strips (laws with memory)


class SnowFoundation:
    """Snow law ``law`` under ``ski``, integrated at the points of ``maps``."""

    def __init__(self, ski: Ski, law: SnowLaw, maps: PointMaps, *, width_points: int | None = None,
                 strips: int = 24):
        self.ski, self.law, self.maps = ski, law, maps
        self.width_points, self.strips = width_points, int(strips)
        self.w = ski.interpolate("half_width", maps.x)
        self.c = ski.interpolate("camber", maps.x)
        self.state = law.initial_state((len(maps), self.strips)) if law.has_memory else None
        idx = maps.idx
        m = idx.shape[1]
        self._B6T = np.ascontiguousarray(np.transpose(maps.B[:, 0:6, :], (0, 2, 1)))
        self._triplets = np.zeros((idx.shape[0] * m * m, 3))
        self._triplets[:, 0] = np.repeat(idx[:, :, None], m, axis=2).ravel()
        self._triplets[:, 1] = np.repeat(idx[:, None, :], m, axis=1).ravel()

    # -- kinematics and pressure ----------------------------------------------------
    def surface(self, q_abs: np.ndarray, maps: PointMaps | None = None, state=None) -> SurfaceState:
        maps = self.maps if maps is None else maps
        if maps is self.maps:
            w, c, state = self.w, self.c, self.state if state is None else state
        else:
            w, c = self.ski.interpolate("half_width", maps.x), self.ski.interpolate("camber", maps.x)
        u = maps.evaluate(q_abs)
        rz = u[:, 6:9]
        L = np.linalg.norm(rz, axis=1)
        n = rz / L[:, None]
        nz = n[:, 2]
        if np.any(nz <= 0.05):
            raise FloatingPointError("the running surface is turned more than ~87 deg from the snow "
                                     "(the ski has rolled over its edge)")
        e0 = -u[:, 2] / nz - c
        t = u[:, 5] / nz
        strip_e = None
        if self.law.has_memory:
            if state is None:
                state = self.law.initial_state((len(maps), self.strips))
            integral, strip_e = fixed_points_integral(self.law, e0, t, w, state, self.strips)
        else:
            integral = contact_segment_integral(self.law, e0, t, w, self.width_points)
        return SurfaceState(u, n, L, e0, t, w, c, integral, strip_e)

    def generalized_force(self, q_abs: np.ndarray) -> np.ndarray:
        s = self.surface(q_abs)
        W = self.maps.weight
        loads = np.zeros((len(self.maps), 9))
        loads[:, 0:3] = (W * s.integral.F)[:, None] * s.normal
        loads[:, 3:6] = (W * s.integral.M)[:, None] * s.normal
        return self.maps.generalized(loads, q_abs.size)

    def jacobian_triplets(self, q_abs: np.ndarray) -> np.ndarray:
        """dQ/dq as sparse triplets (row, col, value), shape (k, 3); duplicates add up."""
        s = self.surface(q_abs)
        I = s.integral
        n, L = s.normal, s.rz_length
        nz = n[:, 2]
        r0z, ryz = s.u[:, 2], s.u[:, 5]
        npts = len(self.maps)
        dnz = (EZ[None, :] - nz[:, None] * n) / L[:, None]                   # d n_z / d rz
        dn = (np.eye(3)[None] - n[:, :, None] * n[:, None, :]) / L[:, None, None]  # d n / d rz
        de0 = np.zeros((npts, 9))
        de0[:, 2] = -1.0 / nz
        de0[:, 6:9] = (r0z / nz ** 2)[:, None] * dnz
        dt = np.zeros((npts, 9))
        dt[:, 5] = 1.0 / nz
        dt[:, 6:9] = -(ryz / nz ** 2)[:, None] * dnz
        dF = I.F_e0[:, None] * de0 + I.F_t[:, None] * dt
        dM = I.M_e0[:, None] * de0 + I.M_t[:, None] * dt
        A = np.zeros((npts, 6, 9))
        A[:, 0:3, :] = n[:, :, None] * dF[:, None, :]
        A[:, 3:6, :] = n[:, :, None] * dM[:, None, :]
        A[:, 0:3, 6:9] += I.F[:, None, None] * dn
        A[:, 3:6, 6:9] += I.M[:, None, None] * dn
        B = self.maps.B
        A *= self.maps.weight[:, None, None]
        K = np.matmul(self._B6T, np.matmul(A, B))
        trip = self._triplets
        trip[:, 2] = K.ravel()
        return trip

    # -- memory -----------------------------------------------------------------------
    def commit(self, q_abs: np.ndarray) -> None:
        """Store the snow's history after a converged step (laws with memory only)."""
        if self.law.has_memory:
            s = self.surface(q_abs)
            self.state = self.law.updated_state(s.strip_e, self.state)

    def reset(self) -> None:
        self.state = self.law.initial_state((len(self.maps), self.strips)) if self.law.has_memory else None

    # -- totals -----------------------------------------------------------------------
    def resultant(self, q_abs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Total snow force [N] and its moment about the origin [N m] on the ski."""
        s = self.surface(q_abs)
        W = self.maps.weight
        f = (W * s.integral.F)[:, None] * s.normal
        r0, ry = s.u[:, 0:3], s.u[:, 3:6]
        torque = np.cross(r0, f) + np.cross(ry, (W * s.integral.M)[:, None] * s.normal)
        return f.sum(axis=0), torque.sum(axis=0)
