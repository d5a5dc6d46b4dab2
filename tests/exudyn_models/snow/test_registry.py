"""exudyn_models/snow/registry.py: one list of snow laws, their constants declared once."""
from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from analysis.knobs import Knob
from exudyn_models.snow import (LAWS, ElasticSnow, HypoplasticSnow, NonlinearSnow, SnowLaw, all_constants,
                                law_names, laws_with, register_snow_law, snow_law, snow_law_from_file,
                                unregister_snow_law)
from exudyn_models.snow.registry import constants_table

ROOT = Path(__file__).resolve().parents[3]


def test_the_built_in_laws_are_registered_with_their_constants():
    assert law_names() == ("elastic", "hypoplastic", "nonlinear")
    assert [k.name for k in all_constants()] == ["k", "unloading_ratio", "a", "b", "ramp"]
    assert laws_with("k") == ("elastic", "hypoplastic")
    for cls in LAWS.values():                      # the declared defaults are the constructor's
        declared = cls.from_constants(**{k.name: k.default for k in cls.constants})
        assert cls().parameters() == declared.parameters()


def test_bounds_come_from_the_declaration_with_a_one_line_error():
    with pytest.raises(ValueError, match=r"^NonlinearSnow: ramp must be a number of m >= 0, got -1\.0 "
                                         r"\(docs/ski\.md\)$"):
        NonlinearSnow(2e4, 1e7, ramp=-1.0)
    with pytest.raises(ValueError, match=r"^HypoplasticSnow: unloading_ratio must lie in \[1, inf\)"):
        snow_law("hypoplastic", unloading_ratio=-2.0)
    with pytest.raises(ValueError, match="snow law 'nonlinear' has no constant"):
        snow_law("nonlinear", k=1e7)


def test_registering_checks_the_declaration():
    class NoName(SnowLaw):
        name = "Bad Name"
    with pytest.raises(ValueError, match="lower-case identifier"):
        register_snow_law(NoName)

    class Twice(SnowLaw):
        name = "elastic"
    with pytest.raises(ValueError, match="already registered"):
        register_snow_law(Twice)

    class OtherUnit(SnowLaw):
        name = "other_unit_test"
        constants = (Knob("k", 1.0, "Pa"),)
    with pytest.raises(ValueError, match="one name, one unit"):
        register_snow_law(OtherUnit)
    assert "other_unit_test" not in law_names()
    with pytest.raises(TypeError):
        register_snow_law(ElasticSnow())
    unregister_snow_law("not_there")                   # removing an unknown law is no error


def test_a_law_file_is_read_through_the_registry(tmp_path):
    path = tmp_path / "law.json"
    path.write_text(json.dumps({"law": "hypoplastic", "k": 2e7, "unloading_ratio": 4.0}))
    law = snow_law_from_file(path)
    assert isinstance(law, HypoplasticSnow) and law.stiffness() == 2e7 and law.unloading_ratio == 4.0
    path.write_text(json.dumps({"law": "elastic", "k": -1}))
    with pytest.raises(ValueError, match=r"law\.json: ElasticSnow: k must be a positive number"):
        snow_law_from_file(path)
    path.write_text(json.dumps({"law": "powder"}))
    with pytest.raises(ValueError, match=r"law\.json: unknown snow law 'powder'"):
        snow_law_from_file(path)


def test_the_laws_say_their_stiffness():
    assert ElasticSnow(3e7).stiffness() == 3e7 and ElasticSnow().linear
    assert HypoplasticSnow(2e7).stiffness() == 2e7 and HypoplasticSnow().linear
    nonlinear = NonlinearSnow(1e4, 5e7)
    assert nonlinear.stiffness() == 5e7 and not nonlinear.linear
    assert not HypoplasticSnow(virgin=nonlinear).linear
    with pytest.raises(ValueError, match="does not say its stiffness"):
        SnowLaw().stiffness()


def test_docs_ski_md_holds_the_table_of_the_registry():
    text = (ROOT / "docs" / "ski.md").read_text(encoding="utf-8")
    block = re.search(r"<!-- snow-law constants:.*?-->\n((?:\|.*\n)+)", text)
    assert block, "docs/ski.md lacks the table of snow-law constants"
    assert block.group(1).strip() == constants_table(), \
        "docs/ski.md's table of snow-law constants is stale: paste constants_table() there"
