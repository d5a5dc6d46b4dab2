"""Sample designs over the swept axes of a :class:`~analysis.studies.spec.SweepSpec`.

- ``grid``: the Cartesian product of each axis' values (``steps`` points on a
  range, ends included), first axis slowest;
- ``lhs``: a Latin hypercube (``scipy.stats.qmc.LatinHypercube``);
- ``sobol``: a scrambled Sobol' sequence (``scipy.stats.qmc.Sobol``, 2^m points);
- ``saltelli``: Saltelli's extension of the Sobol' sequence (``SALib.sample.sobol``),
  ``N (D + 2)`` points, or ``N (2D + 2)`` with second-order indices, in the
  order :mod:`SALib.analyze.sobol` expects.

Every design is a pure function of the spec and its seed (for given scipy and
SALib versions).  The random designs draw points in the unit cube; each axis
maps its coordinate ``u`` to a value: linearly (or in the logarithm) on a range,
``floor(u n)`` into a list of ``n`` values or the whole numbers of an int range.
"""
from __future__ import annotations

import itertools
import math
from typing import Any, Sequence

import numpy as np

from .spec import Axis, SpecError, SweepSpec


def axis_values(axis: Axis) -> list:
    """The values of ``axis`` on a grid."""
    if not axis.is_range:
        return list(axis.values)
    if axis.scale == "log":
        values = np.geomspace(axis.low, axis.high, axis.steps)
    else:
        values = np.linspace(axis.low, axis.high, axis.steps)
    if axis.kind == "int":
        ints = sorted({int(round(v)) for v in values})
        if len(ints) < axis.steps:
            raise SpecError(f"[parameters] {axis.name}: {axis.steps} steps do not fit into the whole "
                            f"numbers of [{axis.low:g}, {axis.high:g}]")
        return ints
    return [float(v) for v in values]


def from_unit(axis: Axis, u: float) -> Any:
    """Map a unit-cube coordinate ``u`` in [0, 1) to a value of ``axis``."""
    if not axis.is_range:
        n = len(axis.values)
        return axis.values[min(int(math.floor(u * n)), n - 1)]
    if axis.kind == "int":
        lo, hi = int(round(axis.low)), int(round(axis.high))
        return min(lo + int(math.floor(u * (hi - lo + 1))), hi)
    if axis.scale == "log":
        return float(math.exp(math.log(axis.low) + u * (math.log(axis.high) - math.log(axis.low))))
    return float(axis.low + u * (axis.high - axis.low))


def unit_sample(spec: SweepSpec) -> np.ndarray:
    """The random designs' points in the unit cube, shape (n, number of axes)."""
    d, n, seed = len(spec.axes), spec.samples, spec.seed
    from scipy.stats import qmc       # here: importing scipy.stats costs every study worker about 1 s
    if spec.design == "lhs":
        return _engine(qmc.LatinHypercube, d, seed).random(n)
    if spec.design == "sobol":
        return _engine(qmc.Sobol, d, seed, scramble=True).random_base2(int(math.log2(n)))
    if spec.design == "saltelli":
        from SALib.sample import sobol as saltelli
        return saltelli.sample(salib_problem(spec), n, calc_second_order=spec.second_order,
                               scramble=True, seed=seed)
    raise ValueError(f"'{spec.design}' is not a random design")


def design_values(spec: SweepSpec) -> list[dict[str, Any]]:
    """The swept values of every point, in design order."""
    if spec.design == "grid":
        names = spec.axis_names
        return [dict(zip(names, combo)) for combo in itertools.product(*map(axis_values, spec.axes))]
    return [{axis.name: from_unit(axis, float(u)) for axis, u in zip(spec.axes, row)}
            for row in unit_sample(spec)]


def design_points(spec: SweepSpec) -> list[dict[str, Any]]:
    """Full points (every model parameter) in design order: defaults, ``[fixed]``, swept values."""
    base = spec.base_point()
    return [{**base, **values} for values in design_values(spec)]


def salib_problem(spec: SweepSpec) -> dict:
    """SALib's problem over the unit cube of the swept axes (mapped by :func:`from_unit`)."""
    return {"num_vars": len(spec.axes), "names": spec.axis_names, "bounds": [[0.0, 1.0]] * len(spec.axes)}


def spawn_seeds(seed: int, n: int) -> list[int]:
    """``n`` independent integer seeds derived from ``seed`` (numpy ``SeedSequence.spawn``).

    Put one into each point of a Monte-Carlo study: every replicate then draws
    the same random numbers whatever worker runs it and in whatever order.
    """
    return [int(child.generate_state(1)[0]) for child in np.random.SeedSequence(seed).spawn(n)]


def _engine(cls, d: int, seed: int, **kwargs):
    try:
        return cls(d, rng=seed, **kwargs)
    except TypeError:  # scipy < 1.15 names it seed
        return cls(d, seed=seed, **kwargs)


def design_size(spec: SweepSpec) -> int:
    """Number of points without drawing them."""
    if spec.design == "grid":
        return math.prod(len(axis_values(a)) for a in spec.axes)
    if spec.design == "saltelli":
        d = len(spec.axes)
        return spec.samples * ((2 * d + 2) if spec.second_order else (d + 2))
    return spec.samples


__all__: Sequence[str] = ["axis_values", "design_points", "design_size", "design_values", "from_unit",
                          "salib_problem", "spawn_seeds", "unit_sample"]
