"""dynamics/driven_ski.py: the ski of the co-simulation, against the static model it is built from.

Reference: beam/ski_system.py + solvers/static.py (the quasi-static ski of
Sec. 5.2, its own assembly and constraints): the same ski, load and edge angle
must give the same penetration, contact, edging torque and carved radius.
Also: a load step settles at the static answer for the new load.
"""
import math

import exudyn as exu
import numpy as np
import pytest
from dynamics_cases import K_SOFT, driven

from exudyn_models.beam import BootLoad, SkiSystem
from exudyn_models.dynamics import simulate
from exudyn_models.ski import preset
from exudyn_models.snow import ElasticSnow
from exudyn_models.solvers import solve_static

F, PHI = 800.0, math.radians(20.0)


@pytest.fixture(scope="module")
def static():
    system = SkiSystem(preset("A"), ElasticSnow(K_SOFT), elements=8, dead_load=False)
    return solve_static(system, BootLoad(F), PHI)     # the static model's phi > 0 is the right edge: the mirror image


def test_the_settled_ski_is_the_static_solution(static):
    ski = driven(elements=8, friction=0.0, p_ult=0.0, gravity=False)
    ski.settle(F)
    obs = ski.observe(0.0)
    run = static.running
    _, _, edge = ski.loaded_edge(0, stations=run.x.size)            # the static read-off's stations
    assert np.allclose(edge, run.edge_penetration(), rtol=0, atol=2e-3 * run.max_penetration)
    assert obs["A.contact_area"] == pytest.approx(run.contact_area, rel=5e-3)
    q, _ = ski.ski_coordinates()                                    # statics: the snow carries the boot load
    m = ski.binding.maps
    applied_z = float(np.sum(m.weight * ski.binding.point_loads(q)[:, 2]))
    assert obs["A.normal_force"] == pytest.approx(-applied_z, rel=1e-8)
    assert -applied_z == pytest.approx(F * math.cos(PHI), rel=1e-3)   # a follower load: the boot pitches
    react = ski.binding_reactions()
    # the binding's normal vs the pitched boot (normals up to 0.6 deg off): cos -> 1 - 7e-4
    assert react["force_normal"] == pytest.approx(F, rel=2e-3)
    assert react["torque_edging"] == pytest.approx(abs(static.Mx), rel=5e-3)
    assert ski.carving_radius() == pytest.approx(static.turn_radius().radius, rel=5e-3)


def test_a_load_step_oscillates_about_the_static_answer_for_the_new_load():
    # elastic snow does not damp: the ski bounces about its new equilibrium (period ~ 15 ms); the
    # mean over whole periods is the static answer
    ski = driven(elements=8, friction=0.0, p_ult=0.0, gravity=False, turn_radius=1e9)
    ski.settle(600.0)
    ski.set_loads(800.0)
    ski.set_speed(0.0)
    r = simulate(ski, 0.3, 1e-3, spectral_radius=1.0, observe_every=1)
    w = r["binding.normal_displacement"][r.obs_time > 0.1]
    again = driven(elements=8, friction=0.0, p_ult=0.0, gravity=False, turn_radius=1e9)
    again.settle(800.0)
    static = again.binding_kinematics()["normal_displacement"]
    assert np.ptp(w) > 0.1 * static                                # it does bounce
    assert np.mean(w) == pytest.approx(static, rel=0.02)


def test_motion_drive_reacts_with_the_load_it_was_settled_with():
    ski = driven(elements=6, friction=0.0, p_ult=0.0, gravity=False, drive="motion", turn_radius=1e9)
    ski.settle(700.0)
    ski.set_speed(0.0)
    r = simulate(ski, 0.3, 1e-3, spectral_radius=1.0, observe_every=1)
    # held at the binding node (not over the boot any more) the ski rocks about a new equilibrium;
    # over whole periods the binding carries what the snow carries (no gravity here)
    late = r.obs_time > 0.1
    snow = r["A.normal_force"][late] / math.cos(PHI)                 # along the binding's normal
    assert np.mean(r["binding.force_normal"][late]) == pytest.approx(np.mean(snow), rel=0.01)
    assert np.mean(snow) == pytest.approx(700.0, rel=0.05)


