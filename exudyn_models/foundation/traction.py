"""Tangential snow forces on the running surface: friction and the lateral shear limit.

Both act in the plane of the snow and the running surface.  Each is a small
class; "off" is simply not giving one to the foundation.  Everything is
vectorized over the integration points, and each law returns its derivatives
with respect to the section's kinematic values u = (r0, ry, rz) and to the
velocities, from which the foundation assembles dQ/dq and dQ/dq_t.

* :class:`CoulombFriction` -- Coulomb friction mu p along the running surface
  (Mössner Eq. 6.5: the snow friction mu N against the direction of motion).
  The traction -mu p(y) g is integrated across the width like the pressure,
  so its line force is -mu F g at r0 and its line moment -mu M g on ry (the
  friction acts where the pressure acts).  g = v_s / sqrt(|v_s|^2 + eps^2) is
  the regularized direction of the sliding velocity v_s = (I - n n^T) v in
  the running surface (eps [m/s] the regularization velocity).
* :class:`SideGuidance` -- the snow wall beside the loaded edge holds the edge
  up to what it can carry: the ultimate shear pressure p_ult of abstract 6.5
  times the embedded depth d of the loaded edge, C = p_ult d [N/m] (the shear
  tool of Fig. 6.3 gives p = M / (r B e), i.e. a shear force p_ult e per unit
  length of the plate).  Elastic-plastic and one-sided: the wall pressed in
  pushes back with the snow's stiffness up to p_ult (a history per point,
  committed after each step); moving out of its groove the ski is held by
  friction only (Eq. 4.4).  Below C the ski carves along its edge; above C the
  snow shears off and it skids.  It depends on positions only.  With snow that remembers its
  groove the rear of the ski runs deeper, so d and C are larger there
  (abstract 6.7: "a higher resistance against shearing for the afterbody").
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..snow.base import check_positive


@dataclass
class TractionTerms:
    """Line loads of a tangential law at n points and their derivatives.

    ``force`` (n, 3) [N/m] acts at r0, ``moment`` (n, 3) [N] is conjugate to ry
    (None if the law has none); ``d_force_du`` (n, 3, 9) and ``d_force_dv``
    (n, 3, 6) are their derivatives w.r.t. u = (r0, ry, rz) and the velocities
    of (r0, ry), likewise ``d_moment_du``, ``d_moment_dv``.
    """

    force: np.ndarray
    d_force_du: np.ndarray | None
    d_force_dv: np.ndarray | None
    moment: np.ndarray | None = None
    d_moment_du: np.ndarray | None = None
    d_moment_dv: np.ndarray | None = None
    direction: np.ndarray | None = None      # (n, 3) the law's direction (side guidance: across the edge)
    capacity: np.ndarray | None = None       # (n,) the law's capacity [N/m] (side guidance: C)
    utilization: np.ndarray | None = None    # (n,) part of the capacity used (side guidance: sigma)
    inward_velocity: np.ndarray | None = None  # (n,) speed of the edge into the snow wall [m/s]


def _regularized_direction(s: np.ndarray, eps: float, derivative: bool = True):
    """g = s / sqrt(|s|^2 + eps^2) (n, 3) and dg/ds (n, 3, 3) (None unless ``derivative``)."""
    rho = np.sqrt(np.einsum("ni,ni->n", s, s) + eps * eps)
    g = s / rho[:, None]
    if not derivative:
        return g, None
    dg = np.eye(3)[None] / rho[:, None, None] - s[:, :, None] * s[:, None, :] / rho[:, None, None] ** 3
    return g, dg


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (n, 3) arrays (numpy.cross has a large overhead for small arrays)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


class CoulombFriction:
    """Coulomb friction mu p along the running surface, regularized below ``regularization`` [m/s].

    ``mu`` is the coefficient of snow friction (the thesis identifies 0.05 to
    0.45 for a racer, Tab. 6.2; 0.05 for a gliding ski).
    """

    name = "coulomb_friction"

    def __init__(self, mu: float = 0.05, *, regularization: float = 0.01):
        self.mu = float(mu)
        if not (self.mu >= 0 and np.isfinite(self.mu)):
            raise ValueError(f"CoulombFriction: mu must be >= 0, got {mu}")
        self.eps = check_positive("regularization", regularization, "CoulombFriction")

    def terms(self, F, M, dF, dM, normal, dn, v, dv_dr0, jacobian: bool = True) -> TractionTerms:
        """Line loads for pressure line force F (n,) [N/m], moment M (n,) [N] with their
        derivatives dF, dM (n, 9) w.r.t. u, unit normal ``normal`` (n, 3), dn (n, 3, 3) =
        d normal / d rz, velocity ``v`` (n, 3) relative to the snow and dv_dr0 (3, 3) or None,
        the derivative of v w.r.t. r0 (moving snow)."""
        vn = np.einsum("ni,ni->n", normal, v)
        vs = v - normal * vn[:, None]
        g, dg = _regularized_direction(vs, self.eps, jacobian)
        force = -self.mu * F[:, None] * g
        moment = -self.mu * M[:, None] * g
        if not jacobian:
            return TractionTerms(force, None, None, moment)
        n = F.size
        P = np.eye(3)[None] - normal[:, :, None] * normal[:, None, :]
        dg_dv = np.matmul(dg, P)                                           # (n, 3, 3)
        # d vs / d rz = -(n.v) dn - n (v^T dn)
        dvs_drz = -(vn[:, None, None] * dn) - normal[:, :, None] * np.einsum("ni,nij->nj", v, dn)[:, None, :]
        dg_du = np.zeros((n, 3, 9))
        dg_du[:, :, 6:9] = np.matmul(dg, dvs_drz)
        if dv_dr0 is not None:
            dg_du[:, :, 0:3] = np.matmul(dg_dv, np.broadcast_to(dv_dr0, (n, 3, 3)))
        dforce_du = -self.mu * (g[:, :, None] * dF[:, None, :] + F[:, None, None] * dg_du)
        dmoment_du = -self.mu * (g[:, :, None] * dM[:, None, :] + M[:, None, None] * dg_du)
        dforce_dv = np.zeros((n, 3, 6))
        dmoment_dv = np.zeros((n, 3, 6))
        dforce_dv[:, :, 0:3] = -self.mu * F[:, None, None] * dg_dv
        dmoment_dv[:, :, 0:3] = -self.mu * M[:, None, None] * dg_dv
        return TractionTerms(force, dforce_du, dforce_dv, moment, dmoment_du, dmoment_dv)

    def parameters(self) -> dict[str, float]:
        return {"mu": self.mu, "regularization": self.eps}

    def __repr__(self):
        return f"CoulombFriction(mu={self.mu:.4g}, regularization={self.eps:.3g} m/s)"


@dataclass
class WallState:
    """The snow wall's history at each integration point (updated after every converged step).

    ``deflection`` delta [m]: how far the loaded edge has pressed the wall in (>= 0);
    ``anchor`` (n, 2): snow coordinates of the edge point at the last commit;
    ``across`` (n, 2): unit vector across the edge in the snow surface (snow coordinates),
    pointing into the wall; ``active`` marks points whose edge was in the snow.
    """

    deflection: np.ndarray
    anchor: np.ndarray
    across: np.ndarray
    active: np.ndarray

    @classmethod
    def empty(cls, n: int) -> "WallState":
        return cls(np.zeros(n), np.zeros((n, 2)), np.zeros((n, 2)), np.zeros(n, dtype=bool))

    def copy(self) -> "WallState":
        return WallState(self.deflection.copy(), self.anchor.copy(), self.across.copy(), self.active.copy())

    def arrays(self) -> dict[str, np.ndarray]:
        return {"wall_deflection": self.deflection.copy(), "wall_anchor": self.anchor.copy(),
                "wall_across": self.across.copy(), "wall_active": self.active.astype(float)}

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray], n: int) -> "WallState":
        try:
            state = cls(np.array(arrays["wall_deflection"], float).reshape(n),
                        np.array(arrays["wall_anchor"], float).reshape(n, 2),
                        np.array(arrays["wall_across"], float).reshape(n, 2),
                        np.array(arrays["wall_active"], float).reshape(n) > 0.5)
        except (KeyError, ValueError) as exc:
            raise ValueError(f"the saved snow-wall state does not fit {n} points: {exc}") from None
        return state


class SideGuidance:
    """The snow wall beside the loaded edge: elastic up to the shear limit p_ult (abstract 6.5).

    The loaded edge y_e = s w (s = -sign(t): the deeper edge) is embedded
    d = e0 + |t| w deep.  The snow beside it, toward the turn's centre, is a
    wall of height d: pressed in by delta (the edge's motion across its own
    curve, in the snow surface, since the last commit) it pushes back with the
    pressure k_w delta, up to the ultimate shear pressure p_ult where it shears
    off, so the line force on the ski is

        F = d p_w(delta),   p_w = p_ult sat(k_w delta+ / p_ult)   [N/m],

    (delta+ a smooth positive part, sat a smooth min(., 1)), at most
    C = p_ult d: the shear tool of Fig. 6.3 measures p = M / (r B e), a shear
    force p_ult e per unit length of a plate embedded e deep.  ``stiffness``
    k_w [N/m^3] is the wall's hardness (the snow law's k by default).

    The wall is one-sided: moving away from it (out of the turn, up the base
    and out of its groove) the ski is held by friction only -- the skidding of
    Eq. 4.4, L cos(theta) > N sin(theta) -- and a wall left behind is not
    remembered (delta >= 0 at each commit).  Pressed beyond the shear limit it
    yields (delta <= p_ult / k_w at each commit): the snow shears off and the
    edge cuts inward.  The direction across the edge, nu, is the normal of the
    edge's own curve projected on the snow surface (the ski's axis turned by the
    sidecut slope w'(x)), so an edge that does not yield moves along its
    curve: the ski carves, steered by its sidecut and its bending.  A snow that
    remembers its groove lets the rear of the ski run deeper (abstract 6.7),
    so its wall is taller there.  The force acts at the edge point r0 + y_e ry.
    """

    name = "side_guidance"

    def __init__(self, p_ult: float = 100e3, *, stiffness: float | None = None, relaxation: float = 0.01,
                 smoothing: float = 1e-5):
        self.p_ult = check_positive("p_ult", p_ult, "SideGuidance")
        self.stiffness = None if stiffness is None else check_positive("stiffness", stiffness, "SideGuidance")
        self.relaxation = float(relaxation)
        if not (self.relaxation >= 0 and np.isfinite(self.relaxation)):
            raise ValueError(f"SideGuidance: relaxation must be >= 0 s, got {relaxation}")
        self.smoothing = check_positive("smoothing", smoothing, "SideGuidance")

    def wall_stiffness(self, law) -> float:
        """k_w [N/m^3]: the given stiffness, else the snow law's first-loading stiffness
        (``SnowLaw.stiffness()``: k of Eq. 5.6, b of abstract 6.5)."""
        if self.stiffness is not None:
            return self.stiffness
        try:
            return float(law.stiffness())
        except ValueError:
            raise ValueError(f"SideGuidance: give the wall's stiffness, the law {law.describe()} "
                             "does not say its own") from None

    @staticmethod
    def embedded_depth(e0, t, w):
        """Penetration of the deeper edge, max(e0 + |t| w, 0) [m] (Eq. 5.7 at y = -sign(t) w)."""
        return np.maximum(e0 + np.abs(t) * w, 0.0)

    def capacity(self, e0, t, w):
        """C = p_ult d: lateral load per unit length the snow can hold [N/m]."""
        return self.p_ult * self.embedded_depth(e0, t, w)

    @staticmethod
    def edge_side(t):
        """s = -sign(t): +1 when the edge at y = +w is the deeper one (t = 0 counts as +1)."""
        return np.where(t > 0, -1.0, 1.0)

    @staticmethod
    def across(s, w_x, ry, rz):
        """Unit vector (n, 3) in the snow surface normal to the loaded edge's projected curve,
        pointing to the ski's left (+y side).

        The edge y_e = s w(x) runs along t + s w'(x) j (t = ry x rz/|.| the ski's axis, j =
        ry/|ry|); its projection on the snow surface has the tangent (t + s w' j)_xy."""
        ly = np.sqrt(np.einsum("ni,ni->n", ry, ry))
        c = cross(ry, rz)
        lc = np.sqrt(np.einsum("ni,ni->n", c, c))
        tangent = c / lc[:, None] + (s * w_x / ly)[:, None] * ry
        lt = np.sqrt(tangent[:, 0] ** 2 + tangent[:, 1] ** 2)
        out = np.zeros_like(tangent)
        out[:, 0] = -tangent[:, 1] / lt
        out[:, 1] = tangent[:, 0] / lt
        return out

    def pressure(self, delta, k_w):
        """p_w(delta) [Pa] and dp_w/d delta [Pa/m]."""
        d0 = self.smoothing
        root = np.sqrt(delta * delta + d0 * d0)
        dpos = 0.5 * (delta + root)                      # smooth max(delta, 0)
        ddpos = 0.5 * (1.0 + delta / root)
        x = k_w * dpos / self.p_ult
        m = 4.0
        sat = x / (1.0 + x ** m) ** (1.0 / m)            # smooth min(x, 1)
        dsat = (1.0 + x ** m) ** (-1.0 / m - 1.0)
        return self.p_ult * sat, k_w * dsat * ddpos

    def terms(self, e0, t, w, de0, dt, state: WallState, X_e, dX_dp, R_xy, k_w, V_e=None, dV_dp=None,
              jacobian: bool = True) -> tuple[TractionTerms, np.ndarray]:
        """Line loads for the section values e0, t, w (n,) with derivatives de0, dt (n, 9), the wall
        history ``state``, the edge point's snow coordinates ``X_e`` (n, 2) with their derivative
        dX_dp (2, 3) w.r.t. the point's frame position, R_xy (3, 2) taking snow-surface vectors
        into the frame, the wall stiffness k_w, and the edge point's velocity relative to the snow
        in snow coordinates ``V_e`` (n, 2) (with dV_dp (2, 3), its derivative w.r.t. the point's
        position in a moving frame, or None).  Velocity derivatives are w.r.t. the velocities
        of (r0, ry).  Returns the terms and delta."""
        depth = e0 + np.abs(t) * w
        inside = (depth > 0) & state.active
        d = np.where(inside, depth, 0.0)
        s = self.edge_side(t)
        ye = s * w
        delta = state.deflection + np.einsum("ni,ni->n", state.across, X_e - state.anchor)
        p_w, dp_w = self.pressure(delta, k_w)
        tau = self.relaxation if V_e is not None else 0.0
        rate = np.einsum("ni,ni->n", state.across, V_e) if tau > 0 else 0.0
        chi = dp_w / k_w
        F = d * (p_w + tau * k_w * chi * rate)
        nu3 = state.across @ R_xy.T                      # into the wall, in the frame (n, 3)
        force = -F[:, None] * nu3
        moment = ye[:, None] * force
        extra = dict(direction=nu3, capacity=self.p_ult * d, utilization=np.where(d > 0, p_w / self.p_ult, 0.0))
        if not jacobian:
            return TractionTerms(force, None, None, moment, **extra), delta
        n = e0.size
        dd = np.where(inside[:, None], de0 + (np.sign(t) * w)[:, None] * dt, 0.0)    # (n, 9)
        g = state.across @ dX_dp                          # d delta / d p_e (n, 3)
        ddelta = np.zeros((n, 9))
        ddelta[:, 0:3] = g
        ddelta[:, 3:6] = ye[:, None] * g
        dF = (p_w + tau * k_w * chi * rate)[:, None] * dd + (d * dp_w)[:, None] * ddelta
        dforce_dv = np.zeros((n, 3, 6))
        if tau > 0:
            # d chi / d delta by central difference of the smooth p_w (second derivative)
            h = 1e-3 * self.smoothing
            dchi = (self.pressure(delta + h, k_w)[1] - self.pressure(delta - h, k_w)[1]) / (2 * h * k_w)
            dF += (d * tau * k_w * dchi * rate)[:, None] * ddelta
            if dV_dp is not None:
                gv = state.across @ dV_dp
                drate = np.zeros((n, 9))
                drate[:, 0:3] = gv
                drate[:, 3:6] = ye[:, None] * gv
                dF += (d * tau * k_w * chi)[:, None] * drate
            c = d * tau * k_w * chi                        # dF / d rate
            gvel = (c[:, None] * g)                        # rate = across . dX_dp v_e
            dforce_dv[:, :, 0:3] = -nu3[:, :, None] * gvel[:, None, :]
            dforce_dv[:, :, 3:6] = ye[:, None, None] * dforce_dv[:, :, 0:3]
        dforce_du = -nu3[:, :, None] * dF[:, None, :]
        return TractionTerms(force, dforce_du, dforce_dv, moment, ye[:, None, None] * dforce_du,
                             ye[:, None, None] * dforce_dv, **extra), delta

    def committed(self, e0, t, w, delta, X_e, across_xy, k_w) -> WallState:
        """The wall after a converged step: delta clipped to [0, p_ult / k_w] (the wall follows an
        edge moving out, yields to one pressing beyond the shear limit); new anchors."""
        depth = e0 + np.abs(t) * w
        active = depth > 0
        deflection = np.where(active, np.clip(delta, 0.0, self.p_ult / k_w), 0.0)
        return WallState(deflection, X_e.copy(), across_xy.copy(), active)

    def parameters(self) -> dict[str, float]:
        out = {"p_ult": self.p_ult, "relaxation": self.relaxation}
        if self.stiffness is not None:
            out["stiffness"] = self.stiffness
        return out

    def __repr__(self):
        k = "the snow's k" if self.stiffness is None else f"{self.stiffness:.4g} N/m^3"
        return f"SideGuidance(p_ult={self.p_ult:.4g} Pa, wall stiffness {k})"


def _skew(a: np.ndarray) -> np.ndarray:
    """(n, 3, 3) matrices [a]x with [a]x b = a x b."""
    S = np.zeros(a.shape[:-1] + (3, 3))
    S[..., 0, 1], S[..., 0, 2] = -a[..., 2], a[..., 1]
    S[..., 1, 0], S[..., 1, 2] = a[..., 2], -a[..., 0]
    S[..., 2, 0], S[..., 2, 1] = -a[..., 1], a[..., 0]
    return S
