"""The sledge's knobs are declared once (exudyn_models/dynamics/knobs.py): ``skisnow sledge``'s
options, the sledge FMU's variables and the checks of ``Sledge`` take their defaults and ranges
from the declarations, and each refuses a value outside the declared range with its words."""
import math
import re
from pathlib import Path

import pytest

from exudyn_models.dynamics import knobs as K
from skisnow.cli import build_parser, main
from skisnow.commands.sledge import KNOB_OPTIONS

# the declaration, the argument of Sledge(...) it checks (None: checked by release())
MODEL_ARGUMENTS = [(K.MASS, "mass"), (K.EDGE_ANGLE, "edge_angle"), (K.SLOPE_ANGLE, "slope"),
                   (K.INITIAL_TRACK_ANGLE, "heading"), (K.TRACK_WIDTH, "track_width"),
                   (K.COM_HEIGHT, "com_height"), (K.SLEDGE_ELEMENTS, "elements")]


def outside(knob):
    """A value just outside the declared range (an open end itself where there is one)."""
    if knob.kind == "int":
        return knob.upper + 1
    if knob.upper is not None:
        return knob.upper if knob.closed in ("left", "neither") else knob.upper * 1.01
    return knob.lower if knob.closed in ("right", "neither") else knob.lower - 1.0


def test_every_sledge_knob_is_an_option_of_the_command():
    names = {knob.name for knob, _ in KNOB_OPTIONS}
    for knob in K.SLEDGE_KNOBS + (K.P_ULT, K.FRICTION, K.SLEDGE_ELEMENTS):
        assert knob.name in names or f"{knob.name}_deg" in names, knob.name


def test_the_command_line_defaults_are_the_declared_ones():
    args = build_parser().parse_args(["sledge"])
    for knob, _ in KNOB_OPTIONS:
        assert getattr(args, knob.name) == knob.default, knob.name
    assert math.radians(args.slope_angle_deg) == pytest.approx(K.SLOPE_ANGLE.default, rel=1e-15)


def test_the_help_shows_the_declared_range():
    sledge = build_parser()._subparsers._group_actions[0].choices["sledge"]
    text = " ".join(sledge.format_help().split())
    for knob, flag in KNOB_OPTIONS:
        assert re.search(re.escape(flag) + r" \S+ .*?" + re.escape(knob.valid_range()), text), flag


@pytest.mark.parametrize("knob, flag", KNOB_OPTIONS, ids=lambda x: getattr(x, "name", x))
def test_the_command_refuses_a_value_outside_the_declared_range(knob, flag, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["sledge", flag, f"{outside(knob)!r}", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"skisnow: error: {flag}: ") and knob.requirement() in err, err
    assert not out.exists()


def test_the_fmu_variables_are_the_declarations():
    from fmu_wrappers.sledge import SledgeComponent
    from fmu_wrappers.units import fmi_unit

    variables = {v.name: v for v in SledgeComponent.variables}
    for knob in K.SLEDGE_KNOBS + (K.P_ULT, K.FRICTION, K.ELEMENTS):
        v = variables[knob.name]
        assert (v.causality, v.start, v.unit) == ("parameter", knob.default, fmi_unit(knob.unit)), knob.name


@pytest.mark.parametrize("knob", K.SLEDGE_KNOBS, ids=lambda k: k.name)
def test_the_fmu_refuses_a_value_outside_the_declared_range(knob):
    from fmu_wrappers.component import ComponentError
    from fmu_wrappers.sledge import SledgeComponent

    c = SledgeComponent()
    c.set(knob.name, outside(knob))
    with pytest.raises(ComponentError, match=f"^Sledge: parameter {knob.name} must ") as error:
        c.initialize()
    assert knob.requirement() in str(error.value)


@pytest.mark.filterwarnings("ignore:heading = .* rad is more than half a turn")
@pytest.mark.parametrize("knob, argument", MODEL_ARGUMENTS, ids=lambda x: getattr(x, "name", x))
def test_the_model_refuses_a_value_outside_the_declared_range(knob, argument):
    from exudyn_models.dynamics import Sledge
    from exudyn_models.ski import preset
    from exudyn_models.snow import ElasticSnow

    with pytest.raises(ValueError, match=f"^sledge: {knob.name} must ") as error:
        Sledge(preset("4.1-H"), ElasticSnow(6.25e6), assemble=False, **{"elements": 4, argument: outside(knob)})
    assert knob.requirement() in str(error.value)


def test_the_model_defaults_are_the_declared_ones():
    import inspect

    from exudyn_models.dynamics import Sledge

    defaults = inspect.signature(Sledge).parameters
    for knob, argument in MODEL_ARGUMENTS:
        assert defaults[argument].default == knob.default, argument


def test_the_table_in_the_docs_is_the_declarations():
    text = (Path(__file__).resolve().parents[3] / "docs" / "dynamics.md").read_text(encoding="utf-8")
    block = re.search(r"<!-- sledge knobs:.*?-->\n((?:\|.*\n)+)", text)
    assert block, "docs/dynamics.md lacks the table of the sledge's knobs"
    assert block.group(1).strip() == K.knobs_table(), \
        "docs/dynamics.md's table of the sledge's knobs is stale: paste knobs_table() there"
