"""What a case kind holds (docs/cases.md): its known constants, data tables and noise keys.

Each domain declares the schema of its own kinds next to its experiment, in a light
module (no solver imports) that calls :func:`register_kind`:
``analysis.pointmass.schema`` (straight_run, traverse), ``analysis.track.schema``
(turn_track), ``analysis.dlt.schema`` (dlt), ``exudyn_models.ski_load.schema``
(ski_load).  Those modules are found through the ``skisnow.case_kinds`` entry points
(:mod:`analysis.plugins`), each imported the first time its kind is asked for, so that
``analysis`` never imports a package above it and reading a ski_load case does not
import Exudyn.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterator

from ..plugins import EntryPointModules
from .tables import Table, read_table


@dataclass(frozen=True)
class TableSpec:
    """Required and optional columns of one data table and the checks it gets."""

    columns: tuple[str, ...]
    optional: tuple[str, ...] = ()
    types: Mapping[str, str] = field(default_factory=dict)
    min_rows: int = 1
    increasing: tuple[str, ...] = ()
    strictly_increasing: tuple[str, ...] = ()
    group_by: str | None = None
    positive: tuple[str, ...] = ()
    nonnegative: tuple[str, ...] = ()
    required: bool = True
    nan_ok: tuple[str, ...] = ()

    def read(self, path: Path) -> Table:
        return read_table(path, self.columns, optional=self.optional, types=self.types,
                          min_rows=self.min_rows, increasing=self.increasing,
                          strictly_increasing=self.strictly_increasing, group_by=self.group_by,
                          positive=self.positive, nonnegative=self.nonnegative, nan_ok=self.nan_ok)


REQUIRED = object()  # marker: a known constant without default


@dataclass(frozen=True)
class Measured:
    """The measured column(s) of a kind, named when the base fit misses the declared noise
    (:func:`analysis.cases.plausibility.base_misfit`)."""

    table: str       # the data table
    columns: str     # its measured column(s), e.g. "x, y"
    unit: str        # their SI unit
    wrong: str       # the likely wrong units, e.g. "mm or cm"
    noise: str       # the [noise] key of their standard deviation


@dataclass(frozen=True)
class KindSpec:
    """What one experiment kind of docs/cases.md holds.

    ``check``: the plausibility checks of a loaded case (unit mistakes, with the helpers of
    :mod:`analysis.cases.plausibility`), run by ``load_case``; ``measured``: what the base-misfit
    message names."""

    known: Mapping[str, Any]          # name -> default value, or REQUIRED
    data: Mapping[str, TableSpec]
    noise: tuple[str, ...]
    positive_known: tuple[str, ...] = ()
    check: Callable[[Any], None] | None = None
    measured: Measured | None = None


ENTRY_POINT_GROUP = "skisnow.case_kinds"
_PLUGINS = EntryPointModules(ENTRY_POINT_GROUP)
_KINDS: dict[str, KindSpec] = {}


def register_kind(kind: str, spec: KindSpec, *, replace: bool = False) -> KindSpec:
    """Make ``load_case`` read cases whose ``experiment`` is ``kind`` with ``spec``."""
    if not isinstance(kind, str) or not kind.strip():
        raise ValueError(f"a case kind needs a non-empty string name, got {kind!r}")
    if not isinstance(spec, KindSpec):
        raise TypeError(f"case kind '{kind}': the schema must be a KindSpec, got {type(spec).__name__}")
    if kind in _KINDS and not replace and _KINDS[kind] != spec:
        raise ValueError(f"a case kind '{kind}' is already registered; pass replace=True")
    _KINDS[kind] = spec
    return spec


def unregister_kind(kind: str) -> None:
    _KINDS.pop(kind, None)


class RegisteredKinds(Mapping):
    """The registered case kinds (name -> :class:`KindSpec`), a read-only mapping that imports a
    kind's schema module the first time the kind is asked for (all of them when listed)."""

    def __getitem__(self, kind: str) -> KindSpec:
        if kind not in _KINDS and isinstance(kind, str):
            _PLUGINS.load(kind)
            if kind not in _KINDS:
                _PLUGINS.load()          # an entry point of another name may register it
        return _KINDS[kind]

    def __iter__(self) -> Iterator[str]:
        _PLUGINS.load()
        return iter(list(_KINDS))

    def __len__(self) -> int:
        _PLUGINS.load()
        return len(_KINDS)

    def hint(self, kind: str) -> str:
        """`` (its schema module failed to import: ...)`` when that is why ``kind`` is unknown."""
        return _PLUGINS.hint(kind).replace("its module", "its schema module")

    def __repr__(self) -> str:
        return f"RegisteredKinds({sorted(self)})"


KINDS = RegisteredKinds()
