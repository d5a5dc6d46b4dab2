"""Detection limits: the smallest strength of an effect that this data set would detect.

"Not found" means little without it: an effect may be absent or too weak to see.  For every
effect that is not in the final model, linearized at the final fit with the effect off:

- j = d residuals / d theta, the effect parameter theta's Jacobian column at its null value
  (the other effect parameters at their null values too; a parameter undefined at the null,
  the critical speed of a drag crisis, at each of the values the experiment starts it from:
  the smallest limit is reported);
- whitened by the final model's noise model (AR(1) innovations per series, divided by sigma:
  the case's sigma when declared, else the final estimate) and projected off the whitened
  columns A of the fitted model's parameters: q = |(I - A A^+) W j|^2;
- an effect of strength |theta - theta_0| = a raises the log-likelihood by about a^2 q / 2,
  i.e. the noise-free likelihood-ratio statistic is LR = a^2 q;
- the engine adds an effect when its p-value is below its per-effect level (alpha over the
  number of ranked effects, :attr:`.ranking.Ranking.threshold`: chi-square, or the chi-bar-squared
  mixture when the null value lies on a bound) and its ΔAIC < 0 (LR > 2 x its parameters).  The
  limit is the a at which LR reaches that threshold c: a = sqrt(c / q) (with sigma estimated the
  engine's LR carries the factor (n - k) / n of :func:`.whiteness.lr_scale`: a = sqrt(c n / ((n - k) q))).

For an effect with a parameter undefined at the null (the critical speed of a drag crisis) the
engine's p-value is that of the maximum of LR over that parameter (Davies 1987: the linearized
bootstrap of :mod:`.nuisance`), larger than the mixture's at the same LR; c is then the LR at which
that p-value falls below the level (the engine's own draws: :func:`davies_threshold`), about 1.4 x
the mixture's c on the point-mass runs (the mixture's c alone gave limits 1.2 x too low: a drag
crisis at that limit was significant in 1 of 8 straight runs).

At the limit the effect is found about half the time (the LR of noisy data scatters around it);
at twice the limit (LR = 4 c) nearly always.  The stopping rule for a further effect
(:func:`.decision.beyond_model_error`) is not included.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from scipy.optimize import brentq

from .chi_bar_squared import mixture_p_value
from .effect import Effect
from .model_fit import ModelFit
from .nuisance import null_draws
from .whiteness import lr_scale, series


@dataclass
class ParameterLimit:
    """The detection limit along one effect parameter."""

    name: str
    null: float
    limit: float              # |theta - null| at which the engine's threshold is reached
    unit: str = ""
    side: str = "both"        # "above" / "below": the null lies on a bound, only that side exists
    at: dict = field(default_factory=dict)   # values of parameters undefined at the null used
    at_units: dict = field(default_factory=dict)

    def text(self) -> str:
        amount = f"{self.limit:.3g}" + (f" {self.unit}" if self.unit else "")
        if self.side == "above":
            what = f"{self.name} >= {self.null + self.limit:.3g}" + (f" {self.unit}" if self.unit else "")
        elif self.side == "below":
            what = f"{self.name} <= {self.null - self.limit:.3g}" + (f" {self.unit}" if self.unit else "")
        elif self.null == 0:
            what = f"|{self.name}| >= {amount}"
        else:
            what = f"|{self.name} - {self.null:g}| >= {amount}"
        if self.at:
            what += " (at " + ", ".join(f"{k} = {v:.3g}" + (f" {self.at_units.get(k)}" if self.at_units.get(k) else "")
                                        for k, v in self.at.items()) + ")"
        return what

    def to_dict(self) -> dict:
        return {"null": self.null, "limit": self.limit, "unit": self.unit, "side": self.side, "at": dict(self.at),
                "at_units": dict(self.at_units)}


@dataclass
class DetectionLimit:
    """One effect not in the final model: its limits per parameter, or why none was computed."""

    effect: str
    parameters: list[ParameterLimit] = field(default_factory=list)
    lr_threshold: float | None = None
    reason: str | None = None

    def text(self) -> str:
        if self.reason:
            return f"{self.effect}: not found; no detection limit ({self.reason})"
        return f"{self.effect}: not found; detectable from " + " or ".join(p.text() for p in self.parameters)

    def to_dict(self) -> dict:
        out = {"parameters": {p.name: p.to_dict() for p in self.parameters}, "lr_threshold": self.lr_threshold,
               "text": self.text()}
        if self.reason:
            out["reason"] = self.reason
        return out


def lr_threshold(level: float, k_interior: int, k_boundary: int, n_parameters: int) -> float:
    """The likelihood-ratio statistic the engine needs: p (chi-square / chi-bar-squared mixture of
    ``k_interior`` + ``k_boundary`` tested parameters) below ``level`` and ΔAIC = -LR + 2 n_parameters < 0."""
    if k_interior + k_boundary == 0:
        return 2.0 * n_parameters
    hi = 1.0
    while mixture_p_value(hi, k_interior, k_boundary) > level:
        hi *= 2.0
    c = brentq(lambda x: mixture_p_value(x, k_interior, k_boundary) - level, 0.0, hi, xtol=1e-10)
    return max(float(c), 2.0 * n_parameters)


def davies_threshold(experiment, final: ModelFit, effects: Sequence[Effect], effect: Effect, level: float,
                     seed: int = 0) -> float:
    """The LR the engine needs for an effect with parameters undefined at the null: its p-value, (1 + m) /
    (1 + N) with m of the N linearized bootstrap draws of :func:`.nuisance.null_draws` at or above LR (drawn
    from ``seed`` as the ranking draws them), is below ``level`` once LR passes the (m_max + 1)-th largest
    draw, m_max the largest m allowed; 0 when the draws cannot be made (the mixture's c stands)."""
    try:
        lr_star = np.sort(null_draws(experiment, final, list(effects), effect, rng=np.random.default_rng(seed)))[::-1]
    except ValueError:
        return 0.0
    m_max = math.ceil(level * (1 + lr_star.size) - 1.0) - 1      # (1 + m) / (1 + N) < level
    return float(lr_star[min(max(m_max, 0), lr_star.size - 1)])


def whiten(X: np.ndarray, groups, mask, sigma: float, rho: float) -> np.ndarray:
    """Rows of ``X`` (one per residual component; the masked ones dropped) as AR(1) innovations per
    series, divided by sigma: white with unit variance under the noise model."""
    X = np.asarray(X, dtype=float)
    X = X[:, None] if X.ndim == 1 else X
    out = []
    c = math.sqrt(1.0 - rho * rho)
    for ix in series(np.asarray(groups), mask):
        x = X[ix]
        u = np.empty_like(x)
        u[0] = x[0]
        u[1:] = (x[1:] - rho * x[:-1]) / c
        out.append(u)
    return (np.concatenate(out) if out else np.zeros((0, X.shape[1]))) / sigma


def _projected_norm2(A: np.ndarray, j: np.ndarray) -> float:
    """|(I - A A^+) j|^2 (A's weak directions dropped through the SVD of the column-scaled A)."""
    if A.shape[1] == 0:
        return float(j @ j)
    scale = np.linalg.norm(A, axis=0)
    scale[scale == 0] = 1.0
    U, s, _ = np.linalg.svd(A / scale, full_matrices=False)
    U = U[:, s > 1e-10 * (s[0] if s.size and s[0] > 0 else 1.0)]
    r = j - U @ (U.T @ j)
    return float(r @ r)


def effect_limit(experiment, final: ModelFit, effects: Sequence[Effect], effect: Effect, level: float,
                 sigma: float) -> DetectionLimit:
    """The detection limit of ``effect`` added to the final model of ``effects`` (module docstring)."""
    out = DetectionLimit(effect.id)
    if effect.constrains:
        out.reason = "a restriction of the model, not an added strength"
        return out
    if not effect.null_values:
        out.reason = "the effect declares no null values"
        return out
    if final.fit.jacobian is None:
        out.reason = f"{type(experiment).__name__} gives no Jacobian of its fit"
        return out
    chain = list(effects) + [effect]
    params = experiment.parameters(chain)
    owned = [p for p in params if effect.owns(p.name)]
    undefined = set(effect.undefined_at_null)
    tested = [p for p in owned if p.name.split("[", 1)[0] not in undefined]
    null = effect.null
    on_bound = effect.on_bound()
    kb = sum(bool(on_bound.get(p.name.split("[", 1)[0])) for p in tested)
    c = lr_threshold(level, len(tested) - kb, kb, len(owned))
    out.lr_threshold = c
    mask = final.mask
    groups = experiment.groups
    A = whiten(np.asarray(final.fit.jacobian, dtype=float), groups, mask, sigma, final.noise.rho)
    base = {**final.values, **{p.name: null[p.name.split("[", 1)[0]] for p in tested}}
    if undefined:
        starts = experiment.effect_starts(effect, final.values, list(effects))
        grid = {tuple((k, float(s[k])) for k in sorted(undefined) if k in s) for s in starts}
        grid = [dict(g) for g in grid if len(g) == len(undefined)]
        if not grid:
            out.reason = f"no values to try for {', '.join(sorted(undefined))}"
            return out
        c = max(c, davies_threshold(experiment, final, effects, effect, level))
        out.lr_threshold = c
    else:
        grid = [{}]
    bounds = {p.name: (p.lower, p.upper) for p in params}
    scales = {p.name: p.scale for p in params}
    # with sigma estimated the engine's statistic is a^2 q (n - k) / n (lr_scale)
    scale = lr_scale(final.n, final.n_parameters + len(owned), final.noise.sigma_known)
    for p in tested:
        best = None
        for at in grid:
            values = {**base, **at}
            J = experiment.jacobian(values, chain, [p.name], bounds=bounds, scales=scales)
            q = _projected_norm2(A, whiten(J, groups, mask, sigma, final.noise.rho)[:, 0])
            if not (q > 0 and math.isfinite(q)):
                continue
            a = math.sqrt(c / (q * scale))
            if best is None or a < best[0]:
                best = (a, at)
        if best is None:
            continue
        key = p.name.split("[", 1)[0]
        side = "both"
        if on_bound.get(key):
            side = "above" if math.isfinite(p.lower) and null[key] == p.lower else "below"
        units = {q.name: q.unit for q in params if q.name in best[1]}
        out.parameters.append(ParameterLimit(p.name, float(null[key]), float(best[0]), p.unit, side, dict(best[1]),
                                             units))
    if not out.parameters:
        out.reason = "the data do not respond to it (its Jacobian column lies in the fitted model's)"
    return out


def detection_limits(experiment, final: ModelFit, effects: Sequence[Effect], pool: Sequence[Effect],
                     level: float, sigma: float) -> list[DetectionLimit]:
    """:func:`effect_limit` of every effect of ``pool`` that is not in ``effects`` and could be
    added (applicable, not excluded by one in the model); a failure is the reason, not an error."""
    ids = {e.id for e in effects}
    excluded = {x for e in effects for x in e.excludes}
    out = []
    for effect in pool:
        if effect.id in ids or effect.id in excluded or any(x in ids for x in effect.excludes):
            continue
        if experiment.applicable(effect):
            continue
        try:
            out.append(effect_limit(experiment, final, effects, effect, level, sigma))
        except Exception as exc:   # the limit is a courtesy: a failure is said, the diagnosis stands
            out.append(DetectionLimit(effect.id, reason=f"{type(exc).__name__}: {exc}"))
    return out
