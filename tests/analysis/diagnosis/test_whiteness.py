"""Noise model and whiteness tests against independent references (dense Gaussian densities,
hand-counted runs, Monte-Carlo frequencies)."""
import math

import numpy as np
import pytest
from scipy import stats

from analysis.diagnosis.whiteness import (ar1_block, ar1_loglik, draw_noise, find_outliers, fit_noise,
                                          innovations, ljung_box, robust_sigma, runs_test, variance_test,
                                          whiteness)


def ar1(n, rho, rng):
    z = np.empty(n)
    z[0] = rng.standard_normal()
    for t in range(1, n):
        z[t] = rho * z[t - 1] + math.sqrt(1 - rho * rho) * rng.standard_normal()
    return z


@pytest.mark.parametrize("rho", [0.0, 0.3, 0.8])
def test_ar1_loglik_equals_the_dense_multivariate_normal(rho):
    rng = np.random.default_rng(1)
    groups = np.repeat([3, 7, 1], [6, 9, 4])
    r = rng.standard_normal(groups.size) * 0.2
    sigma = 0.25
    ref = 0.0
    for g in (3, 7, 1):
        x = r[groups == g]
        cov = sigma ** 2 * ar1_block(x.size, rho)
        ref += stats.multivariate_normal(np.zeros(x.size), cov).logpdf(x)
    assert ar1_loglik(r, groups, rho, sigma) == pytest.approx(ref, rel=1e-10)
    # sigma unknown: the profile over sigma equals the dense density at its maximizer
    fit = fit_noise(r, groups, sigma=None, correlated=False)
    dense = sum(stats.multivariate_normal(np.zeros((groups == g).sum()), fit.sigma ** 2 * np.eye((groups == g).sum())
                                          ).logpdf(r[groups == g]) for g in (3, 7, 1))
    assert fit.loglik == pytest.approx(dense, rel=1e-10)


def test_fit_noise_recovers_rho_and_finds_white_noise_white():
    rng = np.random.default_rng(2)
    groups = np.repeat(np.arange(20), 100)
    corr = np.concatenate([ar1(100, 0.6, rng) for _ in range(20)]) * 0.5
    fit = fit_noise(corr, groups, sigma=0.5)
    assert abs(fit.rho - 0.6) < 0.04
    white = rng.standard_normal(groups.size) * 0.5
    assert fit_noise(white, groups, sigma=0.5).rho < 0.05
    est = fit_noise(corr, groups)              # sigma estimated too
    assert abs(est.sigma - 0.5) < 0.05 and abs(est.rho - 0.6) < 0.04


def test_draw_noise_has_the_asked_marginal_and_lag_one_correlation():
    rng = np.random.default_rng(3)
    groups = np.repeat(np.arange(50), 200)
    z = draw_noise(groups, 2.0, 0.7, rng)
    assert np.std(z) == pytest.approx(2.0, rel=0.03)
    u, _ = innovations(z, groups, 0.7)
    assert np.std(u) == pytest.approx(2.0, rel=0.03)
    lag1 = np.mean([np.corrcoef(z[groups == g][1:], z[groups == g][:-1])[0, 1] for g in range(50)])
    assert lag1 == pytest.approx(0.7, abs=0.03)


def test_runs_test_by_hand():
    # + + - - + : 3 runs, n+ = 3, n- = 2: E = 1 + 2*3*2/5 = 3.4, Var = 2*6*(12 - 5)/(25*4) = 0.84
    z, p = runs_test(np.array([1.0, 2.0, -1.0, -3.0, 0.5]), np.zeros(5))
    assert z == pytest.approx((3 - 3.4) / math.sqrt(0.84))
    assert p == pytest.approx(stats.norm.cdf(z))


def test_one_sided_ljung_box_is_the_mixture_of_its_positive_terms():
    rng = np.random.default_rng(9)
    groups = np.repeat(np.arange(3), 40)
    x = rng.standard_normal(groups.size)
    q, p, used = ljung_box(x, groups, 4)
    terms = []
    for h in range(1, 5):
        pairs = [(x[groups == g][:-h], x[groups == g][h:]) for g in range(3)]
        n_h = sum(a.size for a, _ in pairs)
        c = sum(float(a @ b) for a, b in pairs) / n_h / (float(x @ x) / x.size)
        terms.append(n_h * c * c if c > 0 else 0.0)
    assert used == 4 and q == pytest.approx(sum(terms))
    ref = sum(math.comb(4, j) / 16 * (stats.chi2.sf(q, j) if j else float(q <= 0)) for j in range(5))
    assert p == pytest.approx(ref)
    alternating = np.tile([1.0, -1.0], 60)
    assert ljung_box(alternating, groups, 1)[1] == 1.0       # negative lag-1 correlation is not structure


