"""fmu_wrappers/ski.py and sledge.py: the flexible ski and the sledge as FMUs.

References: the model driven directly (exudyn_models.dynamics.DrivenSki with
exudyn_models.dynamics.simulate, no FMI code); fmpy and its validator; the
component's own parameter checks.
"""
import functools
import math

import fmpy
import numpy as np
import pytest
from fmu_test_driver import Driver

from exudyn_models.dynamics import DrivenSki, simulate, solver_settings
from exudyn_models.foundation import CoulombFriction, SideGuidance
from exudyn_models.ski import preset
from exudyn_models.snow import HypoplasticSnow
from fmu_wrappers.ski import SkiComponent
from fmu_wrappers.sledge import SledgeComponent

VERSIONS = [2, 3]
H, N = 4e-3, 12                       # communication step [s] and number of steps
PARAMS = dict(elements=6, snow_law="hypoplastic", max_internal_step=2e-3, spectral_radius=1.0,
              initial_normal_force=700.0)


def load(k):
    return 700.0 + 80.0 * math.sin(0.7 * k)


def pick(fmus, fmus3, version):
    return fmus if version == 2 else fmus3


@pytest.mark.parametrize("version", VERSIONS)
def test_simulate_fmu_runs_the_ski_and_the_sledge(fmus, fmus3, version):
    paths = pick(fmus, fmus3, version)
    r = fmpy.simulate_fmu(str(paths["ski"]), stop_time=0.02, output_interval=0.004,
                          start_values={"elements": 6, "binding_force_normal": 700.0})
    assert r["time"][-1] == pytest.approx(0.02)
    assert np.all(np.isfinite(r["binding_displacement"])) and np.all(r["penetration"] > 0)
    assert 5.0 < r["turn_radius"][-1] < 40.0                         # carving, not straight
    r = fmpy.simulate_fmu(str(paths["sledge"]), stop_time=0.02, output_interval=0.005,
                          start_values={"elements": 4})
    assert np.all(np.diff(r["com_y"]) > 0)                            # released down the slope
    assert r["speed"][-1] > 3.0                                       # and faster


@functools.lru_cache(maxsize=None)
def direct_run(newton_tolerance=1e-4):
    """The ski driven directly: DrivenSki + one simulate run, the inputs changed at the communication
    points by an observer (one Exudyn solver throughout, its Jacobian kept as modified Newton decides,
    as the FMU keeps it across communication points)."""
    ski = DrivenSki(preset("A"), HypoplasticSnow(6.25e6), speed=10.0, edge_angle=math.radians(20.0),
                    elements=6, friction=CoulombFriction(0.05), guidance=SideGuidance(100e3))
    ski.settle(700.0)
    ski.snow_jacobian_reuse = 0          # as the FMU: the snow's part renewed with the rest of the matrix
    out = []

    def at_communication_point(t):
        k = int(round(t / H))
        if abs(t - k * H) > 1e-9 * H or k < 1:
            return
        out.append([ski.binding_kinematics()["normal_displacement"], ski.binding_reactions()["force_lateral"],
                    ski.carving_radius()])
        ski.set_loads(load(k), 0.0, 0.0)

    ski.set_loads(load(0), 0.0, 0.0)
    ski.set_edge_angle(math.radians(20.0))
    ski.observers.append(at_communication_point)
    simulate(ski, N * H, 2e-3, settings=solver_settings(2e-3, spectral_radius=1.0, newton_tolerance=newton_tolerance),
             observe_every=100)
    return np.array(out)


@pytest.mark.parametrize("version", VERSIONS)
def test_fmu_run_equals_the_direct_exudyn_run(fmus, fmus3, version):
    # trapezoidal rule (spectral radius 1): restarting at every communication point with the
    # accelerations and the Jacobian kept is the uninterrupted run (tests/fmu_wrappers/test_exudyn_stepper.py)
    d = Driver(pick(fmus, fmus3, version)["ski"])
    try:
        d.set(**PARAMS)
        d.init()
        got = []
        for k in range(N):
            d.set(binding_force_normal=load(k))
            assert d.step(k * H, H)
            got.append(d.get("binding_displacement", "binding_reaction_lateral", "turn_radius"))
        assert not d.errors()
    finally:
        d.close()
    want = direct_run()
    scale = np.max(np.abs(want), axis=0)
    rel = np.abs(np.array(got) - want) / scale
    # the same steps and Jacobian decisions: the runs differ only by the rounding of the communication
    # times (exactly equal for the first steps) carried on by modified Newton, which stops at its
    # tolerance (1e-4 of the residual, the FMU's default).  Bound: a thousandth of what that tolerance
    # itself does to the direct run (against 1e-8), per output
    newton = np.max(np.abs(direct_run(1e-8) - want) / scale, axis=0)
    assert np.all(newton > 0)
    assert np.array_equal(rel[0], np.zeros(3)), rel[0]
    assert np.all(rel.max(axis=0) <= 1e-3 * newton), (rel.max(axis=0), newton)


