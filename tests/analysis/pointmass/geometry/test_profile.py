"""Profile geometry: derivatives, curvature, arc length against closed forms; bad profiles."""
import math

import numpy as np
import pytest

from analysis.cases import load_case, write_case
from analysis.pointmass.geometry import Profile, QuadraticSurface, Track3D

G = 9.806


def fd_local(geom, q, v, h=1e-5):
    """Central differences of local() in q and v."""
    lp, lm = np.array(geom.local(q + h, v, G)), np.array(geom.local(q - h, v, G))
    vp, vm = np.array(geom.local(q, v + h, G)), np.array(geom.local(q, v - h, G))
    return (lp - lm) / (2 * h), (vp - vm) / (2 * h)


def test_local_derivatives_match_finite_differences():
    x = np.linspace(0, 200, 81)
    prof = Profile(x, 40 * np.cos(x / 60) - 0.1 * x)
    for q, v in [(13.3, 7.0), (101.7, 22.0), (180.2, 15.0)]:
        loc = np.array(prof.local(q, v, G))
        dq, dv = fd_local(prof, q, v)
        # (qdot, dqdot_dq, dqdot_dv, a_t, da_t, n, dn_dq, dn_dv, contact)
        assert loc[1] == pytest.approx(dq[0], rel=1e-6, abs=1e-12)
        assert loc[2] == pytest.approx(dv[0], rel=1e-6)
        assert loc[4] == pytest.approx(dq[3], rel=1e-6, abs=1e-12)
        assert loc[6] == pytest.approx(dq[5], rel=1e-5, abs=1e-10)
        assert loc[7] == pytest.approx(dv[5], rel=1e-6, abs=1e-12)


def test_circular_arc_normal_force_and_arc_length_closed_form():
    """On a concave circular arc of radius R: N/m = g cos(alpha) + v^2 / R; s = R * angle."""
    R = 150.0
    x = np.linspace(-60, 60, 121)
    prof = Profile(x, R - np.sqrt(R ** 2 - x ** 2))
    for q, v in [(-40.0, 10.0), (0.0, 20.0), (35.0, 25.0)]:
        alpha = math.asin(q / R)
        n = prof.local(q, v, G)[5]
        assert n == pytest.approx(G * math.cos(alpha) + v * v / R, rel=1e-7)
        assert prof.local(q, v, G)[3] == pytest.approx(-G * math.sin(alpha), rel=1e-7)
    s = prof.arc_length(np.array([0.0, 30.0, 60.0]))
    exact = R * (np.arcsin(np.array([0.0, 30.0, 60.0]) / R) - math.asin(-60 / R))
    assert np.allclose(s, exact, rtol=1e-7)


def test_track3d_with_straight_plan_reproduces_the_profile():
    """A 3-D track y = 0 on z = c + cx x + cxx x^2 / 2 equals the profile of the same parabola."""
    c, cx, cxx = 30.0, -0.35, 0.002
    surf = QuadraticSurface(c, cx, 0.0, cxx, 0.0, 0.0)
    x = np.linspace(0, 150, 31)
    track = Track3D(surf, x, np.zeros_like(x))
    prof = Profile(x, c + cx * x + 0.5 * cxx * x * x)   # a quintic spline is exact for a parabola
    for q, v in [(5.0, 3.0), (77.7, 18.0), (140.0, 26.0)]:
        assert np.allclose(track.local(q, v, G), prof.local(q, v, G), rtol=1e-9, atol=1e-12)


def test_vertical_step_and_steep_segment_are_named(tmp_path):
    folder = write_case(tmp_path / "c", "straight_run",
                        {"profile": {"x": [0.0, 10.0, 10.5, 20.0], "z": [10.0, 8.0, 0.0, -1.0]},
                         "times": {"x": [15.0], "t": [2.0]}},
                        known={"mass": 80.0, "air_density": 1.0})
    table = load_case(folder).table("profile")
    with pytest.raises(ValueError, match=r"profile.csv, line 4, column 'z'.*vertical step"):
        Profile.from_table(table)
    with pytest.raises(ValueError, match="profile row 2.*x must increase.*vertical step"):
        Profile([0.0, 5.0, 5.0], [3.0, 2.0, 1.0])
