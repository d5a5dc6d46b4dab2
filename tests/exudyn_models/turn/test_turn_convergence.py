"""The exact (Exudyn) turn model: its own evidence, apart from the table regression.

* Under equal loads (Tab. 5.2's Fz and phi of a few cells) the Exudyn beam is
  compared with ``exact_reference.py``, a separate small-strain beam whose
  sections turn exactly about their own axis (Hermite elements, St Venant
  torsion, closed-form width integrals; it shares only the ski table).  Targets,
  set from what the two models leave out before comparing: r and Mx within 1 %
  (Exudyn's beam is a Timoshenko beam, 0.1-0.3 % softer, docs/ski.md; the
  reference neglects the bending slopes in the section's orientation), the tail
  twist-back within 2 % (a difference of two nearly equal angles).  The seed's
  linear kinematics under the same loads part from both by more than 3 % at
  64 deg (test_scipy_bvp.py).
* The torsional drift of ObjectANCFBeam with Exudyn's unit cross-section
  penalty, and its removal by rigid sections.
* The default turn is refined until r, Mx, phi change by <= 0.5 % on doubling.
* The conditioning of the fixed point against full re-solves, and the smooth,
  monotone fixed-point map.
The 12-cell convergence study is benchmarks/study_turn_convergence.py.
"""
import functools
import math
from dataclasses import replace

import numpy as np
import pytest

from analysis.seed_tables import seed_table
from exudyn_models.beam import BootLoad, SkiSystem
from exudyn_models.ski import preset
from exudyn_models.snow import ElasticSnow
from exudyn_models.solvers import solve_static
from exudyn_models.turn import CarvedTurnSolver, TurnConditions
from exudyn_models.turn.carved_turn import CROSS_SECTION_PENALTY
from exudyn_models.turn.conditioning import SENSITIVE

from exact_reference import ExactKinematicsSki

K = 6.25e6
LOADS = {(r["ski"], r["speed_m_s"], r["traverse_deg"]): (r["Fz_N"], r["phi_deg"]) for r in seed_table("5.2")}


def tail_twist_deg(sol, phi_deg):
    return math.degrees(sol.twist[0]) - phi_deg


# The solutions under a cell's loads, each solved once for the tests of this file that use it
@functools.lru_cache(maxsize=None)
def reference(cell, elements: int):
    """The exact-kinematics reference under the loads of Tab. 5.2's ``cell``."""
    Fz, phi_deg = LOADS[cell]
    return ExactKinematicsSki(preset(cell[0]), K, elements=elements).solve(Fz, math.radians(phi_deg))


@functools.lru_cache(maxsize=None)
def exudyn_static(cell, elements: int, penalty: float):
    """The Exudyn ski under the loads of ``cell`` with the cross-section penalty ``penalty``."""
    Fz, phi_deg = LOADS[cell]
    system = SkiSystem(preset(cell[0]), ElasticSnow(K), elements=elements, cross_section_penalty=penalty)
    return solve_static(system, BootLoad(Fz), math.radians(phi_deg))


@pytest.mark.parametrize("cell", [("A", 9.0, 90.0), ("A", 10.0, 90.0), ("B", 10.0, 135.0)],
                         ids=lambda c: f"{c[0]}/{c[1]:g}/{c[2]:g}")
def test_exudyn_matches_the_exact_kinematics_reference_under_equal_loads(cell):
    _, phi_deg = LOADS[cell]
    ref = reference(cell, 48)
    ex = exudyn_static(cell, 64, CROSS_SECTION_PENALTY)
    assert ex.running.turn_radius().radius == pytest.approx(ref.radius, rel=0.01)
    assert ex.Mx == pytest.approx(ref.Mx, rel=0.01)
    assert tail_twist_deg(ex, phi_deg) == pytest.approx(math.degrees(ref.theta[0]), rel=0.02)


def test_the_reference_is_converged():
    a, b = (reference(("A", 10.0, 90.0), n) for n in (24, 48))
    assert b.radius == pytest.approx(a.radius, rel=5e-4) and b.Mx == pytest.approx(a.Mx, rel=5e-4)


