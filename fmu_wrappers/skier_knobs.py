"""The skier FMU's parameters and inputs, each declared once (Mössner, Eqs. 4.1-4.3, Sec. 4.2.3).

:class:`~.skier.SkierComponent` makes its FMU variables and its checks from these
declarations, and ``skisnow cosim`` its options (angles in degrees at the
command line: :meth:`~analysis.knobs.Knob.in_degrees`).  Only the standard
library is imported here: the command line reads them while it builds its parser.
"""
from __future__ import annotations

import math

from analysis.knobs import Knob

HALF_TURN = math.pi / 2

MASS = Knob("mass", 75.0, "kg", 0.0, None, closed="right",
            description="skier mass m: with equipment", reference="Mössner, Eqs. 4.1-4.3")
SLOPE_ANGLE = Knob("slope_angle", 0.0, "rad", -HALF_TURN, HALF_TURN, closed="neither",
                   description="slope inclination alpha: of the hill", reference="Mössner, Eq. 4.1")
GRAVITY = Knob("gravity", 9.81, "m/s^2", 0.0, None, closed="right", description="g")
LEG_STIFFNESS = Knob("leg_stiffness", 3.0e4, "N/m", 0.0, None, closed="right", description="leg spring k")
LEG_DAMPING = Knob("leg_damping", 1.5e3, "N s/m", 0.0, None, description="leg damping c")
LEAN_TIME_CONSTANT = Knob("lean_time_constant", 0.2, "s", 0.0, None, closed="right",
                          description="tau: how fast the lean follows the equilibrium lean")
ANGULATION = Knob("angulation", 0.0, "rad", -HALF_TURN, HALF_TURN, closed="neither",
                  description="angulation gamma: edge angle minus lean", reference="Mössner, Sec. 4.2.3")
EDGE_LEVER = Knob("edge_lever", 0.035, "m", 0.0, None,
                  description="distance from the binding axis to the loaded edge", reference="Mössner, Sec. 5.1")
INITIAL_TRACK_ANGLE = Knob("initial_track_angle", 0.0, "rad", description="beta at the start time",
                           reference="Mössner, Sec. 4.2.1")
MAX_INTERNAL_STEP = Knob("max_internal_step", 1e-3, "s", 0.0, None, closed="right", description="largest RK4 step")

#: inputs (their start values are the co-simulation's defaults)
SPEED = Knob("speed", 10.0, "m/s", 0.0, None, description="speed v: of the skier along the track")
TURN_RADIUS = Knob("turn_radius", 15.0, "m", 0.0, None, closed="right", description="turn radius r: of the track")

#: the numeric parameters, in the FMU's order (``start_in_equilibrium`` is a flag, not a knob)
PARAMETERS = (MASS, SLOPE_ANGLE, GRAVITY, LEG_STIFFNESS, LEG_DAMPING, LEAN_TIME_CONSTANT, ANGULATION,
              EDGE_LEVER, INITIAL_TRACK_ANGLE, MAX_INTERNAL_STEP)
#: the parameters that may change between steps
TUNABLE = (LEG_STIFFNESS, LEG_DAMPING, ANGULATION)


def parameters_table() -> str:
    """The Markdown table of the skier's declared parameters and inputs (docs/fmu.md holds it; a test
    checks the two agree)."""
    rows = ["| variable | unit | default | valid | meaning | reference |", "|---|---|---|---|---|---|"]
    rows += ["| " + " | ".join(knob.table_cells()) + " |" for knob in PARAMETERS + (SPEED, TURN_RADIUS)]
    return "\n".join(rows)
