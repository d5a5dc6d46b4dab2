"""Plane fit and projection (Sec. 4.3.4, 5.2): a circle drawn in a tilted plane."""
import numpy as np
import pytest

from analysis.track import fit_circle_algebraic, fit_plane, plane_from_normal


def _tilted_circle(n=30, noise=0.0, seed=0):
    rng = np.random.default_rng(seed)
    t = np.radians(np.linspace(0, 120, n))
    local = np.column_stack([4 + 9 * np.cos(t), -1 + 9 * np.sin(t), noise * rng.normal(size=n)])
    a = np.radians(20)                           # slope: rotate about the x axis
    Rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    return local @ Rx.T + np.array([100.0, 50.0, 1500.0]), Rx[:, 2]


def test_best_fit_plane_recovers_the_slope_and_projection_keeps_the_radius():
    points, normal = _tilted_circle()
    plane = fit_plane(points)
    assert abs(plane.normal @ normal) == pytest.approx(1.0, abs=1e-12)
    assert plane.heights(points) == pytest.approx(np.zeros(len(points)), abs=1e-9)
    a, b = plane.coordinates(points)
    assert fit_circle_algebraic(a, b).radius == pytest.approx(9.0, rel=1e-10)


def test_projection_onto_a_given_snow_plane():
    points, normal = _tilted_circle(noise=0.02, seed=1)      # the edge also penetrates +- 2 cm
    plane = plane_from_normal(normal, origin=points[0])
    a, b = plane.coordinates(points)
    assert fit_circle_algebraic(a, b).radius == pytest.approx(9.0, rel=1e-10)
    assert np.allclose(np.cross(plane.axis_1, plane.axis_2), plane.normal)


@pytest.mark.parametrize("call, words", [
    (lambda: fit_plane(np.zeros((2, 3))), "at least 3"),
    (lambda: fit_plane(np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2.0]])), "collinear"),
    (lambda: fit_plane(np.zeros((4, 2))), r"shape \(n, 3\)"),
    (lambda: plane_from_normal([0, 0, 0]), "non-zero"),
    (lambda: plane_from_normal([1, 0, 0]), "parallel"),
])
def test_bad_input(call, words):
    with pytest.raises(ValueError, match=words):
        call()
