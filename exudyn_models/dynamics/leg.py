r"""The skier's leg inside the ski's step: a spring-damper from the body's motion to the binding.

The skier model (``fmu_wrappers/skier.py``) presses on the binding with

.. math::

    F = k\,(u - w) + c\,(\dot u - \dot w)

(leg stiffness ``k``, damping ``c``; ``u``, ``u'`` the body's displacement and
velocity along the load axis, ``w``, ``w'`` the binding's along its normal into
the snow, ``binding_kinematics``).  Coupled explicitly (the skier computes F
from the ski's last ``w``) this stiff, damped link acts on the ski's 4 kg with
the motion of the last communication point, which is unstable once c H / m
nears 2 (docs/dynamics.md, "The coupled turn").  Here the body's ``u``, ``u'``
are the inputs and F is evaluated at every Newton iterate of the ski's own
step, with its Jacobian: the link is implicit on the light side, and the
explicit part of the coupling is the force on the body's 75 kg.

F splits as the skier's does (Mössner, Sec. 4.2.3 and 5.1): ``F cos(gamma)``
normal to the base, ``F sin(gamma)`` across it, and with torque edge control
the edging torque ``F cos(gamma) * edge_lever`` (``BindingLoads``).
"""
from __future__ import annotations

import math

import numpy as np

from .binding import BindingLoads


class LegSpring:
    """Load provider (``SnowContactSystem.add_load``): the leg force on the boot region.

    ``index`` is the binding node's first coordinate (r, ry, rz: 9 values) in the
    system's coordinate vector.  Until the body's motion is first set (``set_body``)
    the leg is not engaged and the binding's own loads act (the static start).
    """

    def __init__(self, binding: BindingLoads, index: int, *, stiffness: float, damping: float,
                 angulation: float = 0.0, edge_lever: float = 0.0, edging: bool = False):
        self.binding, self.index, self.edging = binding, int(index), bool(edging)
        self.set_leg(stiffness, damping, angulation, edge_lever)
        self.u = self.u_t = 0.0
        self.engaged = False

    def set_leg(self, stiffness: float, damping: float, angulation: float, edge_lever: float) -> None:
        """Leg stiffness [N/m] (> 0), damping [N s/m] (>= 0), angulation gamma [rad], edge lever [m]."""
        for name, value, positive in (("leg stiffness", stiffness, True), ("leg damping", damping, False),
                                      ("edge lever", edge_lever, False)):
            if not (math.isfinite(value) and (value > 0 if positive else value >= 0)):
                raise ValueError(f"{name} must be finite and {'> 0' if positive else '>= 0'}, got {value!r}")
        if not -math.pi / 2 < angulation < math.pi / 2:
            raise ValueError(f"angulation must lie strictly between -90 and 90 deg, got {angulation!r} rad")
        self.k, self.c = float(stiffness), float(damping)
        cg = math.cos(angulation)
        # the binding's loads per newton of leg force: normal, lateral, edging torque
        self.split = (cg, math.sin(angulation), cg * float(edge_lever) if self.edging else 0.0)

    def set_body(self, displacement: float, velocity: float) -> None:
        """The body's displacement u [m] and velocity u' [m/s] along the load axis, into the snow."""
        if not (math.isfinite(displacement) and math.isfinite(velocity)):
            raise ValueError(f"body displacement and velocity must be finite, got {displacement!r}, {velocity!r}")
        self.u, self.u_t = float(displacement), float(velocity)
        self.engaged = True

    def carry(self, normal_force: float, binding_displacement: float) -> None:
        """Hold the body where the leg carries ``normal_force`` [N] normal to the base (F cos(gamma))
        with the binding at ``binding_displacement`` [m] and at rest."""
        self.set_body(binding_displacement + normal_force / (self.split[0] * self.k), 0.0)

    def _binding_motion(self, q_abs, q_t):
        i = self.index
        r, rz, v = q_abs[i:i + 3], q_abs[i + 6:i + 9], q_t[i:i + 3]
        L = math.sqrt(float(rz @ rz))
        n = rz / L
        return r, v, n, L, -float(r @ n), -float(v @ n)

    def leg_force(self, q_abs, q_t) -> float:
        """F [N] at the coordinates ``q_abs`` and velocities ``q_t``."""
        *_, w, w_t = self._binding_motion(q_abs, q_t)
        return self.k * (self.u - w) + self.c * (self.u_t - w_t)

    def apply(self, q_abs, q_t) -> float:
        """Set the binding's loads to the leg force at this state; returns F [N]."""
        F = self.leg_force(q_abs, q_t)
        normal, lateral, edging = self.split
        self.binding.set(F * normal, F * lateral, F * edging)
        return F

    def force(self, q_abs, q_t, t) -> np.ndarray:
        if self.engaged:
            self.apply(q_abs, q_t)
        return self.binding.force(q_abs, q_t, t)

    def jacobian(self, q_abs, q_t, t):
        """dQ/dq = F dG/dq + G dF/dq and dQ/dq_t = G dF/dq_t, G the generalized load of a unit leg
        force (the follower part from ``BindingLoads.jacobian``)."""
        if not self.engaged:
            return self.binding.jacobian(q_abs, q_t, t)
        r, v, n, L, _, _ = self._binding_motion(q_abs, q_t)
        self.apply(q_abs, q_t)
        follower, _ = self.binding.jacobian(q_abs, q_t, t)
        normal, lateral, edging = self.split
        G = self.binding.generalized(q_abs, normal, lateral, edging)
        rows = np.flatnonzero(G)
        P = np.eye(3) - np.outer(n, n)
        i = self.index
        # w = -(r . n), w' = -(v . n), n = rz / |rz|: dF/dr = k n, dF/drz = P (k r + c v) / |rz|, dF/dv = c n
        cols_q = np.r_[i:i + 3, i + 6:i + 9]
        dF_q = np.r_[self.k * n, P @ (self.k * r + self.c * v) / L]
        cols_v = np.arange(i, i + 3)
        dF_v = self.c * n
        trip_q = _outer(rows, G[rows], cols_q, dF_q)
        if follower is not None:
            trip_q = np.concatenate([follower, trip_q])
        return trip_q, _outer(rows, G[rows], cols_v, dF_v)


def _outer(rows, g, cols, d) -> np.ndarray:
    """Triplets (row, col, value) of the outer product g d^T."""
    return np.column_stack([np.repeat(rows, cols.size), np.tile(cols, rows.size),
                            np.outer(g, d).ravel()]).astype(float)
