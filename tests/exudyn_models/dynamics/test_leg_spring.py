"""dynamics/leg.py: the skier's leg evaluated inside the ski's step (DrivenSki drive 'leg').

References: the Jacobian against central differences of the force it differentiates; the
start against the static identity F cos(gamma) = normal force; the leg force against its
definition F = k (u - w) + c (u' - w') read from the ski's own binding kinematics.
"""
import math

import numpy as np
import pytest
from dynamics_cases import dense, driven

from exudyn_models.dynamics import LegSpring, simulate

LEG = dict(stiffness=6.0e4, damping=1.5e3, angulation=0.1, edge_lever=0.04)
F_N = 800.0


@pytest.fixture(scope="module", params=["angle", "torque"])
def legged(request):
    ski = driven(elements=6, drive="leg", edge_control=request.param, leg=LEG)
    ski.settle(F_N)
    return ski


def test_the_start_puts_the_body_where_the_leg_carries_the_normal_force(legged):
    assert legged.leg.engaged
    assert legged.leg_force() == pytest.approx(F_N / math.cos(LEG["angulation"]), rel=1e-12)
    w = legged.binding_kinematics()["normal_displacement"]
    assert legged.leg.u - w == pytest.approx(F_N / (math.cos(LEG["angulation"]) * LEG["stiffness"]), rel=1e-12)


def test_the_jacobian_is_the_derivative_of_the_leg_load(legged):
    leg = legged.leg
    q0, v0 = legged.ski_coordinates()
    rng = np.random.default_rng(3)
    # a state off the equilibrium: the binding moved and moving, the body elsewhere
    q = q0 + 1e-3 * rng.standard_normal(q0.size)
    v = v0 + 0.1 * rng.standard_normal(v0.size)
    u, u_t = leg.u, leg.u_t
    try:
        leg.set_body(u + 2e-3, 0.05)
        trip_q, trip_v = leg.jacobian(q, v, 0.0)
        n = q.size
        Kq, Kv = dense(trip_q, n), dense(trip_v, n)
        cols = np.r_[leg.index:leg.index + 3]          # F depends on the binding node's velocity only
        h = 1e-6
        for j in range(n):
            e = np.zeros(n)
            e[j] = h
            dq = (leg.force(q + e, v, 0.0) - leg.force(q - e, v, 0.0)) / (2 * h)
            dv = (leg.force(q, v + e, 0.0) - leg.force(q, v - e, 0.0)) / (2 * h)
            scale_q, scale_v = max(np.max(np.abs(Kq)), 1.0), max(np.max(np.abs(Kv)), 1.0)
            assert np.max(np.abs(Kq[:, j] - dq)) < 1e-6 * scale_q, j
            assert np.max(np.abs(Kv[:, j] - dv)) < 1e-6 * scale_v, j
            if j not in cols:
                assert not np.any(Kv[:, j]), j
        assert np.any(Kv)                                 # the damper is there
    finally:
        leg.set_body(u, u_t)


def test_the_leg_force_follows_the_body_motion():
    ski = driven(elements=6, drive="leg", friction=0.0, p_ult=0.0, gravity=False, turn_radius=1e9, leg=LEG)
    ski.settle(F_N)
    ski.set_speed(0.0)
    u0 = ski.leg.u
    ski.set_body(u0 + 2e-3, 0.0)                          # the body drops 2 mm and stays there
    simulate(ski, 0.15, 1e-3, observe_every=10)
    kin = ski.binding_kinematics()
    F = ski.leg_force()
    assert F == pytest.approx(LEG["stiffness"] * (ski.leg.u - kin["normal_displacement"])
                              - LEG["damping"] * kin["normal_velocity"], rel=1e-12)
    # the leg pushes the ski into the snow: more than at the start, less than the rigid 2 mm would
    F0 = F_N / math.cos(LEG["angulation"])
    assert F0 < F < F0 + LEG["stiffness"] * 2e-3


def test_bad_legs_are_refused():
    ski = driven(elements=4, drive="leg", leg=LEG)
    with pytest.raises(ValueError, match="leg stiffness"):
        LegSpring(ski.binding, ski.flex.binding_index, **{**LEG, "stiffness": 0.0})
    with pytest.raises(ValueError, match="angulation"):
        LegSpring(ski.binding, ski.flex.binding_index, **{**LEG, "angulation": math.pi / 2})
    with pytest.raises(ValueError, match="finite"):
        ski.set_body(float("nan"), 0.0)
    with pytest.raises(ValueError, match="drive 'leg' needs the leg"):
        driven(elements=4, drive="leg")
