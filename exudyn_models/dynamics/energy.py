"""Energy balance of a time simulation: kinetic + potential + elastic against the work of snow and friction.

For a system on still snow (the inertial slope frame) with gravity as the only
conservative external load,

    T(t) + V(t) + U(t) + W_snow(t) + W_friction(t) + W_guidance(t) - W_applied(t) = T(0) + V(0) + U(0),

with the kinetic energy T = 1/2 v^T M(q) v (Exudyn's mass matrix at the
state), the potential of gravity V (skis: -Q_g . q with the consistent load
Q_g = G g, which is linear in the coordinates; the sledge's frame: -m g . r),
the elastic energy U of the beams, and the work the skis do on the snow
(pressure, friction, side guidance: recorded at every step by
``simulate(..., energy=True)``) and the work of the other loads (binding loads).

U is computed independently of the integration: the beams' internal forces
are conservative, so U(q) = -int_0^1 f_int(s q) . q ds (from the stress-free
reference, q the displacement), with f_int Exudyn's ODE2 right-hand side of the
elements alone (snow object and gravity switched off, velocities zero),
Gauss-Legendre in s.  The balance then checks the mass matrix, the loads, the
constraint forces (ideal joints do no work) and the integrator together.
"""
from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np

from .results import DynamicsResult


@dataclass
class EnergyBalance:
    """Energies and works [J] at the recorded states."""

    time: np.ndarray
    kinetic: np.ndarray
    potential: np.ndarray
    elastic: np.ndarray
    work: dict[str, np.ndarray]

    @property
    def mechanical(self) -> np.ndarray:
        return self.kinetic + self.potential + self.elastic

    @property
    def dissipated(self) -> np.ndarray:
        """Work done on the snow (pressure, friction, guidance) minus the applied loads' work."""
        w = sum(self.work[k] for k in ("snow_pressure", "friction", "side_guidance"))
        return w - self.work["applied"]

    @property
    def residual(self) -> np.ndarray:
        """E_mech(t) + W(t) - E_mech(0): zero for an exact balance."""
        return self.mechanical + self.dissipated - self.mechanical[0]

    def relative_error(self, start: int = 0) -> float:
        """max |residual(t) - residual(t_start)| over the largest energy exchanged (the larger of
        the changes of T + V and of the works), from the recorded state ``start`` on.

        The first step of a run starts from zero accelerations (the elements' mass matrix is
        singular, see flexible_ski), which is not consistent when a system is released: that
        step alone leaves an O(h) offset; ``start=1`` measures the balance after it.
        """
        r = self.residual[start:] - self.residual[start]
        scale = max(np.ptp(self.kinetic + self.potential), np.max(np.abs(self.dissipated)), 1e-12)
        return float(np.max(np.abs(r)) / scale)

    def start_offset(self, start: int = 1) -> float:
        """residual(t_start) relative to the energy exchanged: the start step's error."""
        scale = max(np.ptp(self.kinetic + self.potential), np.max(np.abs(self.dissipated)), 1e-12)
        return float(abs(self.residual[start]) / scale)


class _Evaluator:
    """Exudyn's ODE2 right-hand side and mass matrix at given states (restores the system after)."""

    def __init__(self, system):
        self.system, self.mbs = system, system.mbs
        sd = self.mbs.systemData
        cur = exu.ConfigurationType.Current
        self.saved = (sd.GetSystemState(cur), np.array(sd.GetODE2Coordinates_tt(cur)))
        self.solver = exu.MainSolverImplicitSecondOrder()
        s = exu.SimulationSettings()
        s.linearSolver.solverType = exu.LinearSolverType.EXUdense
        s.solution.file.write = False
        s.solution.sensors.active = False
        s.timeIntegration.generalizedAlpha.computeInitialAccelerations = False
        s.timeIntegration.verboseMode = 0
        self.solver.InitializeSolver(self.mbs, s)
        self.n = sd.ODE2Size()

    def set_state(self, q, v):
        sd = self.mbs.systemData
        sd.SetODE2Coordinates(np.asarray(q, dtype=float))
        sd.SetODE2Coordinates_t(np.asarray(v, dtype=float))

    def rhs(self, q) -> np.ndarray:
        self.set_state(q, np.zeros(self.n))
        self.solver.ComputeODE2RHS(self.mbs)
        return np.asarray(self.solver.GetSystemResidual())[: self.n].copy()

    def mass(self, q) -> np.ndarray:
        self.set_state(q, np.zeros(self.n))
        self.solver.ComputeMassMatrix(self.mbs)
        return np.asarray(self.solver.GetSystemMassMatrix())[: self.n, : self.n].copy()

    def restore(self):
        sd = self.mbs.systemData
        cur = exu.ConfigurationType.Current
        sd.SetSystemState(self.saved[0], cur)
        sd.SetODE2Coordinates_tt(self.saved[1], cur)


def energy_balance(system, result: DynamicsResult, points: int = 8, every: int = 1) -> EnergyBalance:
    """The energy balance of ``result`` (run with ``energy=True``) on ``system`` (still snow)."""
    if not result.energy:
        raise ValueError("energy_balance needs a simulation run with energy=True")
    if system.frame.moving:
        raise ValueError("the energy balance holds in the inertial slope frame only (this system's frame moves)")
    idx = np.arange(0, result.time.size, every)
    if idx[-1] != result.time.size - 1:
        idx = np.append(idx, result.time.size - 1)
    s, ws = np.polynomial.legendre.leggauss(points)
    s, ws = 0.5 * (s + 1.0), 0.5 * ws
    ev = _Evaluator(system)
    gravity_loads = system.gravity_loads() if hasattr(system, "gravity_loads") else []
    try:
        system.snow_on = False
        for load, _ in gravity_loads:
            system.mbs.SetLoadParameter(load, "loadVector", [0.0, 0.0, 0.0])
        T, V, U = [], [], []
        Qg = system.G @ system.frame.gravity(0.0)
        for k in idx:
            q, v = result.q[k], result.q_t[k]
            M = ev.mass(q)
            T.append(0.5 * float(v @ M @ v))
            U.append(-sum(w * float(ev.rhs(si * q) @ q) for si, w in zip(s, ws)))
            V.append(-float(Qg @ (system.q_ref + q[: system.n_coordinates])) + system.body_potential(q))
    finally:
        system.snow_on = True
        for load, vector in gravity_loads:
            system.mbs.SetLoadParameter(load, "loadVector", list(vector))
        ev.restore()
    work = result.work()
    t = result.time[idx]
    work_at = {k: np.interp(t, result.power_time, w) for k, w in work.items()}
    return EnergyBalance(t, np.array(T), np.array(V), np.array(U), work_at)
