"""Friction laws: values and derivatives (the inputs of the variational equations)."""
import math

import numpy as np
import pytest

from analysis.pointmass.forces import (ConstantFriction, LoadFriction, PiecewiseFriction, VelocityFriction,
                                       make_friction)


def fd_check(law, p, t=0.3, v=12.0, load=1.3, h=1e-6):
    mu, dv, dl, dp = law.coefficient(t, t, v, load, p)
    f = lambda **kw: law.coefficient(kw.get("t", t), kw.get("t", t), kw.get("v", v), kw.get("load", load),
                                     kw.get("p", p))[0]
    assert dv == pytest.approx((f(v=v + h) - f(v=v - h)) / (2 * h), rel=1e-6, abs=1e-12)
    assert dl == pytest.approx((f(load=load + h) - f(load=load - h)) / (2 * h), rel=1e-6, abs=1e-12)
    for j in range(len(p)):
        pp, pm = list(p), list(p)
        pp[j] += h
        pm[j] -= h
        assert dp[j] == pytest.approx((f(p=pp) - f(p=pm)) / (2 * h), rel=1e-6, abs=1e-12)
    return mu


def test_laws_and_their_derivatives():
    assert fd_check(ConstantFriction(), [0.05]) == 0.05
    assert fd_check(VelocityFriction(), [0.05, 0.002]) == pytest.approx(0.05 + 0.002 * 12.0)   # Eq. 2.3
    mu = fd_check(LoadFriction(VelocityFriction()), [0.05, 0.002, 0.7])
    assert mu == pytest.approx((0.05 + 0.024) * 1.3 ** (0.7 - 1.0))
    # friction force mu N (N/N0)^(n-1): n = 1 is Coulomb friction
    assert LoadFriction().coefficient(0, 0, 5.0, 2.0, [0.1, 1.0])[0] == pytest.approx(0.1)
    piece = PiecewiseFriction([0.2, 0.75])
    assert [p.name for p in piece.parameters] == ["mu_1", "mu_2", "mu_3"]
    assert [piece.coefficient(t, t, 1.0, 1.0, [0.2, 0.45, 0.05])[0] for t in (0.1, 0.5, 1.0)] == [0.2, 0.45, 0.05]


def test_make_friction_names_and_errors():
    assert isinstance(make_friction(["velocity", "load"]), LoadFriction)
    with pytest.raises(ValueError, match="unknown friction law"):
        make_friction("sticky")
    with pytest.raises(ValueError, match="segment breaks"):
        make_friction("piecewise")
    with pytest.raises(ValueError, match="must increase"):
        PiecewiseFriction([0.5, 0.2])
