"""The turn curve of the turn_track model against closed forms and an independent ODE solution."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from analysis.track.turn_curve import pose_derivatives, turn_curve, turning_direction


def grid(length=30.0, n=800):
    return np.unique(np.concatenate([np.linspace(-3.0, length + 3.0, n), [0.0]]))


@pytest.mark.parametrize("direction", [1.0, -1.0])
def test_constant_radius_is_the_exact_circle(direction):
    s = grid()
    r = 14.3
    c = turn_curve([2.0, -1.0], 0.05, 0.4, s, np.full_like(s, r), direction)
    # centre of the circle: anchor + offset m0 + m0 r direction (left normal for a left turn)
    m0 = np.array([-math.sin(0.4), math.cos(0.4)])
    centre = np.array([2.0, -1.0]) + 0.05 * m0 + direction * r * m0
    assert np.max(np.abs(np.hypot(*(c.xy - centre).T) - r)) < 1e-10
    rng = np.random.default_rng(0)
    ang = rng.uniform(0, 1.5, 25)
    rho = r + rng.uniform(-0.5, 0.5, 25)
    pts = centre + rho[:, None] * np.column_stack([np.cos(ang), np.sin(ang)])
    d = c.distances(pts)
    np.testing.assert_allclose(d.d, rho - r, atol=1e-10)           # positive outside the turn


def test_growing_radius_matches_an_independent_ode_solution():
    r0, g, theta0 = 12.0, 0.01, -0.3
    s = grid(40.0, 1200)
    c = turn_curve([0.0, 0.0], 0.0, theta0, s, r0 * (1 + g * s), 1.0)
    sol = solve_ivp(lambda t, q: [math.cos(q[2]), math.sin(q[2]), 1.0 / (r0 * (1 + g * t))], (0, 40.0),
                    [0.0, 0.0, theta0], t_eval=np.linspace(0, 40, 21), rtol=1e-12, atol=1e-12)
    xy = np.column_stack([np.interp(sol.t, s, c.xy[:, 0]), np.interp(sol.t, s, c.xy[:, 1])])
    # linear interpolation between 3.4 cm grid points: chord error r - sqrt(r^2 - ds^2/4) ~ 1e-5 m
    assert np.max(np.hypot(*(xy - sol.y[:2].T).T)) < 2e-5
    # points off the curve along its normal: the distances come back
    th = sol.y[2]
    n_out = -np.column_stack([-np.sin(th), np.cos(th)])          # left turn: outside is to the right
    off = np.linspace(-0.2, 0.2, 21)
    d = c.distances(sol.y[:2].T + off[:, None] * n_out)
    np.testing.assert_allclose(d.d, off, atol=1e-6)
    np.testing.assert_allclose(d.s, sol.t, atol=1e-4)


def test_pose_derivatives_equal_finite_differences():
    s = grid()
    radius = 13.0 * (1 + 0.02 * s)
    rng = np.random.default_rng(1)
    base = turn_curve([1.0, 2.0], 0.1, 1.1, s, radius, -1.0)
    pts = base.xy[::60] + 0.3 * rng.standard_normal((len(base.xy[::60]), 2))
    d0 = base.distances(pts)
    da, dth = pose_derivatives(base, d0)
    h = 1e-6
    fa = (turn_curve([1.0, 2.0], 0.1 + h, 1.1, s, radius, -1.0).distances(pts).d - d0.d) / h
    fth = (turn_curve([1.0, 2.0], 0.1, 1.1 + h, s, radius, -1.0).distances(pts).d - d0.d) / h
    np.testing.assert_allclose(da, fa, atol=1e-4)
    np.testing.assert_allclose(dth, fth, atol=1e-4 * 30)


def test_turning_direction_and_bad_grids():
    t = np.linspace(0, 1, 10)
    assert turning_direction(np.cos(t), np.sin(t)) == 1.0
    assert turning_direction(np.cos(t), -np.sin(t)) == -1.0
    with pytest.raises(ValueError, match="contain s = 0"):
        turn_curve([0, 0], 0, 0, np.linspace(1, 5, 10), np.ones(10), 1.0)
    with pytest.raises(ValueError, match="positive and finite"):
        s = grid()
        turn_curve([0, 0], 0, 0, s, np.where(s > 5, -1.0, 1.0), 1.0)
