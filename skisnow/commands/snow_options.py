"""``--snow`` and ``--snow-<constant>`` options, generated from the snow-law registry.

The registry (``exudyn_models.snow``) imports no numpy, so that building the
parser stays fast; every law that is registered when the parser is built
appears, with its constants' units, defaults, bounds and thesis references.
"""
from __future__ import annotations

import argparse

from .knob_options import check_knob_argument


def _flag(name: str) -> str:
    return "--snow-" + name.replace("_", "-")


def add_snow_arguments(parser: argparse.ArgumentParser, *, default: str = "elastic",
                       memoryless: bool = False, law_help: str = "snow law") -> None:
    """``--snow NAME`` (the registered laws; with ``memoryless`` those without memory only) and one
    ``--snow-<constant>`` option per constant of those laws (default: the law's declared value)."""
    from exudyn_models.snow import LAWS

    laws = [name for name, cls in LAWS.items() if not (memoryless and cls.has_memory)]
    parser.add_argument("--snow", choices=laws, default=default,
                        help=f"{law_help}: {', '.join(laws)} (docs/ski.md; default {default})")
    seen: dict[str, list[str]] = {}
    for name in laws:
        for knob in LAWS[name].constants:
            seen.setdefault(knob.name, []).append(name)
    for constant, owners in seen.items():
        knob = LAWS[owners[0]].knob(constant)
        unit = f" [{knob.unit}]" if knob.unit else ""
        text = (f"{knob.description}{unit}; laws {', '.join(owners)}; default {knob.default:g}"
                f"{'; ' + knob.reference if knob.reference else ''}")
        parser.add_argument(_flag(constant), type=float, default=None, metavar=constant.upper(),
                            help=text.replace("%", "%%"))
    parser.set_defaults(snow_constant_names=tuple(seen))


def snow_from_arguments(args):
    """The law of ``--snow`` with the ``--snow-<constant>`` values given (the others at the law's
    defaults); a one-line ``ValueError`` naming the option when a value is out of its declared
    range or belongs to another law."""
    from exudyn_models.snow import law_class, laws_with

    cls = law_class(args.snow)
    given = {c: getattr(args, "snow_" + c) for c in args.snow_constant_names if getattr(args, "snow_" + c) is not None}
    mine = {k.name: k for k in cls.constants}
    for constant, value in given.items():
        if constant not in mine:
            raise ValueError(f"{_flag(constant)}: the {cls.name} law has no constant {constant} "
                             f"(laws with it: {', '.join(laws_with(constant))}; choose one with --snow)")
        knob = mine[constant]
        check_knob_argument(knob, value, _flag(constant),
                            what=f"the {knob.label} {constant}" if knob.label else f"the {cls.name} law's {constant}")
    return cls.from_constants(**given)
