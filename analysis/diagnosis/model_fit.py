"""One fitted model (base plus effects) as the diagnosis sees it.

:func:`evaluate_model` fits a model from one or more starts, keeps the best,
says when the starts disagree, and scores the fit under the noise model of
:mod:`.whiteness`: log-likelihood maximized over the AR(1) coefficient,
AIC/BIC with the noise parameters counted, intervals from the sandwich
covariance (J'J)^-1 J' Sigma J (J'J)^-1 with Sigma the fitted AR(1) noise
covariance (the usual s^2 (J'J)^-1 for white noise), and the leave-one-series-
out prediction error.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from ..fitting import Estimate, FitResult
from ..cases.json_values import json_value
from ..fitting.distributions import norm_ppf, t_ppf
from .effect import Effect
from .whiteness import NoiseFit, WhitenessReport, ar1_block, fit_noise, series, whiteness

START_TOLERANCE = 1.0    # starts "disagree" when their RSS differ by more than this many sigma^2


class ModelFitError(RuntimeError):
    """No start of a model's fit gave a result (the message says why for each start)."""


@dataclass
class ModelFit:
    """A fitted model: base plus ``effects`` (ids in the order added)."""

    effects: tuple[str, ...]
    fit: FitResult
    values: dict[str, float]
    residuals: np.ndarray          # measured minus model, every component (outliers included)
    mask: np.ndarray               # components used in the fit (False: outlier left out)
    noise: NoiseFit
    estimates: dict[str, Estimate]  # noise-aware intervals of the fitted parameters
    local: dict[str, Any]          # parameters that belong to one series only
    loo_rms: float | None
    whiteness: WhitenessReport
    starts: list[dict] = field(default_factory=list)   # per start: {"start", "rms", "error"}
    notes: list[str] = field(default_factory=list)
    seconds: float = 0.0
    effect_objects: list = field(default_factory=list)  # the Effect objects of ``effects``

    @property
    def n(self) -> int:
        return int(self.mask.sum())

    @property
    def n_parameters(self) -> float:
        """Fitted parameters: those listed, or the solver's own count (``extra["n_parameters"]``,
        possibly effective degrees of freedom)."""
        return fitted_parameters(self.fit)

    @property
    def choices(self) -> dict[str, str]:
        """Discrete choices of the fit by effect id (the control point an effect names)."""
        return dict(self.fit.extra.get("choices", {}))

    @property
    def rms(self) -> float:
        r = self.residuals[self.mask]
        return float(np.sqrt(np.mean(r ** 2))) if r.size else float("nan")

    @property
    def loglik(self) -> float:
        return self.noise.loglik

    @property
    def n_scored(self) -> int:
        """Parameters counted by AIC/BIC: fitted model parameters plus noise parameters."""
        return self.n_parameters + self.noise.n_parameters

    @property
    def aic(self) -> float:
        return -2.0 * self.loglik + 2.0 * self.n_scored

    @property
    def bic(self) -> float:
        return -2.0 * self.loglik + math.log(max(self.n, 1)) * self.n_scored

    @property
    def consistent(self) -> bool:
        return self.whiteness.consistent

    @property
    def label(self) -> str:
        choices = self.choices
        names = [f"{e}({choices[e]})" if e in choices else e for e in self.effects]
        return "base" if not self.effects else "base + " + " + ".join(names)

    def global_estimates(self) -> dict[str, Estimate]:
        """Estimates of the parameters that are not local to one series."""
        return {k: v for k, v in self.estimates.items() if k not in self.local}

    def parameters_json(self) -> dict[str, dict]:
        return {k: estimate_json(v) for k, v in self.global_estimates().items()}

    def to_json(self) -> dict:
        out = {"effects": list(self.effects), "rms": json_value(self.rms), "parameters": self.parameters_json()}
        if self.choices:
            out["choices"] = self.choices
        return out


def fitted_parameters(fit: FitResult) -> float:
    """The number of fitted parameters of ``fit`` (its own count when it gives one)."""
    k = fit.extra.get("n_parameters")
    return len(fit.parameters) if k is None else float(k)


def estimate_json(est: Estimate) -> dict:
    """One parameter estimate as the diagnosis JSON of docs/cases.md writes it."""
    return json_value({"value": est.value, "ci95": list(est.ci95), "stderr": est.stderr, "unit": est.unit,
                       "identifiable": est.identifiable})


