import numpy as np
import pytest
from scipy import stats

from analysis.fitting import Parameter, fit_least_squares


def test_linear_model_intervals_match_ordinary_least_squares_theory():
    """For a linear model the linearized intervals are exact: compare with the OLS formulas."""
    rng = np.random.default_rng(1)
    x = np.linspace(0, 1, 30)
    y = 2.0 + 3.0 * x + rng.normal(0, 0.1, x.size)
    X = np.column_stack([np.ones_like(x), x])
    fit = fit_least_squares(lambda p: y - X @ p, [Parameter("a", 0.0), Parameter("b", 0.0)],
                            jacobian=lambda p: -X)
    beta, rss = np.linalg.lstsq(X, y, rcond=None)[:2]
    s2 = rss[0] / (x.size - 2)
    se = np.sqrt(np.diag(s2 * np.linalg.inv(X.T @ X)))
    q = stats.t.ppf(0.975, x.size - 2)
    assert fit.values["a"] == pytest.approx(beta[0], rel=1e-9)
    assert fit.parameters["b"].stderr == pytest.approx(se[1], rel=1e-6)
    assert fit.parameters["b"].ci95[1] == pytest.approx(beta[1] + q * se[1], rel=1e-6)
    assert fit.converged and fit.identifiable == {"a": True, "b": True}


def test_collinear_parameter_is_named_not_identifiable():
    x = np.linspace(0, 1, 20)
    y = 1.0 + x
    fit = fit_least_squares(lambda p: y - (p[0] + p[1]) * x - 1.0,
                            [Parameter("u", 0.3), Parameter("v", 0.2)])
    assert not fit.identifiable["u"] and not fit.identifiable["v"]
    assert "u is not identifiable from this data" in fit.notes


def test_several_starts_report_disagreement():
    # residual with two minima: (p^2 - 1)^2 + 0.1 p  -> minima near -1 (deeper) and +1
    fit = fit_least_squares(lambda p: np.array([p[0] ** 2 - 1.0, 0.3 * (p[0] + 2.0)]),
                            [Parameter("p", 1.2)], starts=[{"p": -1.2}])
    assert fit.values["p"] < 0
    assert any("starts disagree" in n for n in fit.notes)
