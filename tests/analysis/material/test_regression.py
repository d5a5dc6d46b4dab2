"""Linear least squares with constraints and tests, against closed forms and scipy's bounded solver."""
import numpy as np
import pytest
from scipy import stats
from scipy.optimize import lsq_linear

from analysis.material.regression import f_test, fit_linear


def test_ols_matches_textbook_formulas():
    rng = np.random.default_rng(0)
    X = np.column_stack([np.ones(40), rng.uniform(0, 1, 40)])
    y = X @ [1.0, 2.0] + rng.normal(0, 0.1, 40)
    fit = fit_linear(X, y, ["a", "b"])
    beta, rss = np.linalg.lstsq(X, y, rcond=None)[:2]
    se = np.sqrt(np.diag(rss[0] / 38 * np.linalg.inv(X.T @ X)))
    assert np.allclose(fit.coef, beta)
    assert fit["b"].stderr == pytest.approx(se[1])
    assert fit.p_values[1] == pytest.approx(2 * stats.t.sf(beta[1] / se[1], 38))


def test_f_test_of_one_term_is_the_square_of_its_t_test():
    rng = np.random.default_rng(1)
    X = np.column_stack([np.ones(30), rng.uniform(0, 1, 30), rng.uniform(0, 1, 30)])
    y = X @ [1.0, 0.5, 0.05] + rng.normal(0, 0.1, 30)
    full = fit_linear(X, y, ["a", "b", "c"])
    reduced = fit_linear(X[:, :2], y, ["a", "b"])
    F, p = f_test(reduced, full)
    assert F == pytest.approx(full.t[2] ** 2)
    assert p == pytest.approx(full.p_values[2])


def test_inequality_constraints_agree_with_lsq_linear_bounds():
    rng = np.random.default_rng(2)
    X = rng.uniform(0, 1, (50, 3))
    y = X @ [1.0, -0.3, 0.5] + rng.normal(0, 0.05, 50)
    fit = fit_linear(X, y, ["a", "b", "c"], A=np.eye(3), lower=np.zeros(3))
    ref = lsq_linear(X, y, bounds=(0, np.inf), tol=1e-14)
    assert np.allclose(fit.coef, ref.x, atol=1e-8)
    assert fit.active == [1] and fit["b"].at_bound and not fit["a"].at_bound
    assert fit.dof == 50 - 2
