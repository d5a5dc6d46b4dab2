"""Suspicious effects: effects that fit well but look like a stand-in for something else.

An effect outside the library (a head wind, a rotated survey frame) can be mimicked by one
library effect or a stack of them: the residuals end up white, yet the fitted values say that
the physics is not what the effects describe.  After the ladder the final model is checked:

- ``physical_range`` (every added effect): each parameter that declares a physical range
  (``Effect.physical``, or the experiment's :meth:`~.experiment.Experiment.physical_range`:
  a drag crisis within the speeds the run covers) must not lie outside it beyond its uncertainty
  (the whole 95 % interval outside), and its 95 % interval must not reach a bound of its fitted range other than its null value (a value the fit pushes
  to the end of what it may take is not pinned down by the data: it stands in for something
  the effect does not describe);
- ``leave_one_out`` (two or more effects, several series): each series (run, load step) left
  out in turn is predicted by the model fitted to the others (linearized, the group deletion of
  :func:`.model_fit.loo_rms`); its deleted residuals e_g against their covariance under the
  noise model, C_g = sigma^2 (R_g + A_g (A'A - A_g'A_g)^-1 A_g') (R_g the series' AR(1)
  correlation), give T_g = e_g' C_g^-1 e_g, chi-square with n_g - (local parameters) degrees of
  freedom for a right model; the stack fails when the smallest p-value is below
  alpha / (number of series) (Bonferroni);
- ``split`` (every added effect, where the experiment declares two halves of its data in which the
  effect's parameters must be the same, :meth:`~.experiment.Experiment.split_halves`: the first and
  second half of a recording): the final model is fitted to each half alone, and the difference of the effect's parameters is judged against its covariance,
  d' (C_1 + C_2)^-1 d, chi-square with as many degrees of freedom as the effect has parameters
  identifiable in both halves; it fails when p < alpha / (number of effects).  A wrong control point
  that drifts during the recording (a leaning post) is fitted by a constant offset over the whole
  recording, but not by the same offset in both halves.

- ``feature_trend`` (every final model, with or without effects): the final residuals regressed on
  each of the experiment's own features (:func:`.structure.feature_trends`: a quadratic in the
  feature, beyond what the model's parameters take up, under the model's AR(1) noise, by an F test
  that does not use the declared sigma); it fails when the smallest p-value is below
  alpha / (number of features tested) (Bonferroni).  An effect outside the library that a library
  effect nearly reproduces (a head wind taken up by a Reynolds-dependent drag) leaves residuals
  too small for the tests of :mod:`.whiteness` yet still following speed or arc length.

A failing check does not remove anything from the ladder: the diagnosis reports the effects it
found and sets ``unexplained`` with a reason naming the effect and the check.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..fitting.distributions import chi2_sf
from .whiteness import ar1_block, series


@dataclass(frozen=True)
class Suspicion:
    """One failed check of the final model: the effect it concerns ("" for the model as a whole), the
    check and why."""

    effect: str
    check: str        # "physical_range", "leave_one_out", "split" or "feature_trend"
    reason: str

    def to_dict(self) -> dict:
        return {"effect": self.effect, "check": self.check, "reason": self.reason}


def range_suspicions(experiment, model, effects: Sequence) -> list[Suspicion]:
    """The ``physical_range`` check of every effect in ``effects`` (the final model's)."""
    out = []
    bounds = {p.name: (p.lower, p.upper) for p in experiment.parameters(effects)}
    unit = {p.name: p.unit for p in experiment.parameters(effects)}
    for effect in effects:
        null = effect.null
        for name, est in model.global_estimates().items():
            if not effect.owns(name):
                continue
            base = name.split("[", 1)[0]
            physical = experiment.physical_range(effect, base, model.values)
            if physical is None:
                continue
            lo, hi = physical
            u = f" {unit.get(name, '')}" if unit.get(name) else ""
            v = est.value
            c_lo, c_hi = est.ci95
            if c_hi < lo or c_lo > hi:       # outside beyond its uncertainty: the whole interval
                out.append(Suspicion(effect.id, "physical_range",
                                     f"{effect.id}: {name} = {v:.4g}{u} (95 % interval [{c_lo:.4g}, {c_hi:.4g}]{u}) "
                                     f"lies outside its physical range [{lo:.4g}, {hi:.4g}]{u}"))
                continue
            f_lo, f_hi = bounds.get(name, (-math.inf, math.inf))
            n0 = null.get(base)
            ends = [b for b in (f_lo, f_hi) if math.isfinite(b) and b != n0]
            tol = 1e-9 * max(abs(f_lo) if math.isfinite(f_lo) else 0.0, abs(f_hi) if math.isfinite(f_hi) else 0.0, 1.0)
            hit = [b for b in ends if (b == f_lo and c_lo <= b + tol) or (b == f_hi and c_hi >= b - tol)]
            if hit or not est.identifiable:
                where = f"its 95 % interval [{c_lo:.4g}, {c_hi:.4g}]{u} reaches the bound {hit[0]:.4g}{u}" if hit \
                    else "it is not identifiable"
                out.append(Suspicion(effect.id, "physical_range",
                                     f"{effect.id}: {name} = {v:.4g}{u} is pushed to the end of its range "
                                     f"[{f_lo:.4g}, {f_hi:.4g}]{u} ({where}): the data do not pin it inside, "
                                     "the effect stands in for something it does not describe"))
    return out


def loo_statistics(model, groups: np.ndarray) -> list[tuple[object, float, int]]:
    """Per series (label, T_g, degrees of freedom) of the module docstring's leave-one-out test;
    [] when the fit has no Jacobian or fewer than two series."""
    J = model.fit.jacobian
    if J is None:
        return []
    J = np.asarray(J, dtype=float)
    r = np.asarray(model.residuals, dtype=float)
    mask = model.mask
    parts = series(groups, mask)
    if len(parts) < 2:
        return []
    names = list(model.fit.names)
    local = model.local
    glob = [j for j, n in enumerate(names) if n not in local]
    sigma, rho = model.noise.sigma, model.noise.rho
    reduced = []
    for ix in parts:
        Jg = J[ix]
        loc = [j for j, n in enumerate(names) if n in local and local[n] == groups[ix[0]]]
        rg, Ag = r[ix], Jg[:, glob]
        R = ar1_block(ix.size, rho) if rho > 0 else np.eye(ix.size)
        k_loc = 0
        if loc:
            B = Jg[:, loc]
            M = np.eye(ix.size) - B @ np.linalg.pinv(B)
            rg, Ag, R = M @ rg, M @ Ag, M @ R @ M
            k_loc = int(np.linalg.matrix_rank(B))
        reduced.append((groups[ix[0]], rg, Ag, R, k_loc))
    A = sum(Ag.T @ Ag for _, _, Ag, _, _ in reduced)
    out = []
    for label, rg, Ag, R, k_loc in reduced:
        dof = rg.size - k_loc
        if dof <= 0:
            continue
        Aout = np.linalg.pinv(A - Ag.T @ Ag)
        H = Ag @ np.linalg.pinv(A) @ Ag.T
        try:
            e = np.linalg.solve(np.eye(rg.size) - H, rg)
        except np.linalg.LinAlgError:
            e = np.linalg.lstsq(np.eye(rg.size) - H, rg, rcond=None)[0]
        C = sigma ** 2 * (R + Ag @ Aout @ Ag.T)
        T = float(e @ np.linalg.pinv(C, rcond=1e-10, hermitian=True) @ e)
        out.append((label, T, dof))
    return out


def loo_suspicions(experiment, model, effects: Sequence, alpha: float) -> list[Suspicion]:
    """The ``leave_one_out`` check of a stack (two or more effects)."""
    if len(effects) < 2:
        return []
    stats = loo_statistics(model, np.asarray(experiment.groups))
    if len(stats) < 2:
        return []
    ps = [(chi2_sf(T, dof), label, T, dof) for label, T, dof in stats]
    p, label, T, dof = min(ps, key=lambda t: t[0])
    limit = alpha / len(ps)
    if p >= limit:
        return []
    ids = ", ".join(e.id for e in effects)
    return [Suspicion(effects[-1].id, "leave_one_out",
                      f"the stack {ids} does not predict {experiment.group_label(label)} when fitted to the other "
                      f"{len(ps) - 1}: its deleted residuals give chi^2 = {T:.1f} on {dof} degrees of freedom "
                      f"(p = {p:.2g} < alpha / {len(ps)} = {limit:.2g}); the effects together mimic something "
                      "that differs from series to series")]


def split_suspicions(experiment, model, effects: Sequence, alpha: float) -> list[Suspicion]:
    """The ``split`` check of every effect in ``effects`` (the final model's)."""
    halves = experiment.split_halves()
    if halves is None or not effects:
        return []
    from .model_fit import evaluate_model

    what, *parts = halves
    fits = []
    for part in parts:
        # the outliers the diagnosis left out stay out (a part's ``parent_index``: its components among
        # the experiment's); a gross error in one half would otherwise pull that half's parameters apart
        index = getattr(part, "parent_index", None)
        weights = None if index is None else np.asarray(model.mask, dtype=float)[np.asarray(index)]
        try:
            fits.append(evaluate_model(part, effects, starts=[model.values], weights=weights))
        except Exception:        # a half that cannot be fitted alone gives no evidence either way
            return []
    if any(f.choices != model.choices for f in fits):
        return []                # the halves chose other points: their parameters are not comparable
    out = []
    limit = alpha / len(effects)
    for effect in effects:
        names = [n for n in model.global_estimates() if effect.owns(n)
                 and all(n in f.estimates and f.estimates[n].identifiable for f in fits)]
        if not names:
            continue
        d = np.array([fits[0].estimates[n].value - fits[1].estimates[n].value for n in names])
        C = sum(_covariance(f, names) for f in fits)
        w, V = np.linalg.eigh(0.5 * (C + C.T))
        keep = w > 1e-12 * max(float(w.max()), 1e-300)
        if not keep.any():
            continue
        z = V[:, keep].T @ d
        T = float(np.sum(z * z / w[keep]))
        dof = int(keep.sum())
        p = chi2_sf(T, dof)
        if p >= limit:
            continue
        a = ", ".join(f"{n} = {fits[0].estimates[n].value:.4g} / {fits[1].estimates[n].value:.4g}" for n in names)
        out.append(Suspicion(effect.id, "split",
                             f"{effect.id} is not the same in {what}: {a} (chi^2 = {T:.1f} on {dof} degrees of "
                             f"freedom, p = {p:.2g} < {limit:.2g}); it stands in for something that changes "
                             "during the measurement"))
    return out


def _covariance(model, names) -> np.ndarray:
    """The noise-aware standard errors of ``names`` with the fit's correlations between them."""
    se = np.array([model.estimates[n].stderr for n in names])
    order = list(model.fit.names)
    C = np.asarray(model.fit.covariance, dtype=float)
    if all(n in order for n in names) and C.shape == (len(order), len(order)):
        ix = [order.index(n) for n in names]
        sub = C[np.ix_(ix, ix)]
        d = np.sqrt(np.abs(np.diag(sub)))
        if np.all(d > 0) and np.all(np.isfinite(sub)):
            return sub / np.outer(d, d) * np.outer(se, se)
    return np.diag(se ** 2)


def trend_suspicions(experiment, model, alpha: float, trends=None) -> list[Suspicion]:
    """The ``feature_trend`` check of the final model (``trends``: its
    :func:`.structure.feature_trends` when already computed; none: no feature to judge)."""
    from .structure import feature_trends

    trends = feature_trends(experiment, model) if trends is None else trends
    if not trends:
        return []
    limit = alpha / len(trends)
    t = trends[0]
    if not t.p < limit:
        return []
    return [Suspicion("", "feature_trend",
                      f"the remaining error {t.trend} with {t.feature} ({100 * t.share:.0f} % of it; F = {t.F:.1f} "
                      f"on {t.dfn} and {t.dfd} degrees of freedom, p = {t.p:.2g} < alpha / {len(trends)} = "
                      f"{limit:.2g}): {model.label} leaves a trend in {t.feature} that the noise does not explain")]
