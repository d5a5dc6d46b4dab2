"""Global sensitivity: Sobol indices of a sweep's outputs (SALib, Saltelli estimators).

Needs a ``design = "saltelli"`` sweep: its points come in the order
``SALib.analyze.sobol`` expects.  ``S1`` is the share of the output's variance
due to one parameter alone, ``ST`` the share including all its interactions;
``*_conf`` are SALib's bootstrap half-widths at 95 %.  The indices refer to
the distribution the design samples: uniform on each range (log-uniform for
``scale = "log"``).  Every point must have succeeded: the estimators have no
meaning with holes, so failed points are an error that names them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from .design import design_size, salib_problem
from .spec import SweepSpec


class SensitivityError(ValueError):
    """Sobol indices cannot be computed from these results."""


@dataclass(frozen=True)
class SobolIndices:
    output: str
    parameters: tuple[str, ...]
    S1: np.ndarray
    S1_conf: np.ndarray
    ST: np.ndarray
    ST_conf: np.ndarray
    S2: np.ndarray | None = None

    def rows(self) -> list[dict]:
        return [{"output": self.output, "parameter": p, "S1": float(self.S1[i]),
                 "S1_conf": float(self.S1_conf[i]), "ST": float(self.ST[i]), "ST_conf": float(self.ST_conf[i])}
                for i, p in enumerate(self.parameters)]


def sobol_indices(spec: SweepSpec, values: Sequence, output: str = "y") -> SobolIndices:
    """Sobol indices of ``output`` whose ``values`` are in the design's point order."""
    if spec.design != "saltelli":
        raise SensitivityError(f"Sobol indices need a saltelli design, this sweep is '{spec.design}'")
    expected = design_size(spec)
    if len(values) != expected:
        raise SensitivityError(f"{output}: {len(values)} values for a saltelli design of {expected} points")
    missing = [i for i, v in enumerate(values)
               if v is None or isinstance(v, bool) or not math.isfinite(float(v))]
    if missing:
        shown = ", ".join(map(str, missing[:8])) + (", ..." if len(missing) > 8 else "")
        raise SensitivityError(f"{output}: {len(missing)} of {expected} points have no value (failed or "
                               f"not finite: index {shown}); Sobol indices need every point: narrow the "
                               f"ranges to where the model succeeds")
    from SALib.analyze import sobol

    y = np.asarray(values, dtype=float)
    if np.ptp(y) == 0.0:
        raise SensitivityError(f"{output}: constant over the whole design; it has no variance to share")
    result = sobol.analyze(salib_problem(spec), y, calc_second_order=spec.second_order,
                           conf_level=0.95, print_to_console=False,
                           seed=spec.seed + 1)  # SALib ignores a seed of 0: the bootstrap would vary
    return SobolIndices(output=output, parameters=tuple(spec.axis_names),
                        S1=np.asarray(result["S1"]), S1_conf=np.asarray(result["S1_conf"]),
                        ST=np.asarray(result["ST"]), ST_conf=np.asarray(result["ST_conf"]),
                        S2=np.asarray(result["S2"]) if spec.second_order else None)


def indices_for(spec: SweepSpec, columns: Mapping[str, list]) -> tuple[list[SobolIndices], dict[str, str]]:
    """Indices of every ``[sensitivity]`` output; problems by output instead of raising."""
    found, problems = [], {}
    for name in spec.sensitivity_outputs:
        try:
            found.append(sobol_indices(spec, columns[name], name))
        except SensitivityError as exc:
            problems[name] = str(exc)
    return found, problems
