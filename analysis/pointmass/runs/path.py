"""3-D positions of a skier on a known path (Mössner abstract 6.6: the Streif turn, Tab. 6.2).

The path (surface z = h(x, y) and ground plan y = y(x)) is known from the
smoothed video reconstruction; the model predicts where along it the skier is
at the frame times t_i.  Residuals are the measured minus the model positions,
x, y and z of every frame in turn [m]; d r/dp = r'(q) dq/dp.
"""
from __future__ import annotations

import numpy as np

from ..geometry import Track3D
from ...constants import G
from .base import PointMassExperiment


class PathRun(PointMassExperiment):
    """Measured 3-D positions (n, 3) at times t (n,) on a :class:`Track3D`; starts at its first point."""

    kind = "path"
    measured = "position"
    unit = "m"

    def __init__(self, track: Track3D, times, positions, *, mass: float, air_density: float,
                 g: float = G, sigma: float | None = None, title: str = "", source: str = ""):
        super().__init__(track, mass=mass, air_density=air_density, g=g, sigma=sigma, title=title,
                         source=source)
        t = np.asarray(times, dtype=float)
        X = np.asarray(positions, dtype=float)
        if t.ndim != 1 or X.shape != (t.size, 3) or t.size < 2:
            raise ValueError(f"path positions must have shape (n, 3) for n = len(times) >= 2, got {X.shape}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(X))):
            row = int(np.flatnonzero(~(np.isfinite(t) & np.all(np.isfinite(X), axis=1)))[0])
            raise ValueError(f"path frame {row + 1}: non-finite time or position")
        bad = np.flatnonzero(np.diff(t) <= 0)
        if bad.size:
            raise ValueError(f"path frame {bad[0] + 2}: times must increase (t = {t[bad[0]]} before {t[bad[0] + 1]})")
        if t[0] < 0:
            raise ValueError(f"path frame 1: time must be >= 0, got {t[0]}")
        self.times = t
        self.positions = X

    def _set_data(self, data):
        self.positions = data.reshape(-1, 3)

    @property
    def data(self) -> np.ndarray:
        return self.positions.ravel()

    def v0_start(self) -> float:
        n = min(len(self.times), 4)
        d = np.linalg.norm(np.diff(self.positions[:n], axis=0), axis=1).sum()
        return float(d / (self.times[n - 1] - self.times[0]))

    def predict(self, model, p, sensitivities=True, rtol=None):
        traj = self.trajectory_over_times(model, p, sensitivities, rtol)
        y = traj.state(self.times)
        q, _, sq, _ = traj.split(y)
        r = self.geometry.position(q)
        if sq is None:
            return r.ravel(), None, traj
        dr = self.geometry.tangent_derivative(q)            # (n, 3)
        jac = (dr[:, :, None] * sq.T[:, None, :]).reshape(-1, sq.shape[0])
        return r.ravel(), jac, traj

    def feature_states(self, traj):
        y = traj.state(self.times)
        rep = lambda a: np.repeat(a, 3)
        s = self.geometry.arc_length(y[0])
        return rep(self.times), rep(s), rep(y[0]), rep(y[1])