def test_unit_cross_section_penalty_softens_torsion_with_refinement():
    # With Exudyn's unit cross-section penalty the ski's tail twist-back grows as the mesh is
    # refined, away from the rigid-section reference (the mechanism: the last test of this file).
    # With rigid sections (the seed's Eq. 5.7) it converges to the reference.
    cell = ("A", 10.0, 90.0)
    _, phi_deg = LOADS[cell]
    ref = math.degrees(reference(cell, 48).theta[0])

    def twist(n, penalty):
        return tail_twist_deg(exudyn_static(cell, n, penalty), phi_deg)

    soft = [twist(n, 1.0) for n in (32, 128)]
    assert soft[1] / soft[0] > 1.02 and soft[1] / ref > 1.025              # drifts away with refinement
    rigid = [twist(n, CROSS_SECTION_PENALTY) for n in (64, 128)]
    assert rigid[1] == pytest.approx(rigid[0], rel=0.005)
    assert rigid[1] == pytest.approx(ref, rel=0.02)


def test_the_default_turn_is_converged_on_doubling_and_says_so():
    solver = CarvedTurnSolver(preset("B"), ElasticSnow(K), sensitivity=False)
    c = TurnConditions.from_degrees(80, 10, 20, 45)
    turn = solver.solve(c)
    d = turn.discretization
    assert turn.mesh_converged is True and turn.elements == d["elements"] > d["coarse_elements"]
    assert max(d["r"], d["Mx"], d["phi"]) <= 0.005
    out = turn.to_dict()
    assert out["elements"] == turn.elements and out["discretization_error"]["r"] == d["r"]
    # one more doubling, independently of the refinement loop, moves r by less than the estimate
    finer = CarvedTurnSolver(preset("B"), ElasticSnow(K), elements=2 * turn.elements, refine=False,
                             sensitivity=False).solve(c)
    assert abs(finer.radius / turn.radius - 1) <= max(d["r"], 1e-4)


@pytest.fixture(scope="module")
def near_limit():
    """A/10/90 on a fixed mesh (the conditioning hardly depends on it): the solver and the turn."""
    solver = CarvedTurnSolver(preset("A"), ElasticSnow(K), refine=False)
    c = TurnConditions.from_degrees(80, 10, 20, 90)
    return solver, c, solver.solve(c)


def test_conditioning_predicts_the_response_of_the_full_turn(near_limit):
    solver, c, turn = near_limit
    k = turn.conditioning
    h = 2e-3
    quiet = CarvedTurnSolver(preset("A"), ElasticSnow(K), refine=False, sensitivity=False)
    up, down = (quiet.solve(replace(c, speed=c.speed * (1 + s * h))).radius for s in (1, -1))
    assert k.dr_dspeed == pytest.approx((up - down) / (2 * h * c.speed), rel=0.05)
    stiff, soft = (CarvedTurnSolver(preset("A"), ElasticSnow(K * (1 + s * 0.01)), refine=False,
                                    sensitivity=False).solve(c).radius for s in (1, -1))
    assert k.elasticity_stiffness == pytest.approx((stiff - soft) / (2 * 0.01) / turn.radius, rel=0.10)


def test_near_the_limiting_speed_the_radius_is_flagged_sensitive(near_limit):
    _, _, turn = near_limit
    assert turn.conditioning.amplification > SENSITIVE and turn.conditioning.sensitive
    assert turn.to_dict()["conditioning"]["sensitive"] is True
    calm = CarvedTurnSolver(preset("B"), ElasticSnow(K), refine=False).solve(TurnConditions.from_degrees(80, 9, 20, 45))
    assert calm.conditioning.amplification < SENSITIVE and not calm.conditioning.sensitive


def test_the_fixed_point_map_is_smooth_and_the_iteration_monotone():
    # B/10/45: with the edge weighted as a curve, r_model(r) has no jumps as stations enter or
    # leave contact, and plain iteration r <- r_model(r) approaches the fixed point from one side
    solver = CarvedTurnSolver(preset("B"), ElasticSnow(K), refine=False, sensitivity=False)
    c = TurnConditions.from_degrees(80, 10, 20, 45)
    root = solver.solve(c).radius
    rs = root * (1 + np.linspace(-0.01, 0.01, 7))
    rm = np.array([solver.model_radius(c, r)[0] for r in rs])
    assert np.all(np.diff(rm) > 0)
    assert np.max(np.abs(rm - np.polyval(np.polyfit(rs, rm, 2), rs))) < 1e-5 * root
    r, steps = 1.1 * root, []
    for _ in range(5):
        r_new = solver.model_radius(c, r)[0]
        steps.append(r_new - r)
        r = r_new
    assert all(s < 0 for s in steps) and all(abs(b) < abs(a) for a, b in zip(steps, steps[1:]))


