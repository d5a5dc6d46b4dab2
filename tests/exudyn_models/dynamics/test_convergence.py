"""Convergence of the sledge's time simulation with the time step and with the mesh.

Reference: the same run with a 4x finer step (time) or 24 elements per ski
(mesh).  The integrator is second order, the start (zero accelerations at the
release, see test_energy.py) first order, so the errors must fall at least
linearly with the step; with the mesh they must fall.
"""
import math

import numpy as np
import pytest

from exudyn_models.dynamics import Sledge, simulate
from exudyn_models.foundation import CoulombFriction, SideGuidance
from exudyn_models.ski import preset
from exudyn_models.snow import ElasticSnow

DURATION = 0.4


def final(step, elements):
    s = Sledge(preset("4.1-H"), ElasticSnow(6.25e6), elements=elements, friction=CoulombFriction(0.05),
               guidance=SideGuidance(100e3))
    s.settle()
    s.release(3.0)
    simulate(s, DURATION, step, observe_every=1000)
    f, obs = s.frame_state(), s.observe(DURATION)
    return np.array([f["heading"], f["Y"], obs["right.max_penetration"]])


def test_the_errors_fall_with_the_time_step():
    reference = final(5e-4, 6)
    errors = np.array([np.abs(final(h, 6) - reference) for h in (4e-3, 2e-3, 1e-3)])
    for quantity in (0, 1, 2):                                    # heading, position, penetration
        e = errors[:, quantity]
        orders = np.log2(e[:-1] / e[1:])
        assert np.all(orders > 0.8), (quantity, e, orders)
    assert errors[-1, 0] < 1e-4 and errors[-1, 1] < 5e-4           # rad, m after 1.2 m of track


@pytest.mark.slow
def test_the_results_converge_with_the_mesh():
    reference = final(2e-3, 24)
    coarse, finer = (np.abs(final(2e-3, n) - reference) for n in (6, 12))
    assert finer[0] < coarse[0] and finer[2] < coarse[2], (coarse, finer)     # heading, penetration
    assert finer[0] < math.radians(0.1)
