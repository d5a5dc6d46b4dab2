"""Finding the modules of installed packages that register things (effects, study models).

Registries in ``analysis`` never import the packages above them; those
packages declare an entry point instead, and the registry imports its module
the first time it is asked for something.

In a source checkout (the tests, ``python -m skisnow`` from the worktree) the
entry points of skisnow itself are read from the checkout's own
``pyproject.toml``, whether or not some skisnow is installed: the installed
metadata may belong to another checkout or version whose module names differ.
Entry points of other installed distributions (a user's plugin package) are
always read from their metadata.
"""
from __future__ import annotations

import importlib
import tomllib
from importlib import metadata
from pathlib import Path

DISTRIBUTION = "skisnow"
PYPROJECT = Path(__file__).resolve().parent.parent / "pyproject.toml"


def checkout_entry_points(group: str, pyproject: Path = PYPROJECT) -> list[metadata.EntryPoint]:
    """Entry points of ``group`` declared in the pyproject.toml beside these packages, when it is
    skisnow's own (a source checkout); [] for an installed wheel (no pyproject.toml there)."""
    if not pyproject.is_file():
        return []
    try:
        doc = tomllib.loads(pyproject.read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError):
        return []
    project = doc.get("project", {})
    if project.get("name") != DISTRIBUTION:
        return []
    table = project.get("entry-points", {}).get(group, {})
    return [metadata.EntryPoint(name, value, group) for name, value in table.items()]


def _distribution_name(ep: metadata.EntryPoint) -> str | None:
    dist = getattr(ep, "dist", None)
    return None if dist is None else dist.metadata["Name"]


class EntryPointModules:
    """The modules of one entry-point group, each imported once, when first asked for.

    An entry point is named after what its module registers (an experiment kind, a study
    model); :meth:`load` with a name imports only the entry points called ``name`` or
    ``name.<anything>`` (a module that adds effects to a kind of another package), so that
    diagnosing a turn_track case never imports Exudyn for ski_load.
    """

    def __init__(self, group: str):
        self.group = group
        self.imported: set[str] = set()      # entry-point names whose module was imported (or failed)
        self.errors: dict[str, str] = {}
        self._entry_points: list[metadata.EntryPoint] | None = None

    @property
    def loaded(self) -> bool:
        """True when every entry point of the group has been imported."""
        return self._entry_points is not None and all(ep.name in self.imported for ep in self._entry_points)

    def entry_points(self) -> list[metadata.EntryPoint]:
        """The group's entry points: skisnow's own (the checkout's, else the installed ones) and
        those of other installed distributions (read once)."""
        if self._entry_points is None:
            checkout = checkout_entry_points(self.group)
            installed = list(metadata.entry_points(group=self.group))
            if checkout:   # a source checkout: its own list replaces any installed skisnow's
                installed = [ep for ep in installed if _distribution_name(ep) != DISTRIBUTION]
            names = {ep.name for ep in checkout}
            self._entry_points = checkout + [ep for ep in installed if ep.name not in names]
        return self._entry_points

    def load(self, name: str | None = None) -> dict[str, str]:
        """Import the modules of the group (``name``: only those of that name, see above), each
        once; return the import errors by entry-point name (of those asked for).

        An error is reported, never raised: the other modules still register.
        """
        chosen = [ep for ep in self.entry_points()
                  if name is None or ep.name == name or ep.name.startswith(f"{name}.")]
        for ep in chosen:
            if ep.name in self.imported:
                continue
            self.imported.add(ep.name)
            try:
                importlib.import_module(ep.value.split(":")[0])
            except Exception as exc:
                self.errors[ep.name] = f"{type(exc).__name__}: {exc}"
        return {ep.name: self.errors[ep.name] for ep in chosen if ep.name in self.errors}

    def hint(self, name: str) -> str:
        """`` (its module failed to import: ...)`` if entry point ``name`` failed, else ``""``."""
        return f" (its module failed to import: {self.errors[name]})" if name in self.errors else ""
