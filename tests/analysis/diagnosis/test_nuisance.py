"""p-values of effects with a parameter undefined under the null (analysis/diagnosis/nuisance.py).

Toy: y = c0 + c1 x + f S((x - c)/w), a step of height f >= 0 at an unknown place c (the
shape of a drag crisis: undefined c at f = 0).  The linearized bootstrap of the
sup-LR statistic is checked against the full bootstrap (every simulated data set
refitted from a grid of starts, i.e. the statistic the ranking computes), and the
mixture 0.5 chi2(0) + 0.5 chi2(1), which ignores that c is searched, is shown to be
too small a p-value (the reason the bootstrap is needed).
"""
from dataclasses import dataclass

import numpy as np

from analysis.diagnosis.model_fit import evaluate_model
from analysis.diagnosis.nuisance import null_draws
from analysis.diagnosis.ranking import lr_statistic, mixture_p_value, rank_effects
from analysis.fitting import Parameter

from .toy import ToyEffect, ToyExperiment

WIDTH = 0.1


@dataclass(frozen=True)
class Step(ToyEffect):
    def shape(self, values, x):
        return values["height"] / (1.0 + np.exp(-(x - values["place"]) / WIDTH))


STEP = Step("step", ("toy",), (Parameter("height", 0.1, 0.0, 5.0), Parameter("place", 0.0, -0.6, 0.6)),
            null_values=(0.0, 0.0), undefined_at_null=("place",))
STARTS = [{"height": 0.2, "place": c} for c in np.linspace(-0.6, 0.6, 7)]


class StepToy(ToyExperiment):
    def effect_starts(self, effect, values=None, effects=()):
        return STARTS if effect.id == "step" else effect.start_dicts()

    def simulate(self, values, effects, noise):
        return StepToy(self.x, self.predict(values, effects) + noise, self._groups, self.sigma)


def toy(seed, height=0.0, n=60, sigma=0.1):
    rng = np.random.default_rng(seed)
    x = np.linspace(-1.0, 1.0, n)
    y = 0.3 + 0.7 * x + height / (1.0 + np.exp(-(x - 0.2) / WIDTH)) + sigma * rng.standard_normal(n)
    return StepToy(x, y, np.zeros(n, dtype=int), sigma)


def full_lr(exp):
    base = evaluate_model(exp, [])
    alt = evaluate_model(exp, [STEP], starts=[{**base.values, **s} for s in STARTS])
    return lr_statistic(base, alt), base


def test_linearized_bootstrap_agrees_with_the_full_bootstrap_and_beats_the_mixture():
    exp = toy(1)
    _, base = full_lr(exp)
    lin = null_draws(exp, base, [], STEP, draws=4000, rng=np.random.default_rng(3))
    full = []
    rng = np.random.default_rng(4)
    for _ in range(150):
        sim = exp.simulate(base.values, [], 0.1 * rng.standard_normal(exp.x.size))
        full.append(full_lr(sim)[0])
    full = np.array(full)
    for q in (0.5, 0.9, 0.95):
        a, b = np.quantile(lin, q), np.quantile(full, q)
        assert abs(a - b) <= 0.2 * b + 0.3, (q, a, b)
    # the mixture ignores the search over the place: its 5 % critical value (2.71) is exceeded far
    # more often than 5 % under the null
    assert np.mean(full >= 2.7055) > 0.10 and np.mean(lin >= 2.7055) > 0.10
    # and P(LR* >= the full bootstrap's 95 % point) is about 5 % for the linearized draws
    assert 0.02 <= np.mean(lin >= np.quantile(full, 0.95)) <= 0.10


def test_ranking_uses_the_bootstrap_for_the_undefined_place():
    exp = toy(2, height=0.3)
    base = evaluate_model(exp, [])
    ranking = rank_effects(exp, base, [], [STEP])
    row = ranking.rows[0]
    assert "linearized" in row.p_method and row.bootstrap["method"] == "linearized"
    assert row.p_value >= row.bootstrap["mixture_p_value"]          # the mixture is a lower bound
    assert ranking.significant(row) and abs(row.parameters["place"].value - 0.2) < 0.1
    null = toy(5)
    r0 = rank_effects(null, evaluate_model(null, []), [], [STEP]).rows[0]
    assert r0.p_value > 0.01 and r0.p_value >= mixture_p_value(r0.lr, 0, 1)
