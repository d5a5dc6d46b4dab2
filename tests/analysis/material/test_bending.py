"""EI(x) from a three-point bending test (seed Sec. 5.2, Eq. 5.5) against known stiffness."""
import numpy as np
import pytest

from analysis.material.bending import (BendingSetup, BendingTest, deflection_from_stiffness,
                                       naive_flexural_stiffness)
from analysis.material.load_steps import load_difference
from analysis.material.synthetic import REFERENCE_SETUP, reference_EI, synthetic_bending_test

GAUGE = 1e-5          # dial gauge: 0.01 mm standard deviation per reading


def test_uniform_beam_shape_is_the_textbook_point_load_deflection():
    """G(x): h(a)=h(b)=h''(a)=h''(b)=0, G'' = -M/F, jump of G''' = 1 at p, midspan F L^3 / (48 EI)."""
    s = BendingSetup(-0.8, 0.8, 0.0)
    L = s.span
    assert s.uniform_deflection(np.array([0.0]))[0] == pytest.approx(L ** 3 / 48, rel=1e-12)
    x = np.linspace(-0.79, 0.79, 41)
    assert np.allclose(s.uniform_deflection(x, 2), -s.moment(x, 1.0), atol=1e-12)
    s2 = BendingSetup(-0.75, 0.85, 0.1)
    ends = np.array([s2.support_tail, s2.support_shovel])
    assert np.allclose(s2.uniform_deflection(ends), 0, atol=1e-14)
    assert np.allclose(s2.uniform_deflection(ends, 2), 0, atol=1e-14)
    jump = s2.uniform_deflection(np.array([0.1 + 1e-9]), 3) - s2.uniform_deflection(np.array([0.1 - 1e-9]), 3)
    assert jump[0] == pytest.approx(1.0, rel=1e-9)


def test_reference_integrator_reproduces_the_closed_form_for_uniform_EI():
    s = REFERENCE_SETUP
    x = np.linspace(-0.7, 0.8, 31)
    h = deflection_from_stiffness(x, lambda z: np.full_like(z, 120.0), 200.0, s)
    assert np.allclose(h, 200.0 / 120.0 * s.uniform_deflection(x), rtol=0, atol=1e-9 * h.max())


def test_uniform_ski_without_noise_gives_its_EI_exactly():
    s = REFERENCE_SETUP
    x = np.arange(-0.74, 0.845, 0.02)
    h = 200.0 / 95.0 * s.uniform_deflection(x)
    prof = BendingTest(s, lam=1e-3).fit(x, h, 200.0)
    xt = np.linspace(*prof.trusted, 50)
    assert np.allclose(prof.value(xt), 95.0, rtol=1e-6)
    assert prof.diagnostics["EI_at_load_point_from_jump"] == pytest.approx(95.0, rel=1e-6)


@pytest.mark.parametrize("seed", range(5))
def test_EI_within_5_percent_over_middle_80_percent_and_far_better_than_second_differences(seed):
    """Known EI(x) (30..160 N m^2), loads 50 and 250 N, readings every 2 cm with 0.01 mm noise."""
    syn = synthetic_bending_test(np.random.default_rng(seed), gauge_sigma=GAUGE)
    diff = load_difference(np.tile(syn.x, 2), np.repeat(syn.loads, syn.x.size), syn.h.ravel())
    assert diff.load_change == pytest.approx(200.0)
    test = BendingTest(syn.setup, sigma=GAUGE * diff.noise_factor)
    prof = test.fit(diff.x, diff.delta, diff.load_change)
    lo, hi = prof.trusted
    assert (hi - lo) == pytest.approx(0.8 * syn.setup.span)
    xt = np.linspace(lo, hi, 400)
    spline_error = np.max(np.abs(prof.value(xt) / syn.EI(xt) - 1))
    xn, EIn = naive_flexural_stiffness(diff.x, diff.delta, diff.load_change, syn.setup)
    mid = (xn >= lo) & (xn <= hi)
    naive_error = np.max(np.abs(EIn[mid] / syn.EI(xn[mid]) - 1))
    assert spline_error < 0.05
    assert naive_error > 5 * spline_error
    # the jump of h''' at the load point gives EI(p) independently of h''
    assert prof.diagnostics["EI_at_load_point_from_jump"] == pytest.approx(syn.EI(0.0), rel=0.05)


def test_residuals_are_at_the_noise_level():
    syn = synthetic_bending_test(np.random.default_rng(11), gauge_sigma=GAUGE)
    prof = BendingTest(syn.setup).fit(syn.x, syn.h[1] - syn.h[0], 200.0)   # GCV, sigma unknown
    rms = np.sqrt(np.mean(prof.residuals ** 2))
    assert 0.7 * GAUGE * np.sqrt(2) < rms < 1.2 * GAUGE * np.sqrt(2)


def test_three_loads_use_the_slope_per_unit_load():
    s = REFERENCE_SETUP
    x = np.arange(-0.74, 0.845, 0.02)
    loads = np.array([10.0, 110.0, 210.0])
    h = np.array([deflection_from_stiffness(x, reference_EI, F, s) for F in loads])
    diff = load_difference(np.tile(x, 3), np.repeat(loads, x.size), h.ravel())
    assert diff.load_change == 200.0
    assert diff.noise_factor == pytest.approx(200.0 / np.sqrt(2 * 100.0 ** 2))
    assert np.allclose(diff.delta, h[2] - h[0], atol=1e-12)


def test_supports_outside_the_ski_are_named():
    with pytest.raises(ValueError, match="support_shovel = 1.2 m lies outside the ski"):
        BendingTest(BendingSetup(-0.7, 1.2), ski_extent=(-0.8, 0.9))
    with pytest.raises(ValueError, match="support_tail < load_point < support_shovel"):
        BendingTest(BendingSetup(0.2, 0.8, 0.0))


def test_loads_that_do_not_differ_are_refused():
    x = np.linspace(-0.7, 0.8, 10)
    with pytest.raises(ValueError, match="same load = 100"):
        load_difference(np.tile(x, 2), np.full(20, 100.0), np.zeros(20))
    with pytest.raises(ValueError, match="load difference must be > 0"):
        BendingTest(REFERENCE_SETUP).fit(x, np.ones_like(x), 0.0)


def test_positions_must_match_between_loads():
    x = np.linspace(-0.7, 0.8, 10)
    with pytest.raises(ValueError, match="other positions"):
        load_difference(np.r_[x, x + 0.01], np.repeat([0.0, 100.0], 10), np.zeros(20))


def test_upward_deflection_gets_a_hint_about_the_sign_convention():
    s = REFERENCE_SETUP
    x = np.arange(-0.74, 0.845, 0.02)
    with pytest.raises(ValueError, match="downward deflection"):
        BendingTest(s).fit(x, -deflection_from_stiffness(x, reference_EI, 200.0, s), 200.0)


def test_too_few_positions_on_one_side_are_refused():
    x = np.r_[np.linspace(-0.7, -0.1, 10), 0.3, 0.5]
    with pytest.raises(ValueError, match="between the load point and the shovel support"):
        BendingTest(REFERENCE_SETUP).fit(x, np.ones_like(x), 100.0)
