"""The case schemas of straight runs and traverses (docs/cases.md ``straight_run``, ``traverse``;
Mössner Sec. 2.5, 2.6), registered with :mod:`analysis.cases` for the experiments of
:mod:`.experiment`."""
from __future__ import annotations

import math

import numpy as np

from ..cases.plausibility import check_column, check_known, check_value
from ..cases.schema import REQUIRED, KindSpec, Measured, TableSpec, register_kind
from ..constants import G

G_DEFAULT = G  # m/s^2, the thesis's value (Sec. 5.2)


def check_straight_run(case) -> None:
    """Mass, air density, photocell times and the mean course speed in their ranges."""
    for key in ("mass", "air_density"):
        check_known(case, key, key)
    times, profile = case.table("times"), case.table("profile")
    check_column("course_time", times, "t")
    i = int(np.argmax(times["t"]))
    t, x = float(times["t"][i]), float(times["x"][i])
    if t > 0:
        distance = math.hypot(x - profile["x"][0], float(np.interp(x, profile["x"], profile["z"]) - profile["z"][0]))
        check_value("course_speed", distance / t, path=times.path, column="t", line=times.line_of(i))


def check_traverse(case) -> None:
    """Mass, air density, times and the mean speed along the traverse in their ranges."""
    for key in ("mass", "air_density"):
        check_known(case, key, key)
    pos = case.table("positions")
    check_column("course_time", pos, "t")
    i = len(pos) - 1
    if pos["t"][i] > 0:
        check_value("course_speed", abs(pos["s"][i] - pos["s"][0]) / (pos["t"][i] - pos["t"][0]),
                    path=pos.path, column="t", line=pos.line_of(i))


STRAIGHT_RUN = KindSpec(
    known={"mass": REQUIRED, "air_density": REQUIRED, "g": G_DEFAULT},
    data={"profile": TableSpec(("x", "z"), min_rows=2, strictly_increasing=("x",)),
          "times": TableSpec(("x", "t"), min_rows=1, strictly_increasing=("x", "t"))},
    noise=("sigma_t",),
    positive_known=("mass", "air_density", "g"),
    check=check_straight_run,
    measured=Measured("times", "t", "s", "ms", "sigma_t"))

TRAVERSE = KindSpec(
    known={"mass": REQUIRED, "air_density": REQUIRED, "slope_deg": REQUIRED,
           "traverse_deg": REQUIRED, "g": G_DEFAULT},
    data={"positions": TableSpec(("t", "s"), min_rows=2, strictly_increasing=("t",))},
    noise=("sigma_s",),
    positive_known=("mass", "air_density", "g"),
    check=check_traverse,
    measured=Measured("positions", "s", "m", "mm or cm; and t in s, not ms", "sigma_s"))

register_kind("straight_run", STRAIGHT_RUN, replace=True)
register_kind("traverse", TRAVERSE, replace=True)
