"""A single flexible ski driven at its binding, carving along a track (the ski of the co-simulation).

The simulation frame rides with the binding (:class:`~exudyn_models.foundation.CarvingFrame`):
its origin moves along the track at the speed v, its x axis is the track's
tangent (track angle psi, Sec. 4.2.1) and it turns at omega = v / r toward the
loaded edge, r being the radius the ski carves (by default the least-squares
circle through its loaded edge, Eq. 4.13/4.14, taken at the start of each
step).  In this frame the skier guides the binding along the track: the
binding node is held at x = y = 0 -- the skier's mass, not the ski's, decides
where the track goes, and a lone ski of 4 kg would otherwise be thrown out of
the turn by its own centripetal force.  The ski yaws freely about the binding
(the snow steers it).  The other motions of the binding are driven, by
``drive``:

* ``"loads"``: the normal force, the lateral force and (``edge_control =
  "torque"``) the edging torque act on the boot region (``BindingLoads``);
  the binding sinks, pitches and (torque control) rolls freely; the lateral
  force goes into the lateral reaction;
* ``"motion"``: the binding's sink below the snow surface (with its rate
  within a step) is prescribed; the reactions are the outputs;
* ``"leg"``: the skier's leg, a spring-damper from the body's motion (the
  input, ``set_body``) to the binding, evaluated inside each step with its
  Jacobian (``LegSpring``); it loads the boot region as ``"loads"`` does.

Where the binding must push the ski toward the turn's centre (more than the
ski's own centripetal force) the snow does not hold it (Eq. 4.4: the ski would
slide out) -- see ``skidding``.

With ``edge_control = "angle"`` the edge angle is prescribed at the binding
(its slope ry), as in the static model, and the edging torque is a reaction.
Edge angles follow the time-simulation convention (phi > 0: left edge, turn
to the left, see ``flexible_ski``).
"""
from __future__ import annotations

import math

import exudyn as exu
import numpy as np
from exudyn.itemInterface import CoordinateConstraint, MarkerNodeCoordinate, NodePointGround

from analysis.cases.plausibility import check_radians

from ..beam.mesh import BOOT_HALF_LENGTH
from ..foundation import CarvingFrame, CoulombFriction, SideGuidance
from ..foundation.traction import cross
from .knobs import SLEDGE_ELEMENTS
from ..ski import Ski
from ..snow.base import SnowLaw
from ..snow.groove import GROOVE_CELL
from .binding import BindingLoads
from .flexible_ski import FlexibleSki, Placement
from .leg import LegSpring
from .settle import set_initial_velocities, sink_until_carried, solve_settled
from .snow_system import SnowContactSystem

DRIVES = ("loads", "motion", "leg")
EDGE_CONTROLS = ("angle", "torque")
X, Y, Z, RYX, RYY, RYZ = 0, 1, 2, 3, 4, 5


