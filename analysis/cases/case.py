"""A measurement case: a folder with ``case.toml`` and the CSV files it names.

This module reads the contract of docs/cases.md: the top-level keys and, for the
case's kind, the known constants, data tables and columns and noise keys that the
kind's domain registered (:mod:`.schema`, :func:`~analysis.cases.schema.register_kind`).
Experiments (friction, track, DLT, ski load) build on :class:`Case`.
"""
from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .plausibility import check_case
from .schema import KINDS, REQUIRED
from .tables import CaseError, Table


_TOP_KEYS = {"experiment", "title", "known", "data", "noise"}


@dataclass
class Case:
    """One experiment as read from its folder.

    ``known`` holds the constants of ``[known]`` with the kind's defaults filled
    in (SI units; angles in degrees as in the file, keys ending in ``_deg``).
    ``tables`` holds every data table, already validated.  ``warnings`` lists
    unknown keys and other things a user should see.
    """

    folder: Path
    experiment: str
    title: str
    known: dict[str, Any]
    tables: dict[str, Table]
    noise: dict[str, float]
    warnings: list[str]

    def table(self, name: str) -> Table:
        try:
            return self.tables[name]
        except KeyError:
            raise CaseError(f"the case has no [data] table '{name}'", path=self.folder / "case.toml") from None

    def require(self, name: str) -> float:
        """A known constant that must be present (not None)."""
        value = self.known.get(name)
        if value is None:
            raise CaseError(f"[known] needs '{name}' for this experiment", path=self.folder / "case.toml")
        return value

    @property
    def toml_path(self) -> Path:
        return self.folder / "case.toml"


def _number(value: Any, where: str, path: Path) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise CaseError(f"{where} must be a number, got {value!r}", path=path)
    value = float(value)
    if value != value or value in (float("inf"), float("-inf")):
        raise CaseError(f"{where} must be finite, got {value}", path=path)
    return value


def load_case(folder: str | Path, *, check_units: bool = True) -> Case:
    """Read and validate the case in ``folder`` (docs/cases.md).

    ``check_units``: refuse values outside what is physical for their quantity, naming
    the likely unit mistake (:mod:`analysis.cases.plausibility`); False reads data that
    are extreme on purpose."""
    folder = Path(folder)
    toml_path = folder / "case.toml"
    if not toml_path.is_file():
        raise CaseError("no case.toml in the case folder", path=folder)
    try:
        # utf-8-sig: a byte-order mark (as some Windows editors write) is accepted
        doc = tomllib.loads(toml_path.read_text(encoding="utf-8-sig"))
    except UnicodeDecodeError as exc:
        raise CaseError(f"not a UTF-8 text file ({exc.reason}); save it as UTF-8", path=toml_path) from None
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"not valid TOML: {exc}", path=toml_path) from None

    warnings: list[str] = []
    for key in sorted(set(doc) - _TOP_KEYS):
        warnings.append(f"{toml_path}: unknown key '{key}' ignored")
    kind = doc.get("experiment")
    if kind is None:
        raise CaseError("missing required key 'experiment'", path=toml_path)
    if not isinstance(kind, str) or kind not in KINDS:
        raise CaseError(f"unknown experiment '{kind}'; known kinds: {sorted(KINDS)}{KINDS.hint(str(kind))}",
                        path=toml_path)
    spec = KINDS[kind]

    known_in = doc.get("known", {})
    if not isinstance(known_in, dict):
        raise CaseError("[known] must be a table", path=toml_path)
    known: dict[str, Any] = {}
    for key, default in spec.known.items():
        if key in known_in:
            known[key] = _number(known_in[key], f"[known] {key}", toml_path)
        elif default is REQUIRED:
            raise CaseError(f"[known] needs '{key}' for a {kind} case", path=toml_path)
        else:
            known[key] = default
    for key in sorted(set(known_in) - set(spec.known)):
        warnings.append(f"{toml_path}: unknown key [known] {key} ignored")
        known[key] = known_in[key]
    for key in spec.positive_known:
        if known.get(key) is not None and not known[key] > 0:
            raise CaseError(f"[known] {key} must be > 0, got {known[key]}", path=toml_path)

    data_in = doc.get("data", {})
    if not isinstance(data_in, dict):
        raise CaseError("[data] must be a table of file names", path=toml_path)
    tables: dict[str, Table] = {}
    for name, table_spec in spec.data.items():
        if name not in data_in:
            if table_spec.required:
                raise CaseError(f"[data] needs '{name}' (a CSV file name) for a {kind} case", path=toml_path)
            continue
        file_name = data_in[name]
        if not isinstance(file_name, str):
            raise CaseError(f"[data] {name} must be a file name, got {file_name!r}", path=toml_path)
        tables[name] = table_spec.read(folder / file_name)
    for key in sorted(set(data_in) - set(spec.data)):
        warnings.append(f"{toml_path}: unknown key [data] {key} ignored")

    noise_in = doc.get("noise", {})
    if not isinstance(noise_in, dict):
        raise CaseError("[noise] must be a table", path=toml_path)
    noise: dict[str, float] = {}
    for key, value in noise_in.items():
        if key not in spec.noise:
            warnings.append(f"{toml_path}: unknown key [noise] {key} ignored")
            continue
        noise[key] = _number(value, f"[noise] {key}", toml_path)
        if not noise[key] > 0:
            raise CaseError(f"[noise] {key} must be > 0, got {noise[key]}", path=toml_path)

    title = doc.get("title", folder.name)
    case = Case(folder=folder, experiment=kind, title=str(title), known=known,
                tables=tables, noise=noise, warnings=warnings)
    if check_units:
        check_case(case)
    return case
