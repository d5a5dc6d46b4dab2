"""p-values when an effect has parameters that mean nothing under the null (Davies 1987).

A drag crisis CdA (1 - f S((v - v_crit)/w)) is off at f = 0, where its critical
speed v_crit has no meaning.  The likelihood-ratio statistic is then the
maximum over v_crit of the statistic at a fixed v_crit, and neither chi-square
nor the chi-bar-squared mixture describes it (the mixture, counting only f, is a
lower bound of the true p-value).  The p-value here comes from a parametric
bootstrap of the *linearized* model, which costs one Jacobian per grid point
instead of two nonlinear fits per draw:

- the current model's residual Jacobian J0 (its fitted parameters) and, on a grid
  of the undefined parameters u, the columns a(u) = d r / d theta of the defined
  ones theta at their null values (f = 0);
- noise drawn from the current model's noise fit (sigma, and the AR(1)
  coefficient rho through the Prais-Winsten transform of each series);
- per draw e: the null fit leaves M e (M the projector off the span of J0); the
  alternative at u lowers the squared residual by the projection of M e on
  M a(u) (one-sided, theta >= its null, when the null value lies on the bound);
  LR* = max over the grid of that drop / sigma^2 (sigma known) or
  (n - k) log(|M e|^2 / (|M e|^2 - drop)) (sigma estimated, k the alternative's parameters: the scale
  of the observed statistic, :func:`~analysis.diagnosis.whiteness.lr_scale`);
- p = (1 + #{LR* >= LR}) / (1 + draws).

This is the asymptotic null distribution of the sup-LR test (Davies 1977, 1987;
Andrews and Ploberger 1994) evaluated by Monte Carlo.  ``tests/analysis/diagnosis/
test_nuisance.py`` checks it against the full bootstrap (refits of simulated data).
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from .whiteness import lr_scale, series

DRAWS = 4000
GRID = 24


def _whitening(groups: np.ndarray, mask: np.ndarray, rho: float):
    """A function that maps residual-space vectors (rows: the masked components) to white ones."""
    parts = series(groups, mask)
    rows = np.flatnonzero(mask)
    pos = {int(r): i for i, r in enumerate(rows)}
    idx = [np.array([pos[int(i)] for i in ix]) for ix in parts]
    scale = math.sqrt(1.0 - rho * rho)

    def whiten(X: np.ndarray) -> np.ndarray:
        if rho <= 0:
            return X
        out = np.empty_like(X)
        for ix in idx:
            out[ix[0]] = X[ix[0]]
            out[ix[1:]] = (X[ix[1:]] - rho * X[ix[:-1]]) / scale
        return out
    return whiten


def _grid(params: dict, names: Sequence[str], points: int) -> list[dict[str, float]]:
    per_axis = max(3, int(round(points ** (1.0 / len(names)))))
    axes = []
    for n in names:
        p = params[n]
        if not (math.isfinite(p.lower) and math.isfinite(p.upper)) or p.upper <= p.lower:
            raise ValueError(f"{n} needs finite bounds for the grid of the bootstrap, got [{p.lower}, {p.upper}]")
        axes.append(np.linspace(p.lower, p.upper, per_axis))
    mesh = np.meshgrid(*axes, indexing="ij")
    return [dict(zip(names, (float(m.ravel()[i]) for m in mesh))) for i in range(mesh[0].size)]


def null_draws(experiment, current, current_effects, effect, *, draws: int = DRAWS, grid: int = GRID,
               rng: np.random.Generator | None = None) -> np.ndarray:
    """LR* of ``draws`` simulated data sets under the linearized current model (see the module docstring)."""
    rng = rng or np.random.default_rng(0)
    J0 = current.fit.jacobian
    if J0 is None:
        raise ValueError("the current fit has no Jacobian")
    mask = current.mask
    groups = np.asarray(experiment.groups)
    whiten = _whitening(groups, mask, current.noise.rho)
    sigma_known = current.noise.sigma_known
    chain = list(current_effects) + [effect]
    params = {p.name: p for p in experiment.parameters(chain, start=current.values)}
    undefined = list(effect.undefined_at_null)
    defined = [p.name for p in effect.parameters if p.name not in effect.undefined_at_null]
    null = effect.null
    one_sided = len(defined) == 1 and effect.on_bound().get(defined[0], False)
    sign = 1.0
    if one_sided:
        p = params[defined[0]]
        sign = 1.0 if null[defined[0]] == p.lower else -1.0   # the direction the parameter may move
    bounds = {n: (params[n].lower, params[n].upper) for n in defined}
    scales = {n: params[n].scale for n in defined}
    Q0, _ = np.linalg.qr(whiten(np.asarray(J0, dtype=float)[mask]))
    directions = []
    for point in _grid(params, undefined, grid):
        values = {**current.values, **{d: null[d] for d in defined}, **point}
        A = np.asarray(experiment.jacobian(values, chain, defined, bounds=bounds, scales=scales), dtype=float)[mask]
        A = whiten(A)
        A = A - Q0 @ (Q0.T @ A)
        if not np.all(np.isfinite(A)) or np.linalg.norm(A) == 0:
            continue
        directions.append(A)
    if not directions:
        raise ValueError("the effect's Jacobian vanishes on the whole grid")
    n = int(mask.sum())
    E = rng.standard_normal((n, draws))
    R = E - Q0 @ (Q0.T @ E)                      # null residuals (whitened, in units of sigma)
    rss0 = np.sum(R * R, axis=0)
    best = np.zeros(draws)
    for A in directions:
        if one_sided:
            a = A[:, 0]
            # residual r = r0 + a * delta with delta >= 0 (or <= 0): the fit lowers |r|^2 by
            # max(0, -s a'r0)^2 / |a|^2
            z = np.maximum(0.0, -sign * (a @ R)) ** 2 / float(a @ a)
        else:
            Q, _ = np.linalg.qr(A)
            z = np.sum((Q.T @ R) ** 2, axis=0)
        best = np.maximum(best, z)
    if sigma_known:
        return best
    k_alt = Q0.shape[1] + len(defined) + len(undefined)
    return lr_scale(n, k_alt, False) * n * np.log(rss0 / np.maximum(rss0 - best, 1e-300))


def nuisance_p_value(experiment, current, row, current_effects, *, draws: int = DRAWS, grid: int = GRID,
                     rng: np.random.Generator | None = None) -> None:
    """Replace ``row``'s p-value (a ranking row against ``current``) by the linearized bootstrap's;
    a note when it cannot be computed (the p-value then stays the mixture's lower bound)."""
    try:
        lr_star = null_draws(experiment, current, current_effects, row.effect, draws=draws, grid=grid, rng=rng)
    except Exception as exc:
        row.notes.append(f"no bootstrap over {', '.join(row.effect.undefined_at_null)} "
                         f"({type(exc).__name__}: {exc}): the p-value is a lower bound")
        return
    p = (1.0 + float(np.sum(lr_star >= row.lr))) / (1.0 + lr_star.size)
    row.bootstrap = {"p_value": p, "draws": int(lr_star.size), "mixture_p_value": row.p_value,
                     "method": "linearized", "null_lr_mean": float(np.mean(lr_star)),
                     "null_lr_95": float(np.quantile(lr_star, 0.95))}
    row.p_value = p
    row.p_method = (f"parametric bootstrap of the linearized model over {', '.join(row.effect.undefined_at_null)} "
                    f"({lr_star.size} draws; Davies)")

