"""The base for components backed by an Exudyn system (the ski FMU, the test oscillator).

A subclass builds and assembles its system in ``_build_system`` and maps the
FMU's variables to it in ``_apply_inputs`` (before each step) and
``_update_outputs`` (after each step and after inputs change).  This base
keeps the system in an ``ExudynStepper`` and makes the FMU state complete:

* the Exudyn state (ODE2 coordinates, velocities, accelerations, ODE1,
  algebraic and data coordinates, time) from ``ExudynStepper.get_state``;
* any Python-side history (a snow surface that remembers its groove, a
  friction memory) through ``_history_state`` / ``_set_history_state``;
* the variable values and the component time (``Component.get_state``).

A step Exudyn cannot take (Newton fails, the solution is not finite) becomes
``StepRejected`` and leaves everything at the start of the step.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import exudyn as exu
import numpy as np

from .component import Component, ComponentError, StepRejected
from .exudyn_stepper import ExudynStepper, StepFailed, quiet_settings


@dataclass
class ExudynSystem:
    """An assembled system: keep the ``SystemContainer`` alive as long as ``mbs`` is used."""

    container: exu.SystemContainer
    mbs: exu.MainSystem
    settings: exu.SimulationSettings = field(default_factory=quiet_settings)
    handles: dict[str, Any] = field(default_factory=dict)   # node/object/load indices the mapping needs


class ExudynComponent(Component):
    """Subclasses implement ``_build_system``, ``_apply_inputs`` and ``_update_outputs``.

    ``max_internal_step`` (s) is read from the parameter of that name if the
    component declares one, else from the class attribute; so is
    ``exact_restore`` (``ExudynStepper``; default True).  A parameter
    ``max_communication_step`` (s, 0 = none), if declared, makes longer steps
    be discarded, so that a master retries with shorter ones.
    """

    max_internal_step: float = 1e-3
    #: keep the accelerations across communication points instead of recomputing them from the
    #: equations of motion (needed where the mass matrix is singular: ANCF beams' massless
    #: cross-section modes, see exudyn_models.dynamics.flexible_ski)
    keep_accelerations: bool = False
    #: keep the solver's Jacobian across communication points (``ExudynStepper``; needs
    #: ``keep_accelerations``)
    reuse_jacobian: bool = False

    def __init__(self):
        super().__init__()
        self.system: ExudynSystem | None = None
        self.stepper: ExudynStepper | None = None

    # -- hooks for subclasses ---------------------------------------------------------
    def _build_system(self) -> ExudynSystem:
        """Validate parameters (raise ``ComponentError``), create and assemble the Exudyn system."""
        raise NotImplementedError

    def _apply_inputs(self) -> None:
        """Write the current inputs and tunable parameters into ``self.system`` (before a step)."""

    def _update_outputs(self) -> None:
        """Compute the outputs from the current Exudyn state and inputs into ``self.values``."""

    def _history_state(self) -> dict[str, np.ndarray]:
        """Python-side history the next step depends on (beyond Exudyn's coordinates)."""
        return {}

    def _set_history_state(self, arrays: dict[str, np.ndarray]) -> None:
        """Restore ``_history_state``."""

    def _checkpoint_history(self) -> None:
        """Remember the history before a step, for ``_rollback_history`` if it fails (by default a
        copy of ``_history_state``; a subclass with a long history may journal instead)."""
        self._history_mark = self._history_state()

    def _rollback_history(self) -> None:
        self._set_history_state(self._history_mark)

    def _end_of_step(self) -> None:
        """Update Python-side history after a successful step (e.g. the snow's memory)."""

    # -- Component hooks ----------------------------------------------------------------
    def _build(self) -> None:
        h = float(self.values.get("max_internal_step", self.max_internal_step))
        if not h > 0:
            raise ComponentError(f"{self.model_name}: parameter max_internal_step must be > 0 s, got {h!r}")
        self.system = self._build_system()
        self._apply_inputs()
        try:
            self.stepper = ExudynStepper(self.system.mbs, self.system.settings, h, start_time=self.time,
                                         keep_accelerations=self.keep_accelerations,
                                         reuse_jacobian=self.reuse_jacobian,
                                         exact_restore=bool(self.values.get("exact_restore", True)))
        except StepFailed as exc:
            raise ComponentError(f"{self.model_name}: {exc}") from None

    def _advance(self, dt: float) -> None:
        limit = float(self.values.get("max_communication_step", 0.0))
        if limit > 0 and dt > limit * (1.0 + 1e-12):
            raise StepRejected(f"{self.model_name}: communication step {dt:.6g} s is longer than "
                               f"max_communication_step = {limit:.6g} s")
        self._checkpoint_history()
        self._apply_inputs()
        try:
            self.stepper.step(dt)
        except StepFailed as exc:
            self._rollback_history()
            raise StepRejected(f"{self.model_name}: {exc}") from None
        self._end_of_step()

    def _model_state(self) -> dict[str, np.ndarray]:
        state = {"exudyn." + k: v for k, v in self.stepper.get_state().items()}
        state.update({"history." + k: np.asarray(v, dtype=float) for k, v in self._history_state().items()})
        return state

    def _set_model_state(self, arrays: dict[str, np.ndarray]) -> None:
        exudyn_state = {k[7:]: v for k, v in arrays.items() if k.startswith("exudyn.")}
        try:
            self.stepper.set_state(exudyn_state)
        except ValueError as exc:
            raise ComponentError(f"{self.model_name}: {exc}") from None
        self._set_history_state({k[8:]: v for k, v in arrays.items() if k.startswith("history.")})