@pytest.mark.parametrize("version", VERSIONS)
def test_bad_input_gives_an_error_status_and_a_message(fmus, fmus3, version):
    paths = pick(fmus, fmus3, version)
    for params, message in ((dict(preset="Z"), "unknown ski preset 'Z'"),
                            (dict(snow_law="powder"), "unknown snow_law 'powder'"),
                            (dict(elements=2), "parameter elements must lie in [4, 200]"),
                            (dict(snow_k=-1.0), "parameter snow_k: k must be a positive number"),
                            (dict(ski_file="/nonexistent/ski.csv"), "no such file")):
        d = Driver(paths["ski"])
        try:
            d.set(**params)
            d.init()
            assert not d.step(0.0, H)                                  # Discard, no crash
            assert any(message in m for m in d.errors()), (message, d.errors())
        finally:
            d.close()
    d = Driver(paths["ski"])
    try:
        d.set(elements=6, max_communication_step=0.01)
        d.init()
        before = d.get("binding_displacement", "penetration")
        with pytest.raises(fmpy.fmi1.FMICallException, match=r"status 3 \(error\)"):
            d.set(binding_force_normal=float("nan"))                   # refused by the FMU's C layer
        assert any("set to nan" in m or "is nan" in m for m in d.errors())
        d.set(binding_force_normal=700.0)
        assert not d.step(0.0, 0.02)                                   # longer than max_communication_step
        assert any("longer than max_communication_step" in m for m in d.errors())
        d.set(edge_angle=-0.3)                                         # the other edge: refused
        assert not d.step(0.0, H)
        assert any("would load the other one" in m for m in d.errors())
        d.set(edge_angle=0.349, binding_force_normal=1e9)              # the snow cannot take this step
        assert not d.step(0.0, H)
        assert any("Exudyn could not integrate" in m or "not finite" in m for m in d.errors())
        assert d.get("binding_displacement", "penetration") == before   # the state is unchanged
        d.set(binding_force_normal=700.0)
        assert d.step(0.0, H)                                          # and it goes on
    finally:
        d.close()


def restored_continuation_deviation(monkeypatch, newton_tolerance: float) -> np.ndarray:
    """Largest relative deviation per output (binding displacement, lateral reaction, turn radius) of
    6 steps after a restore from the same 6 steps taken first, with ``exact_restore`` false."""
    import fmu_wrappers.ski as ski_fmu
    monkeypatch.setattr(ski_fmu, "solver_settings_for", lambda values: solver_settings(
        float(values["max_internal_step"]), spectral_radius=float(values["spectral_radius"]),
        newton_tolerance=newton_tolerance))
    c = SkiComponent()
    for k, v in PARAMS.items():
        c.set(k, v)
    c.set("exact_restore", False)
    c.initialize()
    names = ("binding_displacement", "binding_reaction_lateral", "turn_radius")

    def continuation(k0):
        out = []
        for k in range(k0, k0 + 6):
            c.set("binding_force_normal", load(k))
            c.step(c.time, H)
            out.append([c.get(n) for n in names])
        return np.array(out)

    continuation(0)
    saved = c.get_state()
    first = continuation(6)
    c.set_state(saved)
    again = continuation(6)
    return np.max(np.abs(again - first), axis=0) / np.max(np.abs(first), axis=0)


