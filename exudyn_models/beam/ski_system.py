"""The Exudyn system of one ski on snow: ANCF elements, the foundation, the binding.

Built once; loads and the edge angle at the binding change between solves
without re-assembly.  The foundation is one ObjectGenericODE2 over all beam
nodes whose force and sparse Jacobian user functions evaluate every
integration point at once (:class:`~exudyn_models.foundation.SnowFoundation`);
the boot and dead loads enter the same force vector.

The binding node is held at x = y = 0 and, in 3-D, its lateral slope ry is
prescribed: (0, cos phi0, sin phi0) fixes the edge angle phi0 and the yaw,
while the ski is free to sink, pitch, bend and twist elsewhere.  The snow
surface is the plane z = 0, so horizontal motions would otherwise be free.
"""
from __future__ import annotations

import numpy as np
import exudyn as exu
from exudyn.itemInterface import (CoordinateConstraint, MarkerNodeCoordinate, NodePointGround,
                                  ObjectGenericODE2)

from analysis.cases.plausibility import check_radians

from ..foundation import SnowFoundation
from ..ski import Ski
from ..snow.base import SnowLaw
from .elements import Beam3D, Cable2D
from .loads import G, BootLoad
from .mesh import BOOT_HALF_LENGTH, Mesh, make_mesh, section_data


