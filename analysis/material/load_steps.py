"""Response per load step: the difference of two (or more) loads removes the dead load.

Seed Sec. 5.2: "To avoid influences due to the dead load of the ski two
measurements with different loads were done and the difference of the
deflections h is used".  With more than two loads the response at every
position is the least-squares slope d(response)/d(load), reported for the
load span F_max - F_min so that the numbers stay those of a difference.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analysis.cases import Table


@dataclass(frozen=True)
class LoadDifference:
    """Response change ``delta`` at positions ``x`` for the load change ``load_change``."""

    x: np.ndarray
    delta: np.ndarray
    load_change: float
    loads: tuple[float, ...]
    noise_factor: float    # std of delta = noise_factor * std of one reading


def load_difference(x: np.ndarray, load: np.ndarray, value: np.ndarray, *,
                    table: Table | None = None, load_column: str = "load") -> LoadDifference:
    """Group rows by load, check that every load was measured at the same positions.

    Errors name the table file, row and column when ``table`` is given.
    """
    x, load, value = (np.asarray(v, dtype=float) for v in (x, load, value))

    def error(message, row=None, column=None):
        if table is not None:
            return table.error(message, row, column)
        return ValueError(message if row is None else f"row {row}: {message}")

    loads = np.unique(load)
    if loads.size < 2:
        raise error(f"all rows have the same {load_column} = {loads[0]:g}; two different loads "
                    f"are needed (their difference removes the dead load)", None, load_column)
    positions = None
    columns = []
    for F in loads:
        rows = np.flatnonzero(load == F)
        order = np.argsort(x[rows], kind="stable")
        xs = x[rows][order]
        if np.any(np.diff(xs) == 0):
            dup = rows[order][np.flatnonzero(np.diff(xs) == 0)[0] + 1]
            raise error(f"position x = {x[dup]:g} appears twice for {load_column} = {F:g}", dup, "x")
        if positions is None:
            positions = xs
        elif xs.size != positions.size or np.any(np.abs(xs - positions) > 1e-9):
            missing = sorted(set(np.round(positions, 9)) ^ set(np.round(xs, 9)))
            raise error(f"{load_column} = {F:g} was measured at other positions than "
                        f"{load_column} = {loads[0]:g} (differing x: {missing[:5]})", rows[0], "x")
        columns.append(value[rows][order])
    Y = np.array(columns)                    # (n_loads, n_positions)
    Fc = loads - loads.mean()
    slope = Fc @ (Y - Y.mean(axis=0)) / (Fc @ Fc)
    span = float(loads[-1] - loads[0])
    return LoadDifference(x=positions, delta=slope * span, load_change=span,
                          loads=tuple(float(F) for F in loads),
                          noise_factor=span / math.sqrt(float(Fc @ Fc)))
