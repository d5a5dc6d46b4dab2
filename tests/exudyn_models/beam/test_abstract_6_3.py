"""Abstract 6.3: Fz = 2 kN, My = 20 N m, Mx = 55 N m on hard snow -> edging angle 58 deg, peak 250 kPa.

Finding, stated rather than forced: for ski A (the abstract does not name its
ski) no single snow stiffness k gives both numbers.  The edging torque is
Fz times the lever of the snow's resultant, and on hard snow the resultant sits
at the edge, so 55 N m / 2 kN = 27.5 mm (less than the half width) needs a
wide contact, i.e. a small edge angle.  58 deg needs soft snow (k about
2.3e6 N/m^3, peak about 125 kPa); 250 kPa needs k about 2.6e7 N/m^3 (edge
angle about 18 deg); on hard snow (k = 1e8) the angle is about 7 deg.
"""
import functools
import math

import pytest
from scipy.optimize import brentq

from exudyn_models.beam import BootLoad, SkiSystem
from exudyn_models.ski import ski_A
from exudyn_models.snow import ElasticSnow
from exudyn_models.solvers import solve_for_edging_torque

LOAD = BootLoad(2000.0, My=20.0)


@functools.lru_cache(maxsize=None)   # brentq returns a point it evaluated: the roots are not solved again
def solve(log10_k):
    return solve_for_edging_torque(SkiSystem(ski_A(), ElasticSnow(10 ** log10_k), elements=24), LOAD, 55.0)


def test_the_k_of_58_degrees_and_the_k_of_250_kpa_differ_by_a_decade():
    k58 = brentq(lambda lk: math.degrees(solve(lk).edge_angle) - 58.0, 6.0, 7.3, xtol=1e-3)
    k250 = brentq(lambda lk: solve(lk).running.max_pressure - 250e3, 6.5, 8.5, xtol=1e-3)
    at58, at250 = solve(k58), solve(k250)
    assert at58.Mx == pytest.approx(55.0, rel=1e-4) and at250.Mx == pytest.approx(55.0, rel=1e-4)
    assert k250 - k58 > 0.9                                           # a factor of about ten in k
    assert at58.running.max_pressure < 0.6 * 250e3                      # soft enough for 58 deg: low peak
    assert math.degrees(at250.edge_angle) < 0.5 * 58.0                  # hard enough for 250 kPa: flat ski
    hard = solve(8.0)
    assert math.degrees(hard.edge_angle) < 10.0
