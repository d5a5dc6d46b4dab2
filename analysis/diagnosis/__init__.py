"""The diagnosis loop: fit, show where the model fails, rank effects, add, refit.

``diagnose(case_folder)`` returns a :class:`Diagnosis` (``.ranking``, ``.ladder``,
``.verdict``, ``.to_json()``, ``.report(path)``, ``.add(effect)``).  Domains
register their experiment kinds and effects (:mod:`.registry`); the engine
itself knows no physics (docs/diagnosis.md).
"""
from .effect import Effect, apply_effects
from .registry import (effects_for, experiment_factory, experiment_kinds, get_effect, load_plugins,
                       plugin_errors, register_effect, register_experiment, registered_effects,
                       unregister_effect)
from .experiment import Experiment
from .engine import diagnose, load_experiment
from .result import Diagnosis

__all__ = ["Diagnosis", "Effect", "Experiment", "apply_effects", "diagnose", "effects_for", "experiment_factory",
           "experiment_kinds", "get_effect", "load_experiment", "load_plugins", "plugin_errors",
           "register_effect", "register_experiment", "registered_effects", "unregister_effect"]