def _cantilever_tip_twist(elements, penalty, GJ=300.0, m=20.0, L=1.6):
    """Tip twist [rad] of an ObjectANCFBeam clamped at x = 0 under a uniform torque m [N m/m]
    (nodal couples on the slopes ry, rz); None when Exudyn's Newton iteration fails."""
    import exudyn as exu
    from exudyn.itemInterface import (CoordinateConstraint, LoadCoordinate, MarkerNodeCoordinate,
                                      NodePointGround, NodePointSlope23, ObjectANCFBeam)

    mbs = exu.SystemContainer().AddSystem()
    sec = exu.BeamSection()
    sec.stiffnessMatrix = np.diag([2e7, 1e7, 1e7, GJ, 250.0, 3000.0])
    sec.massPerLength, sec.inertia = 1.0, np.eye(3) * 1e-4
    h = L / elements
    nodes = [mbs.AddNode(NodePointSlope23(referenceCoordinates=[x, 0, 0, 0, 1, 0, 0, 0, 1]))
             for x in np.linspace(0, L, elements + 1)]
    for a, b in zip(nodes, nodes[1:]):
        mbs.AddObject(ObjectANCFBeam(nodeNumbers=[a, b], length=h, sectionData=sec,
                                     crossSectionPenaltyFactor=[penalty] * 3))
    ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=mbs.AddNode(NodePointGround()), coordinate=0))
    for c in range(9):
        mbs.AddObject(CoordinateConstraint(markerNumbers=[ground, mbs.AddMarker(
            MarkerNodeCoordinate(nodeNumber=nodes[0], coordinate=c))]))
    for i, n in enumerate(nodes):
        T = m * h * (0.5 if i in (0, elements) else 1.0)
        for c, share in ((5, 0.5), (7, -0.5)):          # ry_z and rz_y: a couple about x
            mbs.AddLoad(LoadCoordinate(markerNumber=mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=c)),
                                       load=share * T))
    mbs.Assemble()
    s = exu.SimulationSettings()
    s.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    s.staticSolver.verboseMode, s.staticSolver.numberOfLoadSteps, s.staticSolver.adaptiveStep = 0, 1, False
    s.staticSolver.newton.relativeTolerance, s.staticSolver.newton.absoluteTolerance = 1e-10, 1e-8
    s.solution.file.write = s.solution.file.writeInitialValues = False
    exu.config.printToConsole = False
    try:
        if not mbs.SolveStatic(s):
            return None
    except Exception:   # Exudyn raises SolverError when Newton fails
        return None
    finally:
        exu.config.printToConsole = True
    q = np.asarray(mbs.systemData.GetODE2Coordinates()).reshape(-1, 9)[-1]
    return math.atan2(q[5], 1.0 + q[4])


def test_the_unit_cross_section_penalty_fails_on_fine_meshes_and_100_holds():
    # The mechanism behind the drift above, on a beam without snow: ObjectANCFBeam holds its
    # cross-section by a penalty whose weight falls against the beam's stiffness as the elements
    # get shorter.  Under a pure torque, the unit factor still gives St Venant's twist m L^2/(2 GJ)
    # on 32 elements, but Newton no longer converges on 128; the factor 100 gives the same twist
    # on every mesh.  (If an Exudyn release changes this, the test says so.)
    exact = 20.0 * 1.6 ** 2 / (2 * 300.0)
    assert _cantilever_tip_twist(32, 1.0) == pytest.approx(exact, rel=0.005)
    assert _cantilever_tip_twist(128, 1.0) is None
    for n in (8, 32, 128, 256):
        assert _cantilever_tip_twist(n, CROSS_SECTION_PENALTY) == pytest.approx(exact, rel=0.005)
