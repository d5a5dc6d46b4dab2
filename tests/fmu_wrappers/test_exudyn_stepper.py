"""fmu_wrappers/exudyn_stepper.py against Exudyn's own solver driven directly, and exact state restore.

References: (1) ``exu.SolveDynamic`` called once per communication step (written here,
independent of the stepper) -- the consistent-restart mode must equal it; (2) one
uninterrupted ``exu.SolveDynamic`` run with the load switched by a pre-step user
function -- the keep-accelerations mode with the trapezoidal rule must equal it.
"""
import exudyn as exu
import numpy as np
import pytest
from exudyn.itemInterface import (CoordinateSpringDamper, LoadCoordinate, MarkerNodeCoordinate, Node1D,
                                  NodeGenericData, NodePointGround, ObjectContactCoordinate, ObjectMass1D)

from fmu_wrappers.exudyn_stepper import ExudynStepper, StepFailed, quiet_settings

H, H_INTERNAL, N = 0.01, 1e-3, 60


def force(k):
    """The piecewise-constant input of communication step k (N)."""
    return 5.0 * np.sin(0.37 * k) + 1.0


def oscillator():
    """Two masses: mass 1 on a spring to ground, mass 2 on a spring to mass 1, the load on mass 2."""
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=mbs.AddNode(NodePointGround()), coordinate=0))
    n1 = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialCoordinates=[0.01]))
    n2 = mbs.AddNode(Node1D(referenceCoordinates=[0.0]))
    m1 = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n1, coordinate=0))
    m2 = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n2, coordinate=0))
    mbs.AddObject(ObjectMass1D(nodeNumber=n1, mass=2.0))
    mbs.AddObject(ObjectMass1D(nodeNumber=n2, mass=0.5))
    mbs.AddObject(CoordinateSpringDamper(markerNumbers=[ground, m1], stiffness=800.0, damping=2.0))
    mbs.AddObject(CoordinateSpringDamper(markerNumbers=[m1, m2], stiffness=300.0, damping=0.5))
    load = mbs.AddLoad(LoadCoordinate(markerNumber=m2, load=0.0))
    mbs.Assemble()
    return sc, mbs, load


def bouncing_mass():
    """A mass falling onto a contact (data coordinate = contact state): exercises data coordinates."""
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=mbs.AddNode(NodePointGround()), coordinate=0))
    n = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialCoordinates=[0.02]))
    m = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=0))
    mbs.AddObject(ObjectMass1D(nodeNumber=n, mass=1.0))
    data = mbs.AddNode(NodeGenericData(initialCoordinates=[0.02], numberOfDataCoordinates=1))  # initial gap
    mbs.AddObject(ObjectContactCoordinate(markerNumbers=[ground, m], nodeNumber=data,
                                          contactStiffness=1e5, contactDamping=20.0))
    load = mbs.AddLoad(LoadCoordinate(markerNumber=m, load=-9.81))
    mbs.Assemble()
    return sc, mbs, load


def per_step_solve_dynamic():
    """Reference 1: exu.SolveDynamic once per communication step, results carried as initial values."""
    sc, mbs, load = oscillator()
    settings = quiet_settings()
    q = []
    for k in range(N):
        mbs.SetLoadParameter(load, "load", force(k))
        settings.timeIntegration.startTime = k * H
        settings.timeIntegration.endTime = (k + 1) * H
        settings.timeIntegration.numberOfSteps = int(round(H / H_INTERNAL))
        assert exu.SolveDynamic(mbs, settings, updateInitialValues=True)
        q.append(np.array(mbs.systemData.GetODE2Coordinates()))
    return np.array(q)


def uninterrupted_solve_dynamic():
    """Reference 2: one SolveDynamic run; the pre-step function (called with the step's end time)
    switches the load at the communication points."""
    sc, mbs, load = oscillator()
    q = []

    def pre_step(mbs_, t):
        mbs_.SetLoadParameter(load, "load", force(int(np.ceil(t / H - 1e-9)) - 1))
        return True

    def sample(mbs_, t):
        if abs(t / H - round(t / H)) < 1e-9 and t > 0:
            q.append(np.array(mbs_.systemData.GetODE2Coordinates()))
        return True

    mbs.SetPreStepUserFunction(pre_step)
    mbs.SetPostStepUserFunction(sample)
    mbs.SetLoadParameter(load, "load", force(0))
    settings = quiet_settings()
    settings.timeIntegration.endTime = N * H
    settings.timeIntegration.numberOfSteps = int(round(N * H / H_INTERNAL))
    assert exu.SolveDynamic(mbs, settings)
    return np.array(q)


def stepped(keep_accelerations, spectral_radius=1.0, reuse_jacobian=False):
    sc, mbs, load = oscillator()
    mbs.SetLoadParameter(load, "load", force(0))
    stepper = ExudynStepper(mbs, quiet_settings(spectral_radius), H_INTERNAL, keep_accelerations=keep_accelerations,
                            reuse_jacobian=reuse_jacobian)
    q = []
    for k in range(N):
        mbs.SetLoadParameter(load, "load", force(k))
        stepper.step(H)
        q.append(np.array(mbs.systemData.GetODE2Coordinates()))
    return np.array(q), stepper


