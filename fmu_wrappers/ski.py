"""The flexible ski FMU: an ANCF ski on snow carving along a track, driven at its binding.

The model is :class:`exudyn_models.dynamics.DrivenSki` (see docs/dynamics.md):
a flexible ski (ObjectANCFBeam) on one of the snow laws (elastic, nonlinear,
hypoplastic with the groove remembered on the snow), with Coulomb friction and
the snow wall's shear limit, in a frame that rides with the binding along the
track at ``speed`` and turns at the radius the ski carves.  The binding is
guided along the track; it is driven by

* ``drive = "loads"``: ``binding_force_normal`` (into the snow), ``binding_force_lateral``
  (across the base, toward the loaded edge) and, with ``edge_control = "torque"``,
  ``edging_torque``; the ski answers with the binding's motion along its normal
  (``binding_displacement``, ``binding_velocity``: the ski contract of ``turn.py``);
* ``drive = "motion"``: ``binding_sink`` (below the snow surface) and its rate;
* ``drive = "leg"``: the skier's body motion ``com_displacement``, ``com_velocity``;
  the skier's leg (``leg_stiffness``, ``leg_damping``, ``angulation``,
  ``edge_lever``: the skier FMU's parameters) is evaluated inside the ski's step
  (``exudyn_models.dynamics.LegSpring``) and its force is the output
  ``leg_force`` (the coupling of ``turn.py`` with ``leg = "ski"``).

With ``edge_control = "angle"`` the input ``edge_angle`` is prescribed at the
binding.  Outputs: the loads the binding exerts on the ski (reactions and
applied loads together, in the binding's frame), the edge angle, penetration,
contact area, maximum pressure, a skidding flag, the turn radius the ski
carves (least-squares circle through its loaded edge, Eq. 4.13/4.14; 1e4 m
when it does not touch at 3 stations) and the track.

The state for rollback holds Exudyn's coordinates and the history on the
Python side: the snow's groove (laws with memory), the snow wall, the frame's
pose (``_history_state``).
"""
from __future__ import annotations

import math
from pathlib import Path

from analysis.knobs import Knob
from exudyn_models.dynamics.knobs import ELEMENTS, FRICTION, P_ULT
from exudyn_models.snow import ElasticSnow, all_constants, law_class, law_names, laws_with

from .component import (ComponentError, DeclaredVariables, StepRejected, check_knobs, input_, knob_parameter,
                        output, parameter)
from .exudyn_component import ExudynComponent, ExudynSystem
from .skier_knobs import ANGULATION, EDGE_LEVER, LEG_DAMPING, LEG_STIFFNESS

STRAIGHT = 1.0e4      # m: the turn radius reported for a ski that does not carve a circle

# the shared parameters (ski and sledge FMUs), each declared once (the snow contact's P_ULT, FRICTION and the
# skis' ELEMENTS in
# exudyn_models/dynamics/knobs.py, where skisnow sledge reads them too)
SPECTRAL_RADIUS = Knob("spectral_radius", 0.5, "", 0.0, 1.0, description="generalized-alpha spectral radius")
SHARED_KNOBS = (P_ULT, FRICTION, ELEMENTS, SPECTRAL_RADIUS)

# the ski FMU's own
SPEED = Knob("speed", 10.0, "m/s", 0.0, None, description="speed along the track")
SLOPE_ANGLE = Knob("slope_angle", 0.0, "rad", 0.0, math.pi / 2, closed="left", description="slope inclination alpha")
INITIAL_EDGE_ANGLE = Knob("initial_edge_angle", math.radians(20.0), "rad", 0.0, math.pi / 2, closed="neither",
                          description="edge angle at the start (> 0: left edge, the turn goes to the left)")
INITIAL_NORMAL_FORCE = Knob("initial_normal_force", 800.0, "N", 0.0, None,
                            description="normal binding force of the static start")
SKI_KNOBS = (SPEED, SLOPE_ANGLE, INITIAL_EDGE_ANGLE, INITIAL_NORMAL_FORCE)
# the skier's leg, evaluated in the ski's step with drive 'leg' (the skier FMU's knobs)
LEG_KNOBS = tuple(k.renamed(k.name, description=f"{k.description} (drive 'leg')")
                  for k in (LEG_STIFFNESS, LEG_DAMPING, ANGULATION, EDGE_LEVER))


