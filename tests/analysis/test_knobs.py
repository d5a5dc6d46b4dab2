"""analysis/knobs.py: a knob's bounds (open or closed), its one-line errors, its renamed copies."""
import math

import pytest

from analysis.knobs import Knob
from analysis.studies import StudyParameter


def test_open_and_closed_bounds():
    k = Knob("k", 1.0, "N/m^3", lower=0.0, closed="right")
    assert k.check(0.0) and "below the valid range (0, inf) N/m^3" in k.check(0.0)
    assert k.check(1e-30) is None and k.check(math.inf) and k.check(True)
    both = Knob("x", 0.5, lower=0.0, upper=1.0)
    assert both.check(0.0) is None and both.check(1.0) is None and both.valid_range() == "[0, 1]"
    neither = Knob("angle", 0.3, "rad", lower=0.0, upper=math.pi / 2, closed="neither")
    assert neither.check(math.pi / 2) and neither.check(0.0) and neither.check(1.0) is None
    with pytest.raises(ValueError, match="closed must be one of"):
        Knob("x", 0.0, closed="open")
    with pytest.raises(ValueError, match="default 0.0 is below the valid range"):
        Knob("k", 0.0, lower=0.0, closed="neither")


def test_validate_names_the_owner_the_knob_and_the_source():
    k = Knob("k", 1.0, "N/m^3", lower=0.0, closed="right", reference="Mössner, Eq. 5.6")
    assert k.validate(2) == 2.0 and isinstance(k.validate(2), float)
    with pytest.raises(ValueError) as err:
        k.validate(-3.0, owner="ElasticSnow")
    assert str(err.value) == "ElasticSnow: k must be a positive number of N/m^3, got -3.0 (Mössner, Eq. 5.6)"
    with pytest.raises(ValueError, match=r"^n must lie in \[1, 3\], got 'two'$"):
        Knob("n", 1.0, lower=1.0, upper=3.0).validate("two")
    assert Knob("n", 2, kind="int", lower=1).validate(3) == 3


def test_a_study_parameter_is_a_knob():
    assert StudyParameter is Knob
    k = Knob("k", 1.0, "N/m^3", lower=0.0, closed="right", description="snow hardness: p per e")
    swept = k.renamed("snow_k")
    assert (swept.name, swept.default, swept.unit, swept.closed) == ("snow_k", 1.0, "N/m^3", "right")
    assert k.label == "snow hardness" and Knob("x", 0.0, description="plain words").label == ""


def test_an_angle_in_degrees_at_the_users_edge():
    angle = Knob("slope_angle", math.radians(20.0), "rad", -math.pi / 2, math.pi / 2, closed="neither",
                 reference="Mössner, Eq. 4.1")
    deg = angle.in_degrees()
    assert (deg.name, deg.unit, deg.lower, deg.upper, deg.closed) == ("slope_angle_deg", "deg", -90.0, 90.0, "neither")
    assert deg.default == pytest.approx(20.0) and deg.reference == angle.reference
    assert deg.check(90.0) and not deg.check(89.9) and angle.in_degrees(default=0.0).default == 0.0
    with pytest.raises(ValueError, match="only an angle in rad has degrees"):
        Knob("mass", 80.0, "kg").in_degrees()
