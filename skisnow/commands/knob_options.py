"""Command-line options made from a model's declared knobs (``analysis.knobs.Knob``).

The option's type, default and help (unit, valid range, default, thesis
reference) come from the declaration, and so does the one-line error for a value
out of range; the declarations import no numpy, so building the parser stays fast.
"""
from __future__ import annotations

import argparse


def flag_of(knob) -> str:
    """``--speed`` for ``speed``, ``--slope-deg`` for ``slope_deg``."""
    return "--" + knob.name.replace("_", "-")


def add_knob_argument(parser: argparse.ArgumentParser, knob, flag: str | None = None, *,
                      default=..., note: str = "") -> None:
    """The option ``flag`` (default :func:`flag_of`) for ``knob``, stored under the knob's name;
    ``default`` replaces the knob's default (e.g. ``None``: not given), ``note`` is added to the help."""
    unit = f" [{knob.unit}]" if knob.unit else ""
    head, _, rest = knob.description.partition(":")
    words = f"{head}{unit}:{rest}" if rest else f"{head}{unit}"
    valid = ", ".join(map(str, knob.choices)) if knob.kind == "choice" else knob.valid_range()
    value = knob.default if default is ... else default
    given = f"default {note}" if value is None else f"default {_show(value)}{'; ' + note if note else ''}"
    text = f"{words}; {valid}; {given}{'; ' + knob.reference if knob.reference else ''}"
    flag = flag or flag_of(knob)
    kind = {"float": float, "int": int}.get(knob.kind)
    extra = {"choices": knob.choices} if knob.kind == "choice" else {"type": kind}
    parser.add_argument(flag, dest=knob.name, default=value, metavar=flag.lstrip("-").replace("-", "_").upper(),
                        help=text.replace("%", "%%"), **extra)


def check_knob_argument(knob, value, flag: str | None = None, hint: str = "", *, default=...,
                        what: str | None = None) -> None:
    """A one-line ``ValueError`` naming ``flag`` when ``value`` is outside the knob's declared range;
    ``hint`` (e.g. a unit mix-up) is added to it, ``default`` as in :func:`add_knob_argument`;
    ``what`` names the value (default: the knob's label, else its name)."""
    if knob.check(value) is None:
        return
    what = what or (f"the {knob.label}" if knob.label else knob.name)
    value_default = knob.default if default is ... else default
    notes = [knob.reference] if knob.reference else []
    if value_default is not None:
        notes.append(f"default {_show(value_default)}")
    raise ValueError(f"{flag or flag_of(knob)}: {what} must {knob.requirement()}, got {_show(value)}{hint}"
                     + (f" ({'; '.join(notes)})" if notes else ""))


def _show(value) -> str:
    return f"{value:g}" if isinstance(value, (int, float)) and not isinstance(value, bool) else f"{value}"
