"""The case schema of surveyed turn tracks (docs/cases.md ``turn_track``; Mössner Sec. 4.3.1, 5.1),
registered with :mod:`analysis.cases` for the experiment of :mod:`.experiment`."""
from __future__ import annotations

from ..cases.plausibility import check_column, check_degrees_column, check_known, check_track_extent
from ..cases.schema import KindSpec, Measured, TableSpec, register_kind


def check_turn_track(case) -> None:
    """Ski dimensions, edge angles (degrees), speeds and the tracks' extent (metres) in their ranges."""
    for key in ("sidecut_radius", "sidecut_depth", "contact_length"):
        check_known(case, key, key)
    runs = case.table("runs")
    check_degrees_column(runs, "edge_deg")
    if "speed" in runs:
        check_column("speed", runs, "speed")
    check_track_extent(case.table("tracks"))


TURN_TRACK = KindSpec(
    known={"sidecut_radius": None, "contact_length": None, "sidecut_depth": None,
           "slope_deg": 0.0},
    data={"runs": TableSpec(("run", "edge_deg"), optional=("speed",), types={"run": "int"}),
          "tracks": TableSpec(("run", "x", "y"), types={"run": "int"}, min_rows=3)},
    noise=("sigma_xy",),
    positive_known=("sidecut_radius", "contact_length", "sidecut_depth"),
    check=check_turn_track,
    measured=Measured("tracks", "x, y", "m", "mm or cm", "sigma_xy"))

register_kind("turn_track", TURN_TRACK, replace=True)
