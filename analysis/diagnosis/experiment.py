"""The Experiment protocol: what a domain gives the diagnosis engine.

An experiment holds one case's measured data, known constants and noise
level, and knows its base model; each effect changes that model through its one hook,
:meth:`~analysis.diagnosis.effect.Effect.apply`, called by
:func:`~analysis.diagnosis.effect.apply_effects`.  The engine only ever calls the
methods below; it knows no physics.

Every domain implements (subclass :class:`Experiment`):

- ``groups``: for every residual component the series it belongs to (a run, a
  load step, a camera); residuals are returned in each series' natural order
  (along the track, along the ski, in time).  A series is the unit of
  leave-one-out prediction and of the noise model's correlation;
- ``base_parameters()``: the base model's :class:`~analysis.fitting.Parameter` s;
- ``residuals(values, effects)``: measured minus model for the parameter values
  (name -> value) of the base model plus ``effects``, in the units of the
  measurement (``unit``), one value per measured component;
- ``features(values, effects)``: per residual component, the signature features
  (name -> array): position along the series, speed, edge angle, load step ...;
  every effect's ``signature`` must be one of them;
- ``sigma``: the known noise standard deviation (None: estimated).

and may implement:

- ``local_parameters(effects)``: parameters that belong to one series only
  (the pose of one run's track): leave-one-out refits them on the left-out series;
- ``analytic_jacobian(values, effects, names)``: columns d residuals / d parameter
  known in closed form (the others are forward differences);
- ``simulate(values, effects, noise)``: a copy of the experiment whose data are
  the model at ``values`` plus ``noise`` (a residual-space vector): the
  parametric bootstrap needs it;
- ``applicable(effect)``: why an effect cannot be applied to this case (None if it can;
  by default the effect's own :meth:`~analysis.diagnosis.effect.Effect.needs`);
- ``effect_starts(effect, values, effects)``: start values of an effect's parameters
  that depend on the data or on the current model (``effects``, fitted ``values``):
  a critical speed inside the speeds a run covers, picked from a coarse profile;
  default the effect's own starts;
- ``plot_data(fig, fits)``: measured data with the model curves of several fits;
- ``numerical_error(values, effects)``: the rms of the model's own numerical error at a fit
  (default ``model_error``; ski_load measures it against a mesh twice as fine);
- ``physical_range(effect, name, values)``: the physical range of an effect's parameter for
  this data (a drag crisis within the speeds the run covers); default the effect's declared one;
- ``residual_share()``: per residual component the share 1 - h_ii of the noise variance the base
  model's residual keeps (h its leverage), when the base model has so many local parameters that its
  residuals are noticeably smaller than the noise (11 per frame and camera of a DLT): the model-free
  noise estimate of the declared-noise check is taken from the residuals divided by its square root
  (default None: the leverage is negligible);
- ``checks(values, effects)``: measured quantities the model does not fit but
  predicts (the edging torque of a ski), as rows for the report;
- ``blocks``: a label per residual component when the residuals are measurements of
  different kinds (a DLT recording's control points and its landmarks): each block gets
  its own variance test (:func:`~analysis.diagnosis.whiteness.block_tests`), so that a
  misfit confined to a small block is not diluted by a large one.

``fit(effects, start=..., starts=..., fixed=..., weights=...)`` is provided: a
least-squares fit in the space of the measured quantity (never on differentiated
data) returning a :class:`~analysis.fitting.FitResult`.  A domain with its own
solver may override it with the same signature and return value; its result may
count parameters it does not list in ``extra["n_parameters"]`` (one DLT per frame,
a smoothing's effective degrees of freedom), name a discrete choice it made in
``extra["choices"]`` ({effect id: "G17"}) and the number of alternatives it chose
from in ``extra["alternatives"]`` ({effect id: 50}: the likelihood ratio is then a
maximum over them, its p-value is Bonferroni-corrected), and leave ``jacobian``
None (the engine then keeps its intervals and skips leave-one-out).
"""
from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from ..fitting import FitResult, Parameter, fit_least_squares
from .effect import Effect