class DrivenSki(SnowContactSystem):
    """One ski on ``snow`` at ``speed`` [m/s] on a slope of inclination ``slope`` [rad].

    ``track_angle`` [rad] is the initial heading psi on the slope, ``edge_angle``
    [rad] the initial edge angle, ``turn_radius`` the radius the frame turns on:
    "ski" (the ski's own carving radius) or a fixed number [m] (inf: straight).
    ``leg`` (drive "leg"): the leg's ``stiffness`` [N/m], ``damping`` [N s/m],
    ``angulation`` [rad] and ``edge_lever`` [m] (``LegSpring``).
    """

    def __init__(self, ski: Ski, snow: SnowLaw, *, drive: str = "loads", edge_control: str = "angle",
                 speed: float = 10.0, slope: float = 0.0, track_angle: float = 0.0, edge_angle: float = 0.0,
                 turn_radius: str | float = "ski", elements: int = SLEDGE_ELEMENTS.default, gauss: int = 4,
                 friction: CoulombFriction | None = None, guidance: SideGuidance | None = None,
                 groove_cell: float = GROOVE_CELL, boot_half_length: float = BOOT_HALF_LENGTH, gravity: bool = True,
                 leg: dict | None = None):
        check_radians(slope, "slope", lower=0.0, upper=math.pi / 2)
        check_radians(track_angle, "track_angle", lower=-2 * math.pi, upper=2 * math.pi)
        check_radians(edge_angle, "edge_angle", lower=-math.pi / 2, upper=math.pi / 2)
        if drive not in DRIVES:
            raise ValueError(f"unknown drive '{drive}'; drives: {', '.join(DRIVES)}")
        if edge_control not in EDGE_CONTROLS:
            raise ValueError(f"unknown edge control '{edge_control}'; choose {', '.join(EDGE_CONTROLS)}")
        if not (turn_radius == "ski" or (isinstance(turn_radius, (int, float)) and turn_radius > 0)):
            raise ValueError(f"turn_radius must be 'ski' or a radius > 0 m, got {turn_radius!r}")
        self.drive, self.edge_control, self.turn_radius_source = drive, edge_control, turn_radius
        self.speed = _check_speed(speed)
        self.side = 1.0 if edge_angle >= 0 else -1.0
        frame = CarvingFrame(slope, speed=self.speed, heading=track_angle, yaw_rate=0.0)
        self.flex = FlexibleSki(ski, Placement((0.0, 0.0, 0.0), 0.0, edge_angle), elements=elements,
                                gauss=gauss, boot_half_length=boot_half_length)
        super().__init__([self.flex], snow, frame=frame, friction=friction, guidance=guidance,
                         groove_cell=groove_cell, gravity=gravity)
        self.initial_edge_angle = float(edge_angle)
        self.binding = BindingLoads(self.flex, self.n_coordinates, side=self.side)
        self.leg = None
        if drive == "leg":
            if leg is None:
                raise ValueError("drive 'leg' needs the leg: stiffness, damping, angulation, edge_lever")
            self.leg = LegSpring(self.binding, self.flex.binding_index, edging=edge_control == "torque", **leg)
        self.add_load(self.leg if self.leg is not None else self.binding)
        mbs = self.mbs
        ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=mbs.AddNode(NodePointGround()), coordinate=0))
        self.constraints: dict[int, int] = {}
        for k in (X, Y, Z, RYX, RYY, RYZ):
            marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=self.flex.binding_node, coordinate=k))
            kwargs = {}
            if k == Z:
                kwargs["offsetUserFunction"] = self._sink_offset
            self.constraints[k] = mbs.AddObject(CoordinateConstraint(markerNumbers=[ground, marker], **kwargs))
        self._sink = (0.0, 0.0, 0.0)          # (t_n, sink at t_n, rate)
        self.edge_angle = self.initial_edge_angle
        self.lateral_offset = 0.0
        self.assemble()
        self._activate(settling=False)

    # -- which binding motions are held ------------------------------------------------------
    def held(self, settling: bool = False) -> set[int]:
        held = {X, Y} | ({RYX} if settling else set())
        if self.drive == "motion" and not settling:
            held |= {Z}
        if self.edge_control == "angle" or settling:
            held |= {RYY, RYZ}
        return held

    def _activate(self, settling: bool) -> None:
        held = self.held(settling)
        for k, c in self.constraints.items():
            self.mbs.SetObjectParameter(c, "activeConnector", k in held)
        self._apply_offsets()

    def _apply_offsets(self) -> None:
        phi, phi0 = self.edge_angle, self.initial_edge_angle
        self.mbs.SetObjectParameter(self.constraints[RYY], "offset", math.cos(phi) - math.cos(phi0))
        self.mbs.SetObjectParameter(self.constraints[RYZ], "offset", -math.sin(phi) + math.sin(phi0))
        self.mbs.SetObjectParameter(self.constraints[Y], "offset", self.lateral_offset)

    def _sink_offset(self, mbs, t, item, offset):
        t0, s0, rate = self._sink
        return -(s0 + rate * (t - t0))

    # -- inputs -----------------------------------------------------------------------------------
    def set_loads(self, normal: float = 0.0, lateral: float = 0.0, edging: float = 0.0) -> None:
        """Binding loads [N, N, N m] (drive 'loads'; the edging torque with edge control 'torque')."""
        self.binding.set(normal, lateral, edging if self.edge_control == "torque" else 0.0)

    def set_body(self, displacement: float, velocity: float) -> None:
        """The skier's body motion along the load axis into the snow [m, m/s] (drive 'leg')."""
        self.leg.set_body(displacement, velocity)

    def leg_force(self) -> float:
        """The leg's force F [N] on the binding now (drive 'leg')."""
        q, q_t = self.ski_coordinates()
        return self.leg.leg_force(q, q_t)

    def set_edge_angle(self, edge_angle: float) -> None:
        """Prescribed edge angle at the binding [rad] (edge control 'angle')."""
        if not -math.pi / 2 < edge_angle < math.pi / 2:
            raise ValueError(f"edge angle must lie strictly between -90 and 90 deg, got {math.degrees(edge_angle):.4g}")
        if edge_angle * self.side < 0:
            raise ValueError(f"the ski was set up on its {'left' if self.side > 0 else 'right'} edge; "
                             f"edge angle {math.degrees(edge_angle):.3g} deg would load the other one")
        if float(edge_angle) == self.edge_angle:
            return                  # the constraints' offsets already hold it (a co-simulation sets it every step)
        self.edge_angle = float(edge_angle)
        self._apply_offsets()

    def set_sink(self, t: float, sink: float, rate: float = 0.0) -> None:
        """Prescribed sink [m] of the binding below the snow surface at time t and its rate [m/s] (drive 'motion')."""
        if not (math.isfinite(sink) and math.isfinite(rate)):
            raise ValueError(f"binding sink and rate must be finite, got {sink!r}, {rate!r}")
        self._sink = (float(t), float(sink), float(rate))

    def set_speed(self, speed: float) -> None:
        self.speed = _check_speed(speed)

    # -- the frame follows the carve --------------------------------------------------------------
    def carving_radius(self, t: float | None = None) -> float:
        """Radius [m] of the least-squares circle through the loaded edge where it is in the snow
        (Eq. 4.13/4.14, projected on the snow surface); inf if fewer than 3 stations touch."""
        return self.edge_radius(0)

    def update_frame(self, t: float) -> float:
        """Turn the frame for the step starting at t: omega = side v / r; returns r [m]."""
        r = self.carving_radius(t) if self.turn_radius_source == "ski" else float(self.turn_radius_source)
        omega = 0.0 if not math.isfinite(r) else self.side * self.speed / r
        self.frame.set_motion(t, self.speed, omega)
        return r

    def before_step(self, t: float) -> None:
        self.update_frame(t)

    # -- read-offs --------------------------------------------------------------------------------------
    def binding_kinematics(self) -> dict[str, float]:
        """Binding position (frame) and velocity [m, m/s], its edge angle [rad]."""
        sd = self.mbs.systemData
        i = self.flex.binding_index
        # the binding node's 9 coordinates as floats (an output read every communication step: no arrays)
        x, y, z, _, ryy, ryz, rzx, rzy, rzz = (self.q_ref[i:i + 9] + sd.GetODE2Coordinates()[i:i + 9]).tolist()
        vx, vy, vz = sd.GetODE2Coordinates_t()[i:i + 3].tolist()
        s = 1.0 / math.sqrt(rzx * rzx + rzy * rzy + rzz * rzz)
        return {"x": x, "y": y, "z": z, "vx": vx, "vy": vy, "vz": vz,
                "edge_angle": math.atan2(-ryz, ryy), "sink": -z, "sink_rate": -vz,
                "normal_displacement": -(x * rzx + y * rzy + z * rzz) * s,
                "normal_velocity": -(vx * rzx + vy * rzy + vz * rzz) * s}

    def binding_reactions(self) -> dict[str, float]:
        """What the binding does to the ski, in the binding's frame (t along the ski, j across
        toward the loaded edge, n the normal): forces [N] and torques [N m] about the binding node,
        constraint reactions and applied loads together.  Torques: edging (rolling onto the
        loaded edge), pitch (about j), yaw (about n)."""
        sd = self.mbs.systemData
        i = self.flex.binding_index
        q = self.q_ref + np.asarray(sd.GetODE2Coordinates())[: self.n_coordinates]
        node = q[i:i + 9]
        p, ry, rz = node[0:3], node[3:6], node[6:9]
        f_gen = np.zeros(9)
        held = self.held()
        for k, c in self.constraints.items():
            if k in held:
                # the reaction on the node; Exudyn's static and dynamic solvers give the
                # multipliers opposite signs (see SnowContactSystem.multiplier_sign)
                f_gen[k] += self.multiplier_sign * float(
                    np.ravel(self.mbs.GetObjectOutput(c, exu.OutputVariableType.Force))[0])
        force = f_gen[0:3].copy()
        torque = cross(np.array([ry, rz]), f_gen[3:9].reshape(2, 3)).sum(axis=0)
        if self.leg is not None and self.leg.engaged:
            self.leg.apply(q, np.asarray(sd.GetODE2Coordinates_t())[: self.n_coordinates])
        if self.binding.active:
            m = self.binding.maps
            loads = self.binding.point_loads(q) * m.weight[:, None]
            u = m.evaluate(q)
            force += loads[:, 0:3].sum(axis=0)
            torque += (cross(u[:, 0:3] - p, loads[:, 0:3]) + cross(u[:, 3:6], loads[:, 3:6])).sum(axis=0)
        t_axis = cross(ry[None], rz[None])[0]
        t_axis /= np.linalg.norm(t_axis)
        n = rz / np.linalg.norm(rz)
        j = self.side * ry / np.linalg.norm(ry)
        return {"force_longitudinal": float(force @ t_axis), "force_lateral": float(force @ j),
                "force_normal": float(-force @ n),
                "torque_edging": float(-self.side * torque @ t_axis), "torque_pitch": float(torque @ j),
                "torque_yaw": float(torque @ n)}

    def observe(self, t: float) -> dict[str, float]:
        """The snow's read-offs (``SnowContactSystem.observe``) and the binding's motion and loads
        (``binding.<name>`` of ``binding_kinematics`` and ``binding_reactions``)."""
        out = super().observe(t)
        out.update({f"binding.{k}": float(v) for k, v in self.binding_kinematics().items()})
        out.update({f"binding.{k}": float(v) for k, v in self.binding_reactions().items()})
        return out

    # -- start ---------------------------------------------------------------------------------------
    def skidding(self, observations: dict | None = None) -> bool:
        """True when the snow does not hold the ski in its turn: the binding must push the ski
        toward the turn's centre by more than the ski's own centripetal force plus 5 % of the
        normal force (the snow would let it slide out, Eq. 4.4), or the snow wall is sheared
        off (or left) over more than half the contact length."""
        react = self.binding_reactions()
        r = self.carving_radius()
        centripetal = self.flex.mass * self.speed ** 2 / r if math.isfinite(r) else 0.0
        pushes_in = react["force_lateral"] > centripetal + 0.05 * abs(react["force_normal"])
        obs = observations if observations is not None else self.observe(float(self.mbs.systemData.GetTime()))
        sheared = obs.get(f"{self.flex.name}.skid_fraction", 0.0) > 0.5
        return bool(pushes_in or sheared)

    def settle(self, normal_force: float = 0.0, edge_angle: float | None = None) -> None:
        """Static equilibrium under the normal force [N] (plus the ski's weight) at the edge angle,
        with the binding held in yaw and roll; then the drive's motions are released (drive
        'motion': the binding is then held at the sink the normal force gave, loads off)."""
        if edge_angle is not None:
            self.set_edge_angle(edge_angle)
        self.binding.set(normal_force, 0.0, 0.0)
        self._activate(settling=True)
        g = self.frame.gravity(0.0)
        weight = -self.flex.mass * g[2] if self.gravity_on else 0.0
        depth = sink_until_carried(self, normal_force * math.cos(self.edge_angle) + weight)
        sd = self.mbs.systemData
        guess = np.zeros(sd.ODE2Size())
        guess[2:self.n_coordinates:9] = -depth
        self._sink = (0.0, depth, 0.0)
        solve_settled(self, guess)
        self._sink = (0.0, self.binding_kinematics()["sink"], 0.0)
        set_initial_velocities(self, np.zeros(sd.ODE2Size()))
        if self.drive == "motion":          # held where the normal force put it; no loads applied
            self.binding.set(0.0, 0.0, 0.0)
        if self.leg is not None:            # the body where the leg carries the normal force
            self.leg.carry(normal_force, self.binding_kinematics()["normal_displacement"])
        self._activate(settling=False)


def _check_speed(speed: float) -> float:
    if not (isinstance(speed, (int, float)) and math.isfinite(speed) and speed >= 0):
        raise ValueError(f"speed must be >= 0 m/s, got {speed!r}")
    return float(speed)
