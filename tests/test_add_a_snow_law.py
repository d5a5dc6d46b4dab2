"""A snow law is one file: a law defined only here, once registered, is in the command line's
choices and options, the ski FMU's parameters and the carved-turn sweep (docs/contributing.md,
"Add a snow law").  The registration is undone after each test, so no other test sees it."""
from __future__ import annotations

import math

import numpy as np
import pytest

from analysis.knobs import Knob
from exudyn_models.snow import ElasticSnow, SnowLaw, register_snow_law, unregister_snow_law


class PowerSnow(SnowLaw):
    """p = k e^n for e > 0 (a test law: n = 1 is Eq. 5.6)."""

    name = "power_test"
    constants = (ElasticSnow.knob("k"),
                 Knob("n", 1.0, "", lower=1.0, upper=3.0, description="exponent of the penetration",
                      reference="a test law"))

    def __init__(self, k: float = ElasticSnow.knob("k").default, n: float = 1.0):
        self.k, self.n = self.checked("k", k), self.checked("n", n)

    def pressure(self, e, state=None):
        e = np.maximum(np.asarray(e, dtype=float), 0.0)
        return self.k * e ** self.n, np.where(e > 0, self.n * self.k * e ** (self.n - 1), 0.0)

    def stiffness(self):
        return self.k


@pytest.fixture
def power_law():
    register_snow_law(PowerSnow)
    try:
        yield PowerSnow
    finally:
        unregister_snow_law(PowerSnow.name)


def subparser(name: str):
    from skisnow.cli import build_parser

    parser = build_parser()
    return next(a for a in parser._subparsers._group_actions if a.choices and name in a.choices).choices[name]


def option(parser, flag: str):
    return next((a for a in parser._actions if flag in a.option_strings), None)


@pytest.mark.parametrize("command", ["sledge", "turn"])
def test_the_command_line_offers_the_law_and_its_constants(power_law, command):
    from skisnow.commands.snow_options import snow_from_arguments

    p = subparser(command)
    assert "power_test" in option(p, "--snow").choices
    assert "exponent of the penetration" in option(p, "--snow-n").help
    args = p.parse_args(["--snow", "power_test", "--snow-n", "1.5", "--snow-k", "2e7"])
    law = snow_from_arguments(args)
    assert isinstance(law, PowerSnow) and (law.k, law.n) == (2e7, 1.5)
    with pytest.raises(ValueError, match=r"^--snow-n: the power_test law's n must lie in \[1, 3\], got 5"):
        snow_from_arguments(p.parse_args(["--snow", "power_test", "--snow-n", "5"]))
    with pytest.raises(ValueError, match="^--snow-n: the elastic law has no constant n"):
        snow_from_arguments(p.parse_args(["--snow-n", "2"]))


def test_the_help_lists_the_law(power_law, capsys):
    from skisnow.cli import main

    with pytest.raises(SystemExit):
        main(["sledge", "--help"])
    text = capsys.readouterr().out
    assert "power_test" in text and "--snow-n" in text


def test_the_ski_fmu_has_its_parameters(power_law):
    from fmu_wrappers.ski import SkiComponent, build_snow
    from fmu_wrappers.sledge import SledgeComponent

    for component in (SkiComponent(), SledgeComponent()):
        spec = component.spec
        assert "'power_test'" in spec["snow_law"].description
        assert spec["snow_n"].start == 1.0 and spec["snow_n"].causality == "parameter"
        assert spec["snow_k"].unit == "N/m3"
    values = dict(SkiComponent().values, snow_law="power_test", snow_n=2.0)
    _, law, _, _ = build_snow(values, "Ski")
    assert isinstance(law, PowerSnow) and law.n == 2.0
    from fmu_wrappers.component import ComponentError
    with pytest.raises(ComponentError, match=r"Ski: parameter snow_n: n must lie in \[1, 3\]"):
        build_snow(dict(values, snow_n=0.5), "Ski")


def test_the_carved_turn_sweeps_it(power_law):
    from exudyn_models.turn.study import CARVED_TURN, evaluate

    assert "power_test" in CARVED_TURN.parameter("snow_law").choices
    assert CARVED_TURN.parameter("snow_n").check(5.0) is not None          # the declared bounds
    point = dict(CARVED_TURN.defaults(), elements=8, refine="no", traverse_deg=90.0)
    elastic = evaluate(point)
    linear = evaluate(dict(point, snow_law="power_test", snow_n=1.0))     # n = 1 is Eq. 5.6
    softer = evaluate(dict(point, snow_law="power_test", snow_n=1.3))
    assert elastic["converged"] and linear["converged"] and softer["converged"]
    assert linear["r"] == pytest.approx(elastic["r"], rel=1e-6)
    # at penetrations below 1 m, e^1.3 < e: the snow is softer, the ski sinks deeper
    assert softer["max_penetration"] > elastic["max_penetration"]


def test_after_the_test_the_law_is_gone():
    from exudyn_models.snow import law_names

    assert "power_test" not in law_names()
    assert math.isfinite(ElasticSnow().stiffness())

