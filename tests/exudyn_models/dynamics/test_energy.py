"""dynamics/energy.py: the energy balance of the released sledge, friction and snow work included.

Reference: the balance itself, T + V + U + W_snow + W_friction + W_wall = const,
with T from Exudyn's mass matrix, V from the positions, U from the elements'
internal forces along a path from the stress-free reference (independent of
the time integration), the works from the powers recorded at every step.
The trapezoidal rule (spectral radius 1) conserves it to O(h^2) per unit time;
the start step has an O(h) offset of its own (zero initial accelerations, the
elements' mass matrix is singular: dynamics/flexible_ski.py).
"""
import numpy as np
import pytest

from exudyn_models.dynamics import Sledge, energy_balance, simulate
from exudyn_models.foundation import CoulombFriction, SideGuidance
from exudyn_models.ski import preset
from exudyn_models.snow import ElasticSnow, HypoplasticSnow

DURATION = 0.2


def balance(step, snow):
    sledge = Sledge(preset("4.1-H"), snow, elements=6, friction=CoulombFriction(0.05), guidance=SideGuidance(100e3))
    sledge.settle()
    sledge.release(3.0)
    result = simulate(sledge, DURATION, step, energy=True, spectral_radius=1.0, newton_tolerance=1e-10,
                      observe_every=1000)
    return energy_balance(sledge, result, every=int(round(0.02 / step)))


@pytest.fixture(scope="module")
def elastic():
    return {h: balance(h, ElasticSnow(6.25e6)) for h in (2e-3, 1e-3)}


def test_the_balance_closes_with_the_work_of_friction_and_snow(elastic):
    eb = elastic[1e-3]
    work = eb.work
    # energy goes into friction and the snow wall; gravity feeds it
    assert work["friction"][-1] > 5.0 and work["side_guidance"][-1] > 0.0
    assert eb.potential[-1] < eb.potential[0] - 20.0
    # after the start step the balance closes to 1e-4 of the energy exchanged
    assert eb.relative_error(start=1) < 1e-4, eb.relative_error(start=1)
    # without friction's and the snow's work it would not
    lost = (eb.mechanical[-1] - eb.mechanical[0]) / max(np.ptp(eb.kinetic + eb.potential), 1.0)
    assert abs(lost) > 100 * eb.relative_error(start=1)


def test_the_balance_converges_with_the_time_step(elastic):
    coarse, fine = elastic[2e-3].relative_error(start=1), elastic[1e-3].relative_error(start=1)
    assert fine < coarse                                    # O(h^2) for the trapezoidal rule
    start_coarse, start_fine = elastic[2e-3].start_offset(), elastic[1e-3].start_offset()
    assert start_fine == pytest.approx(start_coarse / 2, rel=0.3)     # the start step: O(h)


def test_hypoplastic_snow_dissipates_and_the_balance_still_closes():
    eb = balance(1e-3, HypoplasticSnow(6.25e6))
    assert eb.work["snow_pressure"][-1] > 0.0                # work left in the snow (it does not spring back)
    assert eb.relative_error(start=1) < 1e-3, eb.relative_error(start=1)
