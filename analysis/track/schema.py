"""The case schema of surveyed turn tracks (docs/cases.md ``turn_track``; Mössner Sec. 4.3.1, 5.1),
registered with :mod:`analysis.cases` for the experiment of :mod:`.experiment`."""
from __future__ import annotations

from ..cases.schema import KindSpec, TableSpec, register_kind

TURN_TRACK = KindSpec(
    known={"sidecut_radius": None, "contact_length": None, "sidecut_depth": None,
           "slope_deg": 0.0},
    data={"runs": TableSpec(("run", "edge_deg"), optional=("speed",), types={"run": "int"}),
          "tracks": TableSpec(("run", "x", "y"), types={"run": "int"}, min_rows=3)},
    noise=("sigma_xy",),
    positive_known=("sidecut_radius", "contact_length", "sidecut_depth"))

register_kind("turn_track", TURN_TRACK, replace=True)
