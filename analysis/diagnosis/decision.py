"""Deciding: which effect to add, and what the diagnosis says in the end.

One rung of the ladder (:func:`next_step`): the best-ranked effect is added when
the evidence is decisive:

- its likelihood-ratio p-value is below alpha / (number of ranked effects)
  (Bonferroni) and its ΔAIC is negative; and
- it is not confounded: no flat profile, no unidentifiable parameter, no
  parameter that trades off against another one.  A second significant effect
  within CONFOUND_AIC that explains the same residuals (a confounded pair, docs/cases.md)
  does not stop it: the one with the lower AIC is added, the pair is listed and the
  other one is shown as the alternative rung of the ladder.

A further effect, after one is in the model, must also beat the model's own error
(:func:`beyond_model_error`): the further effect's gain in RSS must exceed
n ((u |Δ|)^2 + eps^2): |Δ| the rms change the added effects made to the base model, u their
law-shape uncertainty (``Effect.shape_uncertainty``, 10 %: the real law may differ in detail
from the library's), eps the experiment's numerical error at the current fit
(``Experiment.numerical_error``: mesh, integrator; ski_load measures it for the case against a mesh
twice as fine).  A systematic error of rms a can lower the RSS of n components by at most n a^2.
(Stopping as soon as the residuals pass the whiteness tests was tried and dropped: on the toy a
real second effect with ΔAIC = -22 came after residuals the tests called noise.)

The verdict (:func:`verdict`) after the ladder:

- ``"none"``: nothing was added and the residuals are consistent with noise;
- the id of the first added effect when the final residuals are consistent
  with noise;
- ``"confounded"``: the best effect is significant but confounded (the
  ranking says with what, and what measurement would separate them); when the
  confounding was a pair, ``missing_effect`` is the one added (the lower AIC);
- ``"unexplained"``: structure remains in the final residuals that no library
  effect removes (whatever was added before), or the effects found fit but look like a
  stand-in for something else (:mod:`.suspicion`; the engine sets it after the ladder).
"""
from __future__ import annotations

from dataclasses import dataclass

from .ranking import Ranking


@dataclass(frozen=True)
class Step:
    add: str | None       # effect id to add, or None to stop
    reason: str
    confounded: bool = False
    alternatives: tuple[str, ...] = ()   # effects that explain the data as well as ``add`` (a confounded pair)


def next_step(ranking: Ranking) -> Step:
    """The effect the evidence supports adding next (or why none)."""
    if not ranking.rows:
        return Step(None, "no applicable effect could be fitted")
    best = ranking.rows[0]
    if not ranking.significant(best):
        if best.effect.constrains:
            return Step(None, f"no effect is significant: the best, the restriction {best.id}, has "
                              f"ΔAIC = {best.delta_aic:.1f} (needs < -10)")
        return Step(None, f"no effect is significant: the best, {best.id}, has p = {best.p_value:.3g} "
                          f"(needs < {ranking.threshold:.3g}) and ΔAIC = {best.delta_aic:.1f}")
    pair_only = best.paired and all(c.startswith("explains the same residuals as") for c in best.confounded)
    if best.confounded and pair_only:
        pairs = [p for p in ranking.pairs if best.id in p.effects]
        how = "; ".join(f"to separate: {p.measurement}" for p in pairs)
        return Step(best.id, f"{best.label}: p = {best.p_value:.3g}, ΔAIC = {best.delta_aic:.1f}, rms "
                             f"{ranking.current.rms:.4g} -> {best.rms:.4g}; added as the lower-AIC member of the "
                             f"confounded pair with {', '.join(best.paired)} (docs/cases.md); {how}",
                    confounded=True, alternatives=tuple(best.paired))
    if best.confounded:
        hint = f"; what would pin it down: {best.effect.distinguish}" if best.effect.distinguish else ""
        return Step(None, f"{best.id} is significant (p = {best.p_value:.3g}) but confounded: "
                          + "; ".join(best.confounded) + hint, confounded=True)
    return Step(best.id, f"{best.label}: p = {best.p_value:.3g} ({best.p_method}), ΔAIC = {best.delta_aic:.1f}, "
                         f"rms {ranking.current.rms:.4g} -> {best.rms:.4g}")


def beyond_model_error(experiment, base, current, row, added_effects) -> str | None:
    """None when ``row`` (an effect fitted after ``added_effects``) may be added; else why not (the
    module docstring's rule)."""
    if not added_effects or row.effect.constrains or any(e.constrains for e in added_effects):
        return None      # a restriction trades misfit for parameters: its change is no law-shape scale
    mask = current.mask & row.model.mask
    n = int(mask.sum())
    change = (base.residuals - current.residuals)[mask]
    shape = max(e.shape_uncertainty for e in added_effects)
    size = float((change @ change) / max(n, 1)) ** 0.5
    law = shape * size
    eps = float(experiment.numerical_error(current.values, added_effects))
    budget = n * (law ** 2 + eps ** 2)
    gain = float(current.residuals[mask] @ current.residuals[mask] - row.model.residuals[mask] @ row.model.residuals[mask])
    if gain > budget:
        return None
    unit = experiment.unit
    return (f"{row.label} is not added: its gain in RSS ({gain:.3g} {unit}^2) does not exceed what the model's own "
            f"error could explain, n ((u |Δ|)^2 + eps^2) = {budget:.3g} {unit}^2 (the law shape of "
            f"{', '.join(e.id for e in added_effects)}: u = {shape:g} of their change |Δ| = {size:.3g} {unit}; "
            f"numerical error eps = {eps:.3g} {unit}); p = {row.p_value:.3g}, ΔAIC = {row.delta_aic:.1f}")


def verdict(added: list[str], final_consistent: bool, stopped_confounded: bool,
            added_confounded: bool = False) -> tuple[str, str | None, bool]:
    """(verdict, missing_effect, unexplained) from the automatically added effects;
    ``added_confounded``: the first added effect was the lower-AIC member of a confounded pair."""
    unexplained = not final_consistent
    if added_confounded and added:
        return ("confounded" if not unexplained else "unexplained"), added[0], unexplained
    missing = added[0] if added else None
    if unexplained and not stopped_confounded:
        return "unexplained", missing, True
    if stopped_confounded and not added:
        return "confounded", None, unexplained
    if added:
        return (added[0] if not unexplained else "unexplained"), missing, unexplained
    return "none", None, False
