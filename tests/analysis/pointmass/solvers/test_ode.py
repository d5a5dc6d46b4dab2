"""The ODE in arc length against closed forms, conservation laws and the independent DAE."""
import math

import numpy as np
import pytest

from analysis.pointmass import InclinedPlane, PointMassModel, Profile, QuadraticSurface, Track3D, closed_form
from analysis.pointmass.forces import PiecewiseDrag
from analysis.pointmass.solvers import solve_dae, solve_ode
from analysis.pointmass.synthetic import PHOTOCELLS, STRAIGHT_RUN_TRUTH, run_profile

G = 9.806


def wavy_profile():
    x = np.linspace(0, 300, 151)
    return Profile(x, 60 - 0.2 * x + 3 * np.sin(x / 20))


def test_energy_is_conserved_without_friction_and_drag():
    """(1/2) v^2 + g z stays constant to the integrator tolerance (profile and 3-D track)."""
    track = Track3D(QuadraticSurface(30, -0.3, 0.02, 0.001, 0.0, -0.002),
                    np.linspace(0, 80, 161), 6 * np.sin(np.linspace(0, 80, 161) / 12))
    for geom in (wavy_profile(), track):
        model = PointMassModel(geom, mass=80, air_density=1.0)
        traj = solve_ode(model, model.vector({"mu": 0.0, "cda": 0.0, "v0": 4.0}), t_end=30.0,
                         sensitivities=False, rtol=1e-11, atol=1e-11)
        t = np.linspace(0, traj.t_final, 300)
        q, v = traj.state(t)[:2]
        energy = 0.5 * v ** 2 + G * geom.position(q)[:, 2]
        assert np.max(np.abs(energy - energy[0])) / energy[0] < 1e-9


@pytest.mark.parametrize("a_sign, v0", [(1, 0.6), (1, 40.0), (-1, 15.0)])
def test_traverse_matches_closed_form(a_sign, v0):
    """Eq. 2.22 with constant mu and CdA: accelerating, faster than terminal speed, decelerating."""
    slope, traverse = (25.0, 30.0) if a_sign > 0 else (10.0, 60.0)
    mu, cda, m, rho = 0.1, 0.5, 85.0, 1.1
    plane = InclinedPlane.from_degrees(slope, traverse)
    model = PointMassModel(plane, mass=m, air_density=rho)
    traj = solve_ode(model, model.vector({"mu": mu, "cda": cda, "v0": v0}), t_end=4.0, rtol=1e-11, atol=1e-11)
    al, be = math.radians(slope), math.radians(traverse)
    a = G * math.sin(al) * math.cos(be) - mu * G * math.cos(al)
    assert (a > 0) == (a_sign > 0)
    t = np.linspace(0, 4.0, 41)
    s_ref, v_ref = closed_form(t, a, -rho * cda / (2 * m), v0)
    y = traj.state(t)
    assert np.allclose(y[0], s_ref, rtol=1e-9, atol=1e-9)
    assert np.allclose(y[1], v_ref, rtol=1e-9, atol=1e-9)


def test_skier_stops_on_flat_snow_at_the_coulomb_time():
    """Horizontal plane, no drag: v = v0 - mu g t, at rest at t = v0 / (mu g); reported, not continued."""
    plane = InclinedPlane.from_degrees(0.0, 0.0)
    model = PointMassModel(plane, mass=70, air_density=1.0)
    traj = solve_ode(model, model.vector({"mu": 0.05, "cda": 0.0, "v0": 3.0}), t_end=60.0)
    assert traj.stop.reason == "stopped"
    assert traj.stop.t == pytest.approx(3.0 / (0.05 * G), rel=1e-8)
    assert traj.stop.q == pytest.approx(3.0 ** 2 / (2 * 0.05 * G), rel=1e-8)


def test_leaving_a_circular_crest_is_detected_where_v2_over_R_equals_g_cos_alpha():
    """Frictionless crest z = sqrt(R^2 - x^2): lift-off at cos(theta) = (v0^2/(g R) + 2) / 3."""
    R, v0 = 30.0, 4.0
    x = np.linspace(0.0, 0.9 * R, 400)
    model = PointMassModel(Profile(x, np.sqrt(R * R - x * x)), mass=80, air_density=1.0)
    p = model.vector({"mu": 0.0, "cda": 0.0, "v0": v0})
    theta = math.acos((v0 ** 2 / (G * R) + 2) / 3)
    ode = solve_ode(model, p, t_end=20.0, rtol=1e-11, atol=1e-11)
    dae = solve_dae(model, p, t_end=20.0)
    for stop in (ode.stop, dae.stop):
        assert stop.reason == "left_surface"
        assert stop.q == pytest.approx(R * math.sin(theta), rel=1e-6)
    assert dae.stop.t == pytest.approx(ode.stop.t, rel=1e-7)


def test_ode_and_dae_agree_on_the_synthetic_straight_run():
    """The two solvers (arc length vs Cartesian multipliers) on one case: times and normal force."""
    model = PointMassModel(run_profile(2.0), mass=88, air_density=1.05)
    p = model.vector(STRAIGHT_RUN_TRUTH)
    ode = solve_ode(model, p, t_end=100.0, q_stop=PHOTOCELLS[-1], rtol=1e-11, atol=1e-11)
    dae = solve_dae(model, p, t_end=100.0, x_targets=PHOTOCELLS, x_stop=PHOTOCELLS[-1])
    t_ode, _ = ode.crossing_times(PHOTOCELLS)
    assert np.allclose(t_ode, dae.crossing_times(PHOTOCELLS), rtol=0, atol=1e-8)
    assert dae.max_drift < 1e-8
    t = np.linspace(0.5, t_ode[-1] - 0.1, 25)
    q, v = ode.state(t)[:2]
    n_ode = np.array([model.forces(0, 0, a, b, p)[0] for a, b in zip(q, v)])
    assert np.allclose(dae.normal_force(t), n_ode, rtol=1e-7)
    assert np.allclose(dae.speed(t), v, rtol=1e-8)


def test_piecewise_windows_are_continuous_and_match_the_dae():
    model = PointMassModel(wavy_profile(), mass=80, air_density=1.0, drag=PiecewiseDrag([2.0, 5.0]))
    p = model.vector({"mu": 0.05, "cda_1": 0.2, "cda_2": 0.9, "cda_3": 0.4, "v0": 5.0})
    ode = solve_ode(model, p, t_end=8.0, rtol=1e-11, atol=1e-11)
    dae = solve_dae(model, p, t_end=8.0)
    assert len(ode.windows) == 3
    t = np.array([1.0, 1.999999, 2.0, 2.000001, 6.0, 8.0])
    assert np.allclose(ode.state(t)[0], dae.coordinate(t), rtol=1e-9)
