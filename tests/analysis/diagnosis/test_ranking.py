"""Ranking statistics against closed forms and Monte-Carlo frequencies on the linear toy experiment.

The p-value of a parameter on its bound is the chi-bar-squared mixture
0.5 chi2(0) + 0.5 chi2(1) (Self & Liang 1987); it is checked here against the
frequency of the likelihood-ratio statistic under the null, and against the
parametric bootstrap of :func:`bootstrap_p_value`.
"""
import numpy as np
import pytest
from scipy import stats

from analysis.diagnosis.model_fit import evaluate_model, loo_rms
from analysis.diagnosis.ranking import (bootstrap_p_value, lr_statistic, mixture_p_value, rank_effects)

from .toy import BROKEN, COLLINEAR, CURVE, DEAD, SHIFT, WAVE, ToyExperiment, toy_data


def test_mixture_p_value_closed_forms():
    assert mixture_p_value(0.0, 0, 1) == 1.0
    assert mixture_p_value(2.7055, 0, 1) == pytest.approx(0.05, abs=1e-4)      # half of chi2_1's 10 %
    assert mixture_p_value(3.0, 1, 0) == pytest.approx(stats.chi2.sf(3.0, 1))
    assert mixture_p_value(4.0, 1, 2) == pytest.approx(0.25 * stats.chi2.sf(4, 1) + 0.5 * stats.chi2.sf(4, 2)
                                                       + 0.25 * stats.chi2.sf(4, 3))


def test_boundary_lr_statistic_follows_the_chi_bar_squared_mixture_under_the_null():
    """Under the null (beta = 0, beta >= 0) half the statistics are 0 and P(LR >= 2.71) = 5 %."""
    lrs = []
    for seed in range(300):
        exp = toy_data(beta=0.0, seed=seed)
        base = evaluate_model(exp, [])
        alt = evaluate_model(exp, [CURVE], starts=[{**base.values, "beta": 0.1}])
        lrs.append(lr_statistic(base, alt))
    lrs = np.array(lrs)
    zero = np.mean(lrs < 1e-6)
    lo, hi = stats.binom.ppf([0.0005, 0.9995], 300, 0.5) / 300
    assert lo <= zero <= hi
    lo, hi = stats.binom.ppf([0.0005, 0.9995], 300, 0.05) / 300
    assert lo <= np.mean(lrs >= 2.7055) <= hi
    # the naive chi2_1 p-value would be twice too large
    assert np.mean(lrs >= stats.chi2.ppf(0.95, 1)) < 0.05


def test_bootstrap_p_value_agrees_with_the_mixture():
    exp = toy_data(beta=0.02, seed=11)
    base = evaluate_model(exp, [])
    alt = evaluate_model(exp, [CURVE], starts=[{**base.values, "beta": 0.1}])
    lr = lr_statistic(base, alt)
    p_mix = mixture_p_value(lr, 0, 1)
    p_boot, draws = bootstrap_p_value(exp, base, [], CURVE, lr, n=199, rng=np.random.default_rng(0))
    assert len(draws) == 199
    assert abs(p_boot - p_mix) < 3 * np.sqrt(p_mix * (1 - p_mix) / 199) + 0.01
    assert 0.35 < np.mean(np.array(draws) < 1e-6) < 0.65


def test_linearized_leave_one_out_is_exact_for_the_linear_toy():
    exp = toy_data(beta=0.0, seed=3)
    fit = exp.fit([])
    r, J, g = fit.residuals, fit.jacobian, exp.groups
    press, n = 0.0, 0
    for k in np.unique(g):
        keep = g != k
        A = np.column_stack([np.ones(keep.sum()), exp.x[keep]])
        coef = np.linalg.lstsq(A, exp.y[keep], rcond=None)[0]
        e = exp.y[~keep] - (coef[0] + coef[1] * exp.x[~keep])
        press += float(e @ e)
        n += e.size
    assert loo_rms(J, r, g, np.ones(r.size, bool), [False, False], [None, None]) == pytest.approx(np.sqrt(press / n),
                                                                                               rel=1e-8)


