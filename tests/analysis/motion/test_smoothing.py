"""Smoothing splines of trajectories and their analytic derivatives."""
import numpy as np
import pytest

from analysis.motion.smoothing import noise_level, smooth_trajectories


def test_derivatives_of_a_smoothed_sine_are_close_to_the_true_ones():
    rng = np.random.default_rng(0)
    t = np.linspace(0, 1, 181)
    y = np.sin(6 * t) + rng.normal(0, 0.002, t.size)
    for degree, sigma in ((3, None), (5, 0.002)):
        s = smooth_trajectories(t, y, degree=degree, sigma=sigma)
        inner = slice(20, -20)
        assert np.sqrt(np.mean((s(t)[inner, 0] - np.sin(6 * t[inner])) ** 2)) < 0.002
        # acceleration amplitude 36: within 10 % of it
        assert np.sqrt(np.mean((s(t, 2)[inner, 0] + 36 * np.sin(6 * t[inner])) ** 2)) < 3.6


def test_noise_level_estimate():
    rng = np.random.default_rng(1)
    t = np.linspace(0, 2, 401)
    y = np.c_[np.cos(3 * t), t ** 2] + rng.normal(0, [0.01, 0.003], (t.size, 2))
    assert np.allclose(noise_level(y), [0.01, 0.003], rtol=0.15)


def test_times_must_increase():
    t = np.r_[np.linspace(0, 1, 20), 0.9]
    with pytest.raises(ValueError, match="times must increase strictly"):
        smooth_trajectories(t, np.zeros(21))


def test_the_gcv_parameter_is_scipys():
    """gcv_lambdas (one eigendecomposition for all columns) against scipy's own GCV search in
    make_smoothing_spline (Hutchinson & de Hoog's banded trace): the same parameter up to the
    search's tolerance and the same spline, on uneven and even sampling."""
    from scipy.interpolate import make_smoothing_spline

    from analysis.motion.smoothing import gcv_lambdas
    rng = np.random.default_rng(1)
    for t in (np.sort(rng.uniform(0.0, 3.0, 40)), np.linspace(0.0, 3.0, 300)):
        y = np.column_stack([np.sin(2 * t) + 0.05 * rng.standard_normal(t.size),
                             t ** 2 + 0.2 * rng.standard_normal(t.size)])
        lams = gcv_lambdas(t, y)
        for k in range(2):
            ref = make_smoothing_spline(t, y[:, k])                  # scipy finds lam by GCV itself
            ours = make_smoothing_spline(t, y[:, k], lam=lams[k])
            assert np.max(np.abs(ours(t) - ref(t))) < 1e-4 * np.std(y[:, k])
        assert np.all((lams > 0) & (lams < 0.9 * t.size))           # inside the searched range (0, n)
