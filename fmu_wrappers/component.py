"""A co-simulation component independent of the FMI version: its variables, its step, its state.

A ``Component`` is what an FMU wraps.  It declares its variables (name,
causality, variability, unit, start value, description), validates its
parameters when initialization ends, advances by communication steps with its
inputs held constant, and saves and restores its complete state.  The FMI 2.0
and 3.0 adapters (``fmi2_adapter``, ``fmi3_adapter``) only translate FMI calls
into these methods, so the same component runs directly in Python (tests,
benchmarks) and inside an FMU.

Errors are exceptions here (``ComponentError`` for bad parameters,
``StepRejected`` for a step that cannot be taken); the adapters turn them into
FMI status codes with a log message.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .units import DIMENSIONLESS, check_unit

CAUSALITIES = ("parameter", "input", "output")
VARIABILITIES = ("fixed", "tunable", "continuous", "discrete")


class ComponentError(ValueError):
    """A parameter, preset or saved state the component cannot accept; the message names it."""


class StepRejected(ComponentError):
    """The component cannot take this communication step; its state is unchanged."""


@dataclass(frozen=True)
class Variable:
    """One interface variable.  ``start`` fixes the type (float, int, bool or str)."""

    name: str
    causality: str
    start: float | int | bool | str
    unit: str = DIMENSIONLESS
    description: str = ""
    variability: str = ""

    def __post_init__(self):
        if self.causality not in CAUSALITIES:
            raise ValueError(f"variable '{self.name}': causality must be one of {CAUSALITIES}")
        variability = self.variability or ("fixed" if self.causality == "parameter" else
                                           "continuous" if self.kind == "real" else "discrete")
        object.__setattr__(self, "variability", variability)
        if variability not in VARIABILITIES:
            raise ValueError(f"variable '{self.name}': variability must be one of {VARIABILITIES}")
        if (self.causality == "parameter") != (variability in ("fixed", "tunable")):
            raise ValueError(f"variable '{self.name}': parameters are 'fixed' or 'tunable', "
                             f"inputs and outputs 'continuous' or 'discrete'")
        if variability == "continuous" and self.kind != "real":
            raise ValueError(f"variable '{self.name}': only real variables can be continuous")
        check_unit(self.unit)

    @property
    def kind(self) -> str:
        """'real', 'integer', 'boolean' or 'string'."""
        if isinstance(self.start, bool):
            return "boolean"
        if isinstance(self.start, int):
            return "integer"
        if isinstance(self.start, float):
            return "real"
        if isinstance(self.start, str):
            return "string"
        raise TypeError(f"variable '{self.name}': start must be float, int, bool or str")


class DeclaredVariables:
    """A component's ``variables`` made anew each time they are read: variables generated from a
    registry (the snow laws' constants) include what was registered after the class was defined."""

    def __init__(self, make):
        self.make = make

    def __get__(self, obj, owner=None) -> tuple[Variable, ...]:
        return tuple(self.make())


def parameter(name, start, unit=DIMENSIONLESS, description="", tunable=False) -> Variable:
    return Variable(name, "parameter", start, unit, description, "tunable" if tunable else "fixed")


def _knob_fields(knob, name: str | None) -> tuple:
    """(name, start, FMI unit, description with the reference) of a declared knob."""
    from .units import fmi_unit

    reference = f" ({knob.reference})" if knob.reference else ""
    return name or knob.name, knob.default, fmi_unit(knob.unit), f"{knob.description}{reference}"


def knob_parameter(knob, name: str | None = None, tunable: bool = False) -> Variable:
    """The parameter of a model's declared knob (``analysis.knobs.Knob``): its default, SI unit,
    meaning and reference, under ``name`` (default the knob's)."""
    return parameter(*_knob_fields(knob, name), tunable)


def knob_input(knob, name: str | None = None) -> Variable:
    """The input of a model's declared knob, as :func:`knob_parameter`: its default is the start value."""
    return input_(*_knob_fields(knob, name))


def check_knobs(knobs, values: dict, name: str, error: type = None, what: str = "parameter") -> None:
    """Raise ``error`` (default ComponentError) '<name>: <what> <problem>' for the first of ``knobs``
    whose value in ``values`` is outside its declared range."""
    for knob in knobs:
        problem = knob.complaint(values[knob.name])
        if problem:
            raise (error or ComponentError)(f"{name}: {what} {problem}")


def input_(name, start, unit=DIMENSIONLESS, description="") -> Variable:
    return Variable(name, "input", start, unit, description)


def output(name, start, unit=DIMENSIONLESS, description="") -> Variable:
    return Variable(name, "output", start, unit, description)


class Component:
    """Base class: subclasses set the class attributes and implement the ``_hooks``.

    Life cycle: ``set`` parameters and inputs -> ``initialize(start_time)`` ->
    ``step(t, dt)`` repeatedly (``set`` inputs and tunable parameters between
    steps) -> ``get_state``/``set_state`` at any communication point.
    """

    model_name: ClassVar[str] = "Component"
    description: ClassVar[str] = ""
    variables: ClassVar[tuple[Variable, ...]] = ()
    default_step: ClassVar[float] = 1e-3
    default_stop_time: ClassVar[float] = 1.0

    #: relative tolerance on the master's ``current_time`` against the component's own time
    time_tolerance: ClassVar[float] = 1e-9

    def __init__(self):
        self.variables = tuple(self.variables)        # one instance, one set (DeclaredVariables)
        names = [v.name for v in self.variables]
        if len(set(names)) != len(names):
            raise ValueError(f"{self.model_name}: duplicate variable names")
        self.spec = {v.name: v for v in self.variables}
        # fixed parameters cannot change after initialization, which checks them all
        self._real_settable = tuple(v.name for v in self.variables
                                    if v.kind == "real" and (v.causality == "input" or v.variability == "tunable"))
        self.values: dict[str, float | int | bool | str] = {v.name: v.start for v in self.variables}
        self.time = 0.0
        self.initialized = False
        self._outputs_stale = False

    # -- values -------------------------------------------------------------------
    def get(self, name: str):
        """A variable's value; outputs reflect inputs set since the last step (direct feedthrough)."""
        if self._outputs_stale and self.spec[name].causality == "output":
            self._update_outputs()
            self._outputs_stale = False
        return self.values[name]

    def set(self, name: str, value) -> None:
        """Set a parameter or input; raises ``ComponentError`` where FMI forbids it."""
        var = self.spec.get(name)
        if var is None:
            raise ComponentError(f"{self.model_name} has no variable '{name}'")
        if var.causality == "output":
            raise ComponentError(f"'{name}' is an output of {self.model_name} and cannot be set")
        if self.initialized and var.variability == "fixed":
            raise ComponentError(f"parameter '{name}' of {self.model_name} is fixed and cannot change "
                                 f"after initialization")
        self.values[name] = _coerce(var, value)
        if self.initialized:
            self._outputs_stale = True

    def non_finite_inputs(self) -> list[str]:
        """Names of real inputs and tunable parameters whose value is NaN or infinite."""
        values = self.values
        return [name for name in self._real_settable if not math.isfinite(values[name])]

    # -- life cycle -----------------------------------------------------------------
    def initialize(self, start_time: float = 0.0) -> None:
        """Validate the parameters and build the model; raises ``ComponentError``."""
        bad = [v.name for v in self.variables if v.causality == "parameter" and v.kind == "real"
               and not math.isfinite(self.values[v.name])]
        if bad:
            raise ComponentError(f"{self.model_name}: parameter(s) {', '.join(bad)} must be finite numbers")
        self.time = float(start_time)
        self._build()
        self.initialized = True
        self._update_outputs()
        self._outputs_stale = False

    def step(self, current_time: float, dt: float) -> None:
        """Advance from ``current_time`` by ``dt`` with the inputs held; raises ``StepRejected``."""
        if not self.initialized:
            raise StepRejected(f"{self.model_name} is not initialized")
        if not (isinstance(dt, (int, float)) and dt > 0 and math.isfinite(dt)):
            raise StepRejected(f"the communication step size must be positive and finite, got {dt!r} s")
        if abs(current_time - self.time) > self.time_tolerance * max(1.0, abs(self.time)):
            raise StepRejected(f"doStep at t = {current_time!r} s, but {self.model_name} is at "
                               f"t = {self.time!r} s (restore a state to go back)")
        bad = self.non_finite_inputs()
        if bad:
            raise StepRejected(f"input(s) {', '.join(bad)} of {self.model_name} are not finite "
                               f"({', '.join(repr(self.values[b]) for b in bad)}) at t = {self.time!r} s")
        self._advance(dt)
        self.time = self.time + dt
        self._update_outputs()
        self._outputs_stale = False

    # -- state ----------------------------------------------------------------------
    def get_state(self) -> dict:
        """Everything the continuation depends on, as a fresh copy."""
        state = {"values": dict(self.values), "time": self.time,
                 "model_name": self.model_name, "initialized": self.initialized}
        if self.initialized:
            for key, value in self._model_state().items():
                state["model." + key] = np.array(value, dtype=float)
        return state

    def set_state(self, state: dict) -> None:
        """Restore ``get_state``'s result; raises ``ComponentError`` if it belongs to another model."""
        if state.get("model_name") != self.model_name:
            raise ComponentError(f"this state belongs to '{state.get('model_name')}', "
                                 f"not to {self.model_name}")
        values = state["values"]
        if set(values) != set(self.values):
            raise ComponentError(f"the saved state of {self.model_name} has other variables than this FMU")
        if bool(state["initialized"]) != self.initialized:
            raise ComponentError(f"cannot restore a state saved {'after' if state['initialized'] else 'before'}"
                                 f" initialization into a component {'not ' if not self.initialized else ''}"
                                 f"initialized")
        fixed = [n for n, v in self.spec.items() if v.variability == "fixed" and values[n] != self.values[n]]
        if self.initialized and fixed:
            raise ComponentError(f"the saved state of {self.model_name} was made with other fixed "
                                 f"parameters ({', '.join(fixed)})")
        if self.initialized:
            self._set_model_state({k[6:]: np.array(v) for k, v in state.items() if k.startswith("model.")})
        self.values = {n: _coerce(self.spec[n], v) for n, v in values.items()}
        self.time = float(state["time"])
        self._outputs_stale = False

    # -- hooks for subclasses ---------------------------------------------------------
    def _build(self) -> None:
        """Check the parameters (raise ``ComponentError`` naming one) and build the model."""

    def _advance(self, dt: float) -> None:
        """Integrate the model's state from ``self.time`` to ``self.time + dt`` (inputs held)."""
        raise NotImplementedError

    def _update_outputs(self) -> None:
        """Write the outputs into ``values`` from the current state and the current inputs."""

    def _model_state(self) -> dict[str, np.ndarray]:
        """The model's own state beyond ``values`` and ``time`` (arrays of floats)."""
        return {}

    def _set_model_state(self, arrays: dict[str, np.ndarray]) -> None:
        """Restore ``_model_state``'s arrays (raise ``ComponentError`` if they do not fit)."""


def _coerce(var: Variable, value):
    kind = var.kind
    if kind == "real":
        return float(value)
    if kind == "integer":
        return int(value)
    if kind == "boolean":
        return bool(value)
    return str(value)
