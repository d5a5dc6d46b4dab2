"""The traverse on an inclined plane (Eq. 2.22-2.24): geometry, and what Tab. 2.2 implies."""
import math
from pathlib import Path

import numpy as np
import pytest

from analysis.cases import read_table

from analysis.pointmass.geometry import InclinedPlane, closed_form

DATA = Path(__file__).parents[3] / "data" / "pointmass"
G = 9.806


def test_along_track_gravity_and_normal_force():
    plane = InclinedPlane.from_degrees(18.0, 50.0)
    loc = plane.local(3.0, 8.0, G)
    assert loc[3] == pytest.approx(G * math.sin(math.radians(18)) * math.cos(math.radians(50)))
    assert loc[5] == pytest.approx(G * math.cos(math.radians(18)))
    # the Cartesian description agrees: the tangent lies on the plane and on the line
    gval, Gm, c = plane.constraints(plane.position(7.0), 5.0 * plane.direction)
    assert np.allclose(gval, 0.0, atol=1e-12) and np.allclose(Gm @ plane.direction, 0.0, atol=1e-12)
    assert -G * plane.direction[2] == pytest.approx(loc[3])


def test_closed_form_solves_the_ode():
    """s'' = a + b s'^2 checked by differentiating the closed form numerically (all branches)."""
    t = np.linspace(0.0, 4.0, 401)
    for a, b, v0 in [(2.0, -0.004, 0.5), (2.0, -0.004, 30.0), (-0.8, -0.004, 12.0), (0.0, -0.01, 5.0),
                     (1.5, 0.0, 2.0)]:
        s, v = closed_form(t, a, b, v0)
        assert s[0] == pytest.approx(0.0, abs=1e-14) and v[0] == pytest.approx(v0)
        ok = v > 0.5
        acc = np.gradient(v, t)
        assert np.allclose(acc[ok][1:-1], (a + b * v * v)[ok][1:-1], rtol=1e-3, atol=1e-4)
        assert np.allclose(np.gradient(s, t)[1:-1], v[1:-1], rtol=1e-3, atol=1e-4)


def test_seed_table_2_2_speeds_exceed_what_eq_2_22_allows_on_25_m():
    """Tab. 2.2 disagrees with Eq. 2.22 and the stated setup (25 m, 18 deg, 40 deg to the horizontal).

    Even with no drag (CdA = 0), v_f^2 = v0^2 + 2 a L with a = g (sin a cos b - mu cos a) stays below
    the table's final speeds, whether the 40 degrees are read to the horizontal (beta = 50) or to
    the fall line (beta = 40).  The filmed run must have been longer or steeper than stated; this
    test records the disagreement (reference: tests/data/pointmass/README.md).
    """
    rows = read_table(DATA / "tab_2_2.csv", ("mu", "v0", "vf"), min_rows=3)
    alpha = math.radians(18.0)
    for beta_deg in (50.0, 40.0):
        beta = math.radians(beta_deg)
        for mu, v0, vf in zip(rows["mu"], rows["v0"], rows["vf"]):
            a = G * (math.sin(alpha) * math.cos(beta) - mu * math.cos(alpha))
            vf_max = math.sqrt(v0 ** 2 + 2 * a * 25.0)
            assert vf_max < vf, (beta_deg, mu, vf_max, vf)