def test_leave_one_out_of_one_series_counts_a_confounded_pair_once():
    # one series (PRESS, r_i / (1 - h_ii)): a line fit whose slope column appears twice (two effects
    # that the data cannot tell apart) predicts left-out points exactly as the plain line does; the
    # reference is the brute-force refit without each point
    rng = np.random.default_rng(4)
    x = np.linspace(0.0, 1.0, 12)
    y = 0.3 + 1.7 * x + rng.normal(0.0, 0.05, x.size)
    A = np.column_stack([np.ones(x.size), x])
    coef = np.linalg.lstsq(A, y, rcond=None)[0]
    r = y - A @ coef
    press = 0.0
    for i in range(x.size):
        keep = np.arange(x.size) != i
        c = np.linalg.lstsq(A[keep], y[keep], rcond=None)[0]
        press += float((y[i] - A[i] @ c) ** 2)
    exact = np.sqrt(press / x.size)
    g, mask = np.zeros(x.size, dtype=int), np.ones(x.size, bool)
    assert loo_rms(A, r, g, mask, [False] * 2, [None] * 2) == pytest.approx(exact, rel=1e-10)
    twice = np.column_stack([A, x])
    assert loo_rms(twice, r, g, mask, [False] * 3, [None] * 3) == pytest.approx(exact, rel=1e-10)


def test_noise_aware_intervals_cover_under_correlated_noise():
    """AR(1) noise (rho 0.7): the sandwich 95 % interval of c1 covers the truth about 95 % of the time,
    the white-noise interval of the plain fit far less often."""
    cover_sandwich, cover_white = [], []
    for seed in range(200):
        exp = toy_data(rho=0.7, seed=seed, n_series=6, m=20)
        m = evaluate_model(exp, [])
        lo, hi = m.estimates["c1"].ci95
        cover_sandwich.append(lo <= 0.7 <= hi)
        lo, hi = m.fit.parameters["c1"].ci95
        cover_white.append(lo <= 0.7 <= hi)
    lo, hi = stats.binom.ppf([0.0005, 0.9995], 200, 0.95) / 200
    assert lo - 0.03 <= np.mean(cover_sandwich) <= hi
    assert np.mean(cover_white) < 0.85


def test_ranking_finds_the_curve_and_reports_trade_offs_flat_profiles_and_broken_effects():
    exp = toy_data(beta=0.3, seed=5)
    base = evaluate_model(exp, [])
    ranking = rank_effects(exp, base, [], [CURVE, SHIFT, COLLINEAR, DEAD, BROKEN], profiles="all")
    assert ranking.rows[0].id == "curve" and ranking.significant(ranking.rows[0])
    rows = {r.id: r for r in ranking.rows}
    assert any("trades off against c1" in c for c in rows["collinear"].confounded)
    assert any("flat profile" in c or "not identifiable" in c for c in rows["dead"].confounded)
    skipped = {s.effect: s for s in ranking.skipped}
    assert skipped["broken"].kind == "failed" and "this user effect is broken" in skipped["broken"].reason


def test_starts_that_disagree_are_reported():
    rng = np.random.default_rng(8)
    x = np.tile(np.linspace(0, 3, 40), 3)
    y = 0.5 * np.sin(7.0 * x) + 0.05 * rng.standard_normal(x.size)
    exp = ToyExperiment(x, y, np.repeat([0, 1, 2], 40), sigma=0.05)
    base = evaluate_model(exp, [])
    model = evaluate_model(exp, [WAVE], starts=[{**base.values, "amp": 0.5, "omega": 1.0},
                                                 {**base.values, "amp": 0.5, "omega": 7.0}])
    assert model.values["omega"] == pytest.approx(7.0, abs=0.05)
    assert any(n.startswith("starts disagree") for n in model.notes)




