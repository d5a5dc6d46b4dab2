"""Argument checks shared by the turn formulas: clear errors naming the parameter."""
from __future__ import annotations

import numpy as np


def finite_array(value, name: str) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return a


def positive_array(value, name: str) -> np.ndarray:
    a = finite_array(value, name)
    if np.any(a <= 0):
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return a


def nonnegative_array(value, name: str) -> np.ndarray:
    a = finite_array(value, name)
    if np.any(a < 0):
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return a


def angle_array(value, name: str, *, lower: float = -np.pi / 2, upper: float = np.pi / 2) -> np.ndarray:
    """An angle in radians inside [lower, upper]; a value far outside (e.g. 20 for
    20 degrees) gets an error that points to the unit."""
    a = finite_array(value, name)
    if np.any(a < lower) or np.any(a > upper):
        raise ValueError(f"{name} = {value!r} rad lies outside [{lower:.4g}, {upper:.4g}] rad; "
                         "angles are radians inside skisnow (convert degrees with numpy.radians)")
    return a
