"""``skisnow <group> <command>``: the one console command.

Each command group lives in ``skisnow/commands/<group>.py`` and provides
``register(subparsers)``; the parser it adds sets ``func`` to a function that
takes the parsed arguments and returns an exit code.  Errors in the user's
input end with a one-line message and exit code 2, never a traceback
(set ``SKISNOW_DEBUG=1`` to see one).
"""
from __future__ import annotations

import argparse
import importlib
import os
import re
import sys
import warnings

# Small dense products are much slower with a multi-threaded BLAS on 2 cores.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

COMMAND_MODULES = [
    "turn",
    "sweep",
    "fmu",
    "material",
    "motion",
    "friction",
    "dlt",
    "diagnose",
    "demo",
    "sledge",
]

USER_ERRORS = (ValueError, FileNotFoundError, FileExistsError, NotADirectoryError, IsADirectoryError,
               PermissionError, KeyError)

# A number with a leading minus, exponent included ("-6e6", "-.5", "-1E-3"): an option's value,
# not an option (argparse's own pattern knows no exponent); the option's range check judges it.
NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


class Parser(argparse.ArgumentParser):
    """argparse with negative numbers in scientific notation taken as values (``--snow-k -6e6``)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = NEGATIVE_NUMBER


def _one_line_warnings(previous):
    """A ``warnings.showwarning`` that prints warnings about the user's input as one line
    (``skisnow: warning: ...``) and hands every other warning to ``previous``."""
    def show(message, category, filename, lineno, file=None, line=None):
        from analysis.cases.plausibility import PlausibilityWarning

        if issubclass(category, PlausibilityWarning):
            print(f"skisnow: warning: {message}", file=sys.stderr)
        else:
            previous(message, category, filename, lineno, file, line)
    return show


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = Parser(
        prog="skisnow",
        description="Mechanics of alpine skiing: flexible skis on snow, cameras, friction, diagnosis.")
    parser.add_argument("--version", action="version", version=f"skisnow {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(f"skisnow.commands.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        if args.command is None and "demo" in COMMAND_MODULES:
            args = parser.parse_args(["demo"])
        else:
            parser.print_help()
            return 0 if args.command is None else 2
    previous_show = warnings.showwarning
    warnings.showwarning = _one_line_warnings(previous_show)
    try:
        return int(args.func(args) or 0)
    except USER_ERRORS as exc:
        if os.environ.get("SKISNOW_DEBUG"):
            raise
        message = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        print(f"skisnow: error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("skisnow: interrupted", file=sys.stderr)
        return 130
    finally:
        warnings.showwarning = previous_show