class Experiment:
    """Base class of the experiment kinds the diagnosis works on (see the module docstring)."""

    kind: str = ""
    measured: str = ""          # what one residual component is, e.g. "normal distance to the track"
    unit: str = ""              # its unit, e.g. "m"
    series_name: str = "series"  # what a group is: "run", "load step"
    order_feature: str = ""     # the feature that orders a series (x axis of residual plots)
    effect_class: type = Effect  # effects of this kind carry the hook the model calls
    #: relative forward-difference step of the Jacobian columns that are not analytic
    diff_step: float = 1e-6
    max_nfev: int | None = None
    #: tolerances of scipy's least_squares (relative change of cost, step, gradient)
    tolerance: float = 1e-10
    #: scipy's least_squares method for the provided fit (None: trf with bounds)
    method: str | None = None
    #: False when the components of a series have no natural order (the control points of one
    #: camera frame): the noise is then white, only the variance test judges it, and outliers are
    #: judged against the series' median instead of their neighbours
    ordered: bool = True
    #: rms [measurement units] of the model's own numerical error (mesh, integrator): a second effect
    #: must gain more than it could explain (:func:`analysis.diagnosis.decision.beyond_model_error`)
    model_error: float = 0.0
    #: a label per residual component (None: one block); see the module docstring
    blocks = None

    def __init__(self, *, sigma: float | None = None, title: str = "", source: str = ""):
        if sigma is not None and not (isinstance(sigma, (int, float)) and math.isfinite(sigma) and sigma > 0):
            raise ValueError(f"{source or self.kind}: the noise standard deviation must be > 0, got {sigma!r}")
        self.sigma = None if sigma is None else float(sigma)
        self.title = title
        self.source = source

    # -- to be provided by a domain --------------------------------------------------
    @property
    def groups(self) -> np.ndarray:
        raise NotImplementedError

    def base_parameters(self) -> list[Parameter]:
        raise NotImplementedError

    def residuals(self, values: Mapping[str, float], effects: Sequence[Effect]) -> np.ndarray:
        raise NotImplementedError

    def features(self, values: Mapping[str, float], effects: Sequence[Effect]) -> dict[str, np.ndarray]:
        raise NotImplementedError

    # -- optional ----------------------------------------------------------------------
    def local_parameters(self, effects: Sequence[Effect]) -> dict[str, Any]:
        """Parameter name -> the group it belongs to alone (none by default)."""
        return {}

    def analytic_jacobian(self, values: Mapping[str, float], effects: Sequence[Effect],
                          names: Sequence[str]) -> dict[str, np.ndarray]:
        """Closed-form columns d residuals / d parameter for some of ``names`` (none by default)."""
        return {}

    def simulate(self, values: Mapping[str, float], effects: Sequence[Effect], noise: np.ndarray) -> "Experiment":
        raise NotImplementedError(f"{type(self).__name__} cannot simulate data (no parametric bootstrap)")

    @property
    def can_simulate(self) -> bool:
        return type(self).simulate is not Experiment.simulate

    def applicable(self, effect: Effect) -> str | None:
        """None when ``effect`` can be added to this experiment's model, else the reason."""
        if not effect.applies_to(self.kind):
            return f"effect '{effect.id}' is for {list(effect.experiments)}, not {self.kind}"
        if not isinstance(effect, self.effect_class):
            return (f"effect '{effect.id}' names {self.kind} but is a {type(effect).__name__}, not a "
                    f"{self.effect_class.__name__}: it has no hook the {self.kind} model can call")
        return effect.needs(self)

    def effect_starts(self, effect: Effect, values: Mapping[str, float] | None = None,
                      effects: Sequence[Effect] = ()) -> list[dict[str, float]]:
        """Start values of ``effect``'s parameters for this data, added to the current model of
        ``effects`` with fitted ``values`` (default: the effect's declared starts)."""
        return effect.start_dicts()

    def numerical_error(self, values: Mapping[str, float], effects: Sequence[Effect]) -> float:
        """rms [measurement units] of the model's own numerical error at the fitted ``values`` of base +
        ``effects`` (default: the declared ``model_error``); a domain may measure it for the case, e.g.
        against a finer mesh (:func:`analysis.diagnosis.decision.beyond_model_error`)."""
        return float(self.model_error or 0.0)

    def physical_range(self, effect: Effect, name: str,
                       values: Mapping[str, float] | None = None) -> tuple[float, float] | None:
        """(lower, upper): where parameter ``name`` of ``effect`` may lie physically for this data
        (None: no range declared); see :mod:`analysis.diagnosis.suspicion`."""
        return effect.physical_range(name)

    def split_halves(self) -> tuple[str, "Experiment", "Experiment"] | None:
        """(what the halves are, the experiment of the first half, of the second): two parts of the data
        in which every effect's parameters must be the same (the first and second half of a recording);
        None: no such split (:mod:`analysis.diagnosis.suspicion`, the ``split`` check).  A part with the
        attribute ``parent_index`` (its residual components' indices among this experiment's, in its
        own order) is fitted without the outliers the diagnosis left out."""
        return None

    def plot_data(self, fig, fits: Sequence[Any]) -> bool:
        """Draw the measured data with the models of ``fits`` into ``fig``; False if not provided."""
        return False

    def checks(self, values: Mapping[str, float], effects: Sequence[Effect]) -> list[dict]:
        return []

    def group_label(self, group) -> str:
        return f"{self.series_name} {group}"

    def residual_share(self) -> np.ndarray | None:
        """Per component 1 - leverage of the base model (module docstring); None: all near 1."""
        return None

    def describe(self) -> str:
        return f"{self.kind} '{self.title or self.source}'"

    # -- provided -----------------------------------------------------------------------
    def with_sigma(self, sigma: float | None) -> "Experiment":
        """A shallow copy whose noise standard deviation is ``sigma`` (None: estimated), e.g. when
        the declared noise level is probably wrong."""
        import copy

        new = copy.copy(self)
        new.sigma = None if sigma is None else float(sigma)
        return new

    def parameters(self, effects: Sequence[Effect], start: Mapping[str, float] | None = None) -> list[Parameter]:
        """Base parameters followed by every effect's, with ``start`` values (clipped to bounds)."""
        params = list(self.base_parameters())
        owner = {p.name: "the base model" for p in params}
        for effect in effects:
            for p in effect.parameters:
                if p.name in owner:
                    raise ValueError(f"effect '{effect.id}' adds a parameter '{p.name}' that "
                                     f"{owner[p.name]} already has")
                owner[p.name] = f"effect '{effect.id}'"
                params.append(p)
        start = dict(start or {})
        return [p.with_start(start[p.name]) if p.name in start else p for p in params]

    def jacobian(self, values: Mapping[str, float], effects: Sequence[Effect], names: Sequence[str],
                 r0: np.ndarray | None = None, bounds: Mapping[str, tuple[float, float]] | None = None,
                 scales: Mapping[str, float] | None = None) -> np.ndarray:
        """d residuals / d parameters ``names``: analytic columns where the domain has them,
        forward differences (step ``diff_step`` times the parameter's scale) elsewhere."""
        values = dict(values)
        r0 = self.residuals(values, effects) if r0 is None else r0
        known = self.analytic_jacobian(values, effects, names)
        bounds = dict(bounds or {})
        scales = dict(scales or {})
        J = np.zeros((r0.size, len(names)))
        for j, name in enumerate(names):
            if name in known:
                J[:, j] = known[name]
                continue
            x = values[name]
            h = self.diff_step * max(abs(x), scales.get(name, 0.0), 1e-12)
            lo, hi = bounds.get(name, (-math.inf, math.inf))
            if x + h > hi:
                h = -h
            if x + h < lo:
                h = (hi - x) if hi - x > x - lo else (lo - x)
            shifted = dict(values)
            shifted[name] = x + h
            J[:, j] = (self.residuals(shifted, effects) - r0) / h
        return J

    def fit(self, effects: Sequence[Effect] = (), *, start: Mapping[str, float] | None = None,
            starts: Sequence[Mapping[str, float]] = (), fixed: Mapping[str, float] | None = None,
            weights: np.ndarray | None = None) -> FitResult:
        """Least squares of the base model plus ``effects`` on the measured quantity.

        ``start``: start values (e.g. the base fit's); ``starts``: further starts;
        ``fixed``: parameters held at given values (profiles); ``weights``: a factor
        per residual component (0 leaves an outlier out).  The result's residuals
        are the weighted ones; ``extra["values"]`` holds every parameter, fixed ones too.
        """
        effects = list(effects)
        fixed = dict(fixed or {})
        params = self.parameters(effects, start)
        names_all = [p.name for p in params]
        unknown = set(fixed) - set(names_all)
        if unknown:
            raise ValueError(f"cannot fix {sorted(unknown)}: not parameters of {self.describe()} "
                             f"with {[e.id for e in effects]}")
        free = [p for p in params if p.name not in fixed]
        names = [p.name for p in free]
        bounds = {p.name: (p.lower, p.upper) for p in free}
        scales = {p.name: p.scale for p in free}
        w = None if weights is None else np.asarray(weights, dtype=float)
        cache: dict[str, Any] = {"key": None, "r": None}

        def values_of(x):
            return {**fixed, **dict(zip(names, (float(v) for v in x)))}

        def raw(x):
            key = np.asarray(x, dtype=float).tobytes()
            if cache["key"] != key:
                cache["r"] = np.asarray(self.residuals(values_of(x), effects), dtype=float)
                cache["key"] = key
            return cache["r"]

        def fun(x):
            r = raw(x)
            return r if w is None else r * w

        def jac(x):
            J = self.jacobian(values_of(x), effects, names, r0=raw(x), bounds=bounds, scales=scales)
            return J if w is None else J * w[:, None]

        if not free:
            r = fun(np.zeros(0))
            return FitResult(parameters={}, residuals=r, covariance=np.zeros((0, 0)), jacobian=np.zeros((r.size, 0)),
                             sigma=self.sigma or float(np.sqrt(np.mean(r ** 2))), sigma_known=self.sigma is not None,
                             converged=True, extra={"values": dict(fixed), "effects": [e.id for e in effects]})
        typical = {p.name: scales[p.name] for p in free if scales[p.name] > 0}
        starts = [{k: v for k, v in s.items() if k in names} for s in starts]
        tol = self.tolerance
        result = fit_least_squares(fun, free, jacobian=jac, sigma=self.sigma, starts=starts, typical=typical,
                                   max_nfev=self.max_nfev, ftol=tol, xtol=tol, gtol=tol, method=self.method)
        result.extra["values"] = {**fixed, **result.values}
        result.extra["effects"] = [e.id for e in effects]
        return result
