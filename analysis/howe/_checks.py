"""Argument checks shared by the turn formulas: clear errors naming the parameter."""
from __future__ import annotations

import numpy as np

from ..cases.plausibility import check_length, check_radians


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
    """An angle in radians inside [lower, upper]; a value plausible only in degrees (e.g. 20
    for 20 degrees) gets an error that points to the unit (analysis.cases.plausibility)."""
    return check_radians(finite_array(value, name), name, lower=lower, upper=upper)


def length_array(value, name: str, quantity: str = "penetration") -> np.ndarray:
    """A length [m] inside the physical range of ``quantity``; one plausible only in mm is refused."""
    return check_length(finite_array(value, name), name, quantity)