def test_the_binding_read_offs_are_exudyns_own_node_output_and_an_unchanged_edge_angle_is_not_reapplied():
    # binding_kinematics reads the binding node's 9 coordinates (an FMU output read every step); the
    # reference is Exudyn's own node output (position, velocity, slopes) of that node
    ski = driven(elements=6, friction=0.0, p_ult=0.0, gravity=False)
    ski.settle(700.0)
    mbs, node = ski.mbs, ski.flex.binding_node
    kin = ski.binding_kinematics()
    p = np.asarray(mbs.GetNodeOutput(node, exu.OutputVariableType.Position))
    v = np.asarray(mbs.GetNodeOutput(node, exu.OutputVariableType.Velocity))
    q = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates")) + np.asarray(
        mbs.GetNodeOutput(node, exu.OutputVariableType.Coordinates))
    n = q[6:9] / np.linalg.norm(q[6:9])
    assert [kin["x"], kin["y"], kin["z"]] == pytest.approx(list(p), abs=1e-15)
    assert kin["normal_displacement"] == pytest.approx(-float(p @ n), rel=1e-12)
    assert kin["normal_velocity"] == pytest.approx(-float(v @ n), abs=1e-12)
    assert kin["edge_angle"] == pytest.approx(math.atan2(-q[5], q[4]), rel=1e-12)
    offsets = {k: mbs.GetObjectParameter(c, "offset") for k, c in ski.constraints.items()}
    calls = []
    ski._apply_offsets = lambda: calls.append(1)
    ski.set_edge_angle(ski.edge_angle)                              # the same angle: nothing to apply
    assert not calls and {k: mbs.GetObjectParameter(c, "offset") for k, c in ski.constraints.items()} == offsets
    ski.set_edge_angle(ski.edge_angle + 0.01)
    assert calls == [1] and ski.edge_angle == pytest.approx(PHI + 0.01)


def test_the_snow_part_of_the_newton_matrix_is_kept_at_most_twice_in_a_row_never_twice_in_a_step():
    ski = driven(elements=6, friction=0.05, p_ult=100e3)
    ski.settle(700.0)
    q, v = ski.ski_coordinates()
    n = ski.mbs.systemData.ODE2Size()
    q_full, v_full = np.zeros(n), np.zeros(n)
    q_full[: q.size], v_full[: v.size] = q - ski.q_ref, v

    def update(t, f=(-1e-5, -2e-3)):
        return ski._jacobian(ski.mbs, t, 0, q_full, v_full, *f)

    first = update(0.001)
    assert update(0.002) is first and update(0.003) is first          # kept twice (the next steps)
    third = update(0.004)
    assert third is not first                                         # then computed anew
    assert update(0.004) is not third                                 # a second update within a step
    assert update(0.005, f=(-2e-5, -4e-3)) is not update(0.006, f=(-1e-5, -2e-3))   # the factors (step) changed
    ski.static_solve = True
    kept = update(0.007)
    assert update(0.008) is not kept                                  # static solves: always new
    ski.static_solve = False
    ski.snow_jacobian_reuse = 0
    kept = update(0.009)
    assert update(0.010) is not kept


def test_keeping_the_snow_part_of_the_newton_matrix_changes_the_run_only_within_the_newton_tolerance():
    runs = {}
    for reuse in (0, 2):
        ski = driven(elements=6, friction=0.05, p_ult=100e3)
        ski.settle(700.0)
        ski.set_loads(800.0)
        ski.snow_jacobian_reuse = reuse
        r = simulate(ski, 0.06, 2e-3, observe_every=1)
        runs[reuse] = (r["binding.normal_displacement"], ski.calls.get("jacobian_kept", 0))
    (base, kept0), (fast, kept2) = runs[0], runs[2]
    assert kept0 == 0 and kept2 > 0                                   # it was used
    # the Newton matrix decides how Newton gets there, not where: the same within simulate's relative
    # Newton tolerance (1e-4)
    assert np.allclose(fast, base, rtol=0, atol=1e-4 * np.max(np.abs(base)))
