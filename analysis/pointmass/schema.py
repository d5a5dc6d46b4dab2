"""The case schemas of straight runs and traverses (docs/cases.md ``straight_run``, ``traverse``;
Mössner Sec. 2.5, 2.6), registered with :mod:`analysis.cases` for the experiments of
:mod:`.experiment`."""
from __future__ import annotations

from ..cases.schema import REQUIRED, KindSpec, TableSpec, register_kind
from ..constants import G

G_DEFAULT = G  # m/s^2, the thesis's value (Sec. 5.2)

STRAIGHT_RUN = KindSpec(
    known={"mass": REQUIRED, "air_density": REQUIRED, "g": G_DEFAULT},
    data={"profile": TableSpec(("x", "z"), min_rows=2, strictly_increasing=("x",)),
          "times": TableSpec(("x", "t"), min_rows=1, strictly_increasing=("x", "t"))},
    noise=("sigma_t",),
    positive_known=("mass", "air_density", "g"))

TRAVERSE = KindSpec(
    known={"mass": REQUIRED, "air_density": REQUIRED, "slope_deg": REQUIRED,
           "traverse_deg": REQUIRED, "g": G_DEFAULT},
    data={"positions": TableSpec(("t", "s"), min_rows=2, strictly_increasing=("t",))},
    noise=("sigma_s",),
    positive_known=("mass", "air_density", "g"))

register_kind("straight_run", STRAIGHT_RUN, replace=True)
register_kind("traverse", TRAVERSE, replace=True)