def test_ljung_box_and_runs_are_calibrated_under_white_noise_and_see_correlation():
    rng = np.random.default_rng(4)
    groups = np.repeat(np.arange(5), 30)
    p_lb, p_runs = [], []
    for _ in range(400):
        x = rng.standard_normal(groups.size)
        p_lb.append(ljung_box(x, groups, 5)[1])
        p_runs.append(runs_test(x, groups)[1])
    # 400 draws: the 5 % rejection rate within its binomial 99.9 % band
    lo, hi = stats.binom.ppf([0.0005, 0.9995], 400, 0.05) / 400
    assert lo <= np.mean(np.array(p_lb) < 0.05) <= hi
    assert lo <= np.mean(np.array(p_runs) < 0.05) <= hi
    x = np.concatenate([ar1(30, 0.6, rng) for _ in range(5)])
    assert ljung_box(x, groups, 5)[1] < 1e-3


def test_variance_test_is_the_chi_square_of_the_residuals():
    r = np.array([0.1, -0.2, 0.3, 0.05, -0.1])
    ratio, p = variance_test(r, 0.1, n_parameters=1)
    t = float(r @ r) / 0.01
    assert ratio == pytest.approx(t / 4) and p == pytest.approx(stats.chi2.sf(t, 4))


def test_robust_sigma_ignores_a_smooth_trend_and_outliers():
    rng = np.random.default_rng(5)
    groups = np.repeat(np.arange(6), 40)
    s = np.tile(np.linspace(-1, 1, 40), 6)
    r = 0.02 * rng.standard_normal(s.size) + 0.5 * s ** 2
    r[[10, 100, 170]] += 0.4
    assert robust_sigma(r, groups) == pytest.approx(0.02, rel=0.15)


def test_find_outliers_flags_gross_errors_and_nothing_on_a_smooth_bow():
    rng = np.random.default_rng(6)
    groups = np.repeat(np.arange(4), 30)
    s = np.tile(np.linspace(0, 1, 30), 4)
    bow = 0.3 * np.sin(np.pi * s) - 0.2          # a model error 15 x the noise: structure, not outliers
    r = bow + 0.02 * rng.standard_normal(s.size)
    assert not find_outliers(r, groups, 0.02).any()
    bad = [0, 31, 77, 119]                       # at ends and inside
    r2 = r.copy()
    r2[bad] += np.array([0.2, -0.25, 0.18, 0.3])
    assert sorted(np.flatnonzero(find_outliers(r2, groups, 0.02))) == bad


def test_whiteness_report_consistent_for_noise_and_not_for_structure():
    rng = np.random.default_rng(7)
    groups = np.repeat(np.arange(5), 30)
    noise = 0.1 * rng.standard_normal(groups.size)
    nf = fit_noise(noise, groups, sigma=0.1)
    assert whiteness(noise, groups, n_parameters=2, noise=nf).consistent
    s = np.tile(np.linspace(-1, 1, 30), 5)
    structured = noise + 0.1 * (3 * s ** 2 - 1)
    nf2 = fit_noise(structured, groups, sigma=0.1)
    rep = whiteness(structured, groups, n_parameters=2, noise=nf2)
    assert not rep.consistent and "variance" in rep.failed()


def test_block_tests_are_chi_square_and_f_by_hand():
    # two blocks: 300 components of noise and 60 with 1.7 x its variance (a misfit the large block dilutes)
    rng = np.random.default_rng(5)
    r = np.concatenate([0.5 * rng.standard_normal(300), 0.5 * math.sqrt(1.7) * rng.standard_normal(60)])
    blocks = np.array(["control"] * 300 + ["landmarks"] * 60)
    groups = np.repeat(np.arange(36), 10)
    known = fit_noise(r, groups, sigma=0.5, correlated=False)
    rep = whiteness(r, groups, n_parameters=11, noise=known, ordered=False, blocks=blocks)
    s0, s1 = float(r[:300] @ r[:300]), float(r[300:] @ r[300:])
    assert rep.tests["variance"]["p_value"] == pytest.approx(stats.chi2.sf(s0 / 0.25, 289), rel=1e-12)
    assert rep.tests["variance[landmarks]"]["p_value"] == pytest.approx(stats.chi2.sf(s1 / 0.25, 60), rel=1e-12)
    assert rep.failed() == ["variance[landmarks]"]
    # one block: the pooled test does not see it
    pooled = whiteness(r, groups, n_parameters=11, noise=known, ordered=False)
    assert pooled.tests["variance"]["p_value"] > 0.01 / 2 and pooled.consistent
    # sigma unknown: F = (S1 / 60) / (S0 / 289), upper tail
    free = fit_noise(r, groups, sigma=None, correlated=False)
    rep = whiteness(r, groups, n_parameters=11, noise=free, ordered=False, blocks=blocks)
    f = (s1 / 60) / (s0 / 289)
    assert list(rep.tests) == ["variance[landmarks]"]
    assert rep.tests["variance[landmarks]"]["p_value"] == pytest.approx(stats.f.sf(f, 60, 289), rel=1e-12)