class _LineToy(ToyExperiment):
    """The toy with a line per series: many fitted parameters for its size (two per three points)."""

    def base_parameters(self):
        from analysis.fitting import Parameter
        return [Parameter(f"{c}_{g}", 0.0) for g in np.unique(self.groups) for c in ("c0", "c1")]

    def predict(self, values, effects):
        g = np.unique(self.groups)
        m = (np.array([values[f"c0_{i}"] for i in g])[self.groups]
             + np.array([values[f"c1_{i}"] for i in g])[self.groups] * self.x)
        for e in effects:
            m = m + e.shape(values, self.x)
        return m

    def analytic_jacobian(self, values, effects, names):
        cols = {"gamma": -np.cos(3.0 * self.x)}
        for g in np.unique(self.groups):
            cols[f"c0_{g}"] = -(self.groups == g).astype(float)
            cols[f"c1_{g}"] = -(self.groups == g).astype(float) * self.x
        return {n: cols[n] for n in names if n in cols}


def test_lr_with_sigma_estimated_has_the_f_tests_distribution_when_parameters_are_many():
    """sigma estimated, a line per series of 3 points (61 parameters on 90 points), the null true.  For
    this linear model F = (rss0 - rss1) / (rss1 / (n - k)) is exactly F(1, n - k), so the engine's
    statistic (n - k) / n x 2 (l1 - l0) = (n - k) log(1 + F / (n - k)) has a known distribution; the
    plain 2 (l1 - l0) = n log(1 + F / (n - k)) is about n / (n - k) = 3.1 times as large and fails it."""
    n, k = 90, 61
    raw, used = [], []
    for seed in range(60):
        exp = toy_data(n_series=30, m=3, seed=seed, known=False)
        exp = _LineToy(exp.x, exp.y, exp.groups, None)
        base = evaluate_model(exp, [], correlated=False)
        alt = evaluate_model(exp, [SHIFT], correlated=False)
        assert (alt.n, alt.n_parameters) == (n, k)
        raw.append(2.0 * (alt.loglik - base.loglik))
        used.append(lr_statistic(base, alt))

    def cdf(x):
        return stats.f.cdf((n - k) * np.expm1(np.asarray(x) / (n - k)), 1, n - k)
    assert stats.kstest(used, cdf).pvalue > 1e-3
    assert stats.kstest(raw, cdf).pvalue < 1e-3


def test_effective_parameters_a_fit_adds_beyond_the_named_ones_are_tested_too():
    """A fit that counts 2.5 effective parameters more than the effect names (lens_distortion's distortion
    centres under their prior) is tested with chi-square on 1 + 2.5 degrees of freedom; on the dlt's
    no-effect recordings the 2 named ones alone put 32 % of the p-values below 0.05 (docs/diagnosis.md)."""
    from analysis.diagnosis.ranking import effective_surplus, score

    class Counting(ToyExperiment):
        def fit(self, effects, **kw):
            out = super().fit(effects, **kw)
            if effects:
                out.extra["n_parameters"] = len(out.parameters) + 2.5
            return out

    plain = toy_data(beta=0.0, seed=4)
    exp = Counting(plain.x, plain.y + 0.05 * np.cos(3.0 * plain.x), plain.groups, plain.sigma)
    base = evaluate_model(exp, [])
    alt = evaluate_model(exp, [SHIFT])
    assert effective_surplus(base, alt, SHIFT) == pytest.approx(2.5)
    row = score(base, alt, SHIFT)
    assert row.lr > 0 and row.p_value == pytest.approx(stats.chi2.sf(row.lr, 3.5), rel=1e-9)
    assert "2.5 effective parameters" in row.p_method
    # a fit that counts just what it names is tested on those
    assert effective_surplus(base, evaluate_model(plain, [SHIFT]), SHIFT) == 0.0
