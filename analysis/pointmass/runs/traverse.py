"""Traversing an inclined plane, positions from film analysis (Mössner Sec. 2.2, 2.5.2, 2.6.2).

The measured quantity is the arc length s_i travelled at time t_i; the least
squares minimize sum (s(t_i, p) - s_i)^2 (Eq. 2.30) with ds/dp from the
variational equations (Eq. 2.26-2.28).
"""
from __future__ import annotations

import numpy as np

from ...constants import G
from ...cases import Case, CaseError
from ..geometry import InclinedPlane
from .base import PointMassExperiment


class Traverse(PointMassExperiment):
    """Positions s(t_i) along a straight traverse; s = 0 at t = 0, v0 unknown."""

    kind = "traverse"
    measured = "position"
    unit = "m"

    def __init__(self, plane: InclinedPlane, times, positions, *, mass: float, air_density: float,
                 g: float = G, sigma_s: float | None = None, title: str = "", positions_table=None,
                 source: str = ""):
        super().__init__(plane, mass=mass, air_density=air_density, g=g, sigma=sigma_s,
                         title=title, source=source)
        t = np.asarray(times, dtype=float)
        s = np.asarray(positions, dtype=float)
        if t.ndim != 1 or t.shape != s.shape or t.size < 2:
            raise ValueError("traverse times and positions must be equal-length 1-D arrays with >= 2 rows")
        for i in range(t.size):
            bad = None
            if not (np.isfinite(t[i]) and np.isfinite(s[i])):
                bad = ("time and position must be finite numbers", "t")
            elif t[i] < 0:
                bad = (f"time must be >= 0 (s = 0 at t = 0), got {t[i]}", "t")
            elif i and t[i] <= t[i - 1]:
                bad = (f"times must increase (t = {t[i - 1]} before t = {t[i]})", "t")
            if bad:
                if positions_table is not None:
                    raise positions_table.error(bad[0], i, bad[1])
                raise ValueError(f"position row {i + 1}: {bad[0]}")
        self.times = t
        self.positions = s
        self.positions_table = positions_table

    @classmethod
    def from_case(cls, case: Case) -> "Traverse":
        if case.experiment != "traverse":
            raise CaseError(f"expected a traverse case, got '{case.experiment}'", path=case.toml_path)
        slope, traverse = case.require("slope_deg"), case.require("traverse_deg")
        try:
            plane = InclinedPlane.from_degrees(slope, traverse)
        except ValueError as exc:
            raise CaseError(str(exc), path=case.toml_path) from None
        table = case.table("positions")
        return cls(plane, table["t"], table["s"], mass=case.require("mass"),
                   air_density=case.require("air_density"), g=case.known["g"],
                   sigma_s=case.noise.get("sigma_s"), title=case.title, positions_table=table,
                   source=str(case.folder))

    def _set_data(self, data):
        self.positions = data

    @property
    def data(self) -> np.ndarray:
        return self.positions

    def v0_start(self) -> float:
        """Slope at t = 0 of a quadratic through the first second (at least 3 points) of data."""
        n = max(3, int(np.searchsorted(self.times, self.times[0] + 1.0)))
        t, s = self.times[:n], self.positions[:n]
        if t.size < 3:
            return float((s[-1] - s[0]) / (t[-1] - t[0]))
        c = np.polyfit(t, s, 2)
        return float(c[1])

    def predict(self, model, p, sensitivities=True, rtol=None):
        traj = self.trajectory_over_times(model, p, sensitivities, rtol, self.positions_table)
        y = traj.state(self.times)
        q, _, sq, _ = traj.split(y)
        return q, (None if sq is None else sq.T), traj

    def feature_states(self, traj):
        y = traj.state(self.times)
        return self.times, self.positions, y[0], y[1]
