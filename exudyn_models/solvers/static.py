"""Static solution of a ski on snow and everything read off it (Sec. 5.2, 5.3).

:func:`solve_static` loads a :class:`~exudyn_models.beam.SkiSystem`, solves it with
Exudyn's static Newton solver and returns a :class:`StaticSolution`.  A solve
that does not converge, or whose snow reaction does not carry the applied
load, raises :class:`ConvergenceError`: nothing that looks like a result comes
out of a failure.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..beam import BootLoad, SkiSystem
from ..foundation import SurfaceState
from ..snow.elastic import SOFT_SNOW
from ..snow.scaled import ScaledSnow, secant_stiffness
from .running_surface import RunningSurface


# SOFT_SNOW [N/m^3], the soft snow of the thesis (Mössner, Sec. 5.2, ElasticSnow's default k), is the
# stiffness on which Newton converges from the rigid ski; harder snow is reached from it by the
# snow-stiffness continuation (``_stiffness_continuation``).
#: Stiffness ratio per solve of that continuation.
STIFFNESS_STEP = 4.0


class ConvergenceError(RuntimeError):
    """The static solver did not converge (the message says why)."""


@dataclass
class StaticSolution:
    """A converged static state of the ski on the snow.

    Coordinates: x along the ski [m] (origin at the binding), y across, z up from
    the undisturbed snow surface.  ``edge_angle`` [rad] is the one prescribed at
    the binding; angles inside are radians.
    """

    system: SkiSystem
    q: np.ndarray                  # displacement coordinates of the beam nodes
    load: BootLoad
    edge_angle: float
    stations: int = 401
    width_samples: int = 41
    # what the solve used, kept so that reading the solution later (after the system has been
    # solved again) still describes this state: the law at this edge angle and the snow's memory
    law: object = None
    memory: object = None

    def __post_init__(self):
        self.q = np.array(self.q, dtype=float)
        if self.law is None:
            self.law = self.system.foundation.law
        if self.memory is None and self.law.has_memory and self.system.foundation.state is not None:
            self.memory = self.system.foundation.state.copy()

    @property
    def normal_at_binding(self) -> np.ndarray:
        """n0 = (0, -sin phi0, cos phi0) of this solution's edge angle."""
        return np.array([0.0, -np.sin(self.edge_angle), np.cos(self.edge_angle)])

    # -- fields along the ski ------------------------------------------------------------
    @property
    def q_abs(self) -> np.ndarray:
        return self.system.q_ref + self.q

    @cached_property
    def x(self) -> np.ndarray:
        return np.linspace(self.system.ski.x_tail, self.system.ski.x_shovel, self.stations)

    @cached_property
    def surface(self) -> SurfaceState:
        maps = self.system.element.point_maps(self.system.mesh, self.x)
        state = self._nearest_memory() if self.law.has_memory else None
        return self.system.foundation.surface(self.q_abs, maps, state, law=self.law)

    @property
    def deflection(self) -> np.ndarray:
        """h(x) [m]: height of the ski axis along the running-surface normal (Eq. 5.7)."""
        s = self.surface
        return -(s.e0 + s.c)

    @property
    def twist(self) -> np.ndarray:
        """phi(x) [rad]: rotation of the cross-section relative to the snow surface."""
        u = self.surface.u
        return np.arctan2(u[:, 5], u[:, 4])

    def edge_curve(self) -> np.ndarray:
        """(stations, 3) world positions of the loaded edge of the running surface [m]."""
        s = self.surface
        side = -1.0 if self.edge_angle >= 0 else 1.0
        return s.u[:, 0:3] + (side * s.w)[:, None] * s.u[:, 3:6] + s.c[:, None] * s.normal

    @cached_property
    def running(self) -> RunningSurface:
        """Penetration, pressure, contact and the loaded edge (see :class:`RunningSurface`)."""
        s = self.surface
        pressure_of = None
        if self.law.has_memory:
            state = self._nearest_memory()
            strips = self.system.foundation.strips

            def pressure_of(e):
                eta = np.linspace(-1.0, 1.0, e.shape[1])
                j = np.clip(((eta + 1.0) / 2.0 * strips).astype(int), 0, strips - 1)
                local = state.__class__(**{k: v[:, j] for k, v in vars(state).items()})
                return self.law.pressure(e, local)[0]
        return RunningSurface(self.system.ski, self.law, self.x, s.e0, s.t,
                              self.edge_curve()[:, 0:2], self.edge_angle, self.width_samples, pressure_of)

    def _nearest_memory(self):
        """The snow memory of the integration point nearest to each station."""
        nearest = np.abs(self.x[:, None] - self.system.maps.x[None, :]).argmin(axis=1)
        return self.memory.__class__(**{k: v[nearest] for k, v in vars(self.memory).items()})

    @property
    def contact_ratio(self) -> float:
        return self.running.contact_ratio

    @property
    def max_pressure(self) -> float:
        return self.running.max_pressure

    def turn_radius(self):
        return self.running.turn_radius()

    # -- forces ---------------------------------------------------------------------------
    @cached_property
    def binding_torques(self) -> dict[str, float]:
        """Loads the skier applies at the binding, from the equilibrium of the ski [N m, N].

        ``Mx`` is the edging torque (the reaction of the prescribed edge angle),
        ``My`` the pitching torque, ``Fy`` the lateral force the binding holds.
        """
        sysm = self.system
        qa = self.q_abs
        s = sysm.foundation.surface(qa, state=self.memory, law=self.law)
        b = _binding_position(sysm, qa)
        W = sysm.maps.weight
        f_snow = (W * s.integral.F)[:, None] * s.normal
        m_snow = (W * s.integral.M)[:, None] * s.normal
        torque = np.cross(s.u[:, 0:3] - b, f_snow).sum(0) + np.cross(s.u[:, 3:6], m_snow).sum(0)
        force = f_snow.sum(0)
        n0 = self.normal_at_binding
        if sysm.dead_load:
            fd = -(W * sysm.rho * sysm.g * np.cos(self.edge_angle))[:, None] * n0
            torque += np.cross(s.u[:, 0:3] - b, fd).sum(0)
            force += fd.sum(0)
        bm = sysm.boot_maps
        ub = bm.evaluate(qa)
        fb = np.array([self.load.Fz]) if self.load.is_point_load else self.load.line_load(bm.x)
        fboot = -(bm.weight * fb)[:, None] * n0
        torque += np.cross(ub[:, 0:3] - b, fboot).sum(0)
        force += fboot.sum(0)
        # what the binding must add to bring the ski into equilibrium
        return {"Mx": float(-torque[0]), "My_residual": float(-torque[1]), "Mz": float(-torque[2]),
                "Fx": float(-force[0]), "Fy": float(-force[1]), "Fz_residual": float(-force[2])}

    @property
    def Mx(self) -> float:
        """Edging torque at the binding [N m]: the reaction of the prescribed edge angle."""
        return self.binding_torques["Mx"]

    @cached_property
    def snow_force(self) -> np.ndarray:
        """Resultant snow force on the ski [N] (world frame)."""
        s = self.system.foundation.surface(self.q_abs, state=self.memory, law=self.law)
        return ((self.system.maps.weight * s.integral.F)[:, None] * s.normal).sum(axis=0)

    def key_figures(self) -> dict[str, float]:
        run = self.running
        out = {"Fz": self.load.Fz, "My": self.load.My, "phi_deg": float(np.degrees(self.edge_angle)),
               "Mx": self.Mx, "contact_ratio": run.contact_ratio, "max_pressure": run.max_pressure,
               "max_pressure_x": run.max_pressure_x, "max_penetration": run.max_penetration,
               "binding_lateral_force": self.binding_torques["Fy"]}
        if self.edge_angle != 0:
            out["r"] = float(run.turn_radius().radius)
        return out


