"""fmu_wrappers/units.py: SI exponents of each unit; the element sits right after <CoSimulation>."""
import math
from xml.etree.ElementTree import Element, SubElement

import pytest

from fmu_wrappers.units import UNITS, insert_unit_definitions, unit_definitions

# the SI base-unit exponents written out by hand (kg, m, s, rad)
EXPECTED = {"N": (1, 1, -2, 0), "N.m": (1, 2, -2, 0), "N/m": (1, 0, -2, 0), "N.s/m": (1, 0, -1, 0),
            "Pa": (1, -1, -2, 0), "m/s2": (0, 1, -2, 0), "rad/s": (0, 0, -1, 1), "J": (1, 2, -2, 0)}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_exponents(name):
    exps = UNITS[name][0]
    assert tuple(exps.get(k, 0) for k in ("kg", "m", "s", "rad")) == EXPECTED[name]


def test_display_unit_and_position():
    defs = unit_definitions(["rad", "1", "N", "rad"])
    assert [u.get("name") for u in defs] == ["rad", "N"]
    deg = defs[0].find("DisplayUnit")
    assert deg.get("name") == "deg" and float(deg.get("factor")) == pytest.approx(180.0 / math.pi)
    root = Element("fmiModelDescription")
    for tag in ("CoSimulation", "LogCategories", "ModelVariables"):
        SubElement(root, tag)
    insert_unit_definitions(root, ["N"])
    assert [c.tag for c in root] == ["CoSimulation", "UnitDefinitions", "LogCategories", "ModelVariables"]
