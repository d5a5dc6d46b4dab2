"""Drag laws: the seed's formulas (Eq. 2.7, 2.9, 2.10) and derivatives."""
import math

import pytest

from analysis.pointmass.forces import (ConstantDrag, CrisisDrag, PiecewiseDrag, PostureDrag, RobertsDrag,
                                       SchenauDrag, make_drag)


def fd_check(law, p, v, t=0.4, h=1e-6):
    a, dv, dp = law.area(t, t, v, p)
    f = lambda vv=v, pp=p: law.area(t, t, vv, pp)[0]
    assert dv == pytest.approx((f(v + h) - f(v - h)) / (2 * h), rel=1e-5, abs=1e-10)
    for j in range(len(p)):
        pp, pm = list(p), list(p)
        pp[j] += h
        pm[j] -= h
        assert dp[j] == pytest.approx((f(pp=pp) - f(pp=pm)) / (2 * h), rel=1e-6, abs=1e-10)
    return a


def test_crisis_step():
    law = CrisisDrag()
    assert [p.name for p in law.parameters] == ["cda", "drag_drop", "v_crit"]
    p = [0.65, 0.75, 10.5]
    assert fd_check(law, p, 3.0) == pytest.approx(0.65, rel=1e-3)            # well below v_crit
    assert fd_check(law, p, 10.5) == pytest.approx(0.65 * (1 - 0.75 / 2))    # half the drop at v_crit
    assert fd_check(law, p, 20.0) == pytest.approx(0.65 * 0.25, rel=1e-3)    # the full drop above


def test_roberts_steps_eq_2_10():
    law = RobertsDrag(length=0.4)     # trunk, nu = 1.4e-5: Re = 2e5 at 7 m/s and 4e5 at 14 m/s
    assert law.cd(3.0)[0] == pytest.approx(1.2, abs=1e-6)
    assert law.cd(10.0)[0] == pytest.approx(1.0, abs=1e-3)
    assert law.cd(25.0)[0] == pytest.approx(0.3, abs=2e-5)    # steps smoothed over 5 % in Re
    assert law.cd(7.0)[0] == pytest.approx(1.1, abs=1e-5)    # halfway down the first (smoothed) step
    fd_check(law, [0.5], 13.8)


def test_schenau_eq_2_9_at_its_reference_speed_and_the_branch_mismatch():
    law = SchenauDrag()
    # k1 is defined at 12 m/s, so k1(12)/kn should be 1: Eq. 2.9 gives 0.997
    assert law.ratio(12.0)[0] == pytest.approx(0.997, abs=5e-4)
    # the two branches of Eq. 2.9 do not meet at 14 m/s: 0.944 vs 0.942 (stated, blended here)
    low, high = law._low(14.0)[0], law._high(14.0)[0]
    assert low == pytest.approx(0.9441, abs=1e-3) and high == pytest.approx(0.9418, abs=1e-3)
    assert low - high == pytest.approx(0.0023, abs=5e-4)
    fd_check(law, [0.5], 10.0)
    fd_check(law, [0.5], 14.05)
    assert law.ratio(5.0)[0] == law.ratio(7.0)[0]    # held outside 7-19 m/s


def test_posture_eq_2_7_at_its_reference_posture():
    # Eq. 2.7 at its own reference posture (15, 110 deg) gives 0.993, not exactly 1
    law = PostureDrag()
    assert law.factor(0.0) == pytest.approx((0.798 + 0.195) * (0.167 + 0.8327), rel=1e-9)
    assert law.factor(0.0) == pytest.approx(0.9927, abs=1e-4)
    upright = PostureDrag(trunk_deg=lambda t: 15.0 + 10.0 * t, knee_deg=150.0)
    assert upright.area(2.0, 2.0, 10.0, [0.5])[0] > law.area(2.0, 2.0, 10.0, [0.5])[0]


def test_piecewise_and_errors():
    law = PiecewiseDrag([0.2, 0.75])
    assert [law.area(t, t, 5.0, [0.7, 0.95, 0.3])[0] for t in (0.1, 0.4, 1.5)] == [0.7, 0.95, 0.3]
    assert isinstance(make_drag("crisis").base, ConstantDrag)
    with pytest.raises(ValueError, match="unknown drag law"):
        make_drag("parachute")
    with pytest.raises(ValueError, match="width"):
        CrisisDrag(width=0.0)
