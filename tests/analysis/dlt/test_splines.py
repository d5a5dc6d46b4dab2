"""Smoothing splines: the cubic one against scipy's make_smoothing_spline, the quintic by its
closed-form properties (Reinsch / Woltring: exact for polynomials in the penalty's null space,
interpolation for lam -> 0, least-squares polynomial for lam -> infinity)."""
import numpy as np
import pytest
from scipy.interpolate import make_smoothing_spline

from analysis.dlt.splines import SmoothingSpline, SplineSmoother


def noisy_sine(n=150, sigma=0.1, seed=0):
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 2, n))
    return t, np.sin(3 * t) + sigma * rng.standard_normal(n)


@pytest.mark.parametrize("lam", [1e-6, 1e-3, 1e-1])
def test_cubic_equals_scipy_at_fixed_lam(lam):
    t, y = noisy_sine()
    ref = make_smoothing_spline(t, y, lam=lam)
    fit = SmoothingSpline(3, lam=lam).fit(t, y)
    tt = np.linspace(0.05, 1.95, 300)
    assert np.max(np.abs(fit(tt) - ref(tt))) < 1e-7
    assert np.max(np.abs(fit(tt, 1) - ref(tt, 1))) < 1e-6


def test_cubic_gcv_close_to_scipy():
    t, y = noisy_sine()
    ref = make_smoothing_spline(t, y)          # scipy's GCV
    fit = SmoothingSpline(3).fit(t, y)
    assert np.max(np.abs(fit(t) - ref(t))) < 1e-3 * np.ptp(y)


def test_csaps_p_is_lam():
    t, y = noisy_sine()
    a = SmoothingSpline(3, p=0.999).fit(t, y)
    b = SmoothingSpline(3, lam=0.001 / 0.999).fit(t, y)
    assert np.allclose(a(t), b(t))


@pytest.mark.parametrize("degree, exact", [(3, 1), (5, 2)])
def test_penalty_null_space_is_reproduced(degree, exact):
    t = np.linspace(0, 3, 40) ** 1.2
    coef = [0.7, -2.0, 1.0][-(exact + 1):]
    y = np.polyval(coef, t)
    for lam in (1e-3, 1e3, 1e9):
        fit = SmoothingSpline(degree, lam=lam).fit(t, y)
        assert np.max(np.abs(fit(t) - y)) < 1e-8
        assert np.max(np.abs(fit(t, 1) - np.polyval(np.polyder(coef), t))) < 1e-6


def test_quintic_limits():
    t, y = noisy_sine(60)
    interp = SmoothingSpline(5, lam=1e-20).fit(t, y)     # lam in t units: 1e-20 s^5 is ~1e-13 per sample^5
    assert np.max(np.abs(interp(t) - y)) < 1e-6 and interp.edf[0] > 59.9
    stiff = SmoothingSpline(5, lam=1e12).fit(t, y)
    quad = np.polyval(np.polyfit(t, y, 2), t)
    assert np.max(np.abs(stiff(t) - quad)) < 1e-5 and abs(stiff.edf[0] - 3) < 1e-3


def test_quintic_acceleration_beats_cubic():
    """On a smooth path sampled at 180 Hz with 1 cm noise (seed Sec. 3.2.2), the quintic spline's
    second derivative is closer to the truth than the cubic's (GCV for both)."""
    t = np.arange(180) / 180.0
    truth = lambda tt, nu=0: [np.sin(4 * tt) + tt ** 2, 4 * np.cos(4 * tt) + 2 * tt, -16 * np.sin(4 * tt) + 2][nu]
    rng = np.random.default_rng(3)
    errs = {3: [], 5: []}
    for _ in range(5):
        y = truth(t) + 0.01 * rng.standard_normal(t.size)
        for deg in (3, 5):
            fit = SmoothingSpline(deg).fit(t, y)
            inner = slice(20, -20)
            errs[deg].append(np.sqrt(np.mean((fit(t, 2) - truth(t, 2))[inner] ** 2)))
    assert np.mean(errs[5]) < np.mean(errs[3])


def test_multi_column_gcv_per_column():
    t, y = noisy_sine()
    Y = np.stack([y, 10 * y + 5, np.sin(3 * t)], axis=1)
    fit = SmoothingSpline(5).fit(t, Y)
    single = SmoothingSpline(5).fit(t, y)
    assert fit(t).shape == (t.size, 3)
    assert np.allclose(fit(t)[:, 0], single(t), atol=1e-6)
    assert np.allclose(fit(t)[:, 1], 10 * single(t) + 5, atol=1e-5)   # GCV is scale-free
    assert fit.edf[2] > fit.edf[0]                                      # noise-free column: less smoothing


def test_smoother_reuse_matches_fit():
    t, y = noisy_sine()
    sm = SplineSmoother(t, 5)
    assert np.allclose(sm.fitted(y, 1e-5), SmoothingSpline(5, lam=1e-5).fit(t, y)(t), atol=1e-10)
    assert sm.edf(1e-5) == pytest.approx(SmoothingSpline(5, lam=1e-5).fit(t, y).edf[0])


def test_bad_input():
    t, y = noisy_sine(10)
    with pytest.raises(ValueError, match="degree"):
        SmoothingSpline(4)
    with pytest.raises(ValueError, match="either lam or p"):
        SmoothingSpline(3, lam=1.0, p=0.5)
    with pytest.raises(ValueError, match="strictly increasing"):
        SmoothingSpline(3).fit(t[::-1], y)
    y2 = y.copy()
    y2[3] = np.nan
    with pytest.raises(ValueError, match="finite"):
        SmoothingSpline(3).fit(t, y2)
    with pytest.raises(ValueError, match="at least"):
        SmoothingSpline(5).fit(t[:4], y[:4])
