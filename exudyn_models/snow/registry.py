"""The snow-law registry: the one list of laws that everyone reads.

A law module enters its class with ``@register_snow_law`` when it is defined.
``snow_law(name, **constants)`` and ``snow_law_from_file`` build laws from it;
the command line (``--snow`` choices, ``--snow-<constant>`` options), the FMU's
``snow_law`` and ``snow_<constant>`` parameters, the sweep parameters of the
carved turn and the table of docs/ski.md are generated from it.  Standard
library only: the command line reads it while building its parser.
"""
from __future__ import annotations

import json
import re
from pathlib import Path

from analysis.knobs import Knob

from .base import SnowLaw

#: registered laws by name, in the order of registration
LAWS: dict[str, type[SnowLaw]] = {}

_NAME = re.compile(r"[a-z][a-z0-9_]*$")


def register_snow_law(cls: type[SnowLaw]) -> type[SnowLaw]:
    """Enter the law class ``cls`` under ``cls.name`` (a class decorator)."""
    if not (isinstance(cls, type) and issubclass(cls, SnowLaw)):
        raise TypeError(f"register_snow_law: {cls!r} is not a SnowLaw class")
    name = cls.name
    if not (isinstance(name, str) and _NAME.match(name)):
        raise ValueError(f"register_snow_law: {cls.__name__}.name must be a lower-case identifier, got {name!r}")
    old = LAWS.get(name)
    if old is not None and old.__qualname__ != cls.__qualname__:
        raise ValueError(f"a snow law named '{name}' is already registered ({old.__module__}.{old.__qualname__})")
    names = [k.name for k in cls.constants]
    if any(not isinstance(k, Knob) for k in cls.constants) or len(set(names)) != len(names):
        raise ValueError(f"register_snow_law: {cls.__name__}.constants must be Knob declarations with distinct names")
    for knob in cls.constants:
        other = _declared(knob.name, exclude=name)
        if other is not None and other.unit != knob.unit:
            raise ValueError(f"register_snow_law: {cls.__name__} declares constant '{knob.name}' in {knob.unit!r}, "
                             f"another law in {other.unit!r}; one name, one unit")
    LAWS[name] = cls
    return cls


def unregister_snow_law(name: str) -> None:
    """Remove a law (tests, a user's session)."""
    LAWS.pop(name, None)


def law_names() -> tuple[str, ...]:
    return tuple(LAWS)


def law_class(name: str) -> type[SnowLaw]:
    try:
        return LAWS[name]
    except KeyError:
        raise ValueError(f"unknown snow law '{name}'; laws: {sorted(LAWS)}") from None


def _declared(constant: str, exclude: str = "") -> Knob | None:
    for law, cls in LAWS.items():
        for knob in cls.constants:
            if knob.name == constant and law != exclude:
                return knob
    return None


def all_constants() -> tuple[Knob, ...]:
    """Every constant of the registered laws once, by name (the first law's declaration):
    the ``--snow-<constant>`` options, the FMU's ``snow_<constant>`` parameters."""
    seen: dict[str, Knob] = {}
    for cls in LAWS.values():
        for knob in cls.constants:
            seen.setdefault(knob.name, knob)
    return tuple(seen.values())


def laws_with(constant: str) -> tuple[str, ...]:
    """Names of the laws that have the constant."""
    return tuple(n for n, cls in LAWS.items() if any(k.name == constant for k in cls.constants))


def constants_table() -> str:
    """The Markdown table of every registered law's constants (docs/ski.md holds it; a test
    checks the two agree)."""
    rows = ["| law | constant | unit | default | valid | meaning | reference |", "|---|---|---|---|---|---|---|"]
    for name, cls in LAWS.items():
        for knob in cls.constants:
            rows.append("| " + " | ".join([f"`{name}`"] + knob.table_cells()) + " |")
    return "\n".join(rows)


def snow_law(name: str, **constants) -> SnowLaw:
    """A snow law by name (``law_names()``: 'elastic', 'hypoplastic', 'nonlinear', ...) with its
    SI constants; the others at their declared defaults."""
    cls = law_class(name)
    try:
        return cls.from_constants(**constants)
    except TypeError as exc:
        raise ValueError(f"snow law '{name}': {exc}") from None


def snow_law_from_file(path) -> SnowLaw:
    """A law from a JSON file: ``{"law": "elastic", "k": ...}``, ``{"law": "hypoplastic", ...}`` or the
    penetration-test fit written by ``skisnow material snowtest --law-json`` (``"law": "nonlinear"``)."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: cannot read a snow law ({exc})") from None
    if not isinstance(doc, dict):
        raise ValueError(f"{path}: a snow law is a JSON object {{\"law\": name, <constant>: value, ...}}")
    try:
        cls = law_class(doc.get("law"))
        return cls.from_document(doc)
    except TypeError as exc:
        raise ValueError(f"{path}: snow law '{doc.get('law')}': {exc}") from None
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None
