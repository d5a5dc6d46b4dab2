"""The index-reduced DAE: conservation, constraint drift, and the 3-D turn against the ODE."""
import numpy as np
import pytest

from analysis.pointmass import PointMassModel, QuadraticSurface, Track3D
from analysis.pointmass.solvers import solve_dae, solve_ode

G = 9.806


def test_energy_and_drift_on_a_3d_track():
    x = np.linspace(0, 80, 161)
    track = Track3D(QuadraticSurface(30, -0.3, 0.02, 0.001, 0.0, -0.002), x, 6 * np.sin(x / 12))
    model = PointMassModel(track, mass=80, air_density=1.0)
    sol = solve_dae(model, model.vector({"mu": 0.0, "cda": 0.0, "v0": 4.0}), t_end=6.0)
    t = np.linspace(0, 6.0, 200)
    y = sol.state(t)
    energy = 0.5 * np.sum(y[3:] ** 2, axis=0) + G * y[2]
    assert np.max(np.abs(energy - energy[0])) / energy[0] < 1e-9
    assert sol.max_drift < 1e-9


def test_turn_positions_and_normal_force_agree_with_the_ode():
    """N = ||G^T lambda|| (Eq. 6.6) from the multipliers equals the ODE's m |v^2 k - g_perp|."""
    x = np.linspace(0, 70, 351)
    track = Track3D(QuadraticSurface(0, -0.53, 0.05, -0.002, 0, -0.004), x, 12 * np.tanh((x - 25) / 12))
    model = PointMassModel(track, mass=90, air_density=1.1)
    p = model.vector({"mu": 0.3, "cda": 0.8, "v0": 25.0})
    dae = solve_dae(model, p, t_end=1.9)
    ode = solve_ode(model, p, t_end=1.9, rtol=1e-11, atol=1e-11)
    t = np.linspace(0, 1.9, 20)
    q, v = ode.state(t)[:2]
    assert np.allclose(dae.positions(t), track.position(q), atol=1e-7)
    n_ode = np.array([model.forces(0, 0, a, b, p)[0] for a, b in zip(q, v)])
    assert np.allclose(dae.normal_force(t), n_ode, rtol=1e-6)
    assert n_ode.max() > 1.5 * 90 * G     # the turn loads the skier well beyond his weight
