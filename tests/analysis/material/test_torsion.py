"""GJ(x) from a torsion test (seed Sec. 5.2, the torsion analogue of h = h1 + h2)."""
import numpy as np
import pytest

from analysis.material.synthetic import reference_GJ
from analysis.material.torsion import (TorsionSetup, TorsionTest, naive_torsional_stiffness,
                                       twist_from_stiffness)

SIGMA = np.radians(0.02)     # inclinometer: 0.02 deg per reading


def test_twist_of_a_uniform_ski_is_linear():
    s = TorsionSetup(0.0, -0.75)
    x = np.linspace(-0.7, -0.05, 14)
    assert np.allclose(twist_from_stiffness(x, lambda z: np.full_like(z, 80.0), 20.0, s),
                       20.0 / 80.0 * np.abs(x), atol=1e-12)


def test_uniform_ski_without_noise_gives_its_GJ_exactly():
    s = TorsionSetup(0.0, 0.85)
    x = np.arange(0.02, 0.84, 0.02)
    prof = TorsionTest(s, lam=1e-3).fit(x, 25.0 / 70.0 * x, 25.0)
    assert np.allclose(prof.value(np.linspace(*prof.trusted, 30)), 70.0, rtol=1e-8)


@pytest.mark.parametrize("setup", [TorsionSetup(0.0, 0.85), TorsionSetup(0.0, -0.75)],
                         ids=["shovel", "tail"])
@pytest.mark.parametrize("seed", range(3))
def test_GJ_within_5_percent_and_better_than_differences(setup, seed):
    rng = np.random.default_rng(seed)
    lo, hi = setup.interval
    x = np.arange(lo + 0.02, hi - 1e-9, 0.02)
    phi = twist_from_stiffness(x, reference_GJ, 20.0, setup)
    noisy = phi + rng.normal(0, SIGMA, x.size) - rng.normal(0, SIGMA, x.size)
    prof = TorsionTest(setup, sigma=SIGMA * np.sqrt(2)).fit(x, noisy, 20.0)
    xt = np.linspace(*prof.trusted, 300)
    err = np.max(np.abs(prof.value(xt) / reference_GJ(xt) - 1))
    xn, GJn = naive_torsional_stiffness(x, noisy, 20.0, setup)
    mid = (xn >= prof.trusted[0]) & (xn <= prof.trusted[1])
    naive = np.max(np.abs(GJn[mid] / reference_GJ(xn[mid]) - 1))
    assert err < 0.05
    assert naive > 3 * err


def test_bad_torsion_set_ups():
    with pytest.raises(ValueError, match="coincide"):
        TorsionTest(TorsionSetup(0.1, 0.1))
    with pytest.raises(ValueError, match="torque_point = 1.5 m lies outside the ski"):
        TorsionTest(TorsionSetup(0.0, 1.5), ski_extent=(-0.8, 0.9))
    with pytest.raises(ValueError, match="torque difference must be > 0"):
        TorsionTest(TorsionSetup(0.0, 0.8)).fit(np.linspace(0.1, 0.7, 8), np.ones(8), 0.0)
