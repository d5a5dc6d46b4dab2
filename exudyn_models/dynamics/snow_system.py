"""Skis on snow as one Exudyn system: the ANCF skis, one generic object for everything the snow does.

All skis of a system share one ObjectGenericODE2 over all their nodes.  Its
force user function returns, in one vectorized call for every integration
point of every ski (:class:`~exudyn_models.foundation.SnowFoundation`):

* the snow's pressure, friction and side guidance;
* gravity (and, in a moving frame, the frame's fictitious forces) on the
  ski's mass, ``Q = G a`` with the consistent matrix of ``FlexibleSki.gravity_matrix``;
* the loads of any ``BindingLoads`` (the skier's forces on the boot region);

its Jacobian user function the analytic dQ/dq and dQ/dq_t; it has no mass
(the elements carry the ski's).  After every
converged step (Exudyn's post-step function) the snow's groove is written,
so the next step sees the snow as the ski left it.

The Jacobian convention of ObjectGenericODE2 (checked on a test oscillator):
the user function returns -(f_ODE2 dQ/dq + f_ODE2_t dQ/dq_t).
"""
from __future__ import annotations

import math

import exudyn as exu
import numpy as np
import scipy.sparse as sp
from exudyn.itemInterface import ObjectGenericODE2

from analysis.track import CircleFitError, fit_circle_algebraic

from ..foundation import CoulombFriction, SideGuidance, SnowFoundation, StillSnow, concatenate_maps
from ..foundation.snow_frame import CROSS_Z
from ..snow.base import SnowLaw
from ..snow.groove import GROOVE_CELL, SnowGroove
from .flexible_ski import FlexibleSki


#: an edge sliding out of its groove faster than this [m/s] skids (observations, skid flags)
SKID_SPEED = 0.05
#: updates of the Newton matrix in a row that may keep the snow object's part (SnowContactSystem)
SNOW_JACOBIAN_REUSE = 2


