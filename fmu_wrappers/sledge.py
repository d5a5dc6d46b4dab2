"""The sledge FMU: a rigid frame on two flexible skis, released on a slope (Mössner, Sec. 4.3.1, abstract 6.7).

The model is :class:`exudyn_models.dynamics.Sledge` (docs/dynamics.md): the
frame (mass ``mass`` with the skis, ``track_width``, ``com_height``) carries
two copies of the ski edged at ``edge_angle`` onto their left edges; it is
settled on the slope, then released at ``initial_speed`` along
``initial_track_angle``.  Input: a force on the frame's centre of mass in the
slope plane (``push_force_x/y``, e.g. a towing rope; 0 for the self-running
sledge).  Outputs: the track of the centre of mass and of the outer (right)
ski's binding, speed, heading, sideslip and yaw rate, the turn radius of the
path (speed / yaw rate) and the outer ski's carving radius, penetration and
pressure of the outer ski, the normal forces of both skis and a skidding flag.
"""
from __future__ import annotations

import math

from exudyn.itemInterface import LoadForceVector, MarkerBodyPosition

from exudyn_models.dynamics.knobs import SLEDGE_KNOBS

from .component import DeclaredVariables, check_knobs, input_, knob_parameter, output
from .ski import STRAIGHT, SnowSystemComponent, build_snow, snow_parameters


#: the sledge FMU's own variables (after the shared ones of snow_parameters())
SLEDGE_VARIABLES = (
    *(knob_parameter(knob) for knob in SLEDGE_KNOBS),
    input_("push_force_x", 0.0, "N", "force on the frame along the slope's horizontal X"),
    input_("push_force_y", 0.0, "N", "force on the frame down the fall line Y"),
    output("com_x", 0.0, "m", "centre of mass X on the slope"),
    output("com_y", 0.0, "m", "centre of mass Y (down the fall line)"),
    output("outer_x", 0.0, "m", "binding of the outer (right) ski, X"),
    output("outer_y", 0.0, "m", "binding of the outer (right) ski, Y"),
    output("speed", 0.0, "m/s", "speed of the centre of mass"),
    output("heading", 0.0, "rad", "heading (track angle beta) of the frame"),
    output("sideslip", 0.0, "rad", "direction of motion minus heading (< 0: sliding out of the turn)"),
    output("yaw_rate", 0.0, "rad/s", "turning rate of the frame"),
    output("turn_radius", STRAIGHT, "m", "radius of the path, speed / yaw rate (1e4 m when straight)"),
    output("carving_radius", STRAIGHT, "m", "least-squares circle through the outer ski's loaded edge"),
    output("penetration", 0.0, "m", "deepest edge penetration of the outer ski"),
    output("tail_penetration", 0.0, "m", "mean edge penetration of the outer ski's rear quarter"),
    output("max_pressure", 0.0, "Pa", "largest pressure under the outer ski"),
    output("contact_area", 0.0, "m2", "contact area of both skis"),
    output("outer_normal_force", 0.0, "N", "snow force on the outer ski along the slope normal"),
    output("inner_normal_force", 0.0, "N", "snow force on the inner ski along the slope normal"),
    output("skidding", False, description="the outer ski skids over more than half its contact length"),
)


class SledgeComponent(SnowSystemComponent):
    """Rigid sledge on two flexible skis on snow, released on a slope."""

    model_name = "Sledge"
    description = ("Rigid sledge frame on two flexible ANCF skis (Exudyn) edged at a fixed angle, released on a "
                   "slope (Mössner, Sec. 4.3.1): track, speed, turn radius, sideslip, penetration, skidding.")
    default_step = 5e-3
    default_stop_time = 0.5
    variables = DeclaredVariables(lambda: snow_parameters() + SLEDGE_VARIABLES)

    def _build_system(self) -> ExudynSystem:
        from exudyn_models.dynamics import Sledge

        v = self.values
        ski, snow, friction, guidance = build_snow(v, self.model_name)
        check_knobs(SLEDGE_KNOBS, v, self.model_name)
        def make():
            model = Sledge(ski, snow, mass=v["mass"], edge_angle=v["edge_angle"], slope=v["slope_angle"],
                           heading=v["initial_track_angle"], track_width=v["track_width"],
                           com_height=v["com_height"], elements=int(v["elements"]), friction=friction,
                           guidance=guidance, assemble=False)
            marker = model.mbs.AddMarker(MarkerBodyPosition(bodyNumber=model.body, localPosition=[0.0, 0.0, 0.0]))
            self._push = model.mbs.AddLoad(LoadForceVector(markerNumber=marker, loadVector=[0.0, 0.0, 0.0]))
            model.assemble()
            model.settle()
            model.release(v["initial_speed"])
            return model
        return self._start(make)

    def _apply_inputs(self) -> None:
        self.model.mbs.SetLoadParameter(self._push, "loadVector",
                                        [self.values["push_force_x"], self.values["push_force_y"], 0.0])

    def _update_outputs(self) -> None:
        m = self.model
        if m is None:
            return
        t = float(m.mbs.systemData.GetTime())
        obs = m.observe(t)
        f = m.frame_state()
        outer = m.track_points(t)["right"]
        rate = f["yaw_rate"]
        radius = f["speed"] / abs(rate) if abs(rate) > f["speed"] / STRAIGHT else STRAIGHT
        carve = obs["right.edge_radius"]
        self.values.update(
            com_x=f["X"], com_y=f["Y"], outer_x=outer[0], outer_y=outer[1], speed=f["speed"],
            heading=f["heading"], sideslip=f["sideslip"], yaw_rate=rate, turn_radius=float(radius),
            carving_radius=float(min(carve, STRAIGHT)) if math.isfinite(carve) else STRAIGHT,
            penetration=obs["right.max_penetration"], tail_penetration=obs["right.tail_penetration"],
            max_pressure=obs["right.max_pressure"],
            contact_area=obs["left.contact_area"] + obs["right.contact_area"],
            outer_normal_force=obs["right.normal_force"], inner_normal_force=obs["left.normal_force"],
            skidding=bool(obs.get("right.skid_fraction", 0.0) > 0.5))