def _binding_position(system: SkiSystem, q_abs: np.ndarray) -> np.ndarray:
    m = system.element.coordinates_per_node
    node = q_abs.reshape(-1, m)[system.mesh.binding_node]
    return np.array([node[0], 0.0, node[1]]) if system.element.planar else node[0:3].copy()


def solve_static(system: SkiSystem, load: BootLoad, edge_angle: float = 0.0, *,
                 initial: np.ndarray | None = None, equilibrium_tolerance: float = 1e-6) -> StaticSolution:
    """Apply ``load`` with ``edge_angle`` [rad] at the binding and solve statics.

    ``initial`` are displacement coordinates to start Newton from (default: the
    rigid ski sunk until the snow carries the load).  When that solve fails, hard
    snow is reached by continuation in the snow's stiffness from soft snow
    (``_stiffness_continuation``), else the load is raised in steps
    (``_continuation``).  Raises ConvergenceError when Newton fails or the snow reaction does not balance the applied load (checked
    along the snow normal to ``equilibrium_tolerance`` relative).
    """
    system.set_loads(load, edge_angle)
    ok, q, message = system.solve_static(initial)
    if not ok and load.Fz > 0:
        for fallback in (_stiffness_continuation, _continuation):
            ok, q, message = fallback(system, load, edge_angle, message)
            if ok:
                break
    if not ok:
        raise ConvergenceError(f"static solve failed (Fz = {load.Fz:.1f} N, edge angle "
                               f"{np.degrees(edge_angle):.2f} deg, snow {system.snow.describe()}): {message}")
    sol = StaticSolution(system=system, q=q, load=load, edge_angle=float(edge_angle))
    applied_z = system.applied_force * system.normal_at_binding[2]
    carried_z = float(sol.snow_force[2])
    if abs(carried_z - applied_z) > equilibrium_tolerance * max(abs(applied_z), 1.0):
        raise ConvergenceError(f"the snow carries {carried_z:.3f} N normal to its surface but "
                               f"{applied_z:.3f} N are applied: not in equilibrium")
    return sol


