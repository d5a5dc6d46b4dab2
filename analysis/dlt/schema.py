"""The case schema of DLT recordings (docs/cases.md ``dlt``; Mössner ch. 1, 3), registered with
:mod:`analysis.cases` for the experiment of :mod:`.experiment`."""
from __future__ import annotations

from ..cases.schema import KindSpec, Measured, TableSpec, register_kind

DLT = KindSpec(
    # frame_rate [1/s] (optional): time axis for smoothing, velocities, accelerations
    known={"frame_rate": None},
    # NaN image coordinates (a point not digitized) are reported and skipped by analysis.dlt
    data={"control": TableSpec(("id", "X", "Y", "Z"), types={"id": "str"}),
          "images": TableSpec(("frame", "camera", "id", "x", "y"),
                              types={"frame": "int", "camera": "str", "id": "str"},
                              nan_ok=("x", "y")),
          "check": TableSpec(("id", "X", "Y", "Z"), types={"id": "str"}, required=False)},
    noise=("sigma_px",),
    positive_known=("frame_rate",),
    measured=Measured("images", "x, y", "image units", "another image scale than sigma_px", "sigma_px"))

register_kind("dlt", DLT, replace=True)
