"""Finding the modules of installed packages that register things (effects, study models).

Registries in ``analysis`` never import the packages above them; those
packages declare an entry point instead, and the registry imports its module
the first time it is asked for something.

In a source checkout that is not installed (the tests, ``python -m skisnow``
from the worktree) there is no installed metadata: the entry points are then
read from the checkout's own ``pyproject.toml``, so that the one list of
entry points in ``pyproject.toml`` serves both.
"""
from __future__ import annotations

import importlib
import tomllib
from importlib import metadata
from pathlib import Path

DISTRIBUTION = "skisnow"
PYPROJECT = Path(__file__).resolve().parent.parent / "pyproject.toml"


def checkout_entry_points(group: str, pyproject: Path = PYPROJECT) -> list[metadata.EntryPoint]:
    """Entry points of ``group`` declared in the checkout's pyproject.toml, when the
    distribution is not installed (else [] : the installed metadata has them)."""
    try:
        metadata.distribution(DISTRIBUTION)
        return []
    except metadata.PackageNotFoundError:
        pass
    if not pyproject.is_file():
        return []
    try:
        doc = tomllib.loads(pyproject.read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError):
        return []
    table = doc.get("project", {}).get("entry-points", {}).get(group, {})
    return [metadata.EntryPoint(name, value, group) for name, value in table.items()]


class EntryPointModules:
    """The modules of one entry-point group, imported once on the first :meth:`load`."""

    def __init__(self, group: str):
        self.group = group
        self.loaded = False
        self.errors: dict[str, str] = {}

    def load(self) -> dict[str, str]:
        """Import every module of the group (once); return import errors by entry-point name.

        An error is reported, never raised: the other modules still register.
        """
        if not self.loaded:
            self.loaded = True
            installed = list(metadata.entry_points(group=self.group))
            names = {ep.name for ep in installed}
            extra = [ep for ep in checkout_entry_points(self.group) if ep.name not in names]
            for ep in installed + extra:
                try:
                    importlib.import_module(ep.value.split(":")[0])
                except Exception as exc:
                    self.errors[ep.name] = f"{type(exc).__name__}: {exc}"
        return dict(self.errors)

    def hint(self, name: str) -> str:
        """`` (its module failed to import: ...)`` if entry point ``name`` failed, else ``""``."""
        return f" (its module failed to import: {self.errors[name]})" if name in self.errors else ""
