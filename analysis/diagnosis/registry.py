"""Where domains register their experiment kinds and effects.

The diagnosis engine knows no physics.  ``analysis.pointmass`` registers
``straight_run`` and ``traverse``, ``analysis.track`` registers ``turn_track``,
``analysis.dlt`` registers ``dlt`` and ``exudyn_models`` registers ``ski_load``
(through the real flexible ski).  Modules that register are found through the
``skisnow.experiments`` entry-point group, so that ``analysis`` never imports a
package above it; a user's own package can register the same way, or simply
call :func:`register_effect` before running a diagnosis.

Each entry point is named after the kind its module registers, and is imported
only when that kind is asked for (a module that only adds effects to a kind is
named ``KIND.<name>``); listing every kind or effect imports them all.  The case
schema of a kind is registered beside its experiment, with
:func:`analysis.cases.register_kind` (``skisnow.case_kinds`` entry points).
"""
from __future__ import annotations

from typing import Callable

from ..plugins import EntryPointModules
from .effect import Effect

_EXPERIMENTS: dict[str, Callable] = {}
_EFFECTS: dict[str, Effect] = {}

ENTRY_POINT_GROUP = "skisnow.experiments"
_PLUGINS = EntryPointModules(ENTRY_POINT_GROUP)


def register_experiment(kind: str, factory: Callable) -> None:
    """``factory(case) -> Experiment`` for cases whose ``experiment`` is ``kind``."""
    _EXPERIMENTS[kind] = factory


def experiment_kinds() -> list[str]:
    """The case kinds an experiment is registered for."""
    load_plugins()
    return sorted(_EXPERIMENTS)


def plugin_errors(kind: str | None = None) -> dict[str, str]:
    """Entry-point modules (of ``kind``, else all) that failed to import, by entry-point name."""
    return load_plugins(kind)


def register_effect(effect: Effect, *, replace: bool = False) -> Effect:
    """Make ``effect`` a candidate of the diagnosis for the kinds it applies to."""
    if effect.id in _EFFECTS and not replace and _EFFECTS[effect.id] is not effect:
        raise ValueError(f"an effect with id '{effect.id}' is already registered; pass replace=True")
    _EFFECTS[effect.id] = effect
    return effect


def unregister_effect(effect_id: str) -> None:
    _EFFECTS.pop(effect_id, None)


def load_plugins(kind: str | None = None) -> dict[str, str]:
    """Import the modules of the entry-point group (those of ``kind``, else all) once; return
    their import errors by name."""
    return _PLUGINS.load(kind)


def experiment_factory(kind: str) -> Callable:
    load_plugins(kind)
    if kind not in _EXPERIMENTS:
        load_plugins()          # an entry point of another name may register it
    try:
        return _EXPERIMENTS[kind]
    except KeyError:
        hint = _PLUGINS.hint(kind)
        raise KeyError(f"no experiment registered for '{kind}'{hint}; "
                       f"registered: {sorted(_EXPERIMENTS)}") from None


def effects_for(kind: str) -> list[Effect]:
    """Every registered effect that names ``kind`` among its experiments, in registration order."""
    load_plugins(kind)
    return [e for e in _EFFECTS.values() if e.applies_to(kind)]


def registered_effects() -> list[Effect]:
    load_plugins()
    return list(_EFFECTS.values())


def get_effect(effect_id: str) -> Effect:
    if effect_id not in _EFFECTS:
        load_plugins()
    try:
        return _EFFECTS[effect_id]
    except KeyError:
        raise KeyError(f"unknown effect '{effect_id}'; registered: {sorted(_EFFECTS)}") from None
