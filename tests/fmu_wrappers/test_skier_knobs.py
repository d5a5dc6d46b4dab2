"""The skier FMU's parameters and inputs are declared once (fmu_wrappers/skier_knobs.py): the FMU's
variables, its checks and ``skisnow cosim``'s options are made from the declarations, and each
refuses a value outside the declared range with the declaration's words."""
import math

import pytest

from fmu_wrappers import skier_knobs as K
from fmu_wrappers.component import ComponentError, StepRejected
from fmu_wrappers.skier import SkierComponent
from fmu_wrappers.units import fmi_unit
from skisnow.cli import build_parser, main


def variable(name):
    return next(v for v in SkierComponent.variables if v.name == name)


def outside(knob):
    return knob.upper + 1.0 if knob.upper is not None else knob.lower - 1.0


BOUNDED = [k for k in K.PARAMETERS if k.lower is not None or k.upper is not None]


def test_the_fmu_variables_are_the_declarations():
    for knob in K.PARAMETERS:
        v = variable(knob.name)
        assert (v.causality, v.start, v.unit) == ("parameter", knob.default, fmi_unit(knob.unit)), knob.name
        assert v.variability == ("tunable" if knob in K.TUNABLE else "fixed"), knob.name
    for knob in (K.SPEED, K.TURN_RADIUS):
        assert (variable(knob.name).causality, variable(knob.name).start) == ("input", knob.default)


@pytest.mark.parametrize("knob", BOUNDED, ids=lambda k: k.name)
def test_the_fmu_refuses_a_parameter_outside_the_declared_range(knob):
    c = SkierComponent()
    c.set(knob.name, outside(knob))
    with pytest.raises(ComponentError, match=f"^Skier: parameter {knob.name} must ") as error:
        c.initialize()
    assert f"must {knob.requirement()}, got {outside(knob)!r}" in str(error.value)


@pytest.mark.parametrize("knob", [K.SPEED, K.TURN_RADIUS] + list(K.TUNABLE), ids=lambda k: k.name)
def test_a_step_with_an_input_or_tunable_outside_the_declared_range_is_rejected(knob):
    c = SkierComponent()
    c.initialize()
    c.step(0.0, 1e-3)
    c.set(knob.name, outside(knob))
    with pytest.raises(StepRejected, match=f"{knob.name} must ") as error:
        c.step(c.time, 1e-3)
    assert knob.requirement() in str(error.value)


def test_the_cosim_defaults_are_the_declared_ones():
    from exudyn_models.turn.knobs import SLOPE_DEG

    args = build_parser().parse_args(["cosim"])
    assert (args.speed, args.turn_radius, args.mass) == (K.SPEED.default, K.TURN_RADIUS.default, K.MASS.default)
    assert args.slope_angle_deg == SLOPE_DEG.default               # the thesis's turns, Sec. 5.3
    assert args.angulation_deg == math.degrees(K.ANGULATION.default)


@pytest.mark.parametrize("knob, flag", [(K.SPEED, "--speed"), (K.TURN_RADIUS, "--turn-radius"), (K.MASS, "--mass"),
                                        (K.SLOPE_ANGLE.in_degrees(), "--slope-deg"),
                                        (K.ANGULATION.in_degrees(), "--angulation-deg")], ids=lambda v: str(v)[:30])
def test_cosim_refuses_a_value_outside_the_declared_range(tmp_path, capsys, knob, flag):
    value = outside(knob)
    assert main(["cosim", "--out", str(tmp_path / "out"), flag, f"{value:g}"]) == 2
    err = capsys.readouterr().err
    assert f"{flag}: " in err and f"must {knob.requirement()}, got {value:g}" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_cosim_speed_0_needs_a_stop_time(tmp_path, capsys):
    assert main(["cosim", "--out", str(tmp_path / "out"), "--speed", "0"]) == 2
    err = capsys.readouterr().err
    assert "--speed 0" in err and "give --stop-time" in err


def test_the_table_in_the_docs_is_the_declarations():
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "docs" / "fmu.md").read_text(encoding="utf-8")
    block = re.search(r"<!-- skier parameters:.*?-->\n((?:\|.*\n)+)", text)
    assert block, "docs/fmu.md lacks the table of the skier's parameters"
    assert block.group(1).strip() == K.parameters_table(), \
        "docs/fmu.md's table of the skier's parameters is stale: paste parameters_table() there"
