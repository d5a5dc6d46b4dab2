"""Units of the FMU interfaces, written into the model description (FMI 2.0 and 3.0 alike).

Each unit is given by its exponents of the SI base units (the FMI ``BaseUnit``
element); ``rad`` carries a display unit ``deg`` so that importers may show
angles in degrees while every value exchanged stays SI.
"""
from __future__ import annotations

import math
from xml.etree.ElementTree import Element, SubElement

# name -> (SI base-unit exponents, display units {name: factor})
UNITS: dict[str, tuple[dict[str, int], dict[str, float]]] = {
    "m": ({"m": 1}, {}),
    "s": ({"s": 1}, {}),
    "kg": ({"kg": 1}, {}),
    "N": ({"kg": 1, "m": 1, "s": -2}, {}),
    "N.m": ({"kg": 1, "m": 2, "s": -2}, {}),
    "rad": ({"rad": 1}, {"deg": 180.0 / math.pi}),
    "rad/s": ({"rad": 1, "s": -1}, {"deg/s": 180.0 / math.pi}),
    "m/s": ({"m": 1, "s": -1}, {}),
    "m/s2": ({"m": 1, "s": -2}, {}),
    "N/m": ({"kg": 1, "s": -2}, {}),
    "N.s/m": ({"kg": 1, "s": -1}, {}),
    "Pa": ({"kg": 1, "m": -1, "s": -2}, {}),
    "J": ({"kg": 1, "m": 2, "s": -2}, {}),
    "m2": ({"m": 2}, {}),
    "N/m3": ({"kg": 1, "m": -2, "s": -2}, {}),
    "Pa/m": ({"kg": 1, "m": -2, "s": -2}, {}),
}

DIMENSIONLESS = "1"


def check_unit(unit: str) -> str:
    """Return ``unit`` if it is known (or dimensionless), else raise ``ValueError``."""
    if unit != DIMENSIONLESS and unit not in UNITS:
        raise ValueError(f"unknown unit '{unit}'; known: {', '.join(sorted(UNITS))} or '1'")
    return unit


def fmi_unit(unit: str) -> str:
    """The FMU's name of an SI unit as the models write it ('N/m^3' -> 'N/m3', 'N s/m' -> 'N.s/m',
    '' -> '1')."""
    return check_unit(unit.replace("^", "").replace(" ", ".") or DIMENSIONLESS)


def unit_definitions(used: list[str]) -> Element:
    """The ``<UnitDefinitions>`` element for the units in ``used`` (in first-use order)."""
    root = Element("UnitDefinitions")
    for name in dict.fromkeys(u for u in used if u != DIMENSIONLESS):
        exponents, displays = UNITS[check_unit(name)]
        unit = SubElement(root, "Unit", {"name": name})
        SubElement(unit, "BaseUnit", {k: str(v) for k, v in exponents.items()})
        for display, factor in displays.items():
            SubElement(unit, "DisplayUnit", {"name": display, "factor": repr(factor)})
    return root


def insert_unit_definitions(model_description: Element, used: list[str]) -> None:
    """Put ``<UnitDefinitions>`` where the FMI schemas want it: right after ``<CoSimulation>``."""
    if not [u for u in used if u != DIMENSIONLESS]:
        return
    for old in model_description.findall("UnitDefinitions"):
        model_description.remove(old)
    children = list(model_description)
    position = max((i + 1 for i, child in enumerate(children)
                    if child.tag in ("ModelExchange", "CoSimulation", "ScheduledExecution")), default=0)
    model_description.insert(position, unit_definitions(used))
