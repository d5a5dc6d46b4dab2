"""An independent solution of Mössner's boundary value problem (Eq. 5.8, 5.9) with scipy.

Written separately from the Exudyn path (it shares only the ski tables and the
snow law's constants): linear beam theory in the ski frame,

    h' = -psi,  psi' = M/EI,  M' = Q,  Q' = -f,  phi' = N/GJ,  N' = -m,
    M = Q = N = 0 at both ends,

with f = f3 - f1 - rho g cos(phi) and m = m3, the snow's line force and torque
taken from Mössner's closed forms (Sec. 5.2) with the contact edges
e1 = -min(h + c - w tan(phi), 0), e2 = -min(h + c + w tan(phi), 0):

    f3 = k (e1^2 - e2^2) / (2 tan(phi)),
    m3 = k / tan(phi)^2 ((e2^3 - e1^3)/3 + (h + c)(e2^2 - e1^2)/2).

The edge angle phi(0) is prescribed and the edging torque Mx, a point torque
at the binding (a jump of N), is the extra unknown of the problem, as in the
seed's iteration on Mx.  The ski is cut where the load jumps (the boot edges
and the binding); the pieces are solved together on a common parameter
s in [0, 1] with scipy.integrate.solve_bvp (collocation needs a continuous
right-hand side on each piece; the thesis used shooting with a damped Newton
method, which is the same problem).  The snow is linear on first loading,
p = k e (Eq. 5.6): ``ElasticSnow`` or any law with ``linear`` true, k its ``stiffness()``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_bvp

from ..constants import G
from ..ski import Ski
from ..beam.mesh import BOOT_HALF_LENGTH
from ..snow.base import SnowLaw
from .running_surface import RunningSurface
from .static import ConvergenceError

TAN_FLAT = 1e-6  # below |tan phi| the cross-section is treated as flat (closed forms are 0/0)


def seed_line_loads(h, c, phi, w, k, two_sided=False):
    """f3 [N/m], m3 [N] and their derivatives w.r.t. h and phi (Sec. 5.2 closed forms)."""
    t = np.tan(phi)
    a = h + c
    if two_sided:
        f = -2.0 * k * w * a
        m = -2.0 * k * t * w ** 3 / 3.0
        sec2 = 1.0 + t * t
        return f, m, -2.0 * k * w + 0 * a, 0.0 * a, 0.0 * a, -2.0 * k * w ** 3 / 3.0 * sec2
    flat = np.abs(t) < TAN_FLAT
    ts = np.where(flat, 1.0, t)
    e1 = np.maximum(-(a - w * t), 0.0)
    e2 = np.maximum(-(a + w * t), 0.0)
    f = k * (e1 ** 2 - e2 ** 2) / (2 * ts)
    m = k / ts ** 2 * ((e2 ** 3 - e1 ** 3) / 3 + a * (e2 ** 2 - e1 ** 2) / 2)
    f_h = k * (e2 - e1) / ts
    f_t = k * w * (e1 + e2) / ts - k * (e1 ** 2 - e2 ** 2) / (2 * ts ** 2)
    m_h = k / ts ** 2 * ((e1 ** 2 - e2 ** 2) / 2 + a * (e1 - e2))
    m_t = -2 * m / ts - k * w / ts ** 2 * (e1 ** 2 + e2 ** 2 + a * (e1 + e2))
    # flat cross-section: uniform penetration -(h + c) over the whole width
    e0 = np.maximum(-a, 0.0)
    inside = (-a > 0).astype(float)
    f = np.where(flat, 2 * k * w * e0, f)
    m = np.where(flat, -2 * k * t * w ** 3 / 3 * inside, m)
    f_h = np.where(flat, -2 * k * w * inside, f_h)
    f_t = np.where(flat, 0.0, f_t)
    m_h = np.where(flat, 0.0, m_h)
    m_t = np.where(flat, -2 * k * w ** 3 / 3 * inside, m_t)
    sec2 = 1.0 + t * t
    return f, m, f_h, f_t * sec2, m_h, m_t * sec2


@dataclass
class BVPSolution:
    """Deflection h(x) [m], slope psi, moment M, shear Q, twist phi(x) [rad], torque N."""

    x: np.ndarray
    h: np.ndarray
    psi: np.ndarray
    M: np.ndarray
    Q: np.ndarray
    phi: np.ndarray
    N: np.ndarray
    Mx: float
    message: str
    niter: int
    ski: Ski
    law: SnowLaw
    edge_angle: float

    @property
    def running(self) -> RunningSurface:
        """The running surface read-offs, with the edge projected as in Mössner's linear
        theory: y = side w cos(phi) - (h + c) sin(phi) (the section turns about the foot
        of its normal on the snow surface)."""
        c = self.ski.interpolate("camber", self.x)
        w = self.ski.interpolate("half_width", self.x)
        side = -1.0 if self.edge_angle >= 0 else 1.0
        y_edge = side * w * np.cos(self.phi) - (self.h + c) * np.sin(self.phi)
        return RunningSurface(self.ski, self.law, self.x, -(self.h + c), np.tan(self.phi),
                              np.column_stack([self.x, y_edge]), self.edge_angle)


class SeedBVP:
    """Mössner's beam-on-snow problem for one ski and linear snow (Eq. 5.6), solved with scipy."""

    def __init__(self, ski: Ski, snow: SnowLaw, *, boot_half_length: float = BOOT_HALF_LENGTH,
                 dead_load: bool = True, g: float = G, nodes: int = 200, tol: float = 1e-4):
        if not snow.linear:
            raise ValueError(f"the thesis's linear theory (SeedBVP, --model seed) takes snow linear on first "
                             f"loading, p = k e (Eq. 5.6), only; got {snow.describe()}")
        self.ski, self.snow, self.k, self.two_sided = ski, snow, snow.stiffness(), snow.two_sided
        self.a, self.dead_load, self.g = boot_half_length, dead_load, g
        self.nodes, self.tol = nodes, tol
        self._last = None

    def _fields(self, x):
        ski = self.ski
        return (ski.interpolate("EI", x), ski.interpolate("GJ", x), ski.interpolate("half_width", x),
                ski.interpolate("camber", x), ski.interpolate("line_density", x))

    def _rhs(self, x, y, Fz, My, in_boot: bool):
        """Right-hand side of Eq. 5.9 on one piece of the ski (in or out of the boot)."""
        h, psi, M, Q, phi, N = y
        EI, GJ, w, c, rho = self._fields(x)
        f3, m3, *_ = seed_line_loads(h, c, phi, w, self.k, self.two_sided)
        a = self.a
        boot = Fz / (2 * a) + 3 * My * x / (2 * a ** 3) if in_boot else 0.0
        f = f3 - boot - (rho * self.g * np.cos(phi) if self.dead_load else 0.0)
        return np.vstack([-psi, M / EI, Q, -f, N / GJ, -m3])

    def _jac(self, x, y):
        h, psi, M, Q, phi, N = y
        EI, GJ, w, c, rho = self._fields(x)
        _, _, f_h, f_p, m_h, m_p = seed_line_loads(h, c, phi, w, self.k, self.two_sided)
        n = x.size
        J = np.zeros((6, 6, n))
        J[0, 1] = -1.0
        J[1, 2] = 1.0 / EI
        J[2, 3] = 1.0
        J[3, 0] = -f_h
        J[3, 4] = -(f_p + (rho * self.g * np.sin(phi) if self.dead_load else 0.0))
        J[4, 5] = 1.0 / GJ
        J[5, 0] = -m_h
        J[5, 4] = -m_p
        return J

    def _regions(self):
        """Breakpoints where the load is discontinuous: tail, boot (two halves), shovel."""
        a = self.a
        pts = [self.ski.x_tail] + ([-a] if a > 0 else []) + [0.0] + ([a] if a > 0 else []) + [self.ski.x_shovel]
        return np.array(pts)

    def solve(self, Fz: float, edge_angle: float, My: float = 0.0) -> BVPSolution:
        """Solve with the normal force Fz [N], My [N m] and the edge angle [rad] at x = 0.

        A boot half length of 0 makes Fz a point load at x = 0 (a jump of Q).
        """
        xb = self._regions()
        nreg = xb.size - 1
        i0 = int(np.flatnonzero(xb == 0.0)[0])        # region starting at the binding
        span = np.diff(xb)
        s = np.linspace(0.0, 1.0, self.nodes)
        point = self.a == 0
        in_boot = [not point and -self.a <= 0.5 * (xb[r] + xb[r + 1]) <= self.a for r in range(nreg)]

        def fun(s_, Y, p):
            out = np.empty_like(Y)
            for r in range(nreg):
                x = xb[r] + s_ * span[r]
                out[6 * r:6 * r + 6] = span[r] * self._rhs(x, Y[6 * r:6 * r + 6], Fz, My, in_boot[r])
            return out

        def fun_jac(s_, Y, p):
            J = np.zeros((6 * nreg, 6 * nreg, s_.size))
            for r in range(nreg):
                x = xb[r] + s_ * span[r]
                J[6 * r:6 * r + 6, 6 * r:6 * r + 6] = span[r] * self._jac(x, Y[6 * r:6 * r + 6])
            return J, np.zeros((6 * nreg, 1, s_.size))

        def bc(Y0, Y1, p):
            Mx = p[0]
            res = [Y0[2], Y0[3], Y0[5]]                                     # free tail end
            for r in range(nreg - 1):                                      # interfaces
                left, right = Y1[6 * r:6 * r + 6], Y0[6 * r + 6:6 * r + 12]
                jump = np.zeros(6)
                if r + 1 == i0:
                    jump[5] = -Mx                                           # edging torque: N jumps by -Mx
                    if point:
                        jump[3] = Fz                                        # point load: Q jumps by +Fz
                res.extend(right - left - jump)
            res.extend([Y1[-4], Y1[-3], Y1[-1]])                            # free shovel end
            res.append(Y0[6 * i0 + 4] - edge_angle)                         # edge angle at the binding
            return np.array(res)

        Y, p = self._initial(s, Fz, edge_angle, nreg)
        sol = solve_bvp(fun, bc, s, Y, p=p, fun_jac=fun_jac, tol=self.tol, max_nodes=20000)
        if not sol.success and self._last is not None:      # a poor warm start: try the rigid guess
            self._last = None
            Y, p = self._initial(s, Fz, edge_angle, nreg)
            sol = solve_bvp(fun, bc, s, Y, p=p, fun_jac=fun_jac, tol=self.tol, max_nodes=20000)
        if not sol.success:
            self._last = None
            raise ConvergenceError(f"scipy solve_bvp did not converge (Fz = {Fz} N, edge angle "
                               f"{np.degrees(edge_angle):.2f} deg): {sol.message}")
        self._last = (sol.x, sol.y, sol.p)
        xs = [xb[r] + sol.x * span[r] for r in range(nreg)]
        x = np.concatenate([xs[0]] + [xr[1:] for xr in xs[1:]])
        Yfull = np.concatenate([sol.y[0:6]] + [sol.y[6 * r:6 * r + 6, 1:] for r in range(1, nreg)], axis=1)
        return BVPSolution(x, *Yfull, Mx=float(sol.p[0]), message=sol.message, niter=sol.niter,
                           ski=self.ski, law=self.snow, edge_angle=float(edge_angle))

    def _initial(self, s, Fz, edge_angle, nreg):
        """A rigid ski sunk so that the snow carries the load (or the last solution)."""
        if self._last is not None and self._last[1].shape[0] == 6 * nreg:
            s_old, Y_old, p_old = self._last
            Y = np.vstack([np.interp(s, s_old, row) for row in Y_old])
            Y[4::6] += edge_angle - Y_old[4, -1]
            return Y, p_old.copy()
        xs = np.linspace(self.ski.x_tail, self.ski.x_shovel, 400)
        EI, GJ, w, c, rho = self._fields(xs)
        total = Fz + (np.trapezoid(rho, xs) * self.g * np.cos(edge_angle) if self.dead_load else 0.0)
        from scipy.optimize import brentq

        def carried(h0):
            f3 = seed_line_loads(np.full_like(xs, h0), c, np.full_like(xs, edge_angle), w, self.k, self.two_sided)[0]
            return np.trapezoid(f3, xs) - total

        top = float(np.max(w * np.tan(edge_angle) - c)) + 1e-9
        low = top - 1e-3
        while carried(low) < 0:
            low = top - 2 * (top - low)
        h0 = brentq(carried, low, top)
        Y = np.zeros((6 * nreg, s.size))
        Y[0::6] = h0
        Y[4::6] = edge_angle
        return Y, np.array([total * float(np.interp(0.0, xs, w)) * 0.9 * np.sign(edge_angle)])
