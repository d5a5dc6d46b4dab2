"""Time simulation of flexible skis on snow (Mössner Sec. 4.3.1, abstract 6.7).

``FlexibleSki`` places an ANCF ski; ``SnowContactSystem`` puts skis on a snow
law (pressure, friction, side guidance, the snow's groove) in one Exudyn
system; ``DrivenSki`` is a single ski driven at its binding along a carved
track; ``Sledge`` a rigid frame on two skis released on a slope;
``simulate`` integrates with Exudyn's implicit generalized-alpha solver and
returns a ``DynamicsResult``.

The knobs' declarations (:mod:`.knobs`) import no numpy; the models are imported
on first use, so that the command line reads the declarations while it builds its
parser without importing numpy or Exudyn.
"""
import importlib
import sys
import types

_WHERE = {"BindingLoads": "binding", "LegSpring": "leg", "DRIVES": "driven_ski", "EDGE_CONTROLS": "driven_ski",
          "DrivenSki": "driven_ski", "EnergyBalance": "energy", "energy_balance": "energy",
          "FlexibleSki": "flexible_ski", "Placement": "flexible_ski", "DynamicsResult": "results",
          "TurnRadius": "results", "SettlingError": "settle", "Sledge": "sledge",
          "SimulationError": "simulate", "simulate": "simulate", "SnowContactSystem": "snow_system",
          "solver_settings": "snow_system"}

__all__ = sorted(_WHERE)


class _Package(types.ModuleType):
    """Importing the submodule ``simulate`` binds it to the package's name ``simulate``: the
    function of that name keeps it, as an eager ``from .simulate import simulate`` would."""

    def __setattr__(self, name, value):
        if isinstance(value, types.ModuleType) and _WHERE.get(name) == name:
            value = getattr(value, name)
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


def __getattr__(name: str):
    if name in _WHERE:
        return getattr(importlib.import_module(f".{_WHERE[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
