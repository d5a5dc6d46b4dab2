"""Ranking the candidate effects: refit the current model plus each effect and score it.

Every candidate is fitted from several starts that begin at the current fit
(the current model's values, the effect's parameters at their own starts and
at the effect's further starts); disagreeing starts are reported.  Scores:

- the drop in error (rms, in the units of the measurement);
- ΔAIC and ΔBIC against the current model (likelihoods under the AR(1) noise
  model of :mod:`.whiteness`, maximized over its coefficient);
- the likelihood-ratio statistic LR = 2 (l1 - l0) and its p-value.  A null
  value on a bound (penetration e = 0 with e >= 0) makes the asymptotic
  distribution of LR a chi-bar-squared mixture (Self and Liang 1987): with kb
  parameters on their bound and ki inside, sum_j C(kb, j) 2^-kb chi2(ki + j)
  (chi2(0) a point mass at 0), i.e. 0.5 chi2(0) + 0.5 chi2(1) for one.  The
  binomial weights are exact for orthogonal boundary parameters.  The
  parametric bootstrap (:func:`bootstrap_p_value`: simulate the current model
  with its fitted noise, refit both models, count LR* >= LR) is the check and
  the choice when the mixture does not hold (nuisance parameters undefined
  under the null);
- the leave-one-series-out prediction error (linearized, :func:`.model_fit.loo_rms`).

Three kinds of effect need other p-values:

- parameters *undefined under the null* (``Effect.undefined_at_null``: the
  critical speed of a drag crisis whose drop is 0): LR is a maximum over them
  (Davies 1987) and the mixture is only a lower bound of p; the p-value comes
  from the parametric bootstrap of the linearized model over a grid of the
  undefined parameters (:mod:`.nuisance`), or from the full bootstrap when asked;
- a *discrete choice* (the control point an effect names, ``extra["alternatives"]``
  of the fit): LR is a maximum over the alternatives; the p-value is the mixture's
  times their number (Bonferroni, conservative);
- a *restriction* (``Effect.constrains``: DLT parameters smoothed over time, fewer
  effective parameters than the current model): LR = 2 (l_current - l_restricted)
  is the reversed test, chi-square with the number of parameters saved, and its p
  is large when the data agree with the restriction.  A restriction is decisive
  when it lowers AIC by more than CONSTRAINT_AIC (Burnham and Anderson: essentially
  no support left for the larger model); a small reversed p is reported as a note
  (the restriction predicts better but leaves a small systematic misfit).

Indexed copies of an effect parameter (``k1[cam1]``, ``k1[cam2]``) are counted by
the number of parameters the effect added.

Not "found" but *confounded*: an effect whose parameter has a flat profile
likelihood or is not identifiable, or trades off against another parameter
(|correlation| >= TRADE_OFF) while its estimate lies within TRADE_OFF_WALD standard errors
of its null value (the interval accounts for the correlation: an effect 12 standard
errors from its null is pinned down whatever it correlates with); and pairs of effects whose ΔAIC lie within
CONFOUND_AIC of each other while they change the residuals in the same way
(cosine of their residual changes >= CONFOUND_COSINE).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from ..cases.json_values import json_value
from ..fitting.distributions import chi2_ppf, chi2_sf
from .chi_bar_squared import mixture_p_value
from .effect import Effect
from .model_fit import ModelFit, ModelFitError, estimate_json, evaluate_model
from .nuisance import nuisance_p_value
from .whiteness import draw_noise, fit_noise, lr_scale

TRADE_OFF = 0.99          # |correlation| of an effect parameter with another one: confounded
TRADE_OFF_NOTE = 0.95     # ... reported as a note
CONFOUND_AIC = 1.0
CONFOUND_COSINE = 0.9
PROFILE_POINTS = 6
PROFILE_WALD = 6.0        # profiles are computed when |value - null| / stderr is below this (or stderr is inf)
PROFILE_LIMIT = chi2_ppf(0.95, 1)   # 3.84
TRADE_OFF_WALD = PROFILE_WALD   # ... unless the parameter lies this many standard errors from its null
CONSTRAINT_AIC = 10.0     # a restriction must lower AIC by more than this to be added


def lr_statistic(null: ModelFit, alt: ModelFit) -> float:
    """2 (l_alt - l_null), clipped at 0 (a nested alternative cannot fit worse at its optimum); with sigma
    estimated times (n - k_alt) / n (:func:`~analysis.diagnosis.whiteness.lr_scale`: the F test's scale)."""
    return max(0.0, 2.0 * (alt.loglik - null.loglik)) * lr_scale(alt.n, alt.n_parameters, alt.noise.sigma_known)


@dataclass
class Profile:
    """Profile likelihood of one parameter: 2 (l_best - l(value)) along a grid."""

    name: str
    values: np.ndarray
    delta: np.ndarray          # nan where the refit failed
    best: float

    @property
    def flat(self) -> bool:
        """True when the profile stays below chi2_1(0.95) = 3.84 over the whole grid."""
        d = self.delta[np.isfinite(self.delta)]
        return bool(d.size >= 2 and np.all(d < PROFILE_LIMIT))

    def to_json(self) -> dict:
        return {"values": [float(v) for v in self.values],
                "delta": json_value(self.delta),
                "flat": self.flat}


@dataclass
class EffectScore:
    """One row of the ranking: the current model plus ``effect``."""

    effect: Effect
    model: ModelFit
    delta_rms: float
    delta_aic: float
    delta_bic: float
    lr: float
    p_value: float
    p_method: str
    notes: list[str] = field(default_factory=list)
    confounded: list[str] = field(default_factory=list)   # why this effect is not "found"
    paired: list[str] = field(default_factory=list)       # effects that explain the same residuals (pairs)
    profiles: dict[str, Profile] = field(default_factory=dict)
    bootstrap: dict | None = None
    chain: list[Effect] = field(default_factory=list)   # the effects of ``model`` in order

    @property
    def id(self) -> str:
        return self.effect.id

    @property
    def rms(self) -> float:
        return self.model.rms

    @property
    def parameters(self):
        return {k: v for k, v in self.model.estimates.items() if self.effect.owns(k)}

    @property
    def choice(self) -> str | None:
        """What the effect names (a control point id), when its fit made a discrete choice."""
        return self.model.choices.get(self.id)

    @property
    def label(self) -> str:
        return self.id if self.choice is None else f"{self.id}({self.choice})"

    def to_json(self) -> dict:
        out = {"effect": self.id, "rms": json_value(self.rms), "delta_aic": json_value(self.delta_aic),
               "p_value": json_value(self.p_value),
               "parameters": {k: estimate_json(v) for k, v in self.parameters.items()}}
        if self.choice is not None:
            out["choice"] = self.choice
        return {**out,
                "delta_bic": json_value(self.delta_bic), "lr_statistic": json_value(self.lr),
                "p_value_method": self.p_method, "loo_rms": json_value(self.model.loo_rms),
                "consistent_with_noise": self.model.consistent, "confounded": list(self.confounded),
                "notes": list(self.notes + self.model.notes),
                "profiles": {k: p.to_json() for k, p in self.profiles.items()}}


@dataclass
class Skipped:
    effect: str
    reason: str
    kind: str          # "not applicable", "failed", "excluded"

    def to_json(self) -> dict:
        return {"effect": self.effect, "kind": self.kind, "reason": self.reason}


@dataclass
class ConfoundedPair:
    effects: tuple[str, str]
    delta_aic: tuple[float, float]
    cosine: float
    suggestion: str
    separation: dict | None = None   # the measurement that tells them apart, with numbers (:mod:`.separation`)
    rows: tuple = field(default=(), repr=False, compare=False)   # the two EffectScore rows

    @property
    def measurement(self) -> str:
        """The separating measurement in words and numbers (the qualitative hint when none was derived)."""
        return self.separation["text"] if self.separation else self.suggestion

    def to_json(self) -> dict:
        out = {"effects": list(self.effects), "delta_aic": list(self.delta_aic), "cosine": self.cosine,
               "suggestion": self.suggestion}
        if self.separation:
            out["separation"] = {k: v for k, v in self.separation.items() if k != "curves"}
        return json_value(out)


@dataclass
class Ranking:
    """Candidates scored against ``current``, best (lowest ΔAIC) first."""

    current: ModelFit
    rows: list[EffectScore]
    skipped: list[Skipped]
    pairs: list[ConfoundedPair]
    alpha: float
    sigma: float | None = None      # noise level the rms column is compared with

    @property
    def threshold(self) -> float:
        """Per-effect significance level: alpha / number of ranked effects (Bonferroni)."""
        return self.alpha / max(len(self.rows), 1)

    def significant(self, row: EffectScore) -> bool:
        if row.effect.constrains:   # a restriction that AIC clearly prefers
            return row.delta_aic < -CONSTRAINT_AIC
        return row.p_value < self.threshold and row.delta_aic < 0

    def __getitem__(self, i):
        return self.rows[i]

    def __len__(self):
        return len(self.rows)

    def __iter__(self):
        return iter(self.rows)

    def ids(self) -> list[str]:
        return [r.id for r in self.rows]

    def to_json(self) -> list[dict]:
        return [r.to_json() for r in self.rows]

    def table(self) -> str:
        from .tables import ranking_table
        return ranking_table(self, self.sigma)

    def _repr_html_(self) -> str:
        from .tables import ranking_html
        return ranking_html(self, self.sigma)


def effect_starts(current: ModelFit, effect: Effect, experiment=None) -> list[dict]:
    """Starts of an effect fit: the current fit's values with the effect's parameters at each of
    their starts (``experiment.effect_starts``: starts that depend on the data)."""
    starts = (experiment.effect_starts(effect, current.values, list(current.effect_objects))
              if experiment is not None else effect.start_dicts())
    return [{**current.values, **s} for s in starts]


def copies(current: ModelFit, model: ModelFit, effect: Effect) -> int:
    """How many copies of the effect's parameters the fit added (one per camera for ``k1[cam]``),
    from the number of parameters it added."""
    k = len(effect.parameters)
    added = model.n_parameters - current.n_parameters
    if k == 0 or added <= k:
        return 1
    m = added / k
    return int(round(m)) if abs(m - round(m)) < 1e-9 else 1


def tested_parameters(current: ModelFit, model: ModelFit, effect: Effect) -> tuple[float, int]:
    """(interior, on their bound at the null) parameters the likelihood-ratio test is about: the
    effect's estimates in the fit (indexed copies ``k1[cam1]`` counted each) or, when the fit lists
    none, its declared parameters times :func:`copies`; parameters undefined under the null left out;
    the effective parameters the fit adds beyond the named ones (:func:`effective_surplus`) interior."""
    bound = effect.on_bound() if effect.null_values else {p.name: False for p in effect.parameters}
    owned = [n.split("[", 1)[0] for n in model.fit.parameters if effect.owns(n)]
    if not owned:
        owned = [p.name for p in effect.parameters] * copies(current, model, effect)
    owned = [n for n in owned if n not in effect.undefined_at_null]
    kb = sum(bool(bound.get(n, False)) for n in owned)
    return len(owned) - kb + effective_surplus(current, model, effect), kb


def effective_surplus(current: ModelFit, model: ModelFit, effect: Effect) -> float:
    """Effective parameters the effect's fit adds beyond the ones it names (0 for most effects).

    A fit may count parameters it does not list (``extra["n_parameters"]``): lens_distortion estimates
    each camera's distortion centre under a prior, counted by its effective parameters.  Those are fitted
    under the alternative as well, so the likelihood ratio grows with them: on 40 no-effect dlt
    recordings (white noise, sigma declared) it averaged 4.52 where the fits added 4.49 effective
    parameters, and chi-square with the 2 named ones put 32 % of them below p = 0.05; with the effective
    number the p-values are uniform (Kolmogorov-Smirnov p = 0.54; docs/diagnosis.md).  Counted as interior
    tested parameters."""
    named = sum(1 for n in model.fit.parameters if effect.owns(n))
    added = model.n_parameters - current.n_parameters
    return max(0.0, float(added) - float(named)) if named else 0.0


def score(current: ModelFit, model: ModelFit, effect: Effect, chain: Sequence[Effect] = ()) -> EffectScore:
    if effect.constrains:
        return _score_restriction(current, model, effect, chain)
    lr = lr_statistic(current, model)
    ki, kb = tested_parameters(current, model, effect)
    p = mixture_p_value(lr, ki, kb)
    surplus = effective_surplus(current, model, effect)
    how = ("chi-bar-squared mixture" if kb else "chi-square") if effect.null_values else \
        "chi-square (null values not declared)"
    if surplus:
        how += f", {surplus:.2g} effective parameters of the fit beyond those named counted as tested"
    if effect.undefined_at_null:
        how += f" (a lower bound: {', '.join(effect.undefined_at_null)} undefined under the null)"
    alternatives = int(model.fit.extra.get("alternatives", {}).get(effect.id, 1))
    if alternatives > 1:
        p, how = min(1.0, alternatives * p), how + f", Bonferroni over {alternatives} alternatives"
    return EffectScore(effect=effect, model=model, delta_rms=model.rms - current.rms,
                       delta_aic=model.aic - current.aic, delta_bic=model.bic - current.bic,
                       lr=lr, p_value=p, p_method=how, chain=list(chain))


def _score_restriction(current: ModelFit, model: ModelFit, effect: Effect, chain) -> EffectScore:
    """A restriction: LR = 2 (l_current - l_restricted), chi-square with the parameters saved."""
    lr = lr_statistic(model, current)
    saved = current.n_parameters - model.n_parameters
    p = float(chi2_sf(lr, saved)) if saved > 0 else 1.0
    how = (f"reversed likelihood-ratio test of the restriction ({saved:.1f} parameters fewer; a large p: "
           "the data agree with it)")
    row = EffectScore(effect=effect, model=model, delta_rms=model.rms - current.rms,
                      delta_aic=model.aic - current.aic, delta_bic=model.bic - current.bic,
                      lr=lr, p_value=p, p_method=how, chain=list(chain))
    if p < 0.01:
        row.notes.append(f"the unrestricted model fits better than chance allows (reversed LR p = {p:.2g}): the "
                         "restriction leaves a small systematic misfit (it is judged by AIC)")
    return row


def trade_offs(row: EffectScore) -> None:
    """Notes and confounding from correlations of the effect's parameters with the others."""
    fit = row.model.fit
    names = fit.names
    if len(names) < 2:
        return
    corr = fit.correlation
    local = row.model.local
    for name in [n for n in names if row.effect.owns(n)]:
        i = names.index(name)
        est = row.model.estimates.get(name)
        if est is not None and not est.identifiable:
            row.confounded.append(f"{name} is not identifiable from this data")
        pinned = _distance_from_null(row, name, est)
        for j, other in enumerate(names):
            if j == i or other in local or not np.isfinite(corr[i, j]):
                continue
            c = float(corr[i, j])
            if abs(c) >= TRADE_OFF and not pinned:
                row.confounded.append(f"{name} trades off against {other} (correlation {c:+.3f})")
            elif abs(c) >= TRADE_OFF:
                row.notes.append(f"{name} trades off against {other} (correlation {c:+.3f}) but is pinned down: "
                                 f"{pinned:.0f} standard errors from its null value")
            elif abs(c) >= TRADE_OFF_NOTE:
                row.notes.append(f"{name} correlates with {other} ({c:+.3f})")


def _distance_from_null(row: EffectScore, name: str, est) -> float:
    """|value - null| / standard error when that exceeds TRADE_OFF_WALD, else 0: a correlated
    parameter whose interval (the correlation taken into account) lies far from the null is
    pinned down by the data, the trade-off notwithstanding."""
    null = row.effect.null.get(name.split("[", 1)[0])
    if est is None or null is None or name.split("[", 1)[0] in row.effect.undefined_at_null:
        return 0.0
    if not (est.identifiable and math.isfinite(est.stderr) and est.stderr > 0):
        return 0.0
    z = abs(est.value - null) / est.stderr
    return z if z >= TRADE_OFF_WALD else 0.0


def profile(experiment, row: EffectScore, name: str, *, weights=None, correlated=True,
            points: int = PROFILE_POINTS) -> Profile:
    """Profile likelihood of effect parameter ``name``: refit the others with it held on a grid
    spanning +-5 standard errors (the parameter's bounds where the error is infinite) and its
    null value."""
    effects = row.chain
    est = row.model.estimates[name]
    p = next(q for q in row.effect.parameters if q.name == name)
    v, se = est.value, est.stderr
    if math.isfinite(se) and se > 0:
        lo, hi = v - 5 * se, v + 5 * se
    else:
        width = 10 * (abs(v) + abs(p.start) + 1e-12)
        lo, hi = v - width, v + width
    lo, hi = max(lo, p.lower), min(hi, p.upper)
    grid = np.linspace(lo, hi, points)
    null = row.effect.null.get(name)
    if null is not None and lo <= null <= hi:
        grid = np.unique(np.concatenate([grid, [null]]))
    groups = np.asarray(experiment.groups)
    delta = np.full(grid.size, np.nan)
    for i, g in enumerate(grid):
        try:
            fit = experiment.fit(effects, start=row.model.values, fixed={name: float(g)}, weights=weights)
            if not fit.converged:
                continue
            values = fit.extra.get("values", {**row.model.values, name: float(g)})
            r = fit.residuals if weights is None else experiment.residuals(values, effects)
            noise = fit_noise(r, groups, sigma=experiment.sigma, correlated=correlated, mask=row.model.mask)
            delta[i] = max(0.0, 2.0 * (row.model.loglik - noise.loglik))
        except Exception:
            continue
    return Profile(name=name, values=grid, delta=delta, best=v)


def rank_effects(experiment, current: ModelFit, current_effects: Sequence[Effect],
                 candidates: Sequence[Effect], *, weights=None, alpha: float = 0.01, correlated: bool = True,
                 p_value: str = "mixture", bootstrap: int = 199, profiles: str = "best",
                 seed: int = 0, progress: Callable[[str], None] | None = None) -> Ranking:
    """Fit ``current_effects`` + each candidate and rank them (see the module docstring)."""
    say = progress or (lambda message: None)
    current_ids = {e.id for e in current_effects}
    excluded = {x for e in current_effects for x in e.excludes}
    rows, skipped = [], []
    for i, effect in enumerate(candidates):
        if effect.id in current_ids:
            continue
        if effect.id in excluded or any(x in current_ids for x in effect.excludes):
            skipped.append(Skipped(effect.id, "describes the same physics as an effect already in the model",
                                   "excluded"))
            continue
        reason = experiment.applicable(effect)
        if reason:
            skipped.append(Skipped(effect.id, reason, "not applicable"))
            continue
        say(f"fitting {current.label} + {effect.id} ({i + 1}/{len(candidates)})")
        chain = list(current_effects) + [effect]
        try:
            model = evaluate_model(experiment, chain, starts=effect_starts(current, effect, experiment), weights=weights,
                                   correlated=correlated, alpha=alpha)
        except ModelFitError as exc:
            skipped.append(Skipped(effect.id, str(exc), "failed"))
            continue
        except Exception as exc:  # a user's effect that raises is reported by name; the rest goes on
            skipped.append(Skipped(effect.id, f"{type(exc).__name__}: {exc}", "failed"))
            continue
        row = score(current, model, effect, chain)
        trade_offs(row)
        rows.append(row)
    rows.sort(key=lambda r: (r.delta_aic, r.rms))
    ranking = Ranking(current=current, rows=rows, skipped=skipped, pairs=[], alpha=alpha,
                      sigma=experiment.sigma if experiment.sigma is not None else current.noise.sigma)

    if p_value == "bootstrap" and experiment.can_simulate:
        rng = np.random.default_rng(seed)
        for row in rows:
            if row.effect.constrains:
                row.notes.append("a restriction: its reversed likelihood-ratio test is not bootstrapped")
                continue
            say(f"bootstrap of the likelihood-ratio test for {row.id} ({bootstrap} draws)")
            p, draws = bootstrap_p_value(experiment, current, list(current_effects), row.effect, row.lr,
                                         n=bootstrap, rng=rng, correlated=correlated)
            row.bootstrap = {"p_value": p, "draws": len(draws), "mixture_p_value": row.p_value}
            row.p_value, row.p_method = p, f"parametric bootstrap ({len(draws)} draws)"
    elif p_value == "bootstrap":
        for row in rows:
            row.notes.append(f"{type(experiment).__name__} cannot simulate data: {row.p_method} p-value")
    if p_value != "bootstrap" or not experiment.can_simulate:
        rng = np.random.default_rng(seed)
        for row in rows:
            if row.effect.undefined_at_null and not row.effect.constrains:
                say(f"p-value of {row.id}: linearized parametric bootstrap over "
                    f"{', '.join(row.effect.undefined_at_null)}")
                nuisance_p_value(experiment, current, row, list(current_effects), rng=rng)

    # profiles decide "found or confounded": needed for a significant best effect (or all, if asked)
    best = [r for r in rows[:1] if ranking.significant(r)]
    targets = {"best": best, "all": rows, "none": []}.get(profiles, best)
    for row in targets:
        for name in row.effect.parameter_names:
            if name not in row.model.estimates or not _needs_profile(row, name):
                continue
            say(f"profile likelihood of {name} ({row.id})")
            try:
                prof = profile(experiment, row, name, weights=weights, correlated=correlated)
            except Exception as exc:
                row.notes.append(f"profile of {name} failed: {type(exc).__name__}: {exc}")
                continue
            row.profiles[name] = prof
            if prof.flat:
                row.confounded.append(f"{name} has a flat profile likelihood: the data do not pin it down")

    ranking.pairs = confounded_pairs(ranking, experiment)
    return ranking


def _needs_profile(row: EffectScore, name: str) -> bool:
    """A parameter far from its null value in units of a finite standard error has a curved
    profile (the quadratic approximation holds); only the others are profiled."""
    est = row.model.estimates[name]
    null = row.effect.null.get(name)
    if null is None or not (math.isfinite(est.stderr) and est.stderr > 0):
        return True
    return abs(est.value - null) / est.stderr < PROFILE_WALD


def confounded_pairs(ranking: Ranking, experiment=None) -> list[ConfoundedPair]:
    """Significant effects within CONFOUND_AIC of each other that change the residuals alike; with
    ``experiment``, each pair carries the measurement that separates them (:func:`.separation.separate`)."""
    from .separation import separate

    rows = [r for r in ranking.rows if ranking.significant(r) and not r.effect.constrains]
    base = ranking.current.residuals
    mask = ranking.current.mask
    out = []
    for i in range(len(rows)):
        for j in range(i + 1, len(rows)):
            a, b = rows[i], rows[j]
            if abs(a.delta_aic - b.delta_aic) > CONFOUND_AIC:
                continue
            da = (base - a.model.residuals)[mask]
            db = (base - b.model.residuals)[mask]
            na, nb = np.linalg.norm(da), np.linalg.norm(db)
            cos = float(da @ db / (na * nb)) if na > 0 and nb > 0 else 0.0
            if cos < CONFOUND_COSINE:
                continue
            sep = None
            if experiment is not None:
                try:
                    sep = separate(experiment, ranking.current, a, b, ranking.sigma)
                except Exception as exc:    # a failed extrapolation leaves the qualitative hint
                    sep = None
                    a.notes.append(f"the separating measurement could not be derived: {type(exc).__name__}: {exc}")
            out.append(ConfoundedPair((a.id, b.id), (a.delta_aic, b.delta_aic), cos,
                                      separation_hint(a.effect, b.effect), sep, (a, b)))
            for x, y in ((a, b), (b, a)):
                x.confounded.append(f"explains the same residuals as {y.id} (ΔAIC {x.delta_aic:.1f} vs "
                                    f"{y.delta_aic:.1f}, residual changes alike: cosine {cos:.2f})")
                x.paired.append(y.id)
    return out


def separation_hint(a: Effect, b: Effect) -> str:
    """What measurement would tell ``a`` and ``b`` apart (from their ``distinguish`` texts and signatures)."""
    parts = []
    for e in (a, b):
        if e.distinguish:
            parts.append(f"{e.id}: {e.distinguish}")
    if parts:
        return "; ".join(parts)
    if a.signature and b.signature and a.signature != b.signature:
        parts.append(f"measure where {a.signature} ({a.id}) and {b.signature} ({b.id}) vary independently")
    elif a.signature:
        parts.append(f"both show against {a.signature}: extend its range")
    return "; ".join(parts) or "a measurement over a wider range of conditions"


def bootstrap_p_value(experiment, current: ModelFit, current_effects: Sequence[Effect], effect: Effect,
                      lr_observed: float, *, n: int = 199, rng: np.random.Generator | None = None,
                      correlated: bool = True) -> tuple[float, list[float]]:
    """Parametric bootstrap of the likelihood-ratio test: data simulated from the current model
    with its fitted noise (sigma, rho); p = (1 + #{LR* >= LR}) / (1 + draws)."""
    rng = rng or np.random.default_rng(0)
    groups = np.asarray(experiment.groups)
    draws = []
    for _ in range(n):
        noise = draw_noise(groups, current.noise.sigma, current.noise.rho, rng)
        sim = experiment.simulate(current.values, list(current_effects), noise)
        sim.sigma = experiment.sigma       # the noise level the diagnosis uses (estimated when misdeclared)
        try:
            null = evaluate_model(sim, list(current_effects), starts=[current.values], correlated=correlated)
            alt = evaluate_model(sim, list(current_effects) + [effect], starts=effect_starts(null, effect, sim),
                                 correlated=correlated)
        except Exception:
            continue
        draws.append(lr_statistic(null, alt))
    if not draws:
        return float("nan"), []
    exceed = sum(d >= lr_observed for d in draws)
    return (1 + exceed) / (1 + len(draws)), draws
