"""Finding the modules of installed packages that register things (effects, study models).

Registries in ``analysis`` never import the packages above them; those
packages declare an entry point instead, and the registry imports its module
the first time it is asked for something.
"""
from __future__ import annotations

import importlib
from importlib import metadata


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
            for ep in metadata.entry_points(group=self.group):
                try:
                    importlib.import_module(ep.value.split(":")[0])
                except Exception as exc:
                    self.errors[ep.name] = f"{type(exc).__name__}: {exc}"
        return dict(self.errors)

    def hint(self, name: str) -> str:
        """`` (its module failed to import: ...)`` if entry point ``name`` failed, else ``""``."""
        return f" (its module failed to import: {self.errors[name]})" if name in self.errors else ""
