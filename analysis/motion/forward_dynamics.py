"""Forward simulation of a linked-segment model with given joint torques (for verification).

Written independently of :mod:`analysis.motion.inverse_dynamics`: minimal
coordinates (the absolute orientations of all segments but the root, whose
motion is prescribed), positions by walking the tree from the root, and the
equations of motion by the principle of virtual power
sum_i J_i^T m_i (r_i'' - g) + I_i phi_i'' e_i = Q (no Lagrange multipliers).
A joint torque T acts +T on the child and -T on the parent.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np
from scipy.integrate import solve_ivp

from ..constants import G
from .segments import LinkedSegments, rotate, rotate_derivative

RootMotion = Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray, float, float, float]]
# t -> (r, r', r'', phi, phi', phi'') of the root segment's COM and orientation
TorqueLaw = Callable[[float, np.ndarray, np.ndarray], np.ndarray]
# (t, relative joint angles, their rates) -> joint torques, in the order of model.joints


@dataclass
class Simulation:
    """Sampled forward solution: Cartesian y, y', y'' (n, 3N) and the joint torques (n, n_joints)."""

    t: np.ndarray
    y: np.ndarray
    yd: np.ndarray
    ydd: np.ndarray
    torques: np.ndarray
    model: LinkedSegments
    g: float

    def knee_force_on_shank(self) -> np.ndarray:
        """Force of the thigh on the shank by Newton's law for everything above the knee [N]."""
        above = [self.model.index(s) for s in self.model.subtree(self.model.joint("knee").child)]
        F = np.zeros((self.t.size, 2))
        for i in above:
            m = self.model.segments[i].mass
            F[:, 0] -= m * self.ydd[:, 3 * i]
            F[:, 1] -= m * (self.ydd[:, 3 * i + 1] + self.g)
        return F

    def joint_torque(self, point: str) -> np.ndarray:
        k = [j.point for j in self.model.joints].index(point)
        return self.torques[:, k]

    def landmarks(self) -> dict[str, np.ndarray]:
        return self.model.point_positions(self.y)


class ForwardDynamics:
    """Integrate the model with the root driven by ``root_motion`` and joint torques ``torque``."""

    def __init__(self, model: LinkedSegments, root_motion: RootMotion, torque: TorqueLaw, *, g: float = G):
        self.model, self.root_motion, self.torque, self.g = model, root_motion, torque, g
        self.order = model.order()
        self.free = [s for s in self.order if s != model.root]          # one angle each
        self.dof = {s: k for k, s in enumerate(self.free)}

    def relative_angles(self, phi: Mapping[str, float], rate: Mapping[str, float]):
        q = np.array([phi[j.child] - phi[j.parent] for j in self.model.joints])
        qd = np.array([rate[j.child] - rate[j.parent] for j in self.model.joints])
        return q, qd

    def kinematics(self, t: float, theta: np.ndarray, theta_d: np.ndarray):
        """Positions, velocities, the acceleration Jacobian J (2 x n_dof per segment) and bias c."""
        m = self.model
        r0, v0, a0, p0, pd0, pdd0 = self.root_motion(t)
        n = len(self.free)
        phi = {m.root: p0}
        rate = {m.root: pd0}
        for s in self.free:
            phi[s], rate[s] = theta[self.dof[s]], theta_d[self.dof[s]]
        pos, vel, jac, bias = {m.root: np.asarray(r0, float)}, {m.root: np.asarray(v0, float)}, \
            {m.root: np.zeros((2, n))}, {m.root: np.asarray(a0, float)}
        for s in self.free:
            j = m.parent_joint(s)
            P = j.parent
            a = m.segment(P).point(j.point)
            b = m.segment(s).point(j.point)
            ra, rb = np.array(rotate(phi[P], *a)), np.array(rotate(phi[s], *b))
            da, db = np.array(rotate_derivative(phi[P], *a)), np.array(rotate_derivative(phi[s], *b))
            pos[s] = pos[P] + ra - rb
            vel[s] = vel[P] + da * rate[P] - db * rate[s]
            J = jac[P].copy()
            c = bias[P] - ra * rate[P] ** 2 + rb * rate[s] ** 2
            if P == m.root:
                c = c + da * pdd0
            else:
                J[:, self.dof[P]] += da
            J[:, self.dof[s]] -= db
            jac[s], bias[s] = J, c
        return phi, rate, pos, vel, jac, bias, pdd0

    def accelerations(self, t: float, theta: np.ndarray, theta_d: np.ndarray):
        m = self.model
        phi, rate, pos, vel, jac, bias, pdd0 = self.kinematics(t, theta, theta_d)
        n = len(self.free)
        M = np.zeros((n, n))
        f = np.zeros(n)
        gvec = np.array([0.0, -self.g])
        for s in self.order:
            seg = m.segment(s)
            M += seg.mass * jac[s].T @ jac[s]
            f -= seg.mass * jac[s].T @ (bias[s] - gvec)
            if s != m.root:
                M[self.dof[s], self.dof[s]] += seg.inertia
        q, qd = self.relative_angles(phi, rate)
        T = np.asarray(self.torque(t, q, qd), dtype=float)
        for k, jnt in enumerate(m.joints):
            if jnt.child in self.dof:
                f[self.dof[jnt.child]] += T[k]
            if jnt.parent in self.dof:
                f[self.dof[jnt.parent]] -= T[k]
        theta_dd = np.linalg.solve(M, f)
        return theta_dd, phi, rate, pos, vel, jac, bias, pdd0, T

    def simulate(self, theta0: Mapping[str, float], t_eval: np.ndarray, *,
                 theta_d0: Mapping[str, float] | None = None, rtol: float = 1e-10, atol: float = 1e-12) -> Simulation:
        n = len(self.free)
        x0 = np.zeros(2 * n)
        for s in self.free:
            x0[self.dof[s]] = theta0[s]
            x0[n + self.dof[s]] = (theta_d0 or {}).get(s, 0.0)

        def rhs(t, x):
            return np.r_[x[n:], self.accelerations(t, x[:n], x[n:])[0]]

        sol = solve_ivp(rhs, (float(t_eval[0]), float(t_eval[-1])), x0, t_eval=t_eval, method="DOP853",
                        rtol=rtol, atol=atol)
        if not sol.success:
            raise RuntimeError(f"forward simulation failed: {sol.message}")
        N = len(self.model.segments)
        y, yd, ydd = (np.zeros((t_eval.size, 3 * N)) for _ in range(3))
        torques = np.zeros((t_eval.size, len(self.model.joints)))
        for k, t in enumerate(sol.t):
            th, thd = sol.y[:n, k], sol.y[n:, k]
            thdd, phi, rate, pos, vel, jac, bias, pdd0, T = self.accelerations(t, th, thd)
            torques[k] = T
            for s in self.order:
                i = self.model.index(s)
                acc = jac[s] @ thdd + bias[s]
                y[k, 3 * i:3 * i + 2], yd[k, 3 * i:3 * i + 2], ydd[k, 3 * i:3 * i + 2] = pos[s], vel[s], acc
                y[k, 3 * i + 2] = phi[s]
                yd[k, 3 * i + 2] = rate[s]
                ydd[k, 3 * i + 2] = pdd0 if s == self.model.root else thdd[self.dof[s]]
        return Simulation(t=sol.t, y=y, yd=yd, ydd=ydd, torques=torques, model=self.model, g=self.g)
