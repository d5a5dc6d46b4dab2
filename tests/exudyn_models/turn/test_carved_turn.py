"""The quasi-static carved turn (Sec. 5.2) against Tab. 5.2-5.4 of the seed.

Regression: the presets were reconstructed with the seed's own linear theory,
so ``model="seed"`` (scipy, Eq. 5.8/5.9) is what must reproduce the tables:
r, phi and Mx within 10 %, contact ratio within 0.05, in every cell but the
ones named in EXPECTED_MISSES with their reason.  The Exudyn model is
geometrically exact: it meets the targets where the edge angle is small and
turns tighter than the linear theory at large edge angles, where the seed's
kinematics differ; its own evidence (an independent exact-kinematics reference
under equal loads, mesh convergence, conditioning) is test_turn_convergence.py.  The
agreement reached is written down cell by cell in docs/ski.md.
"""
import math

import numpy as np
import pytest

from analysis.howe import NoCarvedTurnError, turn_forces
from exudyn_models.ski import ski_A
from exudyn_models.snow import ElasticSnow, ShearLimit
from exudyn_models.turn import CarvedTurnSolver, TurnConditions
from exudyn_models.turn.seed_tables import reproduce_tables, seed_cells

CELLS = [c["cell"] for c in seed_cells()]


@pytest.fixture(scope="module")
def exudyn_model():
    # a fixed mesh, no conditioning: the regression of the cells (the refinement and the conditioning
    # are tested in test_turn_convergence.py; the converged tables are in docs/ski.md)
    result = reproduce_tables("exudyn", refine=False, sensitivity=False)
    return {c["cell"]: c for c in result.turns}, result


@pytest.fixture(scope="module")
def seed_tables():
    result = reproduce_tables("seed", sensitivity=False)
    return {c["cell"]: c for c in result.turns}, result


# The model cells of Tab. 5.2-5.4 that the seed's theory on the reconstructed skis is expected to
# miss, each with the reason.  The test below fails for a miss not listed here and for a listed
# cell that now passes, so the list stays the truth.
TARGETS = {"r": 0.10, "phi_deg": 0.10, "Mx": 0.10, "contact_ratio": 0.05}   # relative; contact absolute
EXPECTED_MISSES = {
    ("B/9/45", "phi_deg"): "phi = atan(L/N) with L = m v^2/r - m g sin(alpha) cos(beta) = 355 N - 190 N: "
                           "the lateral force is a difference, so r +5 % becomes L -11 % and phi -11 %",
}


def _misses(cell: dict, quantity: str) -> float:
    """By how much the cell misses its target (<= 0: met)."""
    ours, seed = cell[quantity], cell[f"seed_{quantity}"]
    if quantity == "contact_ratio":
        return abs(ours - seed) - TARGETS[quantity]
    return abs(ours / seed - 1.0) - TARGETS[quantity]


@pytest.mark.parametrize("quantity", list(TARGETS))
@pytest.mark.parametrize("cell", CELLS)
def test_seed_theory_reproduces_tab_5_2_5_3_5_4(seed_tables, cell, quantity):
    c = seed_tables[0][cell]
    miss = _misses(c, quantity)
    expected = (cell, quantity) in EXPECTED_MISSES
    assert (miss > 0) == expected, (
        f"{cell} {quantity}: ours {c[quantity]:.4g}, seed {c[f'seed_{quantity}']:.4g} "
        + (f"now meets the target: remove it from EXPECTED_MISSES" if expected else "misses the target"))


def test_schuss_contact_ratios_of_tab_5_4(seed_tables, exudyn_model):
    for result in (seed_tables[1], exudyn_model[1]):
        for s in result.schuss:
            assert abs(s["contact_ratio"] - s["seed_contact_ratio"]) <= 0.05, (result.model, s)


