"""The diagnosis loop: fit the base model, show where it fails, rank the effects, decide,
add, refit, and write down the error after each step (the ladder).

    experiment (from a case folder through the registry, or built by hand)
      -> base fit; outliers (isolated gross errors) left out and named
      -> [the user's --add effects, one rung each]
      -> rank every applicable library effect against the current model
      -> add the best one if the evidence is decisive (:mod:`.decision`); repeat
      -> final model: are its residuals consistent with noise?  Do its effects look like a
         stand-in for something else (:mod:`.suspicion`: physical ranges, leave-one-run-out)?
      -> :class:`~analysis.diagnosis.result.Diagnosis`

The engine knows no physics: everything physical comes from the experiment
and its effects (:mod:`.experiment`).
"""
from __future__ import annotations

import time
import warnings
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from ..cases.plausibility import ImplausibleData, PlausibilityWarning, base_misfit
from .decision import Step, beyond_model_error, next_step, verdict
from .detection import detection_limits
from .effect import Effect
from .experiment import Experiment
from .model_fit import ModelFit, evaluate_model, leverages
from .ranking import effect_starts, rank_effects
from .registry import effects_for, experiment_factory, get_effect
from .result import Diagnosis, Rung
from .structure import FeatureShare, feature_shares, feature_trends
from .suspicion import loo_suspicions, range_suspicions, split_suspicions, trend_suspicions
from .whiteness import above_white_part, check_declared_noise, find_outliers, robust_sigma

OUTLIER_THRESHOLD = 5.0   # noise standard deviations off a local fit through the neighbours
OUTLIER_PASSES = 3        # the ladder is run again (at most this often in all) when new outliers show
OUTLIER_SHARE = 0.05      # at most this share of the components is left out as outliers
OUTLIER_SHARE_UNORDERED = 0.01   # ... when a series has no order (no neighbours to judge a point by)
OUTLIER_FEW = 3           # ... but a few gross errors may always be left out (3 among 24 photocells: 12 %)


def load_experiment(case) -> Experiment:
    """The experiment of a case folder (or a loaded :class:`~analysis.cases.Case`)."""
    from ..cases import Case, load_case

    if not isinstance(case, Case):
        case = load_case(case)
    return experiment_factory(case.experiment)(case)


def resolve_effects(kind: str, effects: Sequence[str | Effect]) -> list[Effect]:
    out = []
    for e in effects:
        out.append(e if isinstance(e, Effect) else get_effect(str(e)))
    return out


def _outliers(experiment, residuals, groups, flagged) -> np.ndarray:
    """Isolated gross errors judged from the neighbours (no model needed).  More than
    OUTLIER_SHARE of the points (and more than OUTLIER_FEW) off their neighbours is structure,
    not outliers: then none are added."""
    ordered = getattr(experiment, "ordered", True)
    sigma = experiment.sigma or robust_sigma(residuals, groups, ~flagged, ordered=ordered)
    out = find_outliers(residuals, groups, sigma, threshold=OUTLIER_THRESHOLD, known=flagged, ordered=ordered)
    return out if out.sum() <= max(OUTLIER_FEW, _share(experiment) * out.size) else flagged


def _to_noise(experiment, residuals) -> tuple[np.ndarray, np.ndarray | None]:
    """Residuals of a base model with many local parameters scaled back to the noise, r / sqrt(1 - h)
    (:meth:`~analysis.diagnosis.experiment.Experiment.residual_share`; the residuals as they are when the
    experiment gives none), and the share."""
    share = getattr(experiment, "residual_share", lambda: None)()
    if share is None:
        return np.asarray(residuals, dtype=float), None
    return np.asarray(residuals, dtype=float) / np.sqrt(np.asarray(share, dtype=float)), share


def _declared_noise_check(experiment, model: ModelFit, groups, declared: float, alpha: float, mask=None):
    """:func:`~analysis.diagnosis.whiteness.check_declared_noise` of ``model``'s residuals scaled back to the
    noise (:func:`_to_noise`; the variance test then with no parameters subtracted)."""
    scaled, share = _to_noise(experiment, model.residuals)
    return check_declared_noise(scaled, groups, declared, mask=mask,
                                n_parameters=model.n_parameters if share is None else 0.0, alpha=alpha)


def _share(experiment) -> float:
    return OUTLIER_SHARE if getattr(experiment, "ordered", True) else OUTLIER_SHARE_UNORDERED