def evaluate_model(experiment, effects: Sequence[Effect], *, starts: Sequence[Mapping[str, float]] = ({},),
                   weights: np.ndarray | None = None, correlated: bool = True,
                   alpha: float = 0.01) -> ModelFit:
    """Fit base + ``effects`` from every start, keep the best, score it.  Raises
    :class:`ModelFitError` when no start gives a converged fit."""
    import time

    t0 = time.perf_counter()
    effects = list(effects)
    ordered = getattr(experiment, "ordered", True)
    correlated = correlated and ordered
    ids = tuple(e.id for e in effects)
    runs, fits = [], []
    for start in starts:
        try:
            fit = experiment.fit(effects, start=start, weights=weights)
        except Exception as exc:  # a start that fails does not stop the others
            runs.append({"start": dict(start), "rms": None, "error": f"{type(exc).__name__}: {exc}"})
            continue
        if not fit.converged:
            runs.append({"start": dict(start), "rms": None, "error": f"did not converge: {fit.message}"})
            continue
        runs.append({"start": dict(start), "rms": fit.rms, "error": None})
        fits.append(fit)
    if not fits:
        reasons = "; ".join(r["error"] for r in runs)
        raise ModelFitError(f"the fit of base + {list(ids) or 'nothing'} failed from every start: {reasons}")
    best = min(fits, key=lambda f: f.rss)
    notes = [n for n in best.notes if not n.startswith("starts disagree")]
    rss = [f.rss for f in fits]
    sigma = experiment.sigma or math.sqrt(best.rss / max(best.n - fitted_parameters(best), 1))
    if len(rss) > 1 and (max(rss) - min(rss)) / sigma ** 2 > START_TOLERANCE:
        notes.append("starts disagree: rms " + ", ".join(f"{r['rms']:.4g}" for r in runs if r["rms"] is not None)
                     + f" from {len(fits)} starts (misfits differ by "
                     f"{(max(rss) - min(rss)) / sigma ** 2:.1f} sigma^2); the best is kept")
    failed = [r for r in runs if r["error"]]
    if failed and fits:
        notes.append(f"{len(failed)} of {len(runs)} starts failed ({failed[0]['error']})")

    values = dict(best.extra.get("values", best.values))
    w = None if weights is None else np.asarray(weights, dtype=float)
    mask = np.ones(best.residuals.size, dtype=bool) if w is None else (w > 0)
    if w is None or np.all(w == 1.0):
        residuals = np.asarray(best.residuals, dtype=float)
    else:
        residuals = np.asarray(experiment.residuals(values, effects), dtype=float)
    groups = np.asarray(experiment.groups)
    noise = fit_noise(residuals, groups, sigma=experiment.sigma, correlated=correlated, mask=mask)
    local = dict(experiment.local_parameters(effects))
    bounds = {p.name: (p.lower, p.upper) for p in experiment.parameters(effects)}
    estimates = noise_aware_estimates(best, groups, mask, noise, bounds)
    loo = loo_rms(best.jacobian, residuals, groups, mask, [n in local for n in best.names],
                  [local.get(n) for n in best.names])
    report = whiteness(residuals, groups, n_parameters=fitted_parameters(best), noise=noise, mask=mask, alpha=alpha,
                       ordered=ordered, blocks=getattr(experiment, "blocks", None))
    return ModelFit(effects=ids, fit=best, values=values, residuals=residuals, mask=mask, noise=noise,
                    estimates=estimates, local=local, loo_rms=loo, whiteness=report, starts=runs, notes=notes,
                    seconds=time.perf_counter() - t0, effect_objects=effects)


def _scaled_pinv(J: np.ndarray, rcond: float = 1e-8) -> tuple[np.ndarray, np.ndarray]:
    """(J'J)^-1 J' through the SVD of the column-scaled J, weak directions dropped; and the
    mask of columns that live in a weak direction."""
    scale = np.linalg.norm(J, axis=0)
    scale[scale == 0] = 1.0
    U, s, Vt = np.linalg.svd(J / scale, full_matrices=False)
    weak = s < rcond * (s[0] if s.size and s[0] > 0 else 1.0)
    inv = np.where(weak, 0.0, 1.0 / np.where(weak, 1.0, s))
    P = (Vt.T * inv) @ U.T / scale[:, None]
    bad = np.zeros(J.shape[1], dtype=bool)
    for j in np.flatnonzero(weak):
        bad |= np.abs(Vt[j]) > 0.1
    return P, bad


