"""Snow laws: pressure p(e) on the running surface for penetration e (Sec. 5.2, 6.5, 6.7).

Every law is a small :class:`SnowLaw` that declares its constants once and
enters the law registry (:mod:`.registry`) when it is defined;
``snow_law(name, **constants)`` builds one by name.  The foundation integrates
any of them across the ski.

Importing this package imports no numpy (the command line reads the registry
while it builds its parser); ``ScaledSnow``, ``SnowGroove`` and ``ShearLimit``
are loaded on first use.
"""
from .base import SnowLaw
from .elastic import SOFT_SNOW, ElasticSnow
from .hypoplastic import HypoplasticSnow, SnowMemory
from .nonlinear import NonlinearSnow
from .registry import (LAWS, all_constants, law_class, law_names, laws_with, register_snow_law, snow_law,
                       snow_law_from_file, unregister_snow_law)

_LATER = {"ScaledSnow": ".scaled", "SnowGroove": ".groove", "ShearLimit": ".shear"}


def _import_law_modules() -> None:
    """Every other module of this package is a law module: importing it registers its law, so that a
    new law is one file (docs/contributing.md, "Add a snow law")."""
    import importlib
    import pkgutil

    helpers = {"base", "registry"} | {module.lstrip(".") for module in _LATER.values()}
    for module in pkgutil.iter_modules(__path__):
        if module.name not in helpers:
            importlib.import_module(f"{__name__}.{module.name}")


_import_law_modules()


def __getattr__(name: str):
    if name in _LATER:
        import importlib

        return getattr(importlib.import_module(_LATER[name], __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["LAWS", "SOFT_SNOW", "ElasticSnow", "HypoplasticSnow", "NonlinearSnow", "ScaledSnow", "ShearLimit",
           "SnowGroove", "SnowLaw", "SnowMemory", "all_constants", "law_class", "law_names", "laws_with",
           "register_snow_law", "snow_law", "snow_law_from_file", "unregister_snow_law"]