def knobs_table() -> str:
    """The Markdown table of the declared parameters of the ski FMU (the shared ones are the sledge's
    too); docs/fmu.md holds it, a test checks the two agree."""
    rows = ["| parameter | unit | default | valid | meaning | reference |", "|---|---|---|---|---|---|"]
    rows += ["| " + " | ".join(knob.table_cells()) + " |" for knob in SHARED_KNOBS + SKI_KNOBS]
    return "\n".join(rows)


def snow_law_parameters():
    """``snow_law`` and one ``snow_<constant>`` parameter per constant of the registered snow laws
    (``exudyn_models.snow``), generated from the laws' declarations."""
    laws = law_names()
    choice = parameter("snow_law", ElasticSnow.name, description="snow law of exudyn_models.snow, one of "
                       + ", ".join(f"'{name}'" for name in laws) + " (docs/ski.md); a law with memory "
                       "remembers its groove on the snow")
    return (choice,) + tuple(
        knob_parameter(knob.renamed(knob.name, description=f"{knob.description}; laws "
                                                              f"{', '.join(laws_with(knob.name))}"),
                       f"snow_{knob.name}")
        for knob in all_constants())


def snow_parameters():
    """Parameters shared by the ski and sledge FMUs: the ski, the snow, the integrator."""
    return (
        parameter("preset", "A", description="ski preset (exudyn_models.ski.PRESETS: A, B of Tab. 5.1, "
                  "4.1-V/B/A/H of Tab. 4.1); ignored when ski_file is given"),
        parameter("ski_file", "", description="CSV ski table (columns of docs/ski.md); empty: use the preset"),
        *snow_law_parameters(),
        knob_parameter(P_ULT),
        knob_parameter(FRICTION),
        knob_parameter(ELEMENTS),
        parameter("max_internal_step", 2e-3, "s", "largest internal time step of Exudyn's generalized-alpha"),
        knob_parameter(SPECTRAL_RADIUS),
        parameter("max_communication_step", 0.0, "s", "longer communication steps are discarded; 0 = no limit"),
        parameter("exact_restore", True, description="true: the step after a state save renews Exudyn's "
                  "Jacobian, so a restored state continues bitwise as the first time; false: the Jacobian is "
                  "kept across saves too (faster for a master that saves every step), a restored state "
                  "continues within the Newton tolerance (1e-4)"),
    )


def build_snow(values: dict, name: str):
    """(ski table, snow law, friction, side guidance) from the shared parameters; ComponentError
    naming the parameter when one is bad."""
    from exudyn_models.foundation import CoulombFriction, SideGuidance
    from exudyn_models.ski import Ski, preset

    ski_file = str(values["ski_file"])
    try:
        if ski_file:
            if not Path(ski_file).is_file():
                raise ComponentError(f"{name}: parameter ski_file: no such file '{ski_file}'")
            ski = Ski.from_csv(ski_file)
        else:
            ski = preset(str(values["preset"]))
    except ComponentError:
        raise
    except ValueError as exc:
        raise ComponentError(f"{name}: parameter {'ski_file' if ski_file else 'preset'}: {exc}") from None
    law = str(values["snow_law"])
    try:
        cls = law_class(law)
    except ValueError:
        raise ComponentError(f"{name}: unknown snow_law '{law}'; laws: {', '.join(law_names())}") from None
    try:
        constants = {k.name: k.validate(values[f"snow_{k.name}"], owner=f"{name}: parameter snow_{k.name}")
                     for k in cls.constants}
    except ValueError as exc:
        raise ComponentError(str(exc)) from None
    try:
        snow = cls.from_constants(**constants)
    except ValueError as exc:
        raise ComponentError(f"{name}: snow law parameters: {exc}") from None
    check_knobs(SHARED_KNOBS, values, name)
    mu, p_ult = float(values["friction"]), float(values["p_ult"])
    return (ski, snow, CoulombFriction(mu) if mu > 0 else None,
            SideGuidance(p_ult) if p_ult > 0 else None)


