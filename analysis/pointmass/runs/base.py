"""What every point-mass experiment shares: building models, residuals, features and the fit.

An experiment holds the measured data, the known constants and the geometry.
Subclasses say how to predict the measured quantity from a trajectory
(:meth:`predict`): photocell times (Eq. 2.29), positions along a traverse
(Eq. 2.30) or 3-D positions on a path (abstract 6.6).  Residuals are measured
minus model, in the units of the measurement (s or m).
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field, fields
from typing import Any, Mapping, Sequence

import numpy as np

from ...cases.json_values import json_value

from ...fitting import FitError, FitResult, Parameter, fit_least_squares, profile_likelihood
from ..model import PointMassModel
from ..solvers import LeftSurfaceError, ModelDomainError, NotReachedError, Trajectory, solve_ode


@dataclass
class PointMassFit(FitResult):
    """A :class:`FitResult` plus the model, the experiment, the trajectory and per-residual features."""

    model: Any = None
    experiment: Any = None
    trajectory: Trajectory | None = None
    features: dict[str, np.ndarray] = field(default_factory=dict)
    profiles: dict[str, Any] = field(default_factory=dict)

    @property
    def vector(self) -> np.ndarray:
        return self.model.vector(self.values)

    def predicted(self) -> np.ndarray:
        return self.experiment.predict(self.model, self.vector, sensitivities=False)[0]

    def to_json(self) -> dict[str, Any]:
        """The ``skisnow friction fit --json`` document: parameters, rms, identifiable, correlation."""
        return json_value({"parameters": {k: {"value": e.value, "ci95": list(e.ci95)}
                                          for k, e in self.parameters.items()},
                           "rms": self.rms,
                           "identifiable": dict(self.identifiable),
                           "correlation": self.correlation_dict()})


class PointMassExperiment:
    """Base class; see :class:`StraightRun`, :class:`Traverse`, :class:`PathRun`."""

    kind = ""
    measured = ""        # name of the measured quantity
    unit = ""            # its unit
    feature_names = ("time", "position", "speed", "normal_force")

    def __init__(self, geometry, *, mass: float, air_density: float, g: float, sigma: float | None = None,
                 title: str = "", source: str = ""):
        for name, value in (("mass", mass), ("air_density", air_density), ("g", g)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{source + ': ' if source else ''}{name} must be a finite number > 0, got {value!r}")
        if sigma is not None and not (math.isfinite(sigma) and sigma > 0):
            raise ValueError(f"{source + ': ' if source else ''}the noise sigma must be > 0, got {sigma}")
        self.geometry = geometry
        self.mass = float(mass)
        self.air_density = float(air_density)
        self.g = float(g)
        self.sigma = sigma
        self.title = title
        self.source = source
        self.rtol = 1e-9
        #: scipy's least-squares method: dogbox handles the active bounds of nested effects
        #: (drag_drop = 0, a crisis pressed against the speed range) where trf crawls
        self.method = "dogbox"

    # -- to be provided by subclasses -------------------------------------------
    @property
    def data(self) -> np.ndarray:
        """The measured values, flattened in residual order."""
        raise NotImplementedError

    def v0_start(self) -> float:
        raise NotImplementedError

    def with_data(self, data) -> "PointMassExperiment":
        """A copy of this experiment whose measured values (flattened, in residual order) are ``data``
        (simulated data for a parametric bootstrap; geometry and constants unchanged)."""
        data = np.array(data, dtype=float).ravel()
        if data.size != self.data.size:
            raise ValueError(f"{self.describe()}: {data.size} values for {self.data.size} measurements")
        new = copy.copy(self)
        new._set_data(data)
        return new

    def _set_data(self, data: np.ndarray) -> None:
        raise NotImplementedError

    def simulate(self, model: PointMassModel, p, sensitivities: bool = True, rtol: float | None = None
                 ) -> Trajectory:
        """The trajectory up to the last measured time (experiments measured at times ``self.times``)."""
        rtol = rtol or self.rtol
        return solve_ode(model, p, t_end=float(self.times[-1]), sensitivities=sensitivities, rtol=rtol, atol=rtol)

    def trajectory_over_times(self, model, p, sensitivities, rtol, table=None) -> Trajectory:
        """:meth:`simulate`, with an error naming the first measured time the model does not reach."""
        traj = self.simulate(model, p, sensitivities, rtol)
        if traj.stop.reason != "time":
            i = min(int(np.searchsorted(self.times, traj.stop.t)), len(self.times) - 1)
            where = f"{table.path}, line {table.line_of(i)}" if table is not None else f"row {i + 1}"
            error = LeftSurfaceError if traj.stop.reason == "left_surface" else NotReachedError
            raise error(f"the model gives no position at t = {self.times[i]} s ({where}) with "
                        f"{model.as_dict(p)}: {traj.stop.describe()}")
        return traj

    def predict(self, model: PointMassModel, p, sensitivities: bool = True, rtol: float | None = None):
        """(prediction, d prediction / dp or None, trajectory); raises ModelDomainError."""
        raise NotImplementedError

    def feature_states(self, trajectory: Trajectory) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(time, position, q, v) at every residual."""
        raise NotImplementedError

    # -- shared -----------------------------------------------------------------
    def model(self, friction=None, drag=None, effects: Sequence[str] = ()) -> PointMassModel:
        """A model on this experiment's geometry and constants, v0 started from the data."""
        v0 = Parameter("v0", min(max(self.v0_start(), 0.0), 60.0), 0.0, 60.0, "m/s", "initial speed")
        return PointMassModel(self.geometry, mass=self.mass, air_density=self.air_density, g=self.g,
                              friction=friction, drag=drag, effects=effects, v0=v0)

    def residuals(self, model: PointMassModel, values) -> np.ndarray:
        """Measured minus model at ``values`` (mapping or vector), units of the measurement."""
        return self.data - self.predict(model, model.vector(values), sensitivities=False)[0]

    def features(self, model: PointMassModel, values) -> dict[str, np.ndarray]:
        """Per residual: time [s], position [m], speed [m/s], normal force [N] of the model at ``values``."""
        p = model.vector(values)
        traj = self.simulate(model, p, sensitivities=False)
        return self._features(model, p, traj)

    def _features(self, model, p, traj) -> dict[str, np.ndarray]:
        time, position, q, v = self.feature_states(traj)
        normal = np.array([model.forces(0.0, 0.0, float(a), float(b), p)[0] for a, b in zip(q, v)])
        return {"time": time, "position": position, "speed": v, "normal_force": normal}

    def fit(self, model: PointMassModel | None = None, *, friction=None, drag=None,
            effects: Sequence[str] = (), start: FitResult | Mapping[str, float] | None = None,
            starts: Sequence[Mapping[str, float]] = (), positivity: str = "bounds",
            profile: Sequence[str] = (), bounds: Mapping[str, tuple[float, float]] | None = None,
            rtol: float | None = None, submodel_starts: bool = True) -> PointMassFit:
        """Least squares on the measured quantity with analytic sensitivities.

        ``start``: a previous fit (e.g. the base fit) or a mapping of start values;
        parameters it does not name keep their own starts.  ``starts``: further
        start values; the submodels' own alternative starts are added unless
        ``submodel_starts`` is False (the best optimum is kept; disagreement is noted).
        ``positivity``: "bounds" (default) or "square" (the thesis's Eq. 2.25).
        ``profile``: parameters whose profile likelihood is computed; a flat one
        marks the parameter as not identifiable.
        Raises :class:`FitError` when the fit does not converge.
        """
        if model is None:
            model = self.model(friction=friction, drag=drag, effects=effects)
        elif friction is not None or drag is not None or effects:
            raise ValueError("give either a model or friction/drag/effects, not both")
        if positivity not in ("bounds", "square"):
            raise ValueError(f"positivity must be 'bounds' or 'square', got {positivity!r}")
        start_values = dict(start.values) if isinstance(start, FitResult) else dict(start or {})
        start_values = {k: v for k, v in start_values.items() if k in model.names}
        bounds = dict(bounds or {})
        params = model.with_parameters(start_values, bounds)
        rtol = self.rtol if rtol is None else rtol
        speeds = self.check_start(model, [p.start for p in params])
        extra_starts = [dict(s) for s in starts]
        for law in (model.friction, model.drag):
            law_starts = list(getattr(law, "start_values", ()))
            if hasattr(law, "speed_range"):
                law_bounds, law_starts = law.speed_range(float(np.min(speeds)), float(np.max(speeds)))
                bounds = {**law_bounds, **bounds}
            if submodel_starts:
                extra_starts += [{**start_values, **s} for s in law_starts]
        params = model.with_parameters(start_values, bounds)
        cache: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}
        first = {"done": False}

        def evaluate(x):
            key = np.asarray(x, dtype=float).tobytes()
            if key not in cache:
                try:
                    pred, jac, _ = self.predict(model, np.asarray(x, float), True, rtol)
                    cache.clear()
                    cache[key] = (self.data - pred, -jac)
                except ModelDomainError:
                    if not first["done"]:
                        raise
                    n = self.data.size
                    return np.full(n, np.nan), np.full((n, len(x)), np.nan)
            first["done"] = True
            return cache[key]

        squared = [p.name for p in params if p.lower == 0.0 and p.name != "v0"] if positivity == "square" else ()
        typical = {**model.typical}
        result = fit_least_squares(lambda x: evaluate(x)[0], params, jacobian=lambda x: evaluate(x)[1],
                                   sigma=self.sigma, starts=extra_starts, typical=typical, squared=squared,
                                   ftol=1e-10, xtol=1e-10, gtol=1e-10, max_nfev=200, method=self.method)
        if not result.converged:
            raise FitError(f"{self.describe()}: the fit of {model.describe()} did not converge "
                           f"({result.message}); no result")
        p_best = model.vector(result.values)
        try:
            traj = self.simulate(model, p_best, sensitivities=False)
            self.predict(model, p_best, sensitivities=False)
        except ModelDomainError as exc:
            raise FitError(f"{self.describe()}: at the fitted parameters {model.as_dict(p_best)}: {exc}") from None
        out = PointMassFit(**{f.name: getattr(result, f.name) for f in fields(FitResult)},
                           model=model, experiment=self, trajectory=traj,
                           features=self._features(model, p_best, traj))
        for name in profile:
            self.profile(out, name)
        return out

    def profile(self, fit: PointMassFit, name: str, values: Sequence[float] | None = None, points: int = 15):
        """Profile likelihood of ``name`` at the fit; a flat profile marks it as not identifiable."""
        model = fit.model
        params = model.with_parameters(fit.values)
        j = model.names.index(name)
        if values is None:
            p = params[j]
            best, se = fit.values[name], fit.parameters[name].stderr
            lo = p.lower if math.isfinite(p.lower) else best - 10 * (abs(best) + 1)
            hi = p.upper if math.isfinite(p.upper) else best + 10 * (abs(best) + 1)
            if math.isfinite(se) and se > 0:
                lo, hi = max(lo, best - 6 * se), min(hi, best + 6 * se)
            values = np.unique(np.concatenate([np.linspace(lo, hi, points), [best]]))

        def res(x):
            try:
                return self.data - self.predict(model, x, False)[0]
            except ModelDomainError:
                return np.full(self.data.size, np.nan)

        def jac(x):
            return -self.predict(model, x, True)[1]

        prof = profile_likelihood(res, params, fit.vector, name, values, jacobian=jac, sigma=self.sigma)
        fit.profiles[name] = prof
        if prof.is_flat():
            from dataclasses import replace
            fit.parameters[name] = replace(fit.parameters[name], identifiable=False)
            note = f"{name} is not identifiable from this data"
            if note not in fit.notes:
                fit.notes.append(note + " (flat profile likelihood)")
        return prof

    def check_start(self, model, p) -> np.ndarray:
        """Evaluate the model at the start values; return its speeds at the data [m/s].

        A domain error there (the skier stops before a photocell) is the user's to see.
        """
        try:
            traj = self.predict(model, model.vector(p), sensitivities=False)[2]
        except ModelDomainError as exc:
            raise type(exc)(f"{self.describe()}, at the start values: {exc}; "
                            "give start values (start={...}) with which the model covers the data") from None
        return np.concatenate([[model.vector(p)[-1]], self.feature_states(traj)[3]])

    def describe(self) -> str:
        return f"{self.kind} '{self.title or self.source}'"