def noise_aware_estimates(fit: FitResult, groups: np.ndarray, mask: np.ndarray, noise: NoiseFit,
                          bounds: Mapping[str, tuple[float, float]] | None = None) -> dict[str, Estimate]:
    """Intervals from the sandwich covariance under the AR(1) noise model, clipped to the
    parameters' ``bounds`` (a penetration e >= 0 has no negative end)."""
    bounds = dict(bounds or {})
    names = fit.names
    if not names:
        return {}
    if fit.jacobian is None:          # an experiment with its own solver: its own intervals
        return dict(fit.parameters)
    J = np.asarray(fit.jacobian, dtype=float)
    rows = np.flatnonzero(mask)
    Jm = J[rows]
    P, bad = _scaled_pinv(Jm)
    n, k = Jm.shape
    sigma2 = noise.sigma ** 2 * (n / max(n - k, 1) if not noise.sigma_known else 1.0)
    # P Sigma P' with Sigma block-diagonal over the series
    cov = np.zeros((k, k))
    pos = {int(r): i for i, r in enumerate(rows)}
    for ix in series(groups, mask):
        cols = [pos[int(i)] for i in ix]
        Pg = P[:, cols]
        R = ar1_block(len(cols), noise.rho) if noise.rho > 0 else np.eye(len(cols))
        cov += Pg @ R @ Pg.T
    cov *= sigma2
    q95 = norm_ppf(0.975) if noise.sigma_known else t_ppf(0.975, max(n - k, 1))
    q90 = norm_ppf(0.95) if noise.sigma_known else t_ppf(0.95, max(n - k, 1))
    out = {}
    for i, name in enumerate(names):
        old = fit.parameters[name]
        se = math.sqrt(cov[i, i]) if cov[i, i] >= 0 and not bad[i] else math.inf
        ok = old.identifiable and math.isfinite(se)
        if not ok:
            se = math.inf
        v = old.value
        lo, hi = bounds.get(name, (-math.inf, math.inf))
        clip = lambda a, b: (max(a, lo), min(b, hi))  # noqa: E731
        out[name] = Estimate(value=v, stderr=se, ci90=clip(v - q90 * se, v + q90 * se),
                             ci95=clip(v - q95 * se, v + q95 * se), unit=old.unit, identifiable=ok,
                             at_bound=old.at_bound)
    return out


def leverages(J: np.ndarray, used: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(h, judgeable): h_ii of the fit's rows (``used``) from the SVD of those rows truncated at their
    rank, and for the other rows whether they lie in the fitted rows' row space (a row outside it belongs
    to a point that alone would determine a parameter: the fit cannot judge it)."""
    h = np.zeros(J.shape[0])
    judgeable = np.ones(J.shape[0], dtype=bool)
    if not J.shape[1] or not used.any():
        return h, judgeable
    u, s, vt = np.linalg.svd(J[used], full_matrices=False)
    rank = int(np.sum(s > s[0] * 1e-10)) if s.size and s[0] > 0 else 0
    h[used] = np.sum(u[:, :rank] ** 2, axis=1)
    if np.any(~used):
        j = J[~used]
        off = np.linalg.norm(j - (j @ vt[:rank].T) @ vt[:rank], axis=1)
        judgeable[~used] = off <= 1e-8 * np.maximum(np.linalg.norm(j, axis=1), 1e-300)
    return h, judgeable


def loo_rms(J: np.ndarray | None, r: np.ndarray, groups: np.ndarray, mask: np.ndarray,
            is_local: Sequence[bool], owner: Sequence[Any]) -> float | None:
    """Root-mean-square leave-one-series-out prediction error, linearized at the fit.

    Parameters local to a series are refitted on the left-out series itself; the
    global ones come from the other series.  With the local columns projected out
    of each series (M_g = I - B_g B_g^+) the deleted residuals of series g are
    (I - H_gg)^-1 M_g r_g, H_gg = A_g (A'A)^-1 A_g' (the classical group-deletion
    formula, exact for a linear model).  An experiment of one series (the photocells of one
    run) has no series to leave out: then each component is left out in turn (PRESS,
    r_i / (1 - h_ii)).
    """
    if J is None:
        return None
    J = np.asarray(J, dtype=float)
    r = np.asarray(r, dtype=float)
    parts = series(groups, mask)
    if len(parts) == 1 and not any(is_local):
        ix = parts[0]
        used = np.zeros(J.shape[0], dtype=bool)
        used[ix] = True
        h = leverages(J, used)[0][ix]          # at the rank of J (a confounded pair counts once)
        e = r[ix] / np.clip(1.0 - h, 1e-9, None)
        return math.sqrt(float(e @ e) / ix.size) if ix.size else None
    glob = [j for j in range(J.shape[1]) if not is_local[j]]
    reduced = []
    for ix in series(groups, mask):
        Jg = J[ix]
        loc = [j for j in range(J.shape[1]) if is_local[j] and owner[j] == groups[ix[0]]]
        rg, Ag = r[ix], Jg[:, glob]
        if loc:
            B = Jg[:, loc]
            Bp = np.linalg.pinv(B)
            rg = rg - B @ (Bp @ rg)
            Ag = Ag - B @ (Bp @ Ag)
        reduced.append((rg, Ag))
    if not reduced:
        return None
    press, n = 0.0, 0
    if glob:
        A = sum(Ag.T @ Ag for _, Ag in reduced)
        Ainv = np.linalg.pinv(A)
    for rg, Ag in reduced:
        n += rg.size
        if glob:
            H = Ag @ Ainv @ Ag.T
            try:
                e = np.linalg.solve(np.eye(rg.size) - H, rg)
            except np.linalg.LinAlgError:
                e = np.linalg.lstsq(np.eye(rg.size) - H, rg, rcond=None)[0]
        else:
            e = rg
        press += float(e @ e)
    return math.sqrt(press / n) if n else None
