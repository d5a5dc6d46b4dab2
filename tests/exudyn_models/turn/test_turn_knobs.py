"""The carved turn's conditions are declared once (exudyn_models/turn/knobs.py): ``skisnow turn``'s
options, the carved_turn study's parameters and TurnConditions take their defaults and ranges
from the declarations, and each refuses a value outside the declared range with its words."""
import math
import re

import pytest

from analysis.studies.spec import SpecError, parse_spec
from exudyn_models.turn import TurnConditions
from exudyn_models.turn.knobs import ELEMENTS, MASS, SHEAR_LIMIT, SLOPE_DEG, SPEED, TRAVERSE_DEG
from exudyn_models.turn.study import CARVED_TURN
from skisnow.cli import build_parser, main

# the declaration, its option of 'skisnow turn' and the attribute the option is stored under
OPTIONS = [(SPEED, "--speed"), (MASS, "--mass"), (SLOPE_DEG, "--slope"), (TRAVERSE_DEG, "--traverse"),
           (ELEMENTS, "--elements")]
CONDITIONS = [SPEED, MASS, SLOPE_DEG, TRAVERSE_DEG]


def test_the_command_line_defaults_are_the_declared_ones():
    args = build_parser().parse_args(["turn"])
    for knob, _ in OPTIONS:
        assert getattr(args, knob.name) == knob.default, knob.name
    assert args.shear_limit is None                  # not given: the shear limit is not checked


def test_the_study_parameters_are_the_declarations():
    for knob in CONDITIONS + [SHEAR_LIMIT, ELEMENTS]:
        assert CARVED_TURN.parameter(knob.name) == knob
    assert CARVED_TURN.defaults()["speed"] == SPEED.default


def test_the_help_shows_the_declared_range_and_reference():
    turn = build_parser()._subparsers._group_actions[0].choices["turn"]
    text = " ".join(turn.format_help().split())
    for knob in CONDITIONS:
        assert knob.valid_range() in text and knob.reference.split(":")[0] in text, knob.name


def outside(knob):
    return knob.upper + 1 if knob.upper is not None else knob.lower - 1


@pytest.mark.parametrize("knob, flag", OPTIONS, ids=lambda v: getattr(v, "name", v))
def test_the_command_line_refuses_a_value_outside_the_declared_range(capsys, knob, flag):
    value = outside(knob)
    assert main(["turn", "--no-plots", flag, f"{value:g}"]) == 2
    err = capsys.readouterr().err
    assert f"{flag}: " in err and f"must {knob.requirement()}, got {value:g}" in err and "Traceback" not in err


@pytest.mark.parametrize("knob", CONDITIONS + [SHEAR_LIMIT, ELEMENTS], ids=lambda k: k.name)
def test_the_study_refuses_a_value_outside_the_declared_range(knob):
    value = outside(knob)
    doc = {"sweep": {"model": "carved_turn", "design": "grid"},
           "parameters": {"ski": {"values": ["A", "B"]}}, "fixed": {knob.name: value}}
    with pytest.raises(SpecError, match=f"{re.escape(knob.name)}: .*{re.escape(knob.valid_range())}"):
        parse_spec(doc)


@pytest.mark.parametrize("knob", CONDITIONS, ids=lambda k: k.name)
def test_the_model_refuses_a_value_outside_the_declared_range(knob):
    given = {MASS.name: MASS.default, SPEED.name: SPEED.default, SLOPE_DEG.name: SLOPE_DEG.default,
             TRAVERSE_DEG.name: TRAVERSE_DEG.default, knob.name: outside(knob)}
    with pytest.raises(ValueError) as error:
        TurnConditions.from_degrees(given["mass"], given["speed"], given["slope_deg"], given["traverse_deg"])
    assert f"{knob.name} must {knob.requirement()}" in str(error.value)
    assert knob.reference in str(error.value)


def test_the_declared_range_ends_are_accepted_by_the_model():
    assert TurnConditions.from_degrees(MASS.lower, SPEED.upper, SLOPE_DEG.upper, TRAVERSE_DEG.upper).mass == MASS.lower
    assert TurnConditions.from_degrees(MASS.upper, SPEED.default, SLOPE_DEG.lower, TRAVERSE_DEG.lower).slope == 0.0


def test_the_table_in_the_docs_is_the_declarations():
    from pathlib import Path

    from exudyn_models.turn.knobs import conditions_table

    text = (Path(__file__).resolve().parents[3] / "docs" / "ski.md").read_text(encoding="utf-8")
    block = re.search(r"<!-- turn conditions:.*?-->\n((?:\|.*\n)+)", text)
    assert block, "docs/ski.md lacks the table of the turn's conditions"
    assert block.group(1).strip() == conditions_table(), \
        "docs/ski.md's table of the turn's conditions is stale: paste conditions_table() there"


def test_a_turn_at_the_upper_end_of_the_mass_range_has_its_conditioning():
    from exudyn_models.ski import ski_A
    from exudyn_models.snow import ElasticSnow
    from exudyn_models.turn import CarvedTurnSolver

    turn = CarvedTurnSolver(ski_A(), ElasticSnow(6.25e6), elements=16, refine=False).solve(
        TurnConditions.from_degrees(MASS.upper, 5.0, SLOPE_DEG.default, 90.0))
    assert turn.conditioning is not None and math.isfinite(turn.conditioning.elasticity_mass)