def solver_settings_for(values: dict):
    from exudyn_models.dynamics import solver_settings
    return solver_settings(float(values["max_internal_step"]), spectral_radius=float(values["spectral_radius"]))


class SnowSystemComponent(ExudynComponent):
    """An Exudyn component whose model is a SnowContactSystem in ``self.model``."""

    keep_accelerations = True
    #: the Jacobian (48 ANCF elements: 12-13 ms, docs/dynamics.md) carries over communication points
    reuse_jacobian = True
    model = None

    def _start(self, make) -> ExudynSystem:
        """Build and start the model with ``make()``; its errors become ComponentError naming this FMU."""
        from exudyn_models.dynamics import SettlingError
        try:
            model = make()
        except (ValueError, SettlingError) as exc:
            raise ComponentError(f"{self.model_name}: {exc}") from None
        # the snow's part of the Newton matrix is renewed with the rest: the FMU state's exact
        # continuation (exact_restore) knows only Exudyn's Jacobian
        model.snow_jacobian_reuse = 0
        self.model = model
        return ExudynSystem(model.SC, model.mbs, solver_settings_for(self.values), {"model": model})

    def _history_state(self):
        return self.model.history_state() if self.model is not None else {}

    def _set_history_state(self, arrays):
        try:
            self.model.set_history_state(arrays)
        except (KeyError, ValueError) as exc:
            raise ComponentError(f"{self.model_name}: the saved state does not fit this model: {exc}") from None

    def _checkpoint_history(self):
        if self.model is not None:
            self.model.checkpoint_history()

    def _rollback_history(self):
        if self.model is not None:
            self.model.rollback_history()


#: the ski FMU's own variables (after the shared ones of snow_parameters())
SKI_VARIABLES = (
    parameter("drive", "loads", description="'loads' (binding forces in, binding motion out), 'motion' "
              "(binding sink in, reactions out) or 'leg' (the skier's body motion in, the leg between body "
              "and binding evaluated in the ski's step, leg force out)"),
    parameter("edge_control", "angle", description="'angle' (input edge_angle prescribed at the binding) or "
              "'torque' (input edging_torque, the ski rolls freely)"),
    knob_parameter(SPEED, tunable=True),
    knob_parameter(SLOPE_ANGLE),
    parameter("initial_track_angle", 0.0, "rad", "track angle beta at the start (0: traverse)"),
    knob_parameter(INITIAL_EDGE_ANGLE),
    knob_parameter(INITIAL_NORMAL_FORCE),
    input_("binding_force_normal", 800.0, "N", "normal force of the binding on the ski, into the snow "
           "(drive 'loads')"),
    input_("binding_force_lateral", 0.0, "N", "lateral force across the base toward the loaded edge "
           "(drive 'loads')"),
    input_("edging_torque", 0.0, "N.m", "torque rolling the ski onto its loaded edge (edge_control 'torque')"),
    input_("edge_angle", math.radians(20.0), "rad", "edge angle at the binding (edge_control 'angle')"),
    input_("binding_sink", 0.0, "m", "sink of the binding below the snow surface (drive 'motion')"),
    input_("binding_sink_rate", 0.0, "m/s", "its rate (drive 'motion'; the sink ramps within a step)"),
    *(knob_parameter(knob) for knob in LEG_KNOBS),
    input_("com_displacement", 0.0, "m", "the skier's body displacement u along the load axis into the snow, "
           "in the datum of binding_displacement (drive 'leg'; from the first step on: the ski starts with "
           "the body where the leg carries initial_normal_force)"),
    input_("com_velocity", 0.0, "m/s", "its rate u' (drive 'leg')"),
    output("leg_force", 0.0, "N", "F = k (u - w) + c (u' - w') of the leg on the binding (drive 'leg')"),
    output("binding_displacement", 0.0, "m", "binding motion along its normal into the snow (from the "
           "undeformed ski on the snow surface)"),
    output("binding_velocity", 0.0, "m/s", "its rate"),
    output("binding_reaction_longitudinal", 0.0, "N", "force of the binding on the ski along the ski"),
    output("binding_reaction_lateral", 0.0, "N", "force of the binding on the ski across the base toward "
           "the loaded edge, i.e. into the turn (large and > 0: the snow does not hold the ski)"),
    output("binding_reaction_normal", 0.0, "N", "force of the binding on the ski into the snow"),
    output("binding_torque_edging", 0.0, "N.m", "torque of the binding rolling the ski onto its loaded edge"),
    output("binding_torque_pitch", 0.0, "N.m", "torque about the lateral axis"),
    output("binding_torque_yaw", 0.0, "N.m", "torque about the normal"),
    output("ski_edge_angle", 0.0, "rad", "edge angle of the ski at the binding"),
    output("penetration", 0.0, "m", "deepest penetration of the loaded edge (Eq. 5.7)"),
    output("tail_penetration", 0.0, "m", "mean edge penetration over the rear quarter of the contact length"),
    output("contact_area", 0.0, "m2", "area of the running surface in contact with the snow"),
    output("max_pressure", 0.0, "Pa", "largest snow pressure on the running surface"),
    output("skidding", False, description="the snow does not hold the ski in the turn (the binding must "
           "push it inward, Eq. 4.4) or the snow wall is sheared off over half the contact length"),
    output("lateral_slip", 0.0, "m/s", "speed of the loaded edge out of its groove"),
    output("turn_radius", STRAIGHT, "m", "radius the ski carves: least-squares circle through its loaded edge "
           "(Eq. 4.13/4.14); 1e4 m when straight"),
    output("track_x", 0.0, "m", "binding position X on the slope (horizontal)"),
    output("track_y", 0.0, "m", "binding position Y on the slope (down the fall line)"),
    output("track_angle", 0.0, "rad", "track angle beta of the binding"),
)