@pytest.mark.parametrize("cell", [c for c in CELLS if c.endswith("/45") and c != "A/10/45"])
def test_exudyn_model_meets_the_targets_at_small_edge_angles(exudyn_model, cell):
    # the cells whose edge angle stays below ~25 deg, where exact and linear kinematics coincide
    c = exudyn_model[0][cell]
    assert c["phi_deg"] < 25
    assert c["r"] == pytest.approx(c["seed_r"], rel=0.10)
    assert c["Mx"] == pytest.approx(c["seed_Mx"], rel=0.10)
    assert abs(c["contact_ratio"] - c["seed_contact_ratio"]) <= 0.05


def test_exudyn_model_turns_tighter_than_the_seed_theory_at_large_edge_angles(exudyn_model, seed_tables):
    for cell in CELLS:
        ex, sd = exudyn_model[0][cell], seed_tables[0][cell]
        if sd["phi_deg"] > 40:
            assert ex["r"] < sd["r"], cell


def test_qualitative_findings_of_sec_5_3(seed_tables):
    cells, _ = seed_tables
    for ski in "AB":
        for v in (9, 10):
            ratios = [cells[f"{ski}/{v}/{b}"]["contact_ratio"] for b in (45, 90, 135)]
            assert ratios[0] > ratios[1] > ratios[2]          # contact shrinks along the turn
    # end of the turn: "up to 180 kPa for 9 m/s and up to 320 kPa for 10 m/s" (both skis)
    p9 = max(cells[f"{s}/9/135"]["max_pressure"] for s in "AB")
    p10 = max(cells[f"{s}/10/135"]["max_pressure"] for s in "AB")
    assert p9 == pytest.approx(180e3, rel=0.10)
    assert p10 == pytest.approx(320e3, rel=0.10)


@pytest.fixture(scope="module")
def solver():
    return CarvedTurnSolver(ski_A(), ElasticSnow(6.25e6), shear_limit=ShearLimit(150e3), refine=False,
                            sensitivity=False)


def test_the_turn_is_a_fixed_point_of_loads_and_radius(solver):
    c = TurnConditions.from_degrees(80, 9, 20, 90)
    turn = solver.solve(c)
    # the loads are those of the returned radius up to the fixed point's tolerance (rtol 1e-5)
    f = turn_forces(c.mass, c.speed, turn.radius, c.slope, c.traverse)
    assert turn.Fz == pytest.approx(float(f.total), rel=1e-4)
    assert turn.running.turn_radius().radius == pytest.approx(turn.radius, rel=1e-4)
    assert -0.15 <= turn.running.max_pressure_x <= 0.15                # maximum pressure under the boot


def test_schuss_carries_the_normal_component_of_the_weight(solver):
    turn = solver.solve(TurnConditions.from_degrees(80, 9, 20, None))
    assert turn.Fz == pytest.approx(80 * 9.806 * math.cos(math.radians(20)))
    assert math.isinf(turn.radius) and turn.Mx == pytest.approx(0.0, abs=1e-6)


def test_shear_limit_flags_the_end_of_a_fast_turn(solver):
    assert solver.solve(TurnConditions.from_degrees(80, 9, 20, 45)).exceeds_shear_limit is False
    assert solver.solve(TurnConditions.from_degrees(80, 10, 20, 135)).exceeds_shear_limit is True


def test_no_carved_solution_is_reported_not_returned(solver):
    with pytest.raises(NoCarvedTurnError, match="no carved turn at v = 15"):
        solver.solve(TurnConditions.from_degrees(80, 15, 20, 135))


@pytest.mark.parametrize("args, words", [((80, -1, 20, 90), r"speed must lie in \(0, 70\] m/s, got -1"),
                                         ((80, 9, 95, 90), r"slope_deg must lie in \[0, 80\] deg, got 95"),
                                         ((80, 9, 20, 200), r"traverse_deg must lie in \[0, 180\] deg"),
                                         ((0, 9, 20, 90), r"carved turn: mass must lie in \[5, 500\] kg")])
def test_bad_conditions_are_named(args, words):
    with pytest.raises(ValueError, match=words):
        TurnConditions.from_degrees(*args)