class SnowContactSystem:
    """Flexible skis on one snow in one Exudyn ``MainSystem`` (not yet assembled).

    Subclasses add their bodies, joints and loads, then call :meth:`assemble`.
    ``groove_cell`` [m] is the node spacing of the snow's memory (laws with memory).
    """

    def __init__(self, skis: list[FlexibleSki], snow: SnowLaw, *, frame=None,
                 friction: CoulombFriction | None = None, guidance: SideGuidance | None = None,
                 groove_cell: float = GROOVE_CELL, width_points: int = 3, strips: int = 24, gravity: bool = True):
        if not skis:
            raise ValueError("a snow contact system needs at least one ski")
        self.skis, self.snow = list(skis), snow
        self.frame = StillSnow() if frame is None else frame
        self.friction, self.guidance = friction, guidance
        self.gravity_on = bool(gravity)
        self.SC = exu.SystemContainer()
        self.mbs = self.SC.AddSystem()
        offset = 0
        for ski in self.skis:
            ski.offset = offset
            ski.add_to(self.mbs)
            offset += ski.n_coordinates
        self.n_coordinates = offset
        self.q_ref = np.concatenate([s.q_ref for s in self.skis])
        self.groove = SnowGroove(snow, groove_cell) if snow.has_memory else None
        self.foundation = SnowFoundation.combined([(s.ski, s.shifted(s.maps)) for s in self.skis], snow,
                                                  width_points=width_points, strips=strips, friction=friction,
                                                  guidance=guidance, groove=self.groove, frame=self.frame)
        if self.groove is not None:
            stations = [s.stations(0.5 * groove_cell) for s in self.skis]
            self.foundation.set_commit_stations(
                concatenate_maps([s.point_maps(x) for s, x in zip(self.skis, stations)]),
                np.concatenate([s.ski.interpolate("half_width", x) for s, x in zip(self.skis, stations)]),
                np.concatenate([s.ski.interpolate("camber", x) for s, x in zip(self.skis, stations)]))
        self.G = np.zeros((self.n_coordinates, 3))
        for s in self.skis:
            self.G[s.offset:s.offset + s.n_coordinates] = s.gravity_matrix()
        self._frame_matrices()
        self.loads: list = []
        self.calls = {"force": 0, "jacobian": 0}
        self.last: dict | None = None
        #: how many Newton-matrix updates in a row may reuse the snow object's part of the last one
        #: (same step size): the beams' part is what ages (docs/dynamics.md, Speed); 0 = always new
        self.snow_jacobian_reuse = SNOW_JACOBIAN_REUSE
        self._snow_jacobian: dict | None = None
        mass = exu.MatrixContainer()
        mass.SetWithSparseMatrix(np.zeros((0, 3)), self.n_coordinates, self.n_coordinates)
        nodes = [n for s in self.skis for n in s.nodes]
        self.snow_object = self.mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=nodes, massMatrix=mass, forceUserFunction=self._force,
            jacobianUserFunction=self._jacobian))
        self.assembled = False
        #: sign that turns Exudyn's constraint 'Force' output into the reaction on the second
        #: marker: +1 after a static solve, -1 after a dynamic step (Exudyn 1.13 gives the
        #: Lagrange multipliers opposite signs in its static and dynamic solvers)
        self.multiplier_sign = 1.0
        #: False switches the snow object off (its force is zero): the energy balance evaluates
        #: the elements' internal forces alone
        self.snow_on = True
        #: start of the step Exudyn is taking (the end of the last converged one) [s]
        self.step_start = 0.0
        #: functions f(t) called after every converged step (recorders)
        self.observers: list = []
        #: True while a static solve runs (the step hooks do nothing then)
        self.static_solve = False

    def _frame_matrices(self) -> None:
        """Translational mass in the plane and its e_z x coupling (fictitious forces of a moving frame)."""
        rows, cols, vals_xy, vals_cross = [], [], [], []
        for s in self.skis:
            m = s.shifted(s.maps)
            w = m.weight * s.rho
            Bp = m.B[:, 0:3, :]
            Kxy = np.einsum("g,gai,gaj->gij", w, Bp[:, 0:2, :], Bp[:, 0:2, :])
            Kc = np.einsum("g,gai,ab,gbj->gij", w, Bp, CROSS_Z, Bp)
            r = np.repeat(m.idx[:, :, None], m.idx.shape[1], axis=2)
            c = np.repeat(m.idx[:, None, :], m.idx.shape[1], axis=1)
            rows.append(r.ravel())
            cols.append(c.ravel())
            vals_xy.append(Kxy.ravel())
            vals_cross.append(Kc.ravel())
        shape = (self.n_coordinates, self.n_coordinates)
        rows, cols = np.concatenate(rows), np.concatenate(cols)
        self.M_xy = sp.coo_matrix((np.concatenate(vals_xy), (rows, cols)), shape=shape).tocsr()
        self.M_cross = sp.coo_matrix((np.concatenate(vals_cross), (rows, cols)), shape=shape).tocsr()

    # -- assembly -----------------------------------------------------------------------------
    def add_load(self, load) -> None:
        """A load provider: ``force(q_abs, q_t, t) -> Q`` and ``jacobian(...) -> (trip_q, trip_v)``."""
        self.loads.append(load)

    def assemble(self) -> None:
        """Assemble; Exudyn's pre- and post-step functions call ``before_step(t_start)`` and
        ``after_step(t)`` (and the ``observers``) around every step."""
        self.mbs.SetPreStepUserFunction(self._pre_step)
        self.mbs.SetPostStepUserFunction(self._post_step)
        self.mbs.Assemble()
        self.assembled = True

    def ski_coordinates(self, configuration=exu.ConfigurationType.Current) -> tuple[np.ndarray, np.ndarray]:
        """(absolute coordinates, velocities) of all ski nodes."""
        sd = self.mbs.systemData
        q = np.asarray(sd.GetODE2Coordinates(configuration=configuration))[: self.n_coordinates]
        v = np.asarray(sd.GetODE2Coordinates_t(configuration=configuration))[: self.n_coordinates]
        return self.q_ref + q, v.copy()

    # -- the snow object's user functions ----------------------------------------------------
    def external_force(self, q_abs: np.ndarray, q_t: np.ndarray, t: float) -> np.ndarray:
        """Gravity, fictitious forces of the frame, binding loads (everything but the snow)."""
        Q = np.zeros(self.n_coordinates)
        if self.gravity_on:
            Q += self.G @ self.frame.gravity(t)
        fictitious = self.frame.fictitious(t)
        if fictitious is not None:
            a0, w = fictitious
            Q -= self.G @ a0
            if w != 0.0:
                Q += (w * w) * (self.M_xy @ q_abs) - (2.0 * w) * (self.M_cross @ q_t)
        for load in self.loads:
            Q += load.force(q_abs, q_t, t)
        return Q

    def _force(self, mbs, t, item, q, q_t):
        self.calls["force"] += 1
        if not self.snow_on:
            return np.zeros(self.n_coordinates)
        q_abs = self.q_ref + np.asarray(q)
        q_t = np.asarray(q_t)
        if not (np.all(np.isfinite(q_abs)) and np.all(np.isfinite(q_t))):
            return np.full(self.n_coordinates, np.nan)         # a diverged iterate: let Exudyn reject it
        try:
            loads, _ = self.foundation.dynamic_loads(q_abs, q_t, t)
        except FloatingPointError:
            # a Newton iterate far off (a ski turned over its edge): a non-finite residual makes
            # Exudyn reject the iteration and retry with a shorter step
            self.calls["rejected"] = self.calls.get("rejected", 0) + 1
            return np.full(self.n_coordinates, np.nan)
        snow = self.foundation.generalized(self.foundation.point_loads(loads), self.n_coordinates)
        external = self.external_force(q_abs, q_t, t)
        self.last = {"t": t, "q": q_abs, "q_t": q_t.copy(), "loads": loads, "snow": snow, "external": external}
        return snow + external

    def jacobian_triplets(self, q_abs: np.ndarray, q_t: np.ndarray, t: float):
        """(dQ/dq, dQ/dq_t) of the snow object's force as triplet arrays."""
        Kq, Kv = self.foundation.dynamic_jacobian(q_abs, q_t, t)
        parts_q, parts_v = [Kq], [Kv]
        for load in self.loads:
            jq, jv = load.jacobian(q_abs, q_t, t)
            if jq is not None:
                parts_q.append(jq)
            if jv is not None:
                parts_v.append(jv)
        fictitious = self.frame.fictitious(t)
        if fictitious is not None and fictitious[1] != 0.0:
            w = fictitious[1]
            parts_q.append(_triplets(self.M_xy, w * w))
            parts_v.append(_triplets(self.M_cross, -2.0 * w))
        return np.concatenate(parts_q), np.concatenate(parts_v)

    def combined_jacobian(self, q_abs: np.ndarray, q_t: np.ndarray, t: float, f_q: float, f_v: float) -> np.ndarray:
        """f_q dQ/dq + f_v dQ/dq_t of the snow object's force, one triplet array."""
        parts = [self.foundation.combined_jacobian(q_abs, q_t, t, f_q, f_v)]
        for load in self.loads:
            jq, jv = load.jacobian(q_abs, q_t, t)
            for j, f in ((jq, f_q), (jv, f_v)):
                if j is not None:
                    j = j.copy()
                    j[:, 2] *= f
                    parts.append(j)
        fictitious = self.frame.fictitious(t)
        if fictitious is not None and fictitious[1] != 0.0:
            w = fictitious[1]
            parts.append(_triplets(self.M_xy, f_q * w * w))
            parts.append(_triplets(self.M_cross, -2.0 * f_v * w))
        return np.concatenate(parts) if len(parts) > 1 else parts[0]

    def _jacobian(self, mbs, t, item, q, q_t, f_ode2, f_ode2_t):
        self.calls["jacobian"] += 1
        kept = self._snow_jacobian
        # Exudyn calls this once per update of the Newton matrix; keep the last snow part unless the
        # factors (the step size) changed, it was kept ``snow_jacobian_reuse`` times, or a kept one
        # did not get Newton to converge within this step (a second update at the same time)
        if (kept is not None and not self.static_solve and kept["factors"] == (f_ode2, f_ode2_t)
                and kept["uses"] < self.snow_jacobian_reuse and kept["t"] != t):
            kept["uses"] += 1
            kept["t"] = t
            self.calls["jacobian_kept"] = self.calls.get("jacobian_kept", 0) + 1
            return kept["matrix"]
        try:
            trip = self.combined_jacobian(self.q_ref + np.asarray(q), np.asarray(q_t), t, -f_ode2, -f_ode2_t)
        except FloatingPointError:
            trip = np.zeros((0, 3))
        mc = exu.MatrixContainer()
        mc.SetWithSparseMatrix(trip, self.n_coordinates, self.n_coordinates, factor=1.0)
        self._snow_jacobian = {"matrix": mc, "factors": (f_ode2, f_ode2_t), "uses": 0, "t": t}
        return mc

    def forget_snow_jacobian(self) -> None:
        """The next update of the Newton matrix computes the snow object's part anew."""
        self._snow_jacobian = None

    # -- around every step ----------------------------------------------------------------------
    def _pre_step(self, mbs, t):
        if self.static_solve:
            return True
        # t is the step's end time; the step starts where the last converged one ended
        self.before_step(self.step_start)
        return True

    def _post_step(self, mbs, t):
        if self.static_solve:          # Exudyn's static solver calls it after its load steps too
            return True
        self.step_start = float(t)
        self.after_step(t)
        for observer in self.observers:
            observer(t)
        return True

    def after_step(self, t: float) -> None:
        """Write the groove and the snow wall (the snow keeps what the converged step did to it)."""
        self.multiplier_sign = -1.0
        self.commit(t)

    def commit(self, t: float) -> None:
        if self.groove is not None or self.guidance is not None:
            q_abs, _ = self.ski_coordinates()
            if self.groove is not None:
                self.foundation.commit_groove(q_abs, t)
            if self.guidance is not None:
                last = self.last         # the converged iterate's own evaluation, if that was the last one
                same = last is not None and last["t"] == t and np.array_equal(last["q"], q_abs)
                self.foundation.commit_wall(q_abs, t, last["loads"] if same else None)

    # -- energy (see energy.py) ---------------------------------------------------------------------
    def gravity_loads(self) -> list[tuple[int, np.ndarray]]:
        """Exudyn loads that are gravity (load index, vector): none here (the skis' gravity is in
        the snow object)."""
        return []

    def body_potential(self, q: np.ndarray) -> float:
        """Potential energy of gravity of bodies other than the skis at ODE2 state q [J]."""
        return 0.0

    # -- history beyond Exudyn's coordinates (for save/restore) ---------------------------------
    def history_state(self) -> dict[str, np.ndarray]:
        state = self._history_besides_groove()
        if self.groove is not None:
            state.update(self.groove.get_arrays())
        return state

    def set_history_state(self, state: dict[str, np.ndarray]) -> None:
        self._set_history_besides_groove(state)
        if self.groove is not None:
            self.groove.set_arrays(state)

    def checkpoint_history(self) -> None:
        """Remember the history for :meth:`rollback_history` (a step that may fail) without
        copying the groove (``SnowGroove.checkpoint``): what a step costs stays independent of
        the length of the track."""
        self._history_mark = self._history_besides_groove()
        if self.groove is not None:
            self.groove.checkpoint()

    def rollback_history(self) -> None:
        """Return to the history of the last :meth:`checkpoint_history`, bit for bit."""
        self._set_history_besides_groove(self._history_mark)
        if self.groove is not None:
            self.groove.rollback()

    def _history_besides_groove(self) -> dict[str, np.ndarray]:
        state = dict(self.frame.get_state())
        state["step_start"] = np.array([self.step_start])
        if self.guidance is not None:
            state.update(self.foundation.wall.arrays())
        return state

    def _set_history_besides_groove(self, state: dict[str, np.ndarray]) -> None:
        if "step_start" in state:
            self.step_start = float(np.ravel(state["step_start"])[0])
        if self.frame.moving:
            self.frame.set_state(state)
        if self.guidance is not None:
            from ..foundation import WallState
            self.foundation.wall = WallState.from_arrays(state, len(self.foundation.maps))

    # -- what the snow does now -------------------------------------------------------------------
    def snow_loads(self, t: float | None = None):
        """The snow's DynamicLoads at the current configuration (recomputed unless cached)."""
        q_abs, q_t = self.ski_coordinates()
        t = float(self.mbs.systemData.GetTime()) if t is None else t
        last = self.last
        if last is not None and last["t"] == t and np.array_equal(last["q"], q_abs) \
                and np.array_equal(last["q_t"], q_t):
            return last["loads"], last["snow"], last["external"]
        loads, _ = self.foundation.dynamic_loads(q_abs, q_t, t)
        snow = self.foundation.generalized(self.foundation.point_loads(loads), self.n_coordinates)
        return loads, snow, self.external_force(q_abs, q_t, t)

    def ski_points(self, k: int) -> slice:
        """The integration points of ski k in the foundation's arrays."""
        r = self.foundation.point_ranges
        return slice(int(r[k]), int(r[k + 1]))

    # -- the loaded edge ----------------------------------------------------------------------------
    def loaded_edge(self, k: int, stations: int = 61) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x, y) [m] of ski k's loaded (deeper) edge in the frame and its penetration [m], at
        ``stations`` points from tail to shovel."""
        cache = self.__dict__.setdefault("_edge_maps", {})
        if (k, stations) not in cache:
            ski = self.skis[k]
            x = np.linspace(ski.ski.x_tail, ski.ski.x_shovel, stations)
            cache[(k, stations)] = (ski.point_maps(x), ski.ski.interpolate("half_width", x),
                                    ski.ski.interpolate("camber", x))
        maps, w, c = cache[(k, stations)]
        q_abs, _ = self.ski_coordinates()
        u = maps.evaluate(q_abs)
        rz = u[:, 6:9]
        n = rz / np.linalg.norm(rz, axis=1)[:, None]
        e0 = -u[:, 2] / n[:, 2] - c
        t = u[:, 5] / n[:, 2]
        side = np.where(t > 0, -1.0, 1.0)          # the deeper edge: y = -sign(t) w
        edge = u[:, 0:3] + (side * w)[:, None] * u[:, 3:6] + c[:, None] * n
        return edge[:, 0], edge[:, 1], e0 + np.abs(t) * w

    def edge_radius(self, k: int) -> float:
        """Radius [m] of the least-squares circle (Eq. 4.13/4.14) through ski k's loaded edge where
        it is in the snow, projected on the snow surface: the radius the ski would carve; inf if
        fewer than 3 stations touch."""
        # the coordinates alone decide it (read every step: by the frame, by an FMU's output)
        q = np.asarray(self.mbs.systemData.GetODE2Coordinates())[: self.n_coordinates].tobytes()
        cache = self.__dict__.setdefault("_edge_radius", {})
        hit = cache.get(k)
        if hit is not None and hit[0] == q:
            return hit[1]
        x, y, pen = self.loaded_edge(k)
        inside = pen > 0
        radius = math.inf
        if inside.sum() >= 3:
            try:
                radius = float(fit_circle_algebraic(x[inside], y[inside], intervals=False).radius)
            except CircleFitError:
                pass
        cache[k] = (q, radius)
        return radius

    # -- hooks of the time integration ------------------------------------------------------------
    def before_step(self, t: float) -> None:
        """Called before every step starting at t (inputs, the frame of a carving ski)."""

    def track_points(self, t: float) -> dict[str, tuple[float, float]]:
        """Snow coordinates (X, Y) [m] of the points whose tracks are recorded: the bindings."""
        q_abs, _ = self.ski_coordinates()
        out = {}
        for s in self.skis:
            i = s.offset + s.binding_index
            out[s.name] = tuple(float(v) for v in self.frame.to_snow(q_abs[i], q_abs[i + 1], t))
        return out

    def observe(self, t: float) -> dict[str, float]:
        """What the snow does to each ski now (names '<ski>.<quantity>'):

        ``max_penetration`` (deepest edge) and ``tail_penetration``/``shovel_penetration``
        (mean edge penetration over the rear/front quarter of the contact length) [m];
        ``max_pressure`` [Pa]; ``contact_area`` [m^2]; ``normal_force`` (snow force along the
        slope normal) and ``lateral_force`` (in the snow plane, across the ski) [N];
        ``lateral_slip`` (contact-weighted mean speed of the loaded edge out of its groove,
        across its own curve, relative to the snow; < 0: into the wall) [m/s];
        ``edge_radius`` (the circle through the loaded edge, the radius the ski would carve)
        [m]; with side guidance ``skid_fraction`` (part of the contact length that skids:
        the wall is sheared off, or the edge slides out faster than ``SKID_SPEED``),
        ``guidance_capacity`` (sum of C over the ski) [N] and ``guidance_utilization`` (the
        wall's load over its capacity).
        """
        loads, _, _ = self.snow_loads(t)
        s = loads.surface
        W = self.foundation.maps.weight
        x_all = self.foundation.maps.x
        law = self.snow
        _, q_t = self.ski_coordinates()
        slip = self.foundation.edge_slip(loads, q_t, t)
        if law.has_memory:
            strip_p = law.pressure(s.strip_e, s.strip_state)[0]
        out = {}
        for k, ski in enumerate(self.skis):
            sl = self.ski_points(k)
            e_edge = s.e0[sl] + np.abs(s.t[sl]) * s.w[sl]
            w, x = W[sl], x_all[sl]
            width = s.integral.contact_width[sl]
            p = strip_p[sl].max(axis=1) if law.has_memory else law.pressure(e_edge)[0]
            xt, xs = ski.ski.contact_points
            quarter = 0.25 * (xs - xt)
            rear, front = (x >= xt) & (x <= xt + quarter), (x <= xs) & (x >= xs - quarter)
            force = loads.normal[0][sl].copy()
            if loads.guidance is not None:
                force += loads.guidance.force[sl]
            across = s.u[sl, 3:6].copy()
            across[:, 2] = 0.0
            across /= np.maximum(np.linalg.norm(across, axis=1), 1e-12)[:, None]
            contact = width > 0
            length = float(np.sum(w[contact]))
            vy = slip[sl]
            name = ski.name
            out[f"{name}.max_penetration"] = float(max(e_edge.max(), 0.0))
            out[f"{name}.tail_penetration"] = float(np.average(np.maximum(e_edge[rear], 0), weights=w[rear]))
            out[f"{name}.shovel_penetration"] = float(np.average(np.maximum(e_edge[front], 0), weights=w[front]))
            out[f"{name}.max_pressure"] = float(p.max())
            out[f"{name}.contact_area"] = float(np.sum(w * width))
            out[f"{name}.normal_force"] = float(np.sum(w * force[:, 2]))
            out[f"{name}.lateral_force"] = float(np.sum(w * np.einsum("ni,ni->n", force, across)))
            out[f"{name}.lateral_slip"] = float(np.sum(w[contact] * vy[contact]) / length) if length > 0 else 0.0
            out[f"{name}.edge_radius"] = self.edge_radius(k)
            if self.guidance is not None:
                util = loads.guidance.utilization[sl]
                cap = loads.capacity[sl]
                skid = (util > 0.95) | (vy > SKID_SPEED)
                out[f"{name}.skid_fraction"] = float(np.sum(w[contact] * skid[contact]) / length) if length > 0 else 0.0
                out[f"{name}.guidance_capacity"] = float(np.sum(w * cap))
                out[f"{name}.guidance_utilization"] = float(np.sum(w * cap * util) / max(np.sum(w * cap), 1e-12))
        return out


def _triplets(matrix: sp.csr_matrix, factor: float) -> np.ndarray:
    coo = matrix.tocoo()
    return np.column_stack([coo.row, coo.col, factor * coo.data]).astype(float)


def solver_settings(step: float, *, spectral_radius: float = 0.5, newton_tolerance: float = 1e-4,
                    modified_newton: bool = True, adaptive_step: bool = True) -> exu.SimulationSettings:
    """Exudyn settings for the skis: implicit generalized-alpha, sparse solver, no files (Exudyn 1.13 names).

    ``modified_newton`` keeps the Jacobian over Newton iterations and time steps
    until the iteration stops contracting (Exudyn's modified Newton, Jacobian
    updated only when needed).  ``newton_tolerance`` is relative to the step's
    initial residual; 1e-4 and 1e-8 gave sledge headings equal to 5 digits.
    ``spectral_radius`` < 1 damps the unresolved high frequencies (the
    elements' stiff cross-section modes, the regularized side guidance).
    """
    if not (step > 0 and math.isfinite(step)):
        raise ValueError(f"time step must be a positive number of seconds, got {step!r}")
    if not 0.0 <= spectral_radius <= 1.0:
        raise ValueError(f"spectral radius must lie in [0, 1], got {spectral_radius!r}")
    s = exu.SimulationSettings()
    s.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    s.solution.file.write = False
    s.solution.sensors.active = False
    ti = s.timeIntegration
    ti.verboseMode = 0
    ti.stepInformation = 0
    ti.adaptiveStep = adaptive_step
    ti.generalizedAlpha.spectralRadius = spectral_radius
    # the elements' mass matrix is singular (massless cross-section deformation, see flexible_ski)
    ti.generalizedAlpha.computeInitialAccelerations = False
    ti.newton.useModifiedNewton = modified_newton
    ti.newton.relativeTolerance = newton_tolerance
    ti.newton.absoluteTolerance = 1e-10
    ti.newton.maxIterations = 25
    s.show.computationTime = False
    s.show.statistics = False
    s.show.statistics = False
    s.show.computationTime = False
    return s
