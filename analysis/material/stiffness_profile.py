"""What a bending or torsion test returns: a stiffness along the ski and where it is trusted."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from .boundary_spline import BoundarySplineFit


@dataclass
class StiffnessProfile:
    """EI(x) [N m^2] or GJ(x) [N m^2 / rad] from a test, with its pointwise standard error.

    ``trusted`` is the interval where the test determines the stiffness (the
    moment or torque there is large enough); outside it :meth:`value` still
    evaluates the formula but the numbers are not measurements.
    """

    name: str                                   # "EI" or "GJ"
    interval: tuple[float, float]               # the measured span
    trusted: tuple[float, float]
    _value: Callable[[np.ndarray], np.ndarray] = field(repr=False)
    _stderr: Callable[[np.ndarray], np.ndarray] = field(repr=False)
    fit: BoundarySplineFit = field(repr=False)
    load_change: float = 0.0
    diagnostics: dict[str, Any] = field(default_factory=dict)

    def value(self, x) -> np.ndarray:
        return self._value(np.asarray(x, dtype=float))

    def stderr(self, x) -> np.ndarray:
        return self._stderr(np.asarray(x, dtype=float))

    def is_trusted(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return (x >= self.trusted[0]) & (x <= self.trusted[1])

    @property
    def residuals(self) -> np.ndarray:
        return self.fit.residuals

    def to_dict(self, n: int = 41) -> dict[str, Any]:
        xs = np.linspace(*self.trusted, n)
        return {"name": self.name, "interval": list(self.interval), "trusted": list(self.trusted),
                "x": xs.tolist(), "value": self.value(xs).tolist(), "stderr": self.stderr(xs).tolist(),
                "rms_residual": float(np.sqrt(np.mean(self.fit.residuals ** 2))),
                "sigma": self.fit.sigma, "sigma_known": self.fit.sigma_known,
                "smoothing": self.fit.lam, "edf": self.fit.edf, "load_change": self.load_change,
                **self.diagnostics}
