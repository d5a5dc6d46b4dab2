"""3-D track: derivatives of the path quantities; lateral force on a turn; arc length."""
import math

import numpy as np
import pytest

from analysis.pointmass.geometry import GridSurface, QuadraticSurface, Track3D

G = 9.806


def test_local_derivatives_match_finite_differences():
    surf = QuadraticSurface(5.0, -0.5, 0.08, -0.003, 0.001, -0.006)
    x = np.linspace(0, 60, 121)
    track = Track3D(surf, x, 8 * np.tanh((x - 30) / 10))
    h = 1e-5
    for q, v in [(10.2, 12.0), (29.5, 20.0), (47.1, 25.0)]:
        loc = np.array(track.local(q, v, G))
        dq = (np.array(track.local(q + h, v, G)) - np.array(track.local(q - h, v, G))) / (2 * h)
        dv = (np.array(track.local(q, v + h, G)) - np.array(track.local(q, v - h, G))) / (2 * h)
        assert loc[1] == pytest.approx(dq[0], rel=1e-6, abs=1e-12)
        assert loc[4] == pytest.approx(dq[3], rel=1e-6, abs=1e-12)
        assert loc[6] == pytest.approx(dq[5], rel=1e-5, abs=1e-9)
        assert loc[7] == pytest.approx(dv[5], rel=1e-6)


def test_turn_on_a_horizontal_plane_needs_the_centripetal_force():
    """Horizontal plane, circular plan of radius R: N = m sqrt(g^2 + (v^2/R)^2) (Eq. 6.6), contact = g."""
    R = 40.0
    x = np.linspace(-30, 30, 241)
    track = Track3D(QuadraticSurface(), x, R - np.sqrt(R ** 2 - x ** 2))
    for q, v in [(-20.0, 10.0), (0.0, 15.0), (25.0, 20.0)]:
        loc = track.local(q, v, G)
        assert loc[5] == pytest.approx(math.hypot(G, v * v / R), rel=1e-7)
        assert loc[8] == pytest.approx(G, rel=1e-9)
        assert loc[3] == pytest.approx(0.0, abs=1e-12)
    assert track.arc_length(np.array([30.0]))[0] == pytest.approx(2 * R * math.asin(30 / R), rel=1e-8)


def test_grid_surface_reproduces_a_smooth_surface():
    xs, ys = np.linspace(0, 50, 26), np.linspace(-10, 10, 11)
    f = lambda x, y: 20 - 0.4 * x + 0.002 * x * x + 0.01 * y * y
    grid = GridSurface(xs, ys, f(xs[:, None], ys[None, :]))
    d = grid.derivatives(23.3, 2.7)
    assert d[0] == pytest.approx(f(23.3, 2.7), rel=1e-9)
    assert d[1] == pytest.approx(-0.4 + 0.004 * 23.3, rel=1e-7)
    assert d[5] == pytest.approx(0.02, rel=1e-6)
    with pytest.raises(ValueError, match="shape"):
        GridSurface(xs, ys, np.zeros((3, 3)))
