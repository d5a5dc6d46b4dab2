"""Bounded nonlinear least squares in the space of the measured quantity.

A thin layer over :func:`scipy.optimize.least_squares` (trust-region reflective
for bounds, Levenberg-Marquardt without) that accepts an analytic Jacobian
(variational equations, seed Eq. 2.26-2.28), supports several starts, and
returns a :class:`~analysis.fitting.result.FitResult` with intervals.  A fit
that does not converge says so in ``converged`` and ``message``.
"""
from __future__ import annotations

from typing import Callable, Mapping, Sequence

import numpy as np
from scipy.optimize import least_squares

from .result import FitResult, Parameter, estimates_from_jacobian

ResidualFn = Callable[[np.ndarray], np.ndarray]
JacobianFn = Callable[[np.ndarray], np.ndarray]


class FitError(RuntimeError):
    """The model could not be evaluated at the start values (nothing was fitted)."""


def fit_least_squares(residuals: ResidualFn, parameters: Sequence[Parameter], *,
                      jacobian: JacobianFn | None = None,
                      sigma: float | None = None,
                      starts: Sequence[Mapping[str, float]] | None = None,
                      typical: Mapping[str, float] | None = None,
                      x_scale: Sequence[float] | str = "jac",
                      ftol: float = 1e-12, xtol: float = 1e-12, gtol: float = 1e-12,
                      max_nfev: int | None = None,
                      diff_step: float | None = None) -> FitResult:
    """Minimize ``sum(residuals(p)**2)`` over ``parameters``.

    ``residuals(p)`` returns measured minus model (or its negative), a 1-D array.
    ``jacobian(p)`` returns d residuals / d p, shape (n, k); without it scipy's
    finite differences are used.  ``starts`` lists alternative start values
    (name -> value); the best optimum is kept and disagreement between starts
    is reported in ``notes``.  ``sigma`` is the known noise standard deviation.
    """
    names = [p.name for p in parameters]
    lower = np.array([p.lower for p in parameters], dtype=float)
    upper = np.array([p.upper for p in parameters], dtype=float)
    bounded = bool(np.any(np.isfinite(lower)) or np.any(np.isfinite(upper)))
    start_vectors = [np.array([p.start for p in parameters], dtype=float)]
    for start in starts or ():
        unknown = set(start) - set(names)
        if unknown:
            raise ValueError(f"start values for unknown parameter(s) {sorted(unknown)}")
        vec = np.array([start.get(p.name, p.start) for p in parameters], dtype=float)
        start_vectors.append(np.clip(vec, lower, upper))

    def fun(x):
        r = np.asarray(residuals(x), dtype=float).ravel()
        if not np.all(np.isfinite(r)):
            raise FitError(f"the model gave non-finite residuals at {dict(zip(names, x))}")
        return r

    r0 = fun(start_vectors[0])
    method = "trf" if bounded or r0.size < len(names) else "lm"
    kwargs = dict(method=method, x_scale=x_scale, ftol=ftol, xtol=xtol, gtol=gtol, max_nfev=max_nfev)
    if jacobian is not None:
        kwargs["jac"] = lambda x: np.asarray(jacobian(x), dtype=float)
    elif diff_step is not None:
        kwargs["diff_step"] = diff_step
    if bounded:
        kwargs["bounds"] = (lower, upper)

    runs = []
    for x0 in start_vectors:
        try:
            runs.append(least_squares(fun, x0, **kwargs))
        except FitError as exc:
            runs.append(exc)
    good = [run for run in runs if not isinstance(run, FitError)]
    if not good:
        raise FitError(str(runs[0]))
    best = min(good, key=lambda run: run.cost)
    notes: list[str] = []
    costs = np.array([run.cost for run in good])
    if len(good) > 1 and np.any(costs > best.cost * (1 + 1e-6) + 1e-300):
        notes.append(f"starts disagree: misfits {np.round(np.sqrt(2 * costs / r0.size), 8).tolist()} "
                     "(rms per start); the best is reported")

    J = jacobian(best.x) if jacobian is not None else best.jac
    at_bound = {n: bool(best.active_mask[i] != 0) if hasattr(best, "active_mask") else False
                for i, n in enumerate(names)}
    estimates, cov, used_sigma, id_notes = estimates_from_jacobian(
        names, best.x, np.asarray(J), best.fun, sigma=sigma,
        units={p.name: p.unit for p in parameters}, at_bound=at_bound, typical=typical)
    converged = bool(best.success) and best.status > 0
    return FitResult(parameters=estimates, residuals=np.asarray(best.fun, dtype=float),
                     covariance=cov, jacobian=np.asarray(J), sigma=used_sigma,
                     sigma_known=sigma is not None, converged=converged, message=best.message,
                     nfev=int(best.nfev), njev=int(best.njev or 0), notes=notes + id_notes)
