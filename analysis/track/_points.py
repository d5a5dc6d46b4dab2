"""Checks for point sets: same length, finite, enough points; errors name the point."""
from __future__ import annotations

import numpy as np


def points_2d(x, y, *, min_points: int, what: str = "points") -> tuple[np.ndarray, np.ndarray]:
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if x.size != y.size:
        raise ValueError(f"{what}: x has {x.size} values, y has {y.size}")
    for name, a in (("x", x), ("y", y)):
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise ValueError(f"{what}: {name} is not finite at point {bad[0]} ({name} = {a[bad[0]]})")
    if x.size < min_points:
        raise ValueError(f"{what}: needs at least {min_points} points, got {x.size}")
    return x, y
