"""The case schema of a ski pressed into snow by known loads (docs/cases.md ``ski_load``;
Mössner ch. 5), registered with :mod:`analysis.cases` for the experiment of :mod:`.experiment`.

No Exudyn here: reading a ski_load case imports this module only."""
from __future__ import annotations

from analysis.cases.schema import REQUIRED, KindSpec, TableSpec, register_kind

SKI_LOAD = KindSpec(
    known={"edge_deg": REQUIRED},
    data={"ski": TableSpec(("x", "half_width", "thickness", "camber", "EI", "GJ", "line_density"),
                           min_rows=3, strictly_increasing=("x",),
                           positive=("half_width", "EI", "GJ"),
                           nonnegative=("thickness", "line_density")),
          "loads": TableSpec(("load", "Fz", "Mx", "My"), types={"load": "int"}),
          "penetration": TableSpec(("load", "x", "e"), types={"load": "int"})},
    noise=("sigma_e",))

register_kind("ski_load", SKI_LOAD, replace=True)