def _model_outliers(experiment, model: ModelFit, flagged, readmit=None) -> np.ndarray:
    """Gross errors judged against a model that fits the rest: |r_i| > OUTLIER_THRESHOLD
    sigma sqrt(1 - h_ii) (h the leverage of the fit).  Used only when the robust scale of
    the model's residuals (1.4826 MAD) is within 1.5 sigma, i.e. the model is not itself off.

    ``readmit``: points left out before (judged against their neighbours on the base model's misfit) or
    taken back before.  One of them out of the fit is taken back when this model passes within
    OUTLIER_THRESHOLD sigma of it (the spread of the model's prediction there, sigma^2 h_i, is not
    allowed for: a point the others predict poorly comes back only close to that prediction) and the fit
    could judge it (its Jacobian row lies in the fitted rows' row space); one in the fit stays in when
    within OUTLIER_THRESHOLD sigma sqrt(1 - h_ii)."""
    r = model.residuals
    sigma = experiment.sigma or model.noise.sigma
    used = ~flagged
    scale = 1.4826 * float(np.median(np.abs(r[used])))
    J = model.fit.jacobian
    if not scale <= 1.5 * sigma:
        return flagged
    spread = np.ones(r.size)   # var(r_i) / sigma^2 allowed for: 1 - h_ii in the fit, 1 outside it
    judgeable = ~used          # the points left out that the fit can judge
    if J is not None and np.asarray(J).shape[1]:   # without a Jacobian the leverage is taken as 0
        J = np.asarray(J, dtype=float)
        if np.any(~used):
            # the fit's Jacobian carries its weights: the rows left out are zero there, so they are
            # evaluated again without weights (if that fails, no point is taken back)
            J = J.copy()
            try:
                J[~used] = np.asarray(experiment.jacobian(model.values, model.effect_objects, model.fit.names,
                                                          r0=r), dtype=float)[~used]
            except (ValueError, ArithmeticError, RuntimeError):
                judgeable = np.zeros(r.size, dtype=bool)
        h, in_space = leverages(J, used)
        spread[used] = 1.0 - h[used]
        judgeable &= in_space
    z = np.abs(r) / (sigma * np.sqrt(np.clip(spread, 1e-6, None)))
    out = flagged | (z > OUTLIER_THRESHOLD)
    if readmit is not None:
        readmit = np.asarray(readmit, dtype=bool)
        out &= ~(readmit & (z <= OUTLIER_THRESHOLD) & (judgeable | used))
    return out if out.sum() <= max(OUTLIER_FEW, _share(experiment) * r.size) else flagged


def _ladder(experiment, added_by_user, pool, flagged, *, auto, max_effects, rank_options, options, say,
            base: ModelFit | None = None):
    """Base fit (unless given), the user's effects, then rank-and-add until nothing decisive is left."""
    weights = None if not flagged.any() else (~flagged).astype(float)
    if base is None:
        say(f"fitting the base model of {experiment.describe()}")
        base = evaluate_model(experiment, [], weights=weights, **options)
    rungs = [Rung(model=base, added=None, how="base", effects=[])]
    current_effects: list[Effect] = []
    for e in added_by_user:
        say(f"adding {e.id} (asked for)")
        current_effects = current_effects + [e]
        model = evaluate_model(experiment, current_effects, starts=effect_starts(rungs[-1].model, e, experiment),
                               weights=weights, **options)
        rungs.append(Rung(model=model, added=e.id, how="user", effects=list(current_effects)))

    rankings, steps, auto_added = [], [], []
    stopped_confounded = False
    for _ in range(max_effects + 1):
        current = rungs[-1].model
        ranking = rank_effects(experiment, current, current_effects, pool, weights=weights, progress=say,
                               **rank_options, **options)
        rankings.append(ranking)
        step = next_step(ranking)
        if step.add is not None and auto:
            row = next(r for r in ranking.rows if r.id == step.add)
            why = beyond_model_error(experiment, rungs[0].model, current, row, current_effects)
            if why:
                step = Step(None, why)
        steps.append(step)
        rungs[-1].ranking = ranking
        if not auto or step.add is None or len(auto_added) >= max_effects:
            stopped_confounded = step.confounded
            break
        row = next(r for r in ranking.rows if r.id == step.add)
        current_effects = list(row.chain)
        auto_added.append(row.id)
        say(f"adding {row.id}: rms {current.rms:.4g} -> {row.rms:.4g} {experiment.unit}")
        rung = Rung(model=row.model, added=row.id, how="auto", effects=list(current_effects))
        for other in step.alternatives:     # the confounded partner: the ladder shows it too
            alt = next(r for r in ranking.rows if r.id == other)
            rung.alternatives.append(Rung(model=alt.model, added=alt.id, how="alternative", effects=list(alt.chain)))
        rungs.append(rung)
    return rungs, rankings, steps, auto_added, stopped_confounded


