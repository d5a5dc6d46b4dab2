"""analysis.cases.plausibility: physical ranges, unit mistakes, the base misfit against the noise."""
import math
import warnings

import numpy as np
import pytest

from analysis.cases.plausibility import (MISFIT_RATIO, QUANTITIES, PlausibilityWarning, base_misfit,
                                         check_length, check_radians)


@pytest.mark.parametrize("quantity, good, wrong, words", [
    ("mass", 80.0, 80e3, "grams"),
    ("course_time", 20.0, 20e3, "milliseconds"),
    ("penetration", 0.004, 4.0, "millimetres"),
    ("deflection", 0.02, 20.0, "millimetres"),
    ("load", 700.0, 0.7, "kilonewtons"),
    ("EI", 150.0, 150e6, "N mm^2"),
    ("GJ", 90.0, 90e6, "N mm^2"),
    ("speed", 25.0, 90.0, "km/h"),
])
def test_each_quantity_names_its_unit_mistake(quantity, good, wrong, words):
    q = QUANTITIES[quantity]
    assert q.problem(good) is None
    problem = q.problem(wrong)
    assert problem and words in problem and f"{q.low:g} .. {q.high:g} {q.unit}" in problem


def test_a_value_no_mistake_explains_gets_the_range_only():
    problem = QUANTITIES["mass"].problem(-3.0)
    assert "expected kg" in problem and "looks like" not in problem


# -- the API edge: radians and metres ---------------------------------------------------------

def test_radians_plausible_only_as_degrees_are_refused():
    with pytest.raises(ValueError, match=r"traverse = 90 rad is more than a full turn: it looks like degrees"):
        check_radians(90.0, "traverse", lower=0.0, upper=math.pi)
    with pytest.raises(ValueError, match=r"math.radians\(4\) = 0.0698"):
        check_radians(4.0, "traverse", lower=0.0, upper=math.pi)
    with pytest.warns(PlausibilityWarning, match="more than half a turn"):
        check_radians(4.0, "heading", lower=-2 * math.pi, upper=2 * math.pi)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert check_radians(1.2, "heading", lower=-2 * math.pi, upper=2 * math.pi) == pytest.approx(1.2)


def test_lengths_plausible_only_in_millimetres_are_refused():
    with pytest.raises(ValueError, match="penetration: penetration 5 m lies outside .* millimetres"):
        check_length([0.001, 5.0], "penetration")
    assert check_length(0.3, "penetration") == pytest.approx(0.3)


def test_turn_formulas_refuse_degrees_and_millimetres():
    from analysis.howe import turn_radius_hard, turn_radius_soft
    with pytest.raises(ValueError, match="looks like degrees"):
        turn_radius_hard(15.8, 45.0)
    with pytest.raises(ValueError, match="millimetres"):
        turn_radius_soft(15.8, 0.02, 5.0, math.radians(45.0))
    assert turn_radius_soft(15.8, 0.02, 0.005, math.radians(45.0)) < turn_radius_hard(15.8, math.radians(45.0))


def test_turn_conditions_refuse_degrees():
    from exudyn_models.turn import TurnConditions
    with pytest.raises(ValueError, match="traverse angle = 90 rad is more than a full turn"):
        TurnConditions(80.0, 9.0, math.radians(20.0), 90.0)
    with pytest.raises(ValueError, match=r"slope must lie in .* if it is in degrees, pass math.radians\(5\)"):
        TurnConditions(80.0, 9.0, 5.0, math.pi / 2)
    with pytest.raises(ValueError, match=r"traverse angle must lie in .* math.radians\(4\)"):
        TurnConditions(80.0, 9.0, math.radians(20.0), 4.0)
    assert TurnConditions.from_degrees(80.0, 9.0, 20.0, 90.0).traverse == pytest.approx(math.pi / 2)


# -- the base fit against the declared noise --------------------------------------------------------

def test_base_misfit_within_the_ratio_is_silent():
    assert base_misfit("straight_run", 0.9 * MISFIT_RATIO * 1e-4, 1e-4) is None
    assert base_misfit("straight_run", 1.0, None) is None


def test_base_misfit_names_the_column_and_judges_hopelessness():
    m = base_misfit("ski_load", 2.3, 1e-4, data=np.full(10, 3.0), source="case")
    assert m.hopeless and "column e of the penetration table is in m" in m.message and "sigma_e" in m.message
    m = base_misfit("ski_load", 5e-3, 1e-4, data=np.full(10, 3e-2))
    assert not m.hopeless and m.ratio == pytest.approx(50.0)
    m = base_misfit("straight_run", 1.1e4, 1e-4)
    assert "column t of the times table is in s (not ms" in m.message and not m.hopeless


def test_other_api_edges_refuse_degrees():
    from analysis.pointmass.geometry.traverse import InclinedPlane
    from exudyn_models.dynamics.driven_ski import DrivenSki
    from exudyn_models.dynamics.sledge import Sledge
    from exudyn_models.ski import preset
    from exudyn_models.snow import ElasticSnow
    with pytest.raises(ValueError, match=r"traverse angle = 30 rad .*math.radians\(30\) = 0.523599"):
        InclinedPlane(math.radians(20.0), 30.0)
    ski, snow = preset("A"), ElasticSnow(6.25e6)
    with pytest.raises(ValueError, match="track_angle = 20 rad is more than a full turn"):
        DrivenSki(ski, snow, track_angle=20.0)
    with pytest.raises(ValueError, match="sledge edge_angle = 18 rad is more than a full turn"):
        Sledge(ski, snow, edge_angle=18.0)
    with pytest.warns(PlausibilityWarning, match="heading = 4 rad is more than half a turn"), \
            pytest.raises(ValueError, match="sledge: edge_angle must lie in"):
        Sledge(ski, snow, heading=4.0, edge_angle=2.0)


def test_load_case_checks_units_unless_told_not_to(tmp_path):
    from analysis.cases import CaseError, load_case, write_case
    folder = write_case(tmp_path / "c", "straight_run",
                        {"profile": {"x": [0.0, 10.0, 20.0], "z": [5.0, 3.0, 0.0]},
                         "times": {"x": [5.0, 15.0], "t": [1.0, 2.0]}},
                        known={"mass": 800.0, "air_density": 1.0})
    with pytest.raises(CaseError, match=r"case.toml: \[known\] mass: mass 800 kg lies outside"):
        load_case(folder)
    assert load_case(folder, check_units=False).known["mass"] == 800.0
