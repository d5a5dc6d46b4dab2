"""fmu_wrappers/mass_spring.py against closed forms of the damped oscillator."""
import math

import numpy as np
import pytest

from fmu_wrappers.component import ComponentError, StepRejected
from fmu_wrappers.mass_spring import PRESETS, MassSpringComponent


def make(**params):
    c = MassSpringComponent()
    for k, v in params.items():
        c.set(k, v)
    return c


def run(c, dt, n, inputs=None):
    c.initialize(0.0)
    xs = []
    for k in range(n):
        for name, value in (inputs or {}).items():
            c.set(name, value)
        c.step(c.time, dt)
        xs.append(c.get("position"))
    return np.array(xs)


def test_free_damped_vibration_matches_the_closed_form():
    m, k, c_, x0, h, dt, n = 2.0, 800.0, 2.0, 0.01, 1e-4, 0.01, 50
    x = run(make(mass=m, stiffness=k, damping=c_, initial_position=x0, max_internal_step=h), dt, n)
    t = dt * np.arange(1, n + 1)
    zeta, w0 = c_ / (2 * math.sqrt(k * m)), math.sqrt(k / m)
    wd = w0 * math.sqrt(1 - zeta ** 2)
    exact = x0 * np.exp(-zeta * w0 * t) * (np.cos(wd * t) + zeta * w0 / wd * np.sin(wd * t))
    # a priori bound of the trapezoidal rule: phase error w0 (w0 h)^2 / 12 per second, factor 2 margin
    bound = 2 * x0 * w0 ** 3 * h ** 2 * t[-1] / 12
    assert np.max(np.abs(x - exact)) <= bound
    assert np.max(np.abs(x - exact)) > 0.0


def test_static_deflection_under_force_and_base_offset():
    m, k, c_ = 1.0, 400.0, 40.0          # damping ratio 1: settles without overshoot
    x = run(make(mass=m, stiffness=k, damping=c_), 0.01, 300, {"force": 8.0, "base_position": 0.05})
    assert x[-1] == pytest.approx(0.05 + 8.0 / k, rel=1e-6)


def test_base_velocity_enters_through_the_damper():
    c = make(mass=1.0, stiffness=0.0, damping=3.0)
    c.set("base_velocity", 2.0)
    run(c, 0.01, 500)
    # no spring: m v' = c (v_b - v), v(0) = 0  ->  v = v_b (1 - exp(-c t / m)); t = 5 s
    assert c.get("velocity") == pytest.approx(2.0 * (1.0 - math.exp(-3.0 * 5.0)), rel=1e-9)
    assert c.get("spring_force") == pytest.approx(3.0 * (c.get("velocity") - 2.0), rel=1e-9)


def test_stand_in_preset_is_the_linearized_snow_law_of_seed_6_5():
    # F = c H L e^2 / (2 tan beta); c = 1.21, H = 0.1 N/mm^3, L = 1.2 m, beta = 45 deg; at F = 1 kN
    a = 1.21 * 0.1e9 * 1.2 / (2 * math.tan(math.radians(45)))
    e = math.sqrt(1000.0 / a)
    p = PRESETS["rigid_ski_on_snow"]
    assert e == pytest.approx(3.71e-3, abs=1e-5)
    assert p["stiffness"] == pytest.approx(1000.0 / e, rel=1e-12)     # secant stiffness
    assert p["stiffness"] == pytest.approx(2.694e5, rel=1e-3)
    assert p["damping"] / (2 * math.sqrt(p["stiffness"] * p["mass"])) == pytest.approx(0.2)
    x = run(make(preset="rigid_ski_on_snow"), 0.01, 100, {"force": 1000.0})
    assert x[-1] == pytest.approx(e, rel=1e-6)       # the linear spring meets the law at 1 kN


def test_errors():
    with pytest.raises(ComponentError, match="unknown preset 'soft'; known presets: custom, rigid_ski_on_snow"):
        make(preset="soft").initialize()
    with pytest.raises(ComponentError, match="mass must be > 0 kg"):
        make(mass=0.0).initialize()
    with pytest.raises(ComponentError, match="spectral_radius"):
        make(spectral_radius=1.5).initialize()
    with pytest.raises(ComponentError, match="max_internal_step"):
        make(max_internal_step=0.0).initialize()
    c = make()
    c.initialize()
    c.set("damping", -1.0)
    with pytest.raises(StepRejected, match="damping must be >= 0"):
        c.step(0.0, 0.01)
    c = make(max_communication_step=0.004)
    c.initialize()
    with pytest.raises(StepRejected, match="longer than max_communication_step"):
        c.step(0.0, 0.01)
    c.step(0.0, 0.004)