def _check_base_misfit(experiment, base: ModelFit) -> None:
    """Before the long ranking: a base rms far above the declared noise suggests a unit mistake
    (a warning naming the column); a misfit as large as the data themselves stops the diagnosis."""
    misfit = base_misfit(experiment.kind, base.rms, experiment.sigma, getattr(experiment, "data", None),
                         source=experiment.source)
    if misfit is None:
        return
    if misfit.hopeless:
        raise ImplausibleData(misfit.message)
    warnings.warn(misfit.message, PlausibilityWarning, stacklevel=3)


def diagnose(target, *, add: Sequence[str | Effect] = (), candidates: Sequence[str | Effect] | None = None,
             auto: bool = True, alpha: float = 0.01, max_effects: int = 3, p_value: str = "mixture",
             bootstrap: int = 199, profiles: str = "best", correlated_noise: bool = True,
             outliers: bool = True, feature_trend: bool = False, seed: int = 0,
             progress: Callable[[str], None] | None = None, check_noise: bool = True) -> Diagnosis:
    """Diagnose a case folder, a loaded case or an :class:`Experiment`.

    ``add``: effects the user adds first (ids or objects), in order.  ``candidates``:
    the effects to rank (default: every registered effect of the experiment's kind).
    ``auto``: add decisive effects one after the other (at most ``max_effects``);
    False ranks once and adds nothing.  ``p_value``: "mixture" (chi-bar-squared) or
    "bootstrap" (parametric, ``bootstrap`` draws).  ``profiles``: profile likelihoods
    for the "best" effect of each ranking when it is significant, "all" or "none".  ``correlated_noise``:
    allow AR(1) noise within each series.  ``outliers``: leave isolated gross errors out.
    ``feature_trend``: a final model whose residuals still follow one of the experiment's features
    (:func:`.suspicion.trend_suspicions`) is ``unexplained`` (off by default, docs/diagnosis.md).
    ``check_noise``: judge a declared sigma against the base model's residuals (False: take it as
    declared).  A declared sigma set aside on the base model's residuals is judged again on the final
    model's; when the effects found leave residuals that agree with it (white part and variance: the base
    misfit was rough, not the noise larger), the diagnosis is run again with the declared sigma.
    """
    if p_value not in ("mixture", "bootstrap"):
        raise ValueError(f"p_value must be 'mixture' or 'bootstrap', got {p_value!r}")
    if not 0 < alpha < 1:
        raise ValueError(f"alpha must lie in (0, 1), got {alpha}")
    say = progress or (lambda message: None)
    t0 = time.perf_counter()
    experiment = target if isinstance(target, Experiment) else load_experiment(target)
    kind = experiment.kind
    added_by_user = resolve_effects(kind, add)
    for e in added_by_user:
        reason = experiment.applicable(e)
        if reason:
            raise ValueError(f"--add {e.id}: {reason}")
    if len({e.id for e in added_by_user}) != len(added_by_user):
        raise ValueError(f"an effect is added twice: {[e.id for e in added_by_user]}")
    pool = effects_for(kind) if candidates is None else resolve_effects(kind, candidates)
    options = dict(alpha=alpha, correlated=correlated_noise)

    groups = np.asarray(experiment.groups)
    flagged = np.zeros(groups.size, dtype=bool)
    say(f"fitting the base model of {experiment.describe()}")
    base = evaluate_model(experiment, [], **options)
    _check_base_misfit(experiment, base)
    noise_check = None
    declared_experiment = experiment
    if check_noise and experiment.sigma is not None and getattr(experiment, "ordered", True):
        # a declared noise level that is too low makes every effect look significant: judged first,
        # without a model (the white part of the residuals), and the diagnosis then estimates sigma
        noise_check = _declared_noise_check(experiment, base, groups, experiment.sigma, alpha)
        if noise_check.misdeclared:
            say(f"the residuals' white noise is {noise_check.ratio:.2g} x the declared sigma: estimating sigma")
            experiment = experiment.with_sigma(None)
            base = evaluate_model(experiment, [], starts=[base.values], **options)
            groups = np.asarray(experiment.groups)
            flagged = np.zeros(groups.size, dtype=bool)
    if outliers:
        flagged = _outliers(experiment, base.residuals, groups, flagged)
        if flagged.any():
            say(f"leaving out {int(flagged.sum())} outlier(s); refitting the base model")
            base = evaluate_model(experiment, [], starts=[base.values], weights=(~flagged).astype(float), **options)
    taken_back = np.zeros(groups.size, dtype=bool)   # points taken back: judged by the model, not the neighbours
    for attempt in range(OUTLIER_PASSES):
        ladder = _ladder(experiment, added_by_user, pool, flagged, auto=auto, max_effects=max_effects,
                         rank_options=dict(p_value=p_value, bootstrap=bootstrap, profiles=profiles, seed=seed),
                         options=options, say=say, base=base)
        if not outliers:
            break
        # outliers are judged again against the best model found: a point off it is left out, and a point
        # left out on the base model's misfit that it predicts within the threshold is taken back
        rungs_, rankings_ = ladder[0], ladder[1]
        best = min([rungs_[-1].model] + [r.rows[0].model for r in rankings_[-1:] if r.rows], key=lambda m: m.rms)
        judged = _model_outliers(experiment, best, _outliers(experiment, best.residuals, groups, flagged),
                                 readmit=flagged | taken_back)
        if np.array_equal(judged, flagged) or attempt == OUTLIER_PASSES - 1:
            break
        back, new = int(np.sum(flagged & ~judged)), int(np.sum(judged & ~flagged))
        taken_back |= flagged & ~judged
        flagged = judged
        base = None
        say(", ".join(([f"taking back {back} point(s) that {best.label} predicts"] if back else [])
                      + ([f"leaving out {new} more outlier(s)"] if new else [])) + "; starting again")
    rungs, rankings, steps, auto_added, stopped_confounded = ladder
    base = rungs[0].model
    final = rungs[-1].model
    if noise_check is not None and noise_check.misdeclared and len(rungs) > 1:
        # the declared sigma judged again on what the effects found leave: a rough base misfit (a ski far
        # softer than its table, on 12 stations) raises the second differences as larger noise would
        recheck = _declared_noise_check(experiment, final, groups, noise_check.declared, alpha, mask=final.mask)
        # agrees: the white part within MISDECLARED_RATIO of it and the variance test passed (both needed:
        # the robust estimate from 40 second differences scatters by a quarter, so noise 2 x the declared
        # may show 1.5 x; its variance does not pass)
        if not recheck.misdeclared and (recheck.variance_p is None or recheck.variance_p >= alpha):
            say(f"with {', '.join(e.id for e in rungs[-1].effects)} the residuals agree with the declared sigma: "
                "diagnosing again with it")
            again = diagnose(declared_experiment, add=added_by_user, candidates=candidates, auto=auto, alpha=alpha,
                             max_effects=max_effects, p_value=p_value, bootstrap=bootstrap, profiles=profiles,
                             correlated_noise=correlated_noise, outliers=outliers, feature_trend=feature_trend,
                             seed=seed, progress=progress, check_noise=False)
            unit = experiment.unit
            again.notes.insert(0, f"the declared noise sigma = {noise_check.declared:.4g} {unit} looked too low on the "
                                  f"base model's residuals (white part {noise_check.robust:.4g} {unit}, "
                                  f"{noise_check.ratio:.2g} x), but the residuals of "
                                  f"{final.label} agree with it (white part {recheck.robust:.4g} {unit}, "
                                  f"{recheck.ratio:.2g} x): the base model's misfit was rough, not the noise "
                                  "larger, and the diagnosis was run again with the declared sigma")
            again.noise_check = recheck
            again.seconds = time.perf_counter() - t0
            return again
    consistent, notes = final.consistent, []
    judged = final           # the model whose residuals are judged for structure left
    trends = []
    last = rungs[-1]
    if len(rungs) > 1 and last.added and any(e.id == last.added and e.constrains for e in last.effects):
        # a restriction trades misfit for parameters by design: whether structure is left that a
        # missing effect could explain is judged on the model it restricted
        consistent = rungs[-2].model.consistent
        judged = rungs[-2].model
        if not final.consistent:
            notes.append(f"the restriction {last.added} leaves a small systematic misfit (rms {final.rms:.4g} "
                         f"{experiment.unit}; tests failed: {', '.join(final.whiteness.failed())}); "
                         f"'unexplained' is judged on {rungs[-2].model.label}")
    if consistent and noise_check is not None and noise_check.misdeclared:
        eps = float(experiment.numerical_error(final.values, list(rungs[-1].effects)))
        excess = above_white_part(_to_noise(experiment, final.residuals)[0], final.mask, noise_check, alpha,
                                  model_error=eps)
        if excess:
            consistent = False
            notes.append(excess)
            say(excess)
    added_confounded = bool(steps and steps[0].add and steps[0].alternatives)
    name, missing, unexplained = verdict(auto_added, consistent, stopped_confounded, added_confounded)
    if noise_check is not None and noise_check.misdeclared:
        notes.append(f"the declared noise sigma = {noise_check.declared:.4g} {experiment.unit} is probably too low: "
                     f"the residuals' white part is {noise_check.robust:.4g} {experiment.unit} "
                     f"({noise_check.ratio:.2g} x) from second differences without a model; effects were judged "
                     f"against the estimated sigma = {final.noise.sigma:.4g} {experiment.unit}")
        if name == "none":
            name = "noise_misdeclared"
    suspicions = []
    final_effects = [e for e in rungs[-1].effects if not e.constrains]
    if final_effects and not any(e.constrains for e in rungs[-1].effects):
        suspicions = range_suspicions(experiment, final, final_effects) + loo_suspicions(
            experiment, final, final_effects, alpha) + split_suspicions(experiment, final, final_effects, alpha)
    if feature_trend and consistent and not unexplained:
        # residuals too small for the whiteness tests may still follow a feature (the model the
        # consistency was judged on: a restriction's misfit is there by design)
        try:
            trends = feature_trends(experiment, judged)
            suspicions = suspicions + trend_suspicions(experiment, judged, alpha, trends=trends)
        except Exception as exc:      # a feature that cannot be had gives no evidence either way
            notes.append(f"the feature-trend check could not be made: {type(exc).__name__}: {exc}")
    if suspicions:
        notes += [f"suspicious: {s.reason}" for s in suspicions]
        if not unexplained:
            say("the effects found look like a stand-in: " + "; ".join(s.reason for s in suspicions))
        unexplained = True
        if name not in ("unexplained",):
            name = "unexplained"
    structure, regressed = [], final
    trended = [s for s in suspicions if s.check == "feature_trend"]
    if trended and len(trended) == len(suspicions):
        # the trend test's own view of the features (beyond the model's Jacobian, whitened), best first
        structure, regressed = [FeatureShare(t.feature, t.share, t.slope, t.unit) for t in trends], judged
    elif unexplained:     # where the remaining structure lies: the final residuals against the features
        if suspicions:  # ... or what the suspicious effects stand in for: the last rung without them
            bad = {s.effect for s in suspicions}
            regressed = next((r.model for r in reversed(rungs) if not bad & {e.id for e in r.effects}), final)
        try:
            structure = feature_shares(experiment, regressed)
        except Exception as exc:
            notes.append(f"the residuals could not be regressed on the features: {type(exc).__name__}: {exc}")
    # what "not found" means: the smallest strength of each effect left out that these data would detect
    limits = detection_limits(experiment, final, rungs[-1].effects, pool,
                              rankings[-1].threshold if rankings else alpha,
                              experiment.sigma if experiment.sigma is not None else final.noise.sigma)
    outlier_rows = [{"series": experiment.group_label(groups[i]), "index": int(i),
                     "residual": float(base.residuals[i])} for i in np.flatnonzero(flagged)]
    checks = {"base": experiment.checks(base.values, []),
              "final": experiment.checks(final.values, rungs[-1].effects) if len(rungs) > 1 else []}
    return Diagnosis(experiment=experiment, rungs=rungs, rankings=rankings, steps=steps, verdict=name,
                     missing_effect=missing, unexplained=unexplained, outliers=outlier_rows, checks=checks,
                     options=dict(add=[e.id for e in added_by_user], auto=auto, alpha=alpha,
                                  max_effects=max_effects, p_value=p_value, bootstrap=bootstrap,
                                  profiles=profiles, correlated_noise=correlated_noise, outliers=outliers,
                                  feature_trend=feature_trend, seed=seed, candidates=None if candidates is None else [
                                      c if isinstance(c, str) else c.id for c in candidates]),
                     candidates=pool, seconds=time.perf_counter() - t0, notes=notes, rerun=diagnose,
                     noise_check=noise_check, structure=structure, structure_of=regressed, suspicions=suspicions,
                     detection_limits=limits)
