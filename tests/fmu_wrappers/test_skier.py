"""fmu_wrappers/skier.py against closed forms (seed Eqs. 4.1-4.3, Sec. 4.2.3)."""
import math

import numpy as np
import pytest

from fmu_wrappers.component import ComponentError, StepRejected
from fmu_wrappers.skier import SkierComponent

G = 9.81


def skier(**params):
    c = SkierComponent()
    for k, v in params.items():
        c.set(k, v)
    return c


def advance(c, dt, n, each=None):
    out = []
    for _ in range(n):
        c.step(c.time, dt)
        out.append(dict(c.values) if each is None else each(c))
    return out


def test_load_demand_and_lean_are_seed_eqs_4_1_to_4_3():
    # seed Eq. 4.1 L = m v^2/r - m g sin(a) cos(b), Eq. 4.2 N = m g cos(a), Eq. 4.3 R = sqrt(L^2 + N^2)
    m, v, r, alpha, beta = 80.0, 12.0, 20.0, math.radians(18.0), math.radians(40.0)
    c = skier(mass=m, slope_angle=alpha, initial_track_angle=beta)
    c.set("speed", v)
    c.set("turn_radius", r)
    c.initialize()
    L = m * v ** 2 / r - m * G * math.sin(alpha) * math.cos(beta)
    N = m * G * math.cos(alpha)
    assert c.get("load_demand") == pytest.approx(math.sqrt(L ** 2 + N ** 2), rel=1e-14)
    # Sec. 4.2.3: tan(phi_s) = N / L with phi_s from the snow surface; lean from the normal = 90 deg - phi_s
    assert c.get("lean_angle") == pytest.approx(math.pi / 2 - math.atan(N / L), rel=1e-14)
    # started in equilibrium: the leg carries the load demand
    assert c.get("binding_force") == pytest.approx(math.sqrt(L ** 2 + N ** 2), rel=1e-12)


def test_lean_follows_its_first_order_lag_and_the_track_is_a_circle():
    v, r, tau, dt = 9.0, 12.0, 0.25, 1e-3
    c = skier(start_in_equilibrium=False, lean_time_constant=tau, max_internal_step=dt)
    c.set("speed", v)
    c.set("turn_radius", r)
    c.initialize()
    rows = advance(c, dt, 800)
    t = dt * np.arange(1, 801)
    phi_eq = math.atan2(v ** 2 / r, G)                 # flat slope: constant equilibrium lean
    phi = np.array([row["lean_angle"] for row in rows])
    assert np.max(np.abs(phi - phi_eq * (1 - np.exp(-t / tau)))) < 1e-12
    beta = np.array([row["track_angle"] for row in rows])
    assert np.max(np.abs(beta - v * t / r)) < 1e-12
    x = np.array([row["track_x"] for row in rows])
    y = np.array([row["track_y"] for row in rows])
    # X = r sin(beta), Y = r (1 - cos(beta)): a circle of radius r
    assert np.max(np.abs(x - r * np.sin(v * t / r))) < 1e-9
    assert np.max(np.abs(y - r * (1 - np.cos(v * t / r)))) < 1e-9


def test_leg_step_response_is_the_damped_oscillator():
    m, k, c_, w1, dt = 70.0, 2.5e4, 800.0, 0.004, 1e-3
    c = skier(mass=m, leg_stiffness=k, leg_damping=c_, max_internal_step=dt)
    c.set("turn_radius", 1e9)          # straight running on the flat: the load is m g
    c.initialize()
    u0 = c.get("com_displacement")
    assert u0 == pytest.approx(m * G / k, rel=1e-12)
    c.set("binding_displacement", w1)   # the binding sinks by w1: u -> u0 + w1
    rows = advance(c, dt, 600)
    t = dt * np.arange(1, 601)
    zeta, w0 = c_ / (2 * math.sqrt(k * m)), math.sqrt(k / m)
    wd = w0 * math.sqrt(1 - zeta ** 2)
    # m u'' + c u' + k u = m g + k w1 with u(0) = u0, u'(0) = 0
    exact = u0 + w1 * (1 - np.exp(-zeta * w0 * t) * (np.cos(wd * t) + zeta * w0 / wd * np.sin(wd * t)))
    u = np.array([row["com_displacement"] for row in rows])
    # a priori RK4 global error on an oscillator: amplitude * (w0 dt)^4 / 120 * w0 t
    assert np.max(np.abs(u - exact)) < w1 * (w0 * dt) ** 4 / 120 * w0 * t[-1]
    u_t = w1 * w0 ** 2 / wd * np.exp(-zeta * w0 * t) * np.sin(wd * t)
    force = np.array([row["binding_force"] for row in rows])
    assert np.max(np.abs(force - (k * (exact - w1) + c_ * u_t))) < 1e-6 * m * G


def test_angulation_splits_the_binding_load():
    gamma, lever = math.radians(10.0), 0.033
    c = skier(angulation=gamma, edge_lever=lever)
    c.initialize()
    F = c.get("binding_force")
    assert c.get("binding_force_normal") == pytest.approx(F * math.cos(gamma))
    assert c.get("binding_force_lateral") == pytest.approx(F * math.sin(gamma))
    assert c.get("edging_torque") == pytest.approx(F * math.cos(gamma) * lever)
    assert c.get("edge_angle") == pytest.approx(c.get("lean_angle") + gamma)   # Sec. 4.2.3


def test_errors():
    with pytest.raises(ComponentError, match="parameter lean_time_constant must be a positive number of s, got 0.0"):
        skier(lean_time_constant=0.0).initialize()
    with pytest.raises(ComponentError, match=r"parameter slope_angle must lie in \(-1.5708, 1.5708\) rad, got 2.0 \(Mössner, Eq. 4.1\)"):
        skier(slope_angle=2.0).initialize()
    c = skier()
    c.initialize()
    c.set("turn_radius", 0.0)
    with pytest.raises(StepRejected, match="input turn_radius must be a positive number of m, got 0.0"):
        c.step(0.0, 1e-3)
    c.set("turn_radius", 15.0)
    c.step(0.0, 1e-3)


def test_with_the_leg_in_the_ski_the_body_feels_the_leg_force_input():
    # straight on the flat the load demand is m g along the load axis: u'' = g - F / m, with F the
    # input leg_force; the binding motion inputs play no part
    m, dt, n = 70.0, 1e-3, 20
    c = skier(mass=m, leg_in_ski=True, max_internal_step=dt)
    c.set("turn_radius", 1e9)
    c.set("leg_force", m * G)
    c.set("binding_displacement", 0.01)
    c.initialize()
    u0 = c.get("com_displacement")
    advance(c, dt, n)
    assert c.get("com_velocity") == pytest.approx(0.0, abs=1e-12)    # the input carries the load
    assert c.get("binding_force") == m * G
    c.set("leg_force", 0.25 * m * G)
    advance(c, dt, n)
    T = n * dt
    assert c.get("com_velocity") == pytest.approx(0.75 * G * T, rel=1e-12)
    assert c.get("com_displacement") == pytest.approx(u0 + 0.75 * G * T ** 2 / 2, rel=1e-12)
    assert c.get("binding_force_normal") == 0.25 * m * G                # angulation 0
