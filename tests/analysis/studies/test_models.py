"""Study models: declarations are checked, models are found by name or import path."""
import pytest

from analysis.studies import StudyModel, StudyOutput, StudyParameter, get_model, register_model
from analysis.studies.testing import ISHIGAMI, ishigami_point, skiing_equation_point


def test_found_by_registered_name_and_by_import_path():
    assert get_model("ishigami") is ISHIGAMI
    assert get_model("analysis.studies.testing:ISHIGAMI") is ISHIGAMI
    with pytest.raises(KeyError, match="no study model named 'nothing'; registered: .*ishigami"):
        get_model("nothing")
    with pytest.raises(KeyError, match="is a function, not a StudyModel"):
        get_model("analysis.studies.testing:ishigami_point")


def test_declarations_are_checked():
    with pytest.raises(ValueError, match="top-level function"):
        StudyModel("m", lambda p: p, (), ())
    with pytest.raises(ValueError, match="declared twice"):
        StudyModel("m", ishigami_point, (StudyParameter("x", 0.0), StudyParameter("x", 1.0)), ())
    with pytest.raises(ValueError, match="both parameter and output"):
        StudyModel("m", ishigami_point, (StudyParameter("y", 0.0),), (StudyOutput("y"),))
    with pytest.raises(ValueError, match="default 5.0 is above the valid range"):
        StudyParameter("x", 5.0, "m", 0.0, 1.0)
    with pytest.raises(ValueError, match="needs its choices"):
        StudyParameter("ski", "A", kind="choice")
    other = StudyModel("ishigami", skiing_equation_point, (), ())
    with pytest.raises(ValueError, match="already registered"):
        register_model(other)


def test_parameter_check_names_the_problem():
    p = StudyParameter("n", 2, kind="int", lower=1, upper=5)
    assert p.check(3) is None and "whole number" in p.check(2.5) and "not a number" in p.check("3")
    assert "below the valid range [1, 5]" in p.check(0)