def test_consistent_restart_equals_solve_dynamic_per_step():
    q, stepper = stepped(keep_accelerations=False)
    ref = per_step_solve_dynamic()
    assert np.max(np.abs(q - ref)) <= 1e-12 * np.max(np.abs(ref))
    assert stepper.time == pytest.approx(N * H, rel=1e-12)


def test_keep_accelerations_equals_one_uninterrupted_run():
    q, _ = stepped(keep_accelerations=True)
    ref = uninterrupted_solve_dynamic()
    assert ref.shape == q.shape
    assert np.max(np.abs(q - ref)) <= 1e-12 * np.max(np.abs(ref))


def test_kept_jacobian_carries_over_communication_points():
    # linear system: one Jacobian is exact for all steps; without keeping it every communication
    # step (SolveSteps call) computes a new one
    q, stepper = stepped(keep_accelerations=True, reuse_jacobian=True)
    ref = uninterrupted_solve_dynamic()
    assert np.max(np.abs(q - ref)) <= 1e-12 * np.max(np.abs(ref))
    assert stepper.solver.it.newtonJacobiCount == 1
    _, renewing = stepped(keep_accelerations=True)
    assert renewing.solver.it.newtonJacobiCount == N


@pytest.mark.parametrize("exact, jacobians", [(True, N), (False, 1)])
def test_a_state_save_renews_the_kept_jacobian_only_for_exact_restores(exact, jacobians):
    # a master that saves every communication point (to roll back if needed)
    sc, mbs, load = oscillator()
    mbs.SetLoadParameter(load, "load", force(0))
    stepper = ExudynStepper(mbs, quiet_settings(), H_INTERNAL, keep_accelerations=True, reuse_jacobian=True,
                            exact_restore=exact)
    q = []
    for k in range(N):
        stepper.get_state()
        mbs.SetLoadParameter(load, "load", force(k))
        stepper.step(H)
        q.append(np.array(mbs.systemData.GetODE2Coordinates()))
    ref = uninterrupted_solve_dynamic()
    assert np.max(np.abs(np.array(q) - ref)) <= 1e-12 * np.max(np.abs(ref))
    assert stepper.solver.it.newtonJacobiCount == jacobians


def test_kept_jacobian_needs_kept_accelerations():
    sc, mbs, load = oscillator()
    with pytest.raises(ValueError, match="keep_accelerations"):
        ExudynStepper(mbs, quiet_settings(), H_INTERNAL, reuse_jacobian=True)


@pytest.mark.parametrize("keep, reuse", [(False, False), (True, False), (True, True)])
def test_restore_reproduces_the_continuation_exactly(keep, reuse):
    sc, mbs, load = bouncing_mass()
    settings = quiet_settings(0.8)
    settings.timeIntegration.newton.useModifiedNewton = True
    stepper = ExudynStepper(mbs, settings, 2e-4, keep_accelerations=keep, reuse_jacobian=reuse)
    for _ in range(30):
        stepper.step(2e-3)
    saved = stepper.get_state()
    assert saved["data"].size == 1

    def continuation():
        out = []
        for k in range(40):
            mbs.SetLoadParameter(load, "load", -9.81 - 50.0 * np.sin(k))
            stepper.step(1e-3 if k % 3 else 2.5e-3)          # variable communication step
            out.append(np.concatenate([stepper.get_state()[key] for key in ("ode2", "ode2_t", "data", "time")]))
        return np.array(out)

    first = continuation()
    assert np.any(first[:, 2] != saved["data"][0]), "the contact state should change during the continuation"
    stepper.set_state(saved)
    mbs.SetLoadParameter(load, "load", -9.81)
    second = continuation()
    assert np.array_equal(first, second)


def test_a_step_that_cannot_be_taken_leaves_the_state_unchanged():
    sc, mbs, load = oscillator()
    stepper = ExudynStepper(mbs, quiet_settings(), H_INTERNAL)
    stepper.step(H)
    before = stepper.get_state()
    mbs.SetLoadParameter(load, "load", 1e308)
    with pytest.raises(StepFailed, match="could not integrate from t = 0.01 s to 0.02 s with 10 internal steps"):
        stepper.step(H)
    after = stepper.get_state()
    assert all(np.array_equal(before[k], after[k]) for k in before)
    mbs.SetLoadParameter(load, "load", 1.0)
    stepper.step(H)
    assert stepper.time == pytest.approx(2 * H)
    with pytest.raises(StepFailed, match="positive"):
        stepper.step(-H)


def test_a_state_of_another_system_is_refused():
    sc, mbs, load = oscillator()
    stepper = ExudynStepper(mbs, quiet_settings(), H_INTERNAL)
    sc2, mbs2, _ = bouncing_mass()
    other = ExudynStepper(mbs2, quiet_settings(), H_INTERNAL)
    with pytest.raises(ValueError, match="'ode2' values, this system has 2"):
        stepper.set_state(other.get_state())
