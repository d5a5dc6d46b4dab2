"""Straight running down a fall-line profile timed by photocells (Mössner, Sec. 2.2, 2.5.1, 2.6.1).

The measured quantity is the time t_i at which the skier passes the photocell at
the horizontal position x_i; the model time t(x_i, p) is found by root finding
on the solution, and the least squares minimize sum (t(x_i, p) - t_i)^2 (Eq. 2.29).
dt_i/dp = -(dx/dp)/(dx/dt) at the crossing (from the variational equations).
"""
from __future__ import annotations

import numpy as np

from ...constants import G
from ...cases import Case, CaseError
from ..geometry import Profile
from ..solvers import LeftSurfaceError, NotReachedError, solve_ode
from .base import PointMassExperiment


class StraightRun(PointMassExperiment):
    """Photocell times along a profile; the skier starts at the first profile point at t = 0."""

    kind = "straight_run"
    measured = "time"
    unit = "s"

    def __init__(self, profile: Profile, photocell_x, times, *, mass: float, air_density: float,
                 g: float = G, sigma_t: float | None = None, title: str = "", times_table=None,
                 source: str = ""):
        super().__init__(profile, mass=mass, air_density=air_density, g=g, sigma=sigma_t,
                         title=title, source=source)
        x = np.asarray(photocell_x, dtype=float)
        t = np.asarray(times, dtype=float)

        def fail(message, row, column):
            if times_table is not None:
                raise times_table.error(message, row, column)
            raise ValueError(f"photocell {row + 1}: {message}")

        if x.ndim != 1 or x.shape != t.shape or x.size == 0:
            raise ValueError("photocell positions and times must be equal-length 1-D arrays")
        for i in range(x.size):
            if not (np.isfinite(x[i]) and np.isfinite(t[i])):
                fail("photocell position and time must be finite numbers", i, "x")
            if i and x[i] <= x[i - 1]:
                fail(f"photocells must be in order along the run (x = {x[i - 1]} before x = {x[i]})", i, "x")
            if i and t[i] <= t[i - 1]:
                fail(f"times must increase along the run (t = {t[i - 1]} before t = {t[i]})", i, "t")
            if x[i] <= profile.q_start or x[i] > profile.q_end:
                fail(f"photocell at x = {x[i]} lies outside the profile "
                     f"(x from {profile.q_start} to {profile.q_end}; the start is at t = 0)", i, "x")
            if t[i] <= 0:
                fail(f"photocell time must be > 0 (the skier starts at t = 0), got {t[i]}", i, "t")
        self.photocell_x = x
        self.times = t
        self.times_table = times_table
        self.arc_lengths = profile.arc_length(x)

    @classmethod
    def from_case(cls, case: Case) -> "StraightRun":
        if case.experiment != "straight_run":
            raise CaseError(f"expected a straight_run case, got '{case.experiment}'", path=case.toml_path)
        profile = Profile.from_table(case.table("profile"))
        times = case.table("times")
        return cls(profile, times["x"], times["t"], mass=case.require("mass"),
                   air_density=case.require("air_density"), g=case.known["g"],
                   sigma_t=case.noise.get("sigma_t"), title=case.title, times_table=times,
                   source=str(case.folder))

    def _set_data(self, data):
        self.times = data

    @property
    def data(self) -> np.ndarray:
        return self.times

    def v0_start(self) -> float:
        """Mean speed to the first photocell, less half the initial gravity gain."""
        s1, t1 = float(self.arc_lengths[0]), float(self.times[0])
        a0 = self.geometry.local(self.geometry.q_start, 0.0, self.g)[3]
        return s1 / t1 - 0.5 * a0 * t1

    def t_limit(self) -> float:
        return 10.0 * float(self.times[-1]) + 60.0

    def simulate(self, model, p, sensitivities=True, rtol=None):
        return solve_ode(model, p, t_end=self.t_limit(), q_stop=float(self.photocell_x[-1]),
                         sensitivities=sensitivities, rtol=rtol or self.rtol, atol=rtol or self.rtol)

    def predict(self, model, p, sensitivities=True, rtol=None):
        traj = self.simulate(model, p, sensitivities, rtol)
        try:
            t, dt = traj.crossing_times(self.photocell_x)
        except NotReachedError:
            reached = self.photocell_x <= traj.stop.q
            i = int(np.argmin(reached))
            where = (f"{self.times_table.path}, line {self.times_table.line_of(i)}"
                     if self.times_table is not None else f"photocell {i + 1}")
            error = LeftSurfaceError if traj.stop.reason == "left_surface" else NotReachedError
            extra = ("; the normal force from the constraint changes sign there, the point mass would fly "
                     "(Mössner, Sec. 2.5.1) and the model does not hold beyond" if error is LeftSurfaceError else "")
            raise error(f"the skier never reaches the photocell at x = {self.photocell_x[i]} m "
                        f"({where}) with {model.as_dict(p)}: {traj.stop.describe()}{extra}") from None
        return t, dt, traj

    def feature_states(self, traj):
        t, _ = traj.crossing_times(self.photocell_x)
        y = traj.state(t)
        return self.times, self.photocell_x, y[0], y[1]
