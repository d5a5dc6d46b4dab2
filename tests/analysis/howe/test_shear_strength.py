"""Lieu and Mote's strength (Eq. 4.5) as printed, and what it says about Sec. 4.4.2."""
import math

import numpy as np
import pytest

from analysis.howe import SNOW_FACTOR, lateral_force, lieu_mote_strength


def _printed(d_m, theta_deg, exponent_theta):
    """Eq. 4.5 written out with math.pow, angle in degrees in sin()'s argument."""
    front = 16120.0 / math.pow(math.sin(math.radians(theta_deg)), 3.7) - 15510.0
    return front * math.pow(39.37 * d_m, 0.7 - 0.37 * exponent_theta)


@pytest.mark.parametrize("d, theta_deg", [(0.002, 10.0), (0.01, 30.0), (0.02, 67.0), (0.03, 80.0)])
def test_formula_as_printed_and_the_snow_factor(d, theta_deg):
    theta = math.radians(theta_deg)
    ice = lieu_mote_strength(d, theta, medium="ice")
    assert ice == pytest.approx(_printed(d, theta_deg, theta_deg), rel=1e-12)
    assert lieu_mote_strength(d, theta) == pytest.approx(SNOW_FACTOR * ice, rel=1e-12)
    assert SNOW_FACTOR == 0.02
    rad = lieu_mote_strength(d, theta, medium="ice", exponent_angle="rad")
    assert rad == pytest.approx(_printed(d, theta_deg, theta), rel=1e-12)


def test_at_one_inch_the_exponent_drops_out():
    d = 1 / 39.37
    for theta_deg in (20.0, 50.0):
        theta = math.radians(theta_deg)
        front = 16120.0 / math.sin(theta) ** 3.7 - 15510.0
        assert lieu_mote_strength(d, theta, medium="ice") == pytest.approx(front, rel=1e-9)


def test_sec_4_4_2_shearing_holds_only_with_the_exponent_in_radians():
    """Sec. 4.4.2: at the end of the turn (v = 11 m/s, r = 6 m, 16 deg, 92 kg, edge angle
    67 deg) "snow is sheared by Eq. 4.5".  The lateral load per metre of edge is
    L / K ~ 1300 N/m (K = 1.6 m).  Finding: read as printed (exponent with theta in
    degrees, -24.1) the snow strength at 5-20 mm penetration is 4e4 to 1e19 N/m, far
    above the load: no shearing.  With theta in radians in the exponent (0.27) it is
    83-120 N/m, far below: shearing, as the text concludes."""
    load_per_m = lateral_force(92.0, 11.0, 6.0, math.radians(16), math.pi) / 1.6
    assert 1250 < load_per_m < 1350
    theta = math.radians(67.0)
    depths = np.array([0.005, 0.01, 0.02])
    as_printed = lieu_mote_strength(depths, theta)
    in_radians = lieu_mote_strength(depths, theta, exponent_angle="rad")
    assert np.all(as_printed > 30 * load_per_m)
    assert np.all(in_radians < 0.1 * load_per_m)
    assert np.all((80 < in_radians) & (in_radians < 125))


@pytest.mark.parametrize("kwargs, words", [
    (dict(depth=0.0, edge_angle=0.5), "depth must be > 0"),
    (dict(depth=0.01, edge_angle=0.0), "divides by sin"),
    (dict(depth=0.01, edge_angle=67.0), "radians"),
    (dict(depth=0.01, edge_angle=0.5, medium="slush"), "medium"),
    (dict(depth=0.01, edge_angle=0.5, exponent_angle="grad"), "exponent_angle"),
])
def test_bad_input(kwargs, words):
    with pytest.raises(ValueError, match=words):
        lieu_mote_strength(**kwargs)
