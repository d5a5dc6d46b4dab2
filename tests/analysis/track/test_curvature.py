"""Curvature along a smoothed track (seed Eq. 4.15/4.16) on known curves."""
import math

import numpy as np
import pytest
from scipy.interpolate import make_smoothing_spline
from scipy.special import fresnel

from analysis.track import curvature_from_derivatives, smooth_track
from analysis.track.curvature import GCV, _penalty_matrix


def test_eq_4_15_on_an_ellipse_with_exact_derivatives():
    a, b = 5.0, 2.0
    t = np.linspace(0, 2 * np.pi, 50)
    k = curvature_from_derivatives(-a * np.sin(t), b * np.cos(t), -a * np.cos(t), -b * np.sin(t))
    assert k == pytest.approx(a * b / (a ** 2 * np.sin(t) ** 2 + b ** 2 * np.cos(t) ** 2) ** 1.5, rel=1e-13)


@pytest.mark.parametrize("direction", [1, -1])
def test_circle_radius_recovered_in_the_interior(direction):
    """Noise-free arc of r = 15 m, 40 points over 90 deg: GCV smoothing gives r within
    0.1 % from 6 points in (3 points in the end effect is still 2 %, see
    test_natural_spline_ends_pull_curvature_to_zero); the sign of kappa follows the
    turning direction."""
    t = np.radians(np.linspace(0, 90, 40))[::direction]
    tr = smooth_track(3 + 15 * np.cos(t), -2 + 15 * np.sin(t))
    inner = tr.interior_mask()
    assert tr.lam_source == "gcv"
    assert tr.radius()[inner] == pytest.approx(15.0, rel=1e-3)
    assert np.all(np.sign(tr.curvature()[inner]) == direction)


def test_clothoid_curvature_recovered():
    """Clothoid x + i y = int exp(i u^2 / (2 A^2)) du has kappa(s) = s / A^2."""
    A = 20.0
    s = np.linspace(2.0, 40.0, 60)
    S, C = fresnel(s / (A * math.sqrt(math.pi)))
    x, y = A * math.sqrt(math.pi) * C, A * math.sqrt(math.pi) * S
    tr = smooth_track(x, y)
    inner = tr.interior_mask()
    kappa = tr.curvature()[inner]
    assert kappa == pytest.approx(s[inner] / A ** 2, rel=2e-3, abs=1e-5)


def test_natural_spline_ends_pull_curvature_to_zero():
    """Stated limitation: the smoothing spline is natural (x'' = y'' = 0 at both ends),
    so kappa(s) = 0 exactly at the first and last point, whatever the data."""
    t = np.radians(np.linspace(0, 90, 40))
    tr = smooth_track(15 * np.cos(t), 15 * np.sin(t))
    assert tr.curvature(tr.s[[0, -1]]) == pytest.approx([0.0, 0.0], abs=1e-9)
    r = tr.radius()
    assert abs(r[3] / 15 - 1) > 0.01 and abs(r[6] / 15 - 1) < 1e-3


def test_hat_matrix_of_the_gcv_is_scipys_smoother():
    """(I + lam K)^-1 y (Reinsch form used for GCV) equals make_smoothing_spline's fit."""
    rng = np.random.default_rng(2)
    s = np.sort(rng.uniform(0, 10, 30))
    y = np.sin(s) + rng.normal(0, 0.1, 30)
    K = _penalty_matrix(s)
    for lam in (1e-3, 0.1, 3.0):
        mine = np.linalg.solve(np.eye(30) + lam * K, y)
        assert mine == pytest.approx(make_smoothing_spline(s, y, lam=lam)(s), abs=1e-10)


def test_gcv_score_matches_its_definition_and_its_minimum_is_found():
    rng = np.random.default_rng(4)
    s = np.linspace(0, 20, 40)
    xy = np.column_stack([s, 0.05 * s ** 2]) + rng.normal(0, 0.05, (40, 2))
    gcv = GCV(s, xy)
    K = _penalty_matrix(s)
    for lam in (0.01, 1.0):
        H = np.linalg.inv(np.eye(40) + lam * K)
        rss = np.sum(((np.eye(40) - H) @ xy) ** 2)
        assert gcv.score(lam) == pytest.approx(40 * rss / np.trace(np.eye(40) - H) ** 2, rel=1e-8)
        assert gcv.effective_dof(lam) == pytest.approx(np.trace(H), rel=1e-8)
    best = gcv.minimize()
    grid = np.logspace(-4, 4, 400)
    assert gcv.score(best) <= min(gcv.score(g) for g in grid) * (1 + 1e-9)


def test_noisier_tracks_are_smoothed_more():
    rng = np.random.default_rng(6)
    t = np.radians(np.linspace(0, 120, 40))
    x, y = 12 * np.cos(t), 12 * np.sin(t)
    lams = [smooth_track(x + rng.normal(0, sd, 40), y + rng.normal(0, sd, 40)).lam for sd in (0.005, 0.05)]
    assert lams[1] > 10 * lams[0]


def test_smoothing_does_not_depend_on_the_frame():
    """One lam for both coordinates: the radius is unchanged when the track is turned."""
    rng = np.random.default_rng(8)
    t = np.radians(np.linspace(0, 100, 30))
    x, y = 10 * np.cos(t) + rng.normal(0, 0.03, 30), 10 * np.sin(t) + rng.normal(0, 0.03, 30)
    a = 1.1
    tr = smooth_track(x, y)
    rot = smooth_track(math.cos(a) * x - math.sin(a) * y, math.sin(a) * x + math.cos(a) * y)
    assert rot.lam == pytest.approx(tr.lam, rel=1e-6)
    assert rot.curvature() == pytest.approx(tr.curvature(), rel=1e-6, abs=1e-9)


def test_manual_smoothing_parameter():
    t = np.radians(np.linspace(0, 90, 20))
    x, y = 15 * np.cos(t) + 0.01 * np.sin(7 * t), 15 * np.sin(t)
    tr = smooth_track(x, y, lam=0.0)
    assert tr.lam_source == "given" and tr.lam == 0.0
    assert tr.residuals() == pytest.approx(np.zeros(20), abs=1e-9)       # interpolation
    assert tr.effective_dof == pytest.approx(20.0)
    stiff = smooth_track(x, y, lam=1e6)
    assert stiff.effective_dof < 2.1                                        # nearly a straight line


@pytest.mark.parametrize("x, y, kwargs, words", [
    ([0, 1, 1, 2, 3], [0, 0, 0, 1, 2], {}, "point 2 repeats point 1"),
    ([0, 1, 2, 3], [0, 1, 2, 4], {}, "at least 5"),
    ([0, 1, 2, 3, 4], [0, 1, 2, 3, 5], {"lam": -1.0}, "lam must be >= 0"),
    ([0, 1, 2, 3, 4], [0, 1, np.inf, 3, 5], {}, "y is not finite at point 2"),
])
def test_bad_tracks_get_a_clear_error(x, y, kwargs, words):
    with pytest.raises(ValueError, match=words):
        smooth_track(x, y, **kwargs)