def test_without_exact_restore_a_restored_state_continues_within_the_newton_tolerance(monkeypatch):
    # exact_restore = False keeps the Jacobian across state saves: the continuation after a restore
    # starts from a new Jacobian, the first one from the kept one; both converge to Newton's relative
    # tolerance of the residual (1e-4, solver_settings), so the outputs differ by the order of that
    # (here the displacement and the radius by less, the lateral reaction by 1.8e-4; the bound: within
    # ten times the tolerance)
    default = restored_continuation_deviation(monkeypatch, 1e-4)
    assert np.all(default <= 1e-3), default
    # and it is the tolerance, not a state left out of the save: 100 times tighter, 20 times smaller
    tight = restored_continuation_deviation(monkeypatch, 1e-6)
    assert np.all(tight <= 0.05 * default), (tight, default)


class FailingSolver:
    """Exudyn's solver, except that ``SolveSteps`` reports failure after it has integrated (so the
    post-step functions have written the groove of the failed step)."""

    def __init__(self, solver):
        self._solver = solver

    def __getattr__(self, name):
        return getattr(self._solver, name)

    def SolveSteps(self, mbs, settings):
        self._solver.SolveSteps(mbs, settings)
        return False


def test_a_failed_step_leaves_the_snow_as_it_was():
    from fmu_wrappers.component import StepRejected
    c, twin = SkiComponent(), SkiComponent()
    for comp in (c, twin):
        for k, v in PARAMS.items():
            comp.set(k, v)
        comp.initialize()
        for k in range(4):
            comp.set("binding_force_normal", load(k))
            comp.step(comp.time, H)
    before = {k: v.copy() for k, v in c.model.history_state().items()}
    solver = c.stepper.solver
    c.stepper.solver = FailingSolver(solver)
    c.set("binding_force_normal", load(4))
    with pytest.raises(StepRejected, match="could not integrate"):
        c.step(c.time, 4 * H)                       # a longer step: it would have grooved new snow
    c.stepper.solver = solver
    after = c.model.history_state()
    assert after.keys() == before.keys()
    for key, value in before.items():
        assert np.array_equal(after[key], value), key
    # and the next steps are those of the twin that never tried the failed one, within ten times
    # Newton's tolerance (1e-4, solver_settings): the failed attempt leaves its Jacobian behind (the
    # same deviation, 1.4e-6 to 5.2e-6, as when the whole history is copied and restored instead)
    for k in range(4, 7):
        for comp in (c, twin):
            comp.set("binding_force_normal", load(k))
            comp.step(comp.time, H)
        assert c.get("binding_displacement") == pytest.approx(twin.get("binding_displacement"), rel=1e-3)
    assert np.array_equal(c.model.history_state()["groove_keys"], twin.model.history_state()["groove_keys"])


@pytest.mark.parametrize("version", VERSIONS)
def test_the_ski_fmu_with_the_leg_in_its_step(fmus, fmus3, version):
    """drive 'leg': the FMU starts with the leg carrying initial_normal_force / cos(gamma), then its
    output leg_force is F = k (u - w) + c (u' - w') of the body inputs and its own binding motion."""
    k, c, gamma = 5.0e4, 1.2e3, 0.15
    d = Driver(pick(fmus, fmus3, version)["ski"])
    try:
        d.set(**{**PARAMS, "snow_law": "elastic"}, drive="leg", leg_stiffness=k, leg_damping=c, angulation=gamma)
        d.init()
        F0, w0 = d.get("leg_force", "binding_displacement")
        assert F0 == pytest.approx(700.0 / math.cos(gamma), rel=1e-9)
        u0 = w0 + F0 / k
        for n in range(1, N + 1):
            u, u_t = u0 + 1e-3 * math.sin(40.0 * n * H), 0.04 * math.cos(40.0 * n * H)
            d.set(com_displacement=u, com_velocity=u_t)
            assert d.step((n - 1) * H, H)
            F, w, w_t = d.get("leg_force", "binding_displacement", "binding_velocity")
            assert F == pytest.approx(k * (u - w) + c * (u_t - w_t), rel=1e-9)
        assert abs(F - F0) > 10.0                      # the body's motion moved the load
        assert not d.errors()
    finally:
        d.close()


def test_components_check_their_parameters():
    c = SledgeComponent()
    c.set("mass", 5.0)                                # lighter than its two skis
    with pytest.raises(ValueError, match="does not exceed the mass of its skis"):
        c.initialize()
    c = SkiComponent()
    c.set("drive", "wheels")
    with pytest.raises(ValueError, match="unknown drive 'wheels'"):
        c.initialize()
