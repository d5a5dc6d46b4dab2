"""The time simulations' knobs, each declared once (Mössner, Sec. 4.3.1, abstract 6.7).

The snow contact's shear limit and friction and the skis' mesh (shared by the ski
and sledge FMUs and ``skisnow sledge``) and the sledge's start: its mass, edge angle, slope, heading,
initial speed and the two assumed dimensions of its frame.  The model
(:class:`~.sledge.Sledge`), ``skisnow sledge``'s options and the sledge FMU's
variables are made from these declarations; the names are the FMU's.

Only the standard library is imported here: the command line builds its options
from these declarations without importing numpy.
"""
from __future__ import annotations

import math

from analysis.knobs import Knob
from exudyn_models.turn.knobs import SHEAR_LIMIT

# -- the snow contact (ski and sledge) ------------------------------------------------------------
P_ULT = SHEAR_LIMIT.renamed("p_ult", default=100e3, closed="both",
                            description="ultimate shear pressure: of the snow wall; 0: no wall")
FRICTION = Knob("friction", 0.05, "", 0.0, None, description="coefficient of snow friction mu",
                reference="Mössner, Eq. 2.1")
#: the mesh of a ski (the ski and sledge FMUs); the sledge's run meshes each ski finer by default
ELEMENTS = Knob("elements", 16, "", 4, 200, kind="int", description="ANCF beam elements of a ski")

# -- the sledge -------------------------------------------------------------------------------------
MASS = Knob("mass", 75.0, "kg", 0.0, 500.0, closed="right",
            description="sledge mass: with its skis (the thesis: an adult's weight)",
            reference="Mössner, Sec. 4.3.1")
#: the thesis's sledge ran at 18 deg; both skis stand on their left edges, 0 < angle < 90 deg
EDGE_ANGLE = Knob("edge_angle", math.radians(18.0), "rad", lower=0.0, upper=math.pi / 2, closed="neither",
                  description="edge angle: of both skis, on their left edges", reference="Mössner, Sec. 4.3.1: 18 deg")
SLOPE_ANGLE = Knob("slope_angle", math.radians(13.0), "rad", 0.0, math.radians(60.0), closed="left",
                   description="slope inclination: of the hill", reference="Mössner, Sec. 4.3.1: 8, 11 and 13 deg")
INITIAL_TRACK_ANGLE = Knob("initial_track_angle", math.radians(20.0), "rad", -math.pi, math.pi,
                           description="heading beta at the release: 0 traverses, 90 deg runs down the fall line")
INITIAL_SPEED = Knob("initial_speed", 3.0, "m/s", 0.0, None,
                     description="initial speed: of the sledge along its heading at the release")
TRACK_WIDTH = Knob("track_width", 0.40, "m", 0.0, 2.0, closed="right",
                   description="track width: distance of the skis (an assumption: not in the thesis)")
COM_HEIGHT = Knob("com_height", 0.30, "m", 0.0, 2.0, closed="right",
                  description="height of the centre of mass: over the bindings "
                              "(an assumption: not in the thesis)")

SLEDGE_ELEMENTS = ELEMENTS.renamed("elements", default=24)

#: every knob of the sledge, in the order of the FMU's variables (its mesh is the shared ``elements``)
SLEDGE_KNOBS = (MASS, EDGE_ANGLE, SLOPE_ANGLE, INITIAL_TRACK_ANGLE, INITIAL_SPEED, TRACK_WIDTH, COM_HEIGHT)


def knobs_table() -> str:
    """The Markdown table of the sledge's declared knobs (docs/dynamics.md holds it; a test checks
    the two agree)."""
    rows = ["| parameter | unit | default | valid | meaning | reference |", "|---|---|---|---|---|---|"]
    rows += ["| " + " | ".join(knob.table_cells()) + " |" for knob in SLEDGE_KNOBS]
    return "\n".join(rows)