def test_three_gross_errors_a_few_points_apart_are_found_without_an_innocent_neighbour():
    """24 points, 10-sigma errors at 7, 12 and 15: flagged early while 12 and 15 were both among its
    neighbours, point 13 or 14 looked off too (in 23 % of 200 draws before every flagged point was
    judged again against its unflagged neighbours; 2.5 % after)."""
    wrong = 0
    for seed in range(50):
        r = np.random.default_rng(seed).standard_normal(24)
        r[[7, 12, 15]] += [-10.0, 10.0, 10.0]
        wrong += list(np.flatnonzero(find_outliers(r, np.zeros(24, int), 1.0))) != [7, 12, 15]
    assert wrong <= 3


def test_the_batched_local_deviations_equal_the_point_by_point_ones():
    from analysis.diagnosis.whiteness import _local_deviation, _local_deviations

    rng = np.random.default_rng(1)
    for _ in range(40):
        m = int(rng.integers(1, 30))
        x = rng.standard_normal(m) + (rng.random(m) < 0.1) * 10.0
        keep = rng.random(m) < 0.85
        one = np.array([_local_deviation(x, j, keep, 3) if keep[j] else 0.0 for j in range(m)])
        assert np.allclose(_local_deviations(x, keep, 3), one, rtol=1e-9, atol=1e-9)


def test_series_keep_the_order_of_first_appearance_and_within_each_series():
    from analysis.diagnosis.whiteness import series

    rng = np.random.default_rng(0)
    for t in range(100):
        g = rng.integers(0, 6, int(rng.integers(0, 40)))
        g = (g, g.astype(float), np.array([f"s{v}" for v in g]), g.astype(object))[t % 4]
        m = rng.random(g.size) < 0.7 if t % 2 else None
        idx = np.arange(g.size) if m is None else np.flatnonzero(m)
        want = [idx[g[idx] == v] for v in dict.fromkeys(g[idx].tolist())]
        got = series(g, m)
        assert len(got) == len(want) and all(np.array_equal(a, b) for a, b in zip(got, want))


def test_the_pooled_statistics_equal_the_series_by_series_sums():
    # thousands of short series laid out interleaved (a DLT recording's tracks): the gathered
    # statistics against the plain loops over the series written here
    rng = np.random.default_rng(11)
    sizes = rng.integers(1, 9, 700)
    labels = rng.permutation(np.repeat(np.arange(sizes.size), sizes))
    x = rng.standard_normal(labels.size) + 0.3 * np.sin(np.arange(labels.size) / 5.0)
    parts = [np.flatnonzero(labels == g) for g in dict.fromkeys(labels.tolist())]
    rho = 0.4
    # innovations: the same values in the same order, series by series
    u, lab = innovations(x, labels, rho)
    ref = np.concatenate([np.r_[x[ix][0], (x[ix][1:] - rho * x[ix][:-1]) / math.sqrt(1 - rho * rho)]
                          for ix in parts])
    assert np.array_equal(u, ref)
    assert np.array_equal(lab, np.repeat(np.arange(len(parts)), [ix.size for ix in parts]))
    # the AR(1) likelihood's quadratic form, through the log-likelihood with sigma known
    q = sum(x[ix][0] ** 2 + np.sum((x[ix][1:] - rho * x[ix][:-1]) ** 2) / (1 - rho * rho) for ix in parts)
    inner = sum(ix.size - 1 for ix in parts)
    n = labels.size
    expected = -0.5 * (n * math.log(2 * math.pi) + inner * math.log(1 - rho * rho) + q)
    assert ar1_loglik(x, labels, rho, 1.0) == pytest.approx(expected, rel=1e-12)
    # Ljung-Box: lag-h products summed series by series
    var = float(x @ x) / x.size
    qplus, used = 0.0, 0
    for h in range(1, 5):
        num = sum(float(x[ix][:-h] @ x[ix][h:]) for ix in parts if ix.size > h)
        pairs = sum(ix.size - h for ix in parts if ix.size > h)
        c = num / pairs / var
        qplus += pairs * c * c if c > 0 else 0.0
        used += 1
    got = ljung_box(x, labels, 4)
    assert got[0] == pytest.approx(qplus, rel=1e-12) and got[2] == used
    # runs: sign changes counted series by series
    runs = mean = var_r = 0.0
    for ix in parts:
        s = x[ix] > 0
        m, npos = s.size, int(s.sum())
        if m < 2 or npos in (0, m):
            continue
        nneg = m - npos
        runs += 1 + int(np.sum(s[1:] != s[:-1]))
        mean += 1 + 2.0 * npos * nneg / m
        var_r += 2.0 * npos * nneg * (2.0 * npos * nneg - m) / (m * m * (m - 1))
    assert runs_test(x, labels)[0] == pytest.approx((runs - mean) / math.sqrt(var_r), rel=1e-12)
