"""fmu_wrappers/convergence.py: the closed form itself, and the master's orders of convergence."""
import numpy as np
import pytest

from fmu_wrappers.convergence import DEFAULTS, convergence_study, two_mass_reference


def test_closed_form_is_the_modal_solution_when_undamped():
    p = {**DEFAULTS, "c1": 0.0, "c2": 0.0}
    m = np.diag([p["m1"], p["m2"]])
    k = np.array([[p["k1"] + p["k2"], -p["k2"]], [-p["k2"], p["k2"]]])
    w2, modes = np.linalg.eig(np.linalg.solve(m, k))          # K v = w^2 M v
    q0 = np.linalg.solve(modes, [p["x1"], p["x2"]])
    t = np.linspace(0.0, 2.0, 41)
    modal = (modes @ (q0[:, None] * np.cos(np.sqrt(w2)[:, None] * t))).T
    assert np.max(np.abs(two_mass_reference(t, **p) - modal)) < 1e-12


def test_gauss_seidel_converges_at_first_order_and_second_with_linear_extrapolation(fmus):
    study = convergence_study(fmus["mass_spring"], steps=(0.01, 0.005, 0.0025), stop_time=1.0)
    orders = study.orders()
    # theory: constant extrapolation (zero-order hold) is first order, linear second order
    assert np.all(np.abs(orders["constant"] - 1.0) < 0.1), study.table()
    assert np.all(np.abs(orders["linear"] - 2.0) < 0.2), study.table()
    assert np.all(study.errors["linear"] < study.errors["constant"])
    assert np.all(np.diff(study.defects["constant"]) < 0)       # the coupling defect falls with H too
