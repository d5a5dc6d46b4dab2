"""One declaration per physical knob: name, SI unit, default, bounds, the thesis reference.

A model declares each of its knobs once as a :class:`Knob` (as PyBaMM's
``possible_options`` and scikit-learn's ``_parameter_constraints`` do); its
validation, the command-line options, the FMU variables, the sweep parameters
and the documentation tables are generated from that declaration.  The study
models of :mod:`analysis.studies` take the same objects (``StudyParameter`` is
this class).

Only the standard library is imported here: the command line builds its options
from these declarations without importing numpy.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

KINDS = ("float", "int", "choice")
#: which ends of [lower, upper] belong to the range (scikit-learn's ``Interval(closed=...)``)
CLOSED = ("both", "left", "right", "neither")


@dataclass(frozen=True)
class Knob:
    """One input of a model.

    ``kind`` is ``"float"`` or ``"int"`` (with optional bounds ``lower``/``upper``;
    ``closed`` says which of them belong to the range, both by default) or
    ``"choice"`` (one of ``choices``, e.g. a ski name).  ``unit`` is SI (angles in
    rad inside; a knob at the user's edge in degrees carries ``_deg`` in its name
    and ``unit="deg"``).  ``reference`` names the source, e.g. "Mössner, Eq. 5.6".
    """

    name: str
    default: Any
    unit: str = ""
    lower: float | None = None
    upper: float | None = None
    choices: tuple = ()
    kind: str = "float"
    description: str = ""
    reference: str = ""
    closed: str = "both"

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"parameter '{self.name}': kind must be one of {KINDS}, got '{self.kind}'")
        if self.closed not in CLOSED:
            raise ValueError(f"parameter '{self.name}': closed must be one of {CLOSED}, got '{self.closed}'")
        if self.kind == "choice" and not self.choices:
            raise ValueError(f"parameter '{self.name}': a choice parameter needs its choices")
        if self.kind != "choice" and self.choices:
            raise ValueError(f"parameter '{self.name}': only choice parameters have choices")
        if self.lower is not None and self.upper is not None and not self.lower <= self.upper:
            raise ValueError(f"parameter '{self.name}': lower {self.lower} > upper {self.upper}")
        problem = self.check(self.default)
        if problem:
            raise ValueError(f"parameter '{self.name}': default {problem}")

    def check(self, value: Any) -> str | None:
        """Why ``value`` is not valid for this knob, or ``None``."""
        if self.kind == "choice":
            if value not in self.choices:
                return f"{value!r} is not one of {list(self.choices)}"
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return f"{value!r} is not a number"
        if not math.isfinite(value):
            return f"{value!r} is not finite"
        if self.kind == "int" and value != int(value):
            return f"{value!r} is not a whole number"
        left_open, right_open = self.closed in ("right", "neither"), self.closed in ("left", "neither")
        if self.lower is not None and (value < self.lower or (left_open and value == self.lower)):
            return f"{value!r} is below the valid range {self.valid_range()}"
        if self.upper is not None and (value > self.upper or (right_open and value == self.upper)):
            return f"{value!r} is above the valid range {self.valid_range()}"
        return None

    def validate(self, value: Any, owner: str = "") -> Any:
        """``value`` as this knob's kind (float, int or the choice), or a one-line ``ValueError``
        naming ``owner`` and the knob, its valid range and its reference."""
        if self.kind != "choice" and not isinstance(value, bool):
            try:
                number = float(value) if self.kind == "float" else value
            except (TypeError, ValueError):
                number = value
            if isinstance(number, float) or (self.kind == "int" and isinstance(number, int)):
                value = number
        complaint = self.complaint(value)
        if complaint:
            raise ValueError(f"{owner}: {complaint}" if owner else complaint)
        return int(value) if self.kind == "int" else value

    def complaint(self, value: Any) -> str | None:
        """'<name> must <requirement>, got <value> (<reference>)' when ``value`` is not valid, else None."""
        problem = self.check(value)
        if problem is None:
            return None
        source = f" ({self.reference})" if self.reference else ""
        return f"{self.name} must {self.requirement()}, got {problem.split(' is ')[0]}{source}"

    def requirement(self) -> str:
        """What a valid value is, in words: 'be a positive finite number', 'lie in [1, inf)', ..."""
        if self.kind == "choice":
            return f"be one of {', '.join(map(str, self.choices))}"
        if self.lower == 0 and self.upper is None:
            unit = f" of {self.unit}" if self.unit else ""
            if self.closed in ("right", "neither"):
                return f"be a positive number{unit}"
            return f"be a number{unit} >= 0"
        if self.lower is None and self.upper is None:
            return "be a finite number"
        return f"lie in {self.valid_range()}"

    def valid_range(self) -> str:
        lo = "-inf" if self.lower is None else f"{self.lower:g}"
        hi = "inf" if self.upper is None else f"{self.upper:g}"
        left = "(" if self.closed in ("right", "neither") or self.lower is None else "["
        right = ")" if self.closed in ("left", "neither") or self.upper is None else "]"
        return f"{left}{lo}, {hi}{right}" + (f" {self.unit}" if self.unit else "")

    @property
    def label(self) -> str:
        """The words before a colon in ``description`` ("snow hardness"), else ''."""
        return self.description.split(":", 1)[0].strip() if ":" in self.description else ""

    def renamed(self, name: str, **changes) -> "Knob":
        """The same knob under another name (e.g. ``snow_k`` for a law's ``k``), other fields as given."""
        return dataclasses.replace(self, name=name, **changes)

    def in_degrees(self, **changes) -> "Knob":
        """This angle [rad] at the user's edge: ``<name>_deg`` in deg, default and bounds converted
        (other fields as given, e.g. another ``default``)."""
        if self.unit != "rad":
            raise ValueError(f"parameter '{self.name}': only an angle in rad has degrees, its unit is '{self.unit}'")
        deg = {key: None if value is None else math.degrees(value)
               for key, value in (("default", self.default), ("lower", self.lower), ("upper", self.upper))}
        return dataclasses.replace(self, name=f"{self.name}_deg", unit="deg", **{**deg, **changes})

    def table_cells(self) -> list[str]:
        """name, unit, default, valid values, meaning, reference: a row of a documentation table."""
        default = f"{self.default:g}" if isinstance(self.default, (int, float)) else f"{self.default}"
        valid = ", ".join(map(str, self.choices)) if self.kind == "choice" else self.valid_range()
        return [f"`{self.name}`", self.unit or "-", default, valid, self.description, self.reference]



def knob_named(knobs, name: str, owner: str, noun: str = "parameter") -> Knob:
    """The knob called ``name`` among ``knobs``; a KeyError naming ``owner`` and the ones it has."""
    for knob in knobs:
        if knob.name == name:
            return knob
    raise KeyError(f"{owner} has no {noun} '{name}'; its {noun}s: {', '.join(k.name for k in knobs) or 'none'}")
