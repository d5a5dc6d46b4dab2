"""The interface every snow law implements.

A snow law gives the pressure p [Pa] on the running surface as a function of
the penetration e [m], measured normal to the running surface (Eq. 5.7), and
the derivative dp/de the solvers need.  Laws with memory (the snow keeps its
deformation) carry a state per material point of the snow, which the solver
commits after each converged load step or time step.

Writing a new law takes a few lines::

    from exudyn_models.snow import SnowLaw

    class PowerSnow(SnowLaw):
        '''p = k e^n for e > 0.'''
        def __init__(self, k, n):
            self.k, self.n = k, n
        def pressure(self, e, state=None):
            e = np.maximum(e, 0.0)
            return self.k * e**self.n, self.n * self.k * e**(self.n - 1)

The foundation integrates any memoryless law across the width of the ski by
Gauss-Legendre quadrature on the contact segment, which is exact for the
linear law of Eq. 5.6 and reproduces the closed forms f3, m3 of Sec. 5.2.
"""
from __future__ import annotations

from typing import Any

import numpy as np


class SnowLaw:
    """Base class: pressure p(e) [Pa] and dp/de [Pa/m] for penetration e [m]."""

    #: True when the pressure depends on the loading history (then ``state`` is used).
    has_memory: bool = False
    #: True when the snow also pulls (e < 0 gives p < 0); only test foundations do.
    two_sided: bool = False
    #: A short name for reports.
    name: str = "snow"
    #: Gauss-Legendre points per smooth piece of the contact segment.  Two are exact
    #: for laws linear in e; smooth nonlinear laws want more.
    quadrature_points: int = 8

    def pressure(self, e: np.ndarray, state: Any = None) -> tuple[np.ndarray, np.ndarray]:
        """Return (p, dp/de) at penetrations ``e`` (same shape)."""
        raise NotImplementedError

    # -- memory ------------------------------------------------------------------
    def initial_state(self, shape: tuple[int, ...]) -> Any:
        """The state of undisturbed snow at points of the given shape."""
        return None

    def updated_state(self, e: np.ndarray, state: Any) -> Any:
        """The state after a converged step that ended with penetrations ``e``."""
        return state

    # -- contact edge ---------------------------------------------------------------
    def contact_pressure(self, state: Any = None) -> float:
        """Pressure just inside a contact edge, lim p(e) for e -> 0+ [Pa].

        Zero for continuous laws; a law with a threshold (p = a + b e) returns a.
        The foundation needs it for the derivative of the width integral with
        respect to the moving contact edge.
        """
        return 0.0

    def at_edge_angle(self, edge_angle: float) -> "SnowLaw":
        """The law for a ski edged at ``edge_angle`` [rad]; laws that do not depend on it return self."""
        return self

    def breakpoints(self) -> tuple[float, ...]:
        """Penetrations e > 0 [m] where p(e) has a kink; the width integral is split there."""
        return ()

    def parameters(self) -> dict[str, float]:
        """The law's constants (SI) for reports and files."""
        return {}

    def describe(self) -> str:
        args = ", ".join(f"{k}={v:.4g}" for k, v in self.parameters().items())
        return f"{type(self).__name__}({args})"

    def __repr__(self) -> str:
        return self.describe()


def check_positive(name: str, value: float, law: str) -> float:
    value = float(value)
    if not (value > 0 and np.isfinite(value)):
        raise ValueError(f"{law}: {name} must be a positive finite number, got {value}")
    return value
