"""The case schema of a ski pressed into snow by known loads (docs/cases.md ``ski_load``;
Mössner ch. 5), registered with :mod:`analysis.cases` for the experiment of :mod:`.experiment`.

No Exudyn here: reading a ski_load case imports this module only."""
from __future__ import annotations

import numpy as np

from analysis.cases.plausibility import check_column, check_ski_table
from analysis.cases.schema import REQUIRED, KindSpec, Measured, TableSpec, register_kind


def check_ski_load(case) -> None:
    """The ski table, loads, moments and penetrations in their ranges; a warning for an edge angle
    that looks like radians."""
    edge = case.known.get("edge_deg")
    if edge is not None and 0 < edge < 1.6:
        case.warnings.append(f"{case.toml_path}: [known] edge_deg = {edge:g} deg is a very small edge "
                             "angle: if it is in radians, give degrees")
    loads, pen = case.table("loads"), case.table("penetration")
    check_ski_table(case.table("ski"))
    if np.max(loads["Fz"]) > 0:
        check_column("load", loads, "Fz", reduce="max")
    for column in ("Mx", "My"):
        check_column("moment", loads, column)
    check_column("penetration", pen, "e")


SKI_LOAD = KindSpec(
    known={"edge_deg": REQUIRED},
    data={"ski": TableSpec(("x", "half_width", "thickness", "camber", "EI", "GJ", "line_density"),
                           min_rows=3, strictly_increasing=("x",),
                           positive=("half_width", "EI", "GJ"),
                           nonnegative=("thickness", "line_density")),
          "loads": TableSpec(("load", "Fz", "Mx", "My"), types={"load": "int"}),
          "penetration": TableSpec(("load", "x", "e"), types={"load": "int"})},
    noise=("sigma_e",),
    check=check_ski_load,
    measured=Measured("penetration", "e", "m", "mm or cm; and the loads Fz in N, not kN", "sigma_e"))

register_kind("ski_load", SKI_LOAD, replace=True)