class SkiComponent(SnowSystemComponent):
    """One flexible ski on snow, guided along a carved track and driven at its binding."""

    model_name = "Ski"
    description = ("Flexible ANCF ski (Exudyn ObjectANCFBeam) on snow (elastic, nonlinear or hypoplastic law, "
                   "friction, snow wall with shear limit) carving along a track, driven at its binding by loads "
                   "or motion; outputs binding reactions, penetration, pressure, skidding and the carved radius.")
    default_step = 1e-3
    default_stop_time = 0.5
    variables = DeclaredVariables(lambda: snow_parameters() + SKI_VARIABLES)

    # -- model ----------------------------------------------------------------------------------
    def _build_system(self) -> ExudynSystem:
        from exudyn_models.dynamics import DRIVES, EDGE_CONTROLS, DrivenSki

        v = self.values
        ski, snow, friction, guidance = build_snow(v, self.model_name)
        if v["drive"] not in DRIVES:
            raise ComponentError(f"{self.model_name}: unknown drive '{v['drive']}'; drives: {', '.join(DRIVES)}")
        if v["edge_control"] not in EDGE_CONTROLS:
            raise ComponentError(f"{self.model_name}: unknown edge_control '{v['edge_control']}'; "
                                 f"choose {', '.join(EDGE_CONTROLS)}")
        check_knobs(SKI_KNOBS + LEG_KNOBS, v, self.model_name)
        leg = None
        self._leg_started = False       # drive 'leg': the body inputs count from the first step on
        if v["drive"] == "leg":
            leg = dict(stiffness=v["leg_stiffness"], damping=v["leg_damping"], angulation=v["angulation"],
                       edge_lever=v["edge_lever"])
        def make():
            model = DrivenSki(ski, snow, drive=v["drive"], edge_control=v["edge_control"], speed=v["speed"],
                              slope=v["slope_angle"], track_angle=v["initial_track_angle"],
                              edge_angle=v["initial_edge_angle"], elements=int(v["elements"]),
                              friction=friction, guidance=guidance, leg=leg)
            model.settle(v["initial_normal_force"])
            return model
        return self._start(make)

    def _apply_inputs(self) -> None:
        m, v = self.model, self.values
        if v["speed"] != m.speed:            # a tunable parameter: checked when it changes
            check_knobs([SPEED], v, self.model_name, StepRejected, "tunable parameter")
            m.set_speed(v["speed"])
        try:
            if m.drive == "loads":
                m.set_loads(v["binding_force_normal"], v["binding_force_lateral"], v["edging_torque"])
            elif m.drive == "leg":
                # the first call (at the start) keeps the body where the leg carries the initial normal
                # force; the inputs move it from the first step on
                if self._leg_started:
                    m.set_body(v["com_displacement"], v["com_velocity"])
                self._leg_started = True
            else:
                m.set_sink(self.time, v["binding_sink"], v["binding_sink_rate"])
        except ValueError as exc:
            raise StepRejected(f"{self.model_name}: {exc}") from None
        if m.edge_control == "angle":
            try:
                m.set_edge_angle(v["edge_angle"])
            except ValueError as exc:
                raise StepRejected(f"{self.model_name}: input edge_angle: {exc}") from None

    #: the outputs in groups computed together; after a step a group is computed when one of its
    #: outputs is first read (or the state is saved), so a host pays only for the outputs it reads
    OUTPUT_GROUPS = {
        "_kinematic_outputs": ("binding_displacement", "binding_velocity", "ski_edge_angle", "leg_force"),
        "_reaction_outputs": ("binding_reaction_longitudinal", "binding_reaction_lateral",
                              "binding_reaction_normal", "binding_torque_edging", "binding_torque_pitch",
                              "binding_torque_yaw"),
        "_track_outputs": ("turn_radius", "track_x", "track_y", "track_angle"),
        "_snow_outputs": ("penetration", "tail_penetration", "contact_area", "max_pressure", "skidding",
                          "lateral_slip"),
    }
    _GROUP_OF = {name: group for group, names in OUTPUT_GROUPS.items() for name in names}
    _stale_groups: frozenset | set = frozenset()

    def _update_outputs(self) -> None:
        if self.model is not None:
            self._stale_groups = set(self.OUTPUT_GROUPS)

    def _refresh(self, group: str) -> None:
        getattr(self, group)()
        self._stale_groups.discard(group)

    def _kinematic_outputs(self) -> None:
        kin = self.model.binding_kinematics()
        self.values.update(binding_displacement=kin["normal_displacement"], binding_velocity=kin["normal_velocity"],
                           ski_edge_angle=kin["edge_angle"],
                           leg_force=self.model.leg_force() if self.model.drive == "leg" else 0.0)

    def _reaction_outputs(self) -> None:
        react = self.model.binding_reactions()
        self.values.update(
            binding_reaction_longitudinal=react["force_longitudinal"],
            binding_reaction_lateral=react["force_lateral"], binding_reaction_normal=react["force_normal"],
            binding_torque_edging=react["torque_edging"], binding_torque_pitch=react["torque_pitch"],
            binding_torque_yaw=react["torque_yaw"])

    def _track_outputs(self) -> None:
        m = self.model
        radius = m.carving_radius()
        origin, heading = m.frame.pose(float(m.mbs.systemData.GetTime()))
        self.values.update(turn_radius=float(min(radius, STRAIGHT)) if math.isfinite(radius) else STRAIGHT,
                           track_x=float(origin[0]), track_y=float(origin[1]), track_angle=float(heading))

    def _snow_outputs(self) -> None:
        m = self.model
        obs = m.observe(float(m.mbs.systemData.GetTime()))
        name = m.flex.name
        self.values.update(
            penetration=obs[f"{name}.max_penetration"], tail_penetration=obs[f"{name}.tail_penetration"],
            contact_area=obs[f"{name}.contact_area"], max_pressure=obs[f"{name}.max_pressure"],
            skidding=m.skidding(obs), lateral_slip=obs[f"{name}.lateral_slip"])

    def get(self, name: str):
        value = super().get(name)
        group = self._GROUP_OF.get(name)
        if group in self._stale_groups:
            self._refresh(group)
            value = self.values[name]
        return value

    def get_state(self) -> dict:
        for group in list(self._stale_groups):
            self._refresh(group)          # the saved values are the outputs of this state
        return super().get_state()

    def set_state(self, state: dict) -> None:
        super().set_state(state)
        self._stale_groups = set()