def _stiffness_continuation(system: SkiSystem, load: BootLoad, edge_angle: float, first_failure: str
                            ) -> tuple[bool, np.ndarray | None, str]:
    """Snow-stiffness continuation after a failed direct solve on hard snow: solve on the law
    made as soft as ``SOFT_SNOW`` (``ScaledSnow``), then raise its stiffness by
    ``STIFFNESS_STEP`` per solve, each from the last, up to the law itself.
    Returns (converged, coordinates, message); not tried for soft laws or laws with memory."""
    law = system.foundation.law
    if law.has_memory:
        return False, None, first_failure
    stiffness = secant_stiffness(law)
    if not stiffness > STIFFNESS_STEP * SOFT_SNOW:
        return False, None, first_failure
    steps = math.ceil(math.log(stiffness / SOFT_SNOW) / math.log(STIFFNESS_STEP))
    q = None
    try:
        for i in range(steps + 1):
            scale = (SOFT_SNOW / stiffness) ** (1.0 - i / steps)
            system.foundation.law = ScaledSnow(law, scale) if i < steps else law
            ok, q_new, message = system.solve_static(q)
            if not ok:
                return False, q_new, (f"{first_failure}; snow-stiffness continuation failed at {scale:.3g} "
                                      f"of the stiffness: {message}")
            q = q_new
    finally:
        system.foundation.law = law
    return True, q, ""


def _continuation(system: SkiSystem, load: BootLoad, edge_angle: float, first_failure: str,
                  steps: int = 8) -> tuple[bool, np.ndarray, str]:
    """Load continuation after a failed direct solve: raise Fz in steps from a light load,
    each step starting from the last.  Returns (converged, coordinates, message)."""
    q = None
    for i in range(1, steps + 1):
        step = BootLoad(load.Fz * i / steps, load.My * i / steps, load.half_length)
        system.set_loads(step, edge_angle)
        ok, q_new, message = system.solve_static(q)
        if not ok:
            return False, q_new, f"{first_failure}; load continuation failed at {i}/{steps} of the load: {message}"
        q = q_new
    return True, q, ""


def solve_for_edging_torque(system: SkiSystem, load: BootLoad, Mx: float, *,
                            bracket: tuple[float, float] = (1e-3, 1.45), xtol: float = 1e-7) -> StaticSolution:
    """The static state under an applied edging torque Mx [N m] (abstract 6.3).

    An applied torque has no stable static path from the flat ski, so the edge
    angle at the binding is found instead such that its reaction equals Mx
    (Brent's method on phi0).  Raises ValueError when no edge angle in
    ``bracket`` [rad] gives Mx: a torque above about Fz times half the width
    rolls the ski over its edge.
    """
    from scipy.optimize import brentq

    cache: dict[float, StaticSolution] = {}
    last = {"q": None}

    def gap(phi):
        try:
            sol = solve_static(system, load, phi, initial=last["q"])
        except ConvergenceError:
            sol = solve_static(system, load, phi)
        last["q"] = sol.q
        cache[phi] = sol
        return sol.Mx - Mx

    lo, hi = bracket
    g_lo = gap(lo)
    try:
        g_hi = gap(hi)
    except ConvergenceError as exc:
        raise ValueError(f"edging torque {Mx} N m: the ski cannot be held at {np.degrees(hi):.1f} deg ({exc})") from None
    if g_lo * g_hi > 0:
        raise ValueError(f"no edge angle between {np.degrees(lo):.1f} and {np.degrees(hi):.1f} deg gives an edging "
                         f"torque of {Mx} N m with Fz = {load.Fz} N (reactions {g_lo + Mx:.2f} to {g_hi + Mx:.2f} N m): "
                         "the ski would roll over its edge")
    phi = brentq(gap, lo, hi, xtol=xtol)
    return cache[phi] if phi in cache else solve_static(system, load, phi)
