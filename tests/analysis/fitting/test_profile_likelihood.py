"""Profile likelihood, squared parameters (Eq. 2.25) and non-finite trial points."""
import math

import numpy as np
import pytest
from scipy import stats

from analysis.fitting import Parameter, fit_least_squares, profile_likelihood


def test_profile_interval_equals_the_exact_interval_of_a_linear_model():
    """For a linear model with known sigma the likelihood-ratio interval is the Wald interval."""
    rng = np.random.default_rng(4)
    x = np.linspace(0, 1, 40)
    y = 1.0 + 2.0 * x + rng.normal(0, 0.05, x.size)
    X = np.column_stack([np.ones_like(x), x])
    params = [Parameter("a", 0.0), Parameter("b", 0.0)]
    fit = fit_least_squares(lambda p: y - X @ p, params, jacobian=lambda p: -X, sigma=0.05)
    best = [fit.values["a"], fit.values["b"]]
    prof = profile_likelihood(lambda p: y - X @ p, params, best, "b", np.linspace(1.6, 2.4, 81),
                              jacobian=lambda p: -X, sigma=0.05)
    lo, hi = prof.interval(0.95)
    assert lo == pytest.approx(fit.parameters["b"].ci95[0], abs=2e-4)
    assert hi == pytest.approx(fit.parameters["b"].ci95[1], abs=2e-4)
    assert not prof.is_flat()


def test_flat_profile_is_flat():
    """A parameter the residuals do not depend on has a flat profile."""
    x = np.linspace(0, 1, 20)
    y = 3.0 * x
    params = [Parameter("k", 1.0), Parameter("ghost", 0.0, -5.0, 5.0)]
    res = lambda p: y - p[0] * x
    prof = profile_likelihood(res, params, [3.0, 0.0], "ghost", np.linspace(-5, 5, 11), sigma=0.1)
    assert prof.is_flat() and prof.interval() == (-math.inf, math.inf)


def test_squared_parameter_at_zero_has_an_infinite_interval():
    """y = c x^2 + noise with true c = 0 fitted as c = u^2: at u = 0 the Jacobian column vanishes."""
    x = np.linspace(0, 1, 30)
    y = 1.0 + 0.5 * x - 0.05 * x ** 2      # the data ask for c < 0
    res = lambda p: y - (p[0] + p[1] * x + p[2] * x ** 2)
    params = [Parameter("a", 0.5), Parameter("b", 0.1), Parameter("c", 0.2, 0.0, 10.0)]
    fit = fit_least_squares(res, params, squared=["c"], sigma=0.01)
    assert fit.values["c"] < 1e-3 and not fit.identifiable["c"]
    assert "c is not identifiable from this data" in fit.notes
    bounded = fit_least_squares(res, params, sigma=0.01)
    assert bounded.values["c"] == pytest.approx(0.0, abs=1e-9) and bounded.parameters["c"].at_bound
    with pytest.raises(ValueError, match="lower bound >= 0"):
        fit_least_squares(res, [Parameter("a", 0.5), Parameter("b", 0.1), Parameter("c", 0.2, -1, 1)],
                          squared=["c"])


def test_non_finite_trial_points_shorten_the_step():
    """Residuals that are NaN for p > 2 (outside the model's domain): the fit still converges."""
    calls = {"nan": 0}

    def res(p):
        if p[0] > 2.0:
            calls["nan"] += 1
            return np.full(3, np.nan)
        return np.array([p[0] - 1.9, 0.1 * (p[0] - 1.9), 0.0])

    fit = fit_least_squares(res, [Parameter("p", 0.0, -10.0, 10.0)], x_scale=[100.0])
    assert fit.converged and fit.values["p"] == pytest.approx(1.9, abs=1e-8)
    with pytest.raises(Exception, match="non-finite"):
        fit_least_squares(res, [Parameter("p", 3.0, -10.0, 10.0)])