class SkiSystem:
    """One ski on one snow law, as an Exudyn system.

    ``planar=True`` uses ANCFCable2D (a flat ski, no torsion), otherwise
    ObjectANCFBeam in 3-D.  ``elements`` is the number of beam elements,
    ``gauss`` the foundation's integration points per element.

    ``cross_section_penalty`` scales ObjectANCFBeam's penalty on the deformation
    of the cross-section (its crossSectionPenaltyFactor).  That penalty's weight
    falls against the beam's stiffness as the elements get shorter: with Exudyn's
    unit factor a clamped beam under pure torque no longer converges on 128
    elements, and the ski on snow, whose pressure acts on the running surface
    spanned by the cross-section's slopes, grows softer in torsion as the mesh is
    refined (tail twist-back under the A/10/90 loads of Tab. 5.2: 1.66, 1.71,
    1.77 deg at 32, 128, 256 elements, against 1.65 deg of a rigid-section
    reference).  The thesis's sections are rigid (Eq. 5.7); 100 makes them so and
    the twist converges (the carved turn uses it,
    ``tests/exudyn_models/turn/test_turn_convergence.py``).  The default stays 1 for
    the other static uses, whose Newton tolerances were set with it.
    """

    def __init__(self, ski: Ski, snow: SnowLaw, *, elements: int = 32, gauss: int = 4,
                 planar: bool = False, width_points: int | None = None, strips: int = 24,
                 dead_load: bool = True, g: float = G, boot_half_length: float = BOOT_HALF_LENGTH,
                 cross_section_penalty: float = 1.0):
        self.ski, self.snow = ski, snow
        self.element = Cable2D if planar else Beam3D
        self.boot_half_length = float(boot_half_length)
        self.mesh: Mesh = make_mesh(ski, elements, self.boot_half_length)
        self.sections = section_data(ski, self.mesh)
        self.dead_load, self.g = bool(dead_load), float(g)
        self.SC = exu.SystemContainer()
        self.mbs = mbs = self.SC.AddSystem()

        self.nodes = self.element.add_nodes(mbs, self.mesh)
        self.cross_section_penalty = float(cross_section_penalty)
        self.beams = self.element.add_elements(mbs, self.nodes, self.mesh, self.sections,
                                               cross_section_penalty=self.cross_section_penalty)
        m = self.element.coordinates_per_node
        self.n_coordinates = m * len(self.nodes)
        self.q_ref = np.concatenate([self.element.reference(x) for x in self.mesh.nodes]).astype(float)

        x, w, el, _ = self.mesh.gauss_points(gauss)
        self.maps = self.element.point_maps(self.mesh, x, w, el)
        self.foundation = SnowFoundation(ski, snow, self.maps, width_points=width_points, strips=strips)
        a = self.boot_half_length
        if a > 0:
            boot_elements = np.flatnonzero((self.mesh.nodes[:-1] >= -a - 1e-12) & (self.mesh.nodes[1:] <= a + 1e-12))
            bx, bw, bel, _ = self.mesh.gauss_points(gauss + 2, boot_elements)
            self.boot_maps = self.element.point_maps(self.mesh, bx, bw, bel)
        else:
            self.boot_maps = self.element.point_maps(self.mesh, np.array([0.0]), np.array([1.0]),
                                                     np.array([self.mesh.binding_node]))
        self.rho = ski.interpolate("line_density", x)

        self.load = BootLoad(0.0, half_length=self.boot_half_length)
        self.edge_angle = 0.0
        self.q_external = np.zeros(self.n_coordinates)
        self.calls = {"force": 0, "jacobian": 0}

        def force(mbs_, t, item, q, q_t):
            self.calls["force"] += 1
            return self.foundation.generalized_force(self.q_ref + np.asarray(q)) + self.q_external

        def jacobian(mbs_, t, item, q, q_t, f_ode2, f_ode2_t):
            self.calls["jacobian"] += 1
            trip = self.foundation.jacobian_triplets(self.q_ref + np.asarray(q))
            mc = exu.MatrixContainer()
            mc.SetWithSparseMatrix(trip, self.n_coordinates, self.n_coordinates, factor=-f_ode2)
            return mc

        mass = exu.MatrixContainer()
        mass.SetWithSparseMatrix(np.zeros((0, 3)), self.n_coordinates, self.n_coordinates)
        self.generic = mbs.AddObject(ObjectGenericODE2(nodeNumbers=self.nodes, massMatrix=mass,
                                                       forceUserFunction=force, jacobianUserFunction=jacobian))
        ground = mbs.AddNode(NodePointGround())
        ground_marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
        b = self.nodes[self.mesh.binding_node]
        held = [0] if planar else [0, 1, 3, 4, 5]
        self.binding_constraints = {}
        for coordinate in held:
            marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=b, coordinate=coordinate))
            self.binding_constraints[coordinate] = mbs.AddObject(
                CoordinateConstraint(markerNumbers=[ground_marker, marker]))
        mbs.Assemble()
        self.settings = self._settings()

    # -- configuration -------------------------------------------------------------------
    @property
    def normal_at_binding(self) -> np.ndarray:
        """Unit normal of the running surface at the binding, n0 = (0, -sin phi0, cos phi0)."""
        return np.array([0.0, -np.sin(self.edge_angle), np.cos(self.edge_angle)])

    def set_loads(self, load: BootLoad, edge_angle: float = 0.0) -> None:
        """Skier loads and the edge angle phi0 [rad] prescribed at the binding."""
        if self.element.planar and edge_angle != 0.0:
            raise ValueError("a planar ski model cannot be edged; build it with planar=False")
        check_radians(edge_angle, "edge_angle", lower=-2 * np.pi, upper=2 * np.pi)   # degrees refused
        if not -np.pi / 2 < edge_angle < np.pi / 2:
            raise ValueError(f"edge angle must lie strictly between -90 and 90 deg, got {np.degrees(edge_angle)}")
        if load.half_length != self.boot_half_length:
            raise ValueError(f"the load's boot half length {load.half_length} m differs from the mesh's "
                             f"{self.boot_half_length} m")
        self.load, self.edge_angle = load, float(edge_angle)
        self.foundation.law = self.snow.at_edge_angle(self.edge_angle)
        n0 = self.normal_at_binding
        loads = np.zeros((len(self.boot_maps), 9))
        f = np.array([load.Fz]) if load.is_point_load else load.line_load(self.boot_maps.x)
        loads[:, 0:3] = -(self.boot_maps.weight * f)[:, None] * n0
        Q = self.boot_maps.generalized(loads, self.n_coordinates)
        if self.dead_load:
            dead = np.zeros((len(self.maps), 9))
            dead[:, 0:3] = -(self.maps.weight * self.rho * self.g * np.cos(self.edge_angle))[:, None] * n0
            Q += self.maps.generalized(dead, self.n_coordinates)
        self.q_external = Q
        if not self.element.planar:
            c, s = np.cos(edge_angle), np.sin(edge_angle)
            for coordinate, offset in ((3, 0.0), (4, c - 1.0), (5, s)):
                self.mbs.SetObjectParameter(self.binding_constraints[coordinate], "offset", offset)

    def set_snow(self, snow: SnowLaw) -> None:
        """Put the ski on another snow law (no re-assembly); a law with memory starts from
        undisturbed snow."""
        self.snow = snow
        self.foundation.law = snow
        self.foundation.reset()

    @property
    def applied_force(self) -> float:
        """Total load along the binding normal that the snow must carry [N]."""
        dead = float(np.sum(self.maps.weight * self.rho)) * self.g * np.cos(self.edge_angle) if self.dead_load else 0.0
        return self.load.Fz + dead

    def rigid_guess(self) -> np.ndarray:
        """Displacement coordinates of the rigid, edged ski sunk until the snow carries the load."""
        x = self.mesh.nodes
        target = self.applied_force
        n0 = self.normal_at_binding

        def carried(lift):
            q = self.q_ref + self.element.rigid_displacement(x, lift, self.edge_angle)
            s = self.foundation.surface(q)
            return float(np.sum(self.maps.weight * s.integral.F * (s.normal @ n0)))

        w, c = self.foundation.w, self.foundation.c
        top = float(np.max(w * abs(np.sin(self.edge_angle)) - c * np.cos(self.edge_angle))) + 1e-6
        if target <= 0:
            return self.element.rigid_displacement(x, top, self.edge_angle)
        low = top - 1e-3
        while carried(low) < target:
            low = top - 2.0 * (top - low)
            if top - low > 1.0:
                raise ValueError(f"the snow cannot carry {target:.1f} N even with the ski sunk 1 m "
                                 f"(law {self.snow.describe()})")
        from scipy.optimize import brentq
        lift = brentq(lambda z: carried(z) - target, low, top, xtol=1e-10)
        return self.element.rigid_displacement(x, lift, self.edge_angle)

    # -- solving ----------------------------------------------------------------------------
    def _settings(self) -> exu.SimulationSettings:
        s = exu.SimulationSettings()
        s.linearSolver.solverType = exu.LinearSolverType.EigenSparse
        s.staticSolver.newton.relativeTolerance = 1e-9
        s.staticSolver.newton.absoluteTolerance = 1e-6
        s.staticSolver.newton.maxIterations = 40
        s.staticSolver.numberOfLoadSteps = 1
        s.staticSolver.adaptiveStep = False
        s.staticSolver.verboseMode = 0
        s.staticSolver.computeLoadsJacobian = 0
        s.solution.file.write = False
        s.solution.file.writeInitialValues = False
        s.show.statistics = False
        return s

    def coordinates(self) -> np.ndarray:
        """Current displacement coordinates of the beam nodes."""
        return np.asarray(self.mbs.systemData.GetODE2Coordinates())[: self.n_coordinates].copy()

    def solve_static(self, initial: np.ndarray | None = None) -> tuple[bool, np.ndarray, str]:
        """Solve statics from ``initial`` displacements (default: the rigid guess).

        From given displacements (a nearby solution: the next load step, a perturbed parameter of a
        fit) Newton first keeps its Jacobian over the iterations (Exudyn's modified Newton: each
        Jacobian of the ANCF elements is numerical and costs more than an iteration), and takes a
        new one every iteration only when that does not converge; both to the same tolerance.
        Returns (converged, displacement coordinates, message).
        """
        if initial is not None:
            newton = self.settings.staticSolver.newton
            own = newton.useModifiedNewton
            newton.useModifiedNewton = True
            try:
                ok, q, message = self._solve_from(np.asarray(initial, dtype=float))
            finally:
                newton.useModifiedNewton = own
            if ok:
                return ok, q, message
        return self._solve_from(self.rigid_guess() if initial is None else np.asarray(initial, dtype=float))

    def _solve_from(self, q0: np.ndarray) -> tuple[bool, np.ndarray, str]:
        full = np.asarray(self.mbs.systemData.GetODE2Coordinates(configuration=exu.ConfigurationType.Initial))
        full[: self.n_coordinates] = q0
        self.mbs.systemData.SetODE2Coordinates(full, configuration=exu.ConfigurationType.Initial)
        exu.config.printToConsole = False   # a failed solve is reported by us, not printed by Exudyn
        try:
            ok = self.mbs.SolveStatic(self.settings)
            message = "" if ok else "Newton did not converge"
        except Exception as exc:  # Exudyn raises SolverError, ModelError (from our callbacks), ...
            text = str(exc)
            if "rolled over its edge" in text:
                text = "the ski rolled over its edge (the running surface turned ~90 deg from the snow)"
            ok, message = False, f"{type(exc).__name__}: {text.splitlines()[0] if text else ''}"
        finally:
            exu.config.printToConsole = True
        return bool(ok), self.coordinates(), message
