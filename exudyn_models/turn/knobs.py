"""The carved turn's conditions, each declared once (Mössner, Sec. 5.2/5.3).

``skisnow turn``'s options, the ``carved_turn`` study's parameters and the
validation of :class:`~.carved_turn.TurnConditions` are made from these
declarations.  Angles are declared in degrees, as the user gives them
(``slope_deg``, ``traverse_deg``); the model converts them to radians.

Only the standard library is imported here: the command line builds its options
from these declarations without importing numpy.
"""
from __future__ import annotations

from analysis.knobs import Knob

MASS = Knob("mass", 80.0, "kg", 5.0, 500.0,
            description="skier mass m: with equipment",
            reference="Mössner, Sec. 5.3: m = 80 kg")
SPEED = Knob("speed", 9.0, "m/s", 0.0, 70.0, closed="right",
             description="speed v: of the skier along the turn (a carved turn needs speed)",
             reference="Mössner, Tab. 5.2-5.4: 9 and 10 m/s")
SLOPE_DEG = Knob("slope_deg", 20.0, "deg", 0.0, 80.0,
                 description="slope inclination alpha: of the hill",
                 reference="Mössner, Sec. 5.3: 20 deg")
TRAVERSE_DEG = Knob("traverse_deg", 90.0, "deg", 0.0, 180.0,
                    description="traverse angle beta: between the ski and the horizontal; 0 means schussing",
                    reference="Mössner, Sec. 5.3: 45, 90 and 135 deg")
SHEAR_LIMIT = Knob("shear_limit", 200e3, "Pa", 0.0, None, closed="right",
                   description="ultimate shear pressure: of the snow; above it the carve breaks out",
                   reference="Mössner, abstract 6.5: 50e3 to 400e3 Pa")
ELEMENTS = Knob("elements", 32, "", 1, None, kind="int",
                description="beam elements: of the first mesh (exudyn model), doubled until r, Mx and phi "
                            "change by at most 0.5 %")

#: every condition of the turn, in the order of the command line's options
CONDITIONS = (SPEED, TRAVERSE_DEG, SLOPE_DEG, MASS)



def conditions_table() -> str:
    """The Markdown table of the turn's declared conditions and mesh (docs/ski.md holds it; a test
    checks the two agree)."""
    rows = ["| parameter | unit | default | valid | meaning | reference |", "|---|---|---|---|---|---|"]
    rows += ["| " + " | ".join(knob.table_cells()) + " |" for knob in CONDITIONS + (SHEAR_LIMIT, ELEMENTS)]
    return "\n".join(rows)
