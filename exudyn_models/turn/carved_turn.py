"""The quasi-static carved turn of Sec. 5.2 ("Dynamics of a carved turn").

For a skier of mass m at speed v on a slope of inclination alpha, at traverse
angle beta, the turn radius r determines the loads (Eq. 5.10, 5.11, 5.13):

    N = m g cos(alpha),  L = m v^2 / r - m g sin(alpha) cos(beta),
    Fz = T = sqrt(N^2 + L^2),  phi = atan(L / N).

The ski is loaded by Fz in the boot region and edged to phi at the binding; the
edging torque Mx is the reaction (what the thesis's iteration on Mx converges
to).  The loaded edge, projected onto the snow surface, gives a new radius by
the least-squares circle (Eq. 4.13/4.14).  The turn is the fixed point
r_model(r) = r, found here by a bracketing root finder (Brent) started from the
skiing equation's radius (Eq. 5.12) instead of plain fixed-point iteration, so
that it converges where the plain iteration would oscillate, and so that a
speed with no carved solution is detected and reported.  Schussing (no turn)
is beta = None: phi = 0 and Fz = N.

The Exudyn model refines its mesh by doubling (32, 64, 128, ... elements)
until r, Mx and phi change by at most ``mesh_rtol`` (0.5 %) on the last
doubling; that change is the result's estimated discretization error.  Each
turn also carries its conditioning (:mod:`.conditioning`): the slope of the
map r -> r_model(r) at the fixed point, the amplification 1/(1 - slope) and the
sensitivities of r to the speed, the mass and the snow stiffness.

Two models of the ski can be used: ``"exudyn"`` (default), the geometrically
exact ANCF beam on the snow foundation, and ``"seed"``, the thesis's linear beam
theory (Eq. 5.8/5.9) solved with scipy.  They agree for a flat or untwisted
ski; at large edge angles the thesis's linear kinematics turn each cross-section
about the foot of its normal on the snow surface instead of about the ski's
axis, which gives larger radii than the exact model (see docs/ski.md).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.optimize import brentq

from analysis.cases.plausibility import check_radians
from analysis.howe import NoCarvedTurnError, solve_skiing_equation, turn_forces

from ..beam import G, BootLoad, SkiSystem
from ..ski import Ski
from ..snow import ScaledSnow, ShearLimit, SnowLaw
from ..solvers import ConvergenceError, NoTurnRadiusError, SeedBVP, solve_static
from .conditioning import Conditioning, conditioning
from .knobs import MASS, SLOPE_DEG, SPEED, TRAVERSE_DEG


# rigid cross-sections (Eq. 5.7): with Exudyn's unit penalty the ski softens in torsion as the mesh
# is refined (see SkiSystem)
CROSS_SECTION_PENALTY = 100.0


@dataclass(frozen=True)
class TurnConditions:
    """The skiing situation: mass [kg], speed [m/s], slope and traverse angle [rad].

    ``traverse`` is beta, the angle between the ski's direction and the
    horizontal (0 to pi along a turn); None means schussing.  The valid ranges
    are the declarations of :mod:`.knobs` (``MASS``, ``SPEED``, ``SLOPE_DEG``,
    ``TRAVERSE_DEG``).
    """

    mass: float
    speed: float
    slope: float
    traverse: float | None

    def __post_init__(self):
        check_radians(self.slope, "slope", lower=math.radians(SLOPE_DEG.lower), upper=math.radians(SLOPE_DEG.upper))
        if self.traverse is not None:
            check_radians(self.traverse, "traverse angle", lower=math.radians(TRAVERSE_DEG.lower),
                          upper=math.radians(TRAVERSE_DEG.upper))
        MASS.validate(self.mass, owner="carved turn")
        SPEED.validate(self.speed, owner="carved turn")

    @classmethod
    def from_degrees(cls, mass: float, speed: float, slope_deg: float, traverse_deg: float | None):
        slope_deg = SLOPE_DEG.validate(slope_deg, owner="carved turn")
        if traverse_deg is not None:
            traverse_deg = TRAVERSE_DEG.validate(traverse_deg, owner="carved turn")
        return cls(mass, speed, math.radians(slope_deg),
                   None if traverse_deg is None else math.radians(traverse_deg))


@dataclass
class CarvedTurn:
    """A converged carved turn: radius, loads and the static state of the ski.

    ``elements`` is the mesh the result comes from (None for the thesis model),
    ``discretization`` the relative change of r, Mx and phi on the last doubling
    of the mesh (the estimated discretization error), ``conditioning`` the
    sensitivity of the fixed point (:class:`~.conditioning.Conditioning`).
    """

    conditions: TurnConditions
    radius: float                 # r [m] (inf when schussing)
    edge_angle: float             # phi [rad]
    Fz: float                     # T [N]
    lateral: float                # L [N]
    normal: float                 # N [N]
    solution: object              # StaticSolution (exudyn) or BVPSolution (seed): .running and .Mx
    skiing_equation_radius: float | None
    iterations: int
    shear_limit: ShearLimit | None = None
    history: list[tuple[float, float]] = field(default_factory=list)
    elements: int | None = None
    discretization: dict | None = None
    mesh_converged: bool | None = None
    conditioning: Conditioning | None = None
    load_radius: float | None = None   # the r0 whose loads the solution carries (r_model(r0) = radius)
    conditioning_failure: str | None = None

    @property
    def Mx(self) -> float:
        return self.solution.Mx

    @property
    def running(self):
        """Penetration, pressure, contact and the loaded edge (a RunningSurface)."""
        return self.solution.running

    @property
    def exceeds_shear_limit(self) -> bool | None:
        if self.shear_limit is None:
            return None
        return bool(self.running.max_pressure > self.shear_limit.p_ult)

    def to_dict(self) -> dict:
        c = self.conditions
        sol = self.running
        out = {"mass": c.mass, "speed": c.speed, "slope_deg": math.degrees(c.slope),
               "traverse_deg": None if c.traverse is None else math.degrees(c.traverse),
               "r": self.radius if math.isfinite(self.radius) else None,
               "phi_deg": math.degrees(self.edge_angle), "Fz": self.Fz, "Mx": self.Mx,
               "L": self.lateral, "N": self.normal,
               "contact_ratio": sol.contact_ratio, "max_pressure": sol.max_pressure,
               "max_pressure_x": sol.max_pressure_x, "max_penetration": sol.max_penetration,
               "r_seq": self.skiing_equation_radius, "iterations": self.iterations, "converged": True,
               "elements": self.elements, "mesh_converged": self.mesh_converged,
               "discretization_error": self.discretization}
        if self.conditioning is not None:
            out["conditioning"] = self.conditioning.to_dict()
        elif self.conditioning_failure:
            out["conditioning"] = {"failure": self.conditioning_failure}
        if self.shear_limit is not None:
            out["shear_limit"] = self.shear_limit.p_ult
            out["exceeds_shear_limit"] = self.exceeds_shear_limit
        if c.traverse is not None:
            out["penetration_depth"] = sol.penetration_depth()
        return out


class _FixedPoint(Exception):
    """Raised inside the root finder when r_model(r0) = r0 to well within the tolerance."""

    def __init__(self, radius: float):
        super().__init__(radius)
        self.radius = radius


class CarvedTurnSolver:
    """Carved turns of one ski on one snow: the Exudyn models are built once per mesh.

    ``elements``: beam elements (ObjectANCFBeam) of the first mesh; with
    ``refine=True`` (default) the mesh is doubled until r, Mx and phi change by
    at most ``mesh_rtol`` on a doubling, up to ``max_elements``.  ``shear_limit``
    the snow's ultimate shear pressure (flags turns whose pressure exceeds it),
    ``rtol`` the relative tolerance of the fixed point r_model(r) = r,
    ``sensitivity`` computes the conditioning of each turn (4 more static solves).
    """

    MODELS = ("exudyn", "seed")

    def __init__(self, ski: Ski, snow: SnowLaw, *, model: str = "exudyn", elements: int = 32,
                 refine: bool = True, mesh_rtol: float = 0.005, max_elements: int = 256,
                 shear_limit: ShearLimit | None = None, rtol: float = 1e-5, max_evaluations: int = 40,
                 sensitivity: bool = True, progress: Callable[[str], None] | None = None, g: float = G):
        if snow.has_memory:
            raise ValueError("the quasi-static turn loads the snow once; use a memoryless law "
                             f"(got {snow.describe()})")
        if model not in self.MODELS:
            raise ValueError(f"unknown ski model '{model}'; models: {self.MODELS}")
        if not (isinstance(elements, int) and elements >= 4):
            raise ValueError(f"elements must be an integer >= 4, got {elements!r}")
        if not 0 < mesh_rtol < 1:
            raise ValueError(f"mesh_rtol must lie in (0, 1), got {mesh_rtol}")
        self.ski, self.snow, self.shear_limit, self.model = ski, snow, shear_limit, model
        self.rtol, self.max_evaluations, self.progress, self.g = rtol, max_evaluations, progress, g
        self.elements, self.refine, self.mesh_rtol = elements, refine, mesh_rtol
        self.max_elements = max(max_elements, elements)
        self.sensitivity = sensitivity
        self._systems: dict[int, SkiSystem] = {}
        if model == "exudyn":
            self.system = self._system(elements)
        else:
            # 80 nodes to start: solve_bvp refines to the same tol (the cells of Tab. 5.2-5.4 move by
            # at most 1.2e-4 relative against 200 starting nodes) at 60 % of the work
            self.bvp = SeedBVP(ski, snow, g=g, tol=1e-3, nodes=80)
        self._last_q: np.ndarray | None = None

    def _system(self, elements: int) -> SkiSystem:
        if elements not in self._systems:
            self._systems[elements] = SkiSystem(self.ski, self.snow, elements=elements, g=self.g,
                                                cross_section_penalty=CROSS_SECTION_PENALTY)
        return self._systems[elements]

    def reset(self) -> None:
        """Forget the warm start, so that the next solve does not depend on the previous one."""
        self._last_q = None
        if self.model == "seed":
            self.bvp._last = None

    def _use_mesh(self, elements: int) -> None:
        """Solve on ``elements`` from now on, warm-started from the current mesh's state."""
        old, new = self.system, self._system(elements)
        if self._last_q is not None and new is not old:
            m = old.element.coordinates_per_node
            q = self._last_q.reshape(-1, m)
            self._last_q = np.column_stack([np.interp(new.mesh.nodes, old.mesh.nodes, q[:, j])
                                            for j in range(m)]).ravel()
        self.system = new

    def _static(self, Fz: float, phi: float):
        if self.model == "seed":
            return self.bvp.solve(Fz, phi)
        load = BootLoad(Fz)
        if self._last_q is not None:
            try:
                sol = solve_static(self.system, load, phi, initial=self._last_q)
                self._last_q = sol.q
                return sol
            except ConvergenceError:
                pass
        sol = solve_static(self.system, load, phi)
        self._last_q = sol.q
        return sol

    def static_with_stiffer_snow(self, Fz: float, phi: float, factor: float):
        """The static state under (Fz, phi [rad]) on the snow with its stiffness times ``factor``."""
        if self.model == "seed":
            bvp = SeedBVP(self.ski, ScaledSnow(self.snow, factor),
                          g=self.g, tol=self.bvp.tol, nodes=self.bvp.nodes)
            bvp._last = self.bvp._last
            return bvp.solve(Fz, phi)
        system = self.system
        system.set_snow(ScaledSnow(self.snow, factor))
        try:
            return solve_static(system, BootLoad(Fz), phi, initial=self._last_q)
        finally:
            system.set_snow(self.snow)

    def schuss(self, conditions: TurnConditions) -> CarvedTurn:
        N = conditions.mass * self.g * math.cos(conditions.slope)
        sol = self._static(N, 0.0)
        return CarvedTurn(conditions, math.inf, 0.0, N, 0.0, N, sol, None, 1, self.shear_limit,
                          elements=self.system.mesh.n_elements if self.model == "exudyn" else None)

    def solve(self, conditions: TurnConditions) -> CarvedTurn:
        """The carved turn for ``conditions``; raises NoCarvedTurnError when there is none."""
        self.reset()
        if self.model == "exudyn":
            self._use_mesh(self.elements)
        if conditions.traverse is None:
            return self.schuss(conditions)
        c, g = conditions, self.g
        seq = solve_skiing_equation(c.speed, self.ski.sidecut_radius, c.slope, c.traverse, g)
        if not seq.exists:
            raise NoCarvedTurnError(seq.reason)
        history: list[tuple[float, float]] = []
        turn = self._fixed_point(c, float(seq.radius), history)
        discretization, mesh_converged = None, None
        if self.model == "exudyn" and self.refine:
            mesh_converged = False
            n = self.elements
            while 2 * n <= self.max_elements:
                n *= 2
                previous = self.system
                self._use_mesh(n)
                try:
                    finer = self._fixed_point(c, float(seq.radius), history, start=turn)
                except (ConvergenceError, NoCarvedTurnError) as exc:
                    # the coarser turn stands, reported as not converged on the mesh
                    self.system, self._last_q = previous, None
                    discretization = dict(discretization or {}, failure=f"{n} elements: {exc}")
                    break
                discretization = {"r": abs(finer.radius / turn.radius - 1), "Mx": abs(finer.Mx / turn.Mx - 1),
                                  "phi": abs(finer.edge_angle / turn.edge_angle - 1),
                                  "coarse_elements": self._systems[n // 2].mesh.n_elements,
                                  "elements": self.system.mesh.n_elements}
                turn = finer
                if max(discretization[k] for k in ("r", "Mx", "phi")) <= self.mesh_rtol:
                    mesh_converged = True
                    break
        turn.discretization, turn.mesh_converged = discretization, mesh_converged
        turn.history, turn.iterations = history, len(history)
        turn.elements = self.system.mesh.n_elements if self.model == "exudyn" else None
        if self.sensitivity:
            try:
                turn.conditioning = conditioning(self, turn)
            except (ConvergenceError, NoCarvedTurnError, NoTurnRadiusError) as exc:
                turn.conditioning_failure = f"the conditioning could not be computed: {exc}"
        return turn

    # -- the fixed point r_model(r) = r ------------------------------------------------------
    def model_radius(self, conditions: TurnConditions, r0: float):
        """(r_model, static solution) for the loads of radius ``r0`` [m] (Eq. 5.10-5.13)."""
        c, g = conditions, self.g
        f = turn_forces(c.mass, c.speed, r0, c.slope, c.traverse, g)
        if not f.lateral > 0:
            raise NoCarvedTurnError(f"at r = {r0:.4g} m the lateral force is {f.lateral:.4g} N: "
                                    "the ski would have to be edged the other way")
        sol = self._static(float(f.total), float(f.edge_angle))
        try:
            r = float(sol.running.turn_radius().radius)
        except NoTurnRadiusError as exc:
            raise ConvergenceError(str(exc)) from None
        return r, sol

    def _fixed_point(self, c: TurnConditions, r_seq: float, history: list, start: CarvedTurn | None = None):
        cache: dict[float, tuple[float, object]] = {}
        evaluations = [0]

        def gap(r0: float) -> float:
            if r0 in cache:
                return cache[r0][0] - r0
            if evaluations[0] >= self.max_evaluations:
                raise ConvergenceError(f"carved turn: no fixed point after {evaluations[0]} static solves")
            evaluations[0] += 1
            r, sol = self.model_radius(c, r0)
            cache[r0] = (r, sol)
            history.append((r0, r))
            if self.progress is not None:
                self.progress(f"r0 = {r0:8.4f} m -> r = {r:8.4f} m (phi = {math.degrees(sol.edge_angle):6.2f} deg)")
            if abs(r - r0) <= 0.1 * self.rtol * r0:
                raise _FixedPoint(r0)       # closer than Brent's bracket would prove: stop here
            return r - r0

        try:
            lo, hi = (self._local_bracket(gap, start) if start is not None else None) or self._bracket(gap, c, r_seq)
            root = brentq(gap, lo, hi, rtol=self.rtol, xtol=1e-6, maxiter=self.max_evaluations)
            gap(root)
        except _FixedPoint as done:
            root = done.radius
        r, sol = cache[root]
        f = turn_forces(c.mass, c.speed, root, c.slope, c.traverse, self.g)
        turn = CarvedTurn(c, r, float(f.edge_angle), float(f.total), float(f.lateral), float(f.normal),
                          sol, r_seq, evaluations[0], self.shear_limit)
        turn.load_radius = root
        near = sorted(cache, key=lambda x: abs(x - root))[:2]      # secant slope of r_model near the root
        if len(near) == 2 and near[0] != near[1]:
            turn._slope = (cache[near[1]][0] - cache[near[0]][0]) / (near[1] - near[0])
        return turn

    @staticmethod
    def _local_bracket(gap, start: CarvedTurn):
        """A bracket around the fixed point near a coarser mesh's one, by secant steps
        (None: not found; the caller then brackets from the skiing equation)."""
        r0 = start.radius
        try:
            g0 = gap(r0)
            slope = getattr(start, "_slope", 0.0)
            amplification = 1.0 / (1.0 - slope) if slope < 0.95 else 1.0
            r1 = r0 + 1.3 * amplification * (g0 if abs(g0) > 1e-5 * r0 else math.copysign(1e-5 * r0, g0))
            for _ in range(4):
                g1 = gap(r1)
                if (g1 > 0) != (g0 > 0):
                    return tuple(sorted((r0, r1)))
                slope = (g1 - g0) / (r1 - r0)
                if not slope < 0:
                    return None
                r0, g0, r1 = r1, g1, r1 - 1.3 * g1 / slope     # overshoot the secant root a little
        except (ConvergenceError, NoCarvedTurnError):
            return None
        return None

    def _bracket(self, gap, c: TurnConditions, r0: float):
        # r_model(r0) - r0 < 0 above the fixed point and > 0 below it (r_model rises with r0
        # more slowly than r0).  Start at the skiing equation's radius, take one fixed-point
        # step, then widen downward until the sign changes.
        g0 = gap(r0)
        if g0 >= 0:
            hi, lo = r0 * 1.5, r0
            while gap(hi) > 0:
                lo, hi = hi, hi * 1.5
            return lo, hi
        hi = r0 + g0
        g_hi = gap(hi)
        lo = hi
        while g_hi < 0:
            lo = 0.8 * hi
            if lo <= 0.05 * r0:
                raise NoCarvedTurnError(f"no carved turn at v = {c.speed:.4g} m/s, beta = "
                                        f"{math.degrees(c.traverse):.4g} deg: no fixed point above "
                                        f"r = {lo:.4g} m")
            try:
                g_lo = gap(lo)
            except (ConvergenceError, NoCarvedTurnError) as exc:
                raise NoCarvedTurnError(f"no carved turn at v = {c.speed:.4g} m/s, beta = "
                                        f"{math.degrees(c.traverse):.4g} deg: below r = {hi:.4g} m the "
                                        f"ski cannot be held statically ({exc})") from None
            if g_lo > 0:
                break
            hi, g_hi = lo, g_lo
        return lo, hi
