"""The ski system: equilibrium, the edging-torque reaction, bad input."""
import numpy as np
import pytest
import exudyn as exu

from exudyn_models.beam import BootLoad, SkiSystem
from exudyn_models.ski import ski_A
from exudyn_models.snow import ElasticSnow
from exudyn_models.solvers import ConvergenceError, solve_for_edging_torque, solve_static


@pytest.fixture(scope="module")
def system():
    return SkiSystem(ski_A(), ElasticSnow(6.25e6), elements=24)


def test_snow_carries_the_load_and_the_binding_holds_the_rest(system):
    sol = solve_static(system, BootLoad(1045.0), np.radians(45.13))
    applied = system.applied_force * system.normal_at_binding
    assert sol.snow_force[2] == pytest.approx(applied[2], rel=1e-6)        # vertical: exactly
    t = sol.binding_torques
    # the binding holds the ski sideways (the twisted ski's snow force is not parallel to the load)
    assert sol.snow_force[1] + t["Fy"] == pytest.approx(applied[1], rel=1e-6)
    assert abs(t["Fy"]) < 0.02 * 1045.0


def test_edging_torque_is_the_reaction_of_the_prescribed_edge_angle(system):
    sol = solve_static(system, BootLoad(1045.0), np.radians(45.13))
    lam = np.array([system.mbs.GetObjectOutput(system.binding_constraints[c], exu.OutputVariableType.Force)
                    for c in (3, 4, 5)])
    b = system.mesh.binding_node
    ry = (system.q_ref + sol.q).reshape(-1, 9)[b, 3:6]
    assert np.cross(ry, lam)[0] == pytest.approx(sol.Mx, rel=1e-6)
    # the ski is free to pitch about its lateral axis: no torque is needed there
    torque = np.array([sol.binding_torques[k] for k in ("Mx", "My_residual", "Mz")])
    assert abs(torque @ ry / np.linalg.norm(ry)) < 1e-6 * sol.Mx
    # the seed's edging torque is about Fz times a lever a little inside the edge
    assert 0.5 * 0.032 * 1045 < sol.Mx < 1.0 * 0.0335 * 1045


def test_the_other_edge_is_the_mirror_image(system):
    right = solve_static(system, BootLoad(1045.0), np.radians(45.13))
    left = solve_static(system, BootLoad(1045.0), -np.radians(45.13))
    assert left.Mx == pytest.approx(-right.Mx, rel=1e-6)
    assert left.running.contact_ratio == pytest.approx(right.running.contact_ratio, rel=1e-6)
    assert left.running.turn_radius().radius == pytest.approx(right.running.turn_radius().radius, rel=1e-6)


def test_applied_torque_finds_its_edge_angle(system):
    target = solve_static(system, BootLoad(1500.0), 0.6)
    sol = solve_for_edging_torque(system, BootLoad(1500.0), target.Mx)
    assert sol.edge_angle == pytest.approx(0.6, abs=1e-5)
    with pytest.raises(ValueError, match="roll over its edge"):
        solve_for_edging_torque(system, BootLoad(1500.0), 1500.0 * 0.06)


def test_bad_loads_are_named(system):
    with pytest.raises(ValueError, match="Fz must be >= 0 N"):
        BootLoad(-5.0)
    with pytest.raises(ValueError, match="edge angle must lie strictly between"):
        system.set_loads(BootLoad(500.0), np.radians(95))
    flat = SkiSystem(ski_A(), ElasticSnow(6.25e6), elements=8, planar=True)
    with pytest.raises(ValueError, match="planar ski model cannot be edged"):
        flat.set_loads(BootLoad(500.0), 0.2)


def test_a_load_the_snow_cannot_carry_is_an_error():
    # a ski that bottoms out: the snow would have to yield more than a metre
    weak = SkiSystem(ski_A(), ElasticSnow(1.0), elements=8)
    weak.set_loads(BootLoad(800.0), 0.0)
    with pytest.raises(ValueError, match="cannot carry 837.3 N"):
        weak.rigid_guess()


def test_a_failed_newton_reports_and_returns_nothing(system, monkeypatch):
    monkeypatch.setattr(system.settings.staticSolver.newton, "maxIterations", 1)
    with pytest.raises(ConvergenceError, match="static solve failed"):
        solve_static(system, BootLoad(1451.0), np.radians(59.45))
