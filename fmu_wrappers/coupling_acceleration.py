"""Acceleration of the co-simulation's coupling iteration: interface quasi-Newton (IQN-ILS).

Within one macro step the master's Gauss-Seidel sweep is a fixed-point map on
the *cut* values, the outputs a slave reads before their source has stepped
in the sweep: ``x~ = H(x)`` (the values assumed for the sources' outputs at
the end of the step -> the values the sources then produce).  Plain iteration
``x_{k+1} = x~_k`` diverges where the coupling is stiff against the step (a
stiff spring-damper between a heavy and a light body).  IQN-ILS (Degroote,
Bathe and Vierendeels, Computers & Structures 87, 2009; the "IQN-ILS" of
preCICE) builds the inverse Jacobian of the residual ``r = x~ - x`` from the
sweeps of the step by least squares:

    V = [r_{i+1} - r_i],  W = [x~_{i+1} - x~_i]   (i < k),
    alpha = argmin |V alpha + r_k|,   x_{k+1} = x~_k + W alpha,

after a first plain update ``x_1 = x_0 + omega0 r_0``.  With m cut values it
is Newton's method on them after about m + 1 sweeps.  The residuals are
scaled per value (``scale``: its typical size) so that values of different
units weigh alike in the least squares.
"""
from __future__ import annotations

import numpy as np

ACCELERATIONS = ("none", "iqn-ils")


class InterfaceQuasiNewton:
    """IQN-ILS for one macro step: feed each sweep's (x, x~) to :meth:`next`, which returns
    the cut values for the next sweep.  ``omega0``: relaxation of the first update
    (1 = the plain Gauss-Seidel update)."""

    def __init__(self, scale: np.ndarray, omega0: float = 1.0):
        self.scale = np.where(np.asarray(scale, dtype=float) > 0, scale, 1.0)
        self.omega0 = float(omega0)
        self.residuals: list[np.ndarray] = []       # scaled r_i
        self.outputs: list[np.ndarray] = []         # x~_i

    def next(self, x: np.ndarray, x_tilde: np.ndarray) -> np.ndarray:
        """Cut values for the next sweep, given this sweep's assumed ``x`` and produced ``x_tilde``."""
        x, x_tilde = np.asarray(x, dtype=float), np.asarray(x_tilde, dtype=float)
        r = (x_tilde - x) / self.scale
        self.residuals.append(r)
        self.outputs.append(x_tilde)
        if len(self.residuals) == 1:
            return x + self.omega0 * (x_tilde - x)
        V = np.column_stack([a - b for a, b in zip(self.residuals[1:], self.residuals[:-1])])
        W = np.column_stack([a - b for a, b in zip(self.outputs[1:], self.outputs[:-1])])
        alpha, *_ = np.linalg.lstsq(V, -r, rcond=1e-12)
        return x_tilde + W @ alpha
