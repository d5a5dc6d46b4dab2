"""The diagnosis loop: fit, show where the model fails, rank effects, add, refit."""
from .effect import Effect
from .registry import (effects_for, experiment_factory, get_effect, load_plugins,
                       register_effect, register_experiment, unregister_effect)

__all__ = ["Effect", "effects_for", "experiment_factory", "get_effect", "load_plugins",
           "register_effect", "register_experiment", "unregister_effect"]
