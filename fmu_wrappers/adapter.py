"""What the FMI 2.0 and 3.0 adapters share: a component behind guarded FMI entry points.

pythonfmu (and pythonfmu3) turn *any* Python exception into ``fmi2Fatal`` and
release the Python objects of the instance while the importer still holds it,
which can crash the host later.  So no exception leaves these methods: an
error is logged with status *error* and reported the only other way the
pythonfmu binaries allow, ``doStep`` returning ``fmi2Discard``/``fmi3Discard``
(the step was not taken, the FMU stays at the start of the step):

* a bad parameter or unknown preset found when initialization ends: logged,
  then every ``doStep`` is discarded with the same message;
* a step the model cannot take, or NaN/infinite inputs: logged, that step is
  discarded, the state is unchanged (the master may fix the input, roll back,
  or retry with a smaller step);
* setting a fixed parameter after initialization, or a state that does not
  belong to this FMU: logged, the value/state is not taken.

Note: the pythonfmu binaries forward log messages only when the importer
instantiates with logging on (``loggingOn=True``); the status codes are
returned either way.
"""
from __future__ import annotations

import math
import traceback
from typing import ClassVar

from .component import Component, ComponentError, Variable
from .state_bytes import state_from_bytes, state_to_bytes


def guard_value_access(cls, base, getters: dict, setters: tuple) -> None:
    """Give ``cls`` get/set methods that call ``base``'s but log instead of raising.

    ``getters`` maps a method name to the value returned per reference on failure
    (the binaries read exactly one value per reference, so a list must come back).
    """
    for name, fallback in getters.items():
        def get(self, vrs, _base=getattr(base, name), _fallback=fallback):
            return self._safe_get(_base, vrs, _fallback)
        get.__name__ = name
        setattr(cls, name, get)
    for name in setters:
        def set_(self, vrs, values, _base=getattr(base, name)):
            self._safe_set(_base, vrs, values)
        set_.__name__ = name
        setattr(cls, name, set_)


class ComponentAdapter:
    """Mixin for a pythonfmu slave class: set ``component_class`` in the subclass."""

    component_class: ClassVar[type[Component]] = Component

    def _init_component(self) -> None:
        self.component = self.component_class()
        self._failed: str = ""
        self._start_time = 0.0
        self.description = self.component.description

    # -- logging (implemented per FMI version) -----------------------------------------
    def _log_error(self, message: str) -> None:
        raise NotImplementedError

    def _log_info(self, message: str) -> None:
        raise NotImplementedError

    # -- values -----------------------------------------------------------------------
    def _getter(self, var: Variable):
        return lambda: self.component.get(var.name)

    def _setter(self, var: Variable):
        return lambda value: self._set_value(var.name, value)

    def _set_value(self, name: str, value) -> None:
        try:
            self.component.set(name, value)
        except ComponentError as exc:
            self._log_error(str(exc))
        except Exception as exc:     # never let an exception reach pythonfmu
            self._log_error(f"setting '{name}' failed: {type(exc).__name__}: {exc}")

    # -- the real values' direct path (a master gets and sets them every communication step) --------
    def _fast_get(self, names: dict, generic, vrs, fallback):
        """The values of ``vrs`` straight from the component; any problem (a reference that is not of
        this type, an error) goes the guarded generic way, which logs it."""
        try:
            get = self.component.get
            return [float(get(names[vr])) for vr in vrs]
        except Exception:
            return self._safe_get(generic, vrs, fallback)

    def _fast_set(self, names: dict, generic, vrs, values) -> None:
        try:
            pairs = [(names[vr], value) for vr, value in zip(vrs, values)]
        except Exception:
            return self._safe_set(generic, vrs, values)
        for name, value in pairs:
            self._set_value(name, value)

    def _safe_get(self, get, vrs, fallback):
        try:
            return get(self, vrs)
        except Exception as exc:
            self._log_error(f"get failed for value references {list(vrs)}: {type(exc).__name__}: {exc}")
            return [fallback] * len(vrs)

    def _safe_set(self, set_, vrs, values):
        try:
            set_(self, vrs, values)
        except Exception as exc:
            self._log_error(f"set failed for value references {list(vrs)}: {type(exc).__name__}: {exc}")

    # -- life cycle -------------------------------------------------------------------
    def setup_experiment(self, start_time=0.0, stop_time=None, tolerance=None):
        try:
            start = float(start_time)
            if not math.isfinite(start):
                raise ValueError(f"start time {start_time!r}")
            self._start_time = start
        except Exception as exc:
            self._log_error(f"setupExperiment: invalid start time: {exc}")

    def enter_initialization_mode(self, *args):
        pass

    def exit_initialization_mode(self):
        try:
            self.component.initialize(self._start_time)
        except ComponentError as exc:
            self._failed = f"initialization failed: {exc}"
            self._log_error(self._failed)
        except Exception as exc:
            self._failed = f"initialization failed: {type(exc).__name__}: {exc}"
            self._log_error(self._failed + "\n" + traceback.format_exc(limit=3))

    def do_step(self, current_time, step_size, *args):
        if self._failed:
            self._log_error(f"{self.component.model_name} cannot step: {self._failed}")
            return False
        try:
            self.component.step(float(current_time), float(step_size))
            return True
        except ComponentError as exc:
            self._log_error(str(exc))
            return False
        except Exception as exc:
            self._failed = (f"internal error in the step from t = {current_time!r} s: {type(exc).__name__}: "
                            f"{exc}; restore a saved FMU state to continue")
            self._log_error(self._failed + "\n" + traceback.format_exc(limit=3))
            return False

    def terminate(self):
        pass

    # -- FMU state --------------------------------------------------------------------
    def _get_fmu_state(self):
        try:
            return {"component": self.component.get_state(), "failed": self._failed}
        except Exception as exc:
            self._log_error(f"getFMUstate failed: {type(exc).__name__}: {exc}")
            return {"component": None, "failed": f"getFMUstate failed: {exc}"}

    def _set_fmu_state(self, state):
        try:
            if not isinstance(state, dict) or not isinstance(state.get("component"), dict):
                reason = state.get("failed") if isinstance(state, dict) else ""
                raise ComponentError(reason or "this FMU state is empty or was not made by this FMU")
            self.component.set_state(state["component"])
            self._failed = str(state.get("failed", ""))
        except ComponentError as exc:
            self._log_error(f"setFMUstate refused: {exc}")
        except Exception as exc:
            self._log_error(f"setFMUstate failed: {type(exc).__name__}: {exc}")

    @staticmethod
    def _fmu_state_to_bytes(state) -> bytes:
        try:
            flat = {"failed": state.get("failed", "")}
            component = state["component"]
            for key, value in component.items():
                flat["component/" + key] = value
            return state_to_bytes(flat)
        except Exception:
            return b""     # deserializing it gives an empty state, which setFMUstate refuses with a message

    @staticmethod
    def _fmu_state_from_bytes(data: bytes):
        try:
            flat = state_from_bytes(data)
            component = {k[len("component/"):]: v for k, v in flat.items() if k.startswith("component/")}
            for key in ("time",):
                if key in component:
                    component[key] = float(component[key])
            return {"component": component, "failed": flat.get("failed", "")}
        except Exception as exc:
            return {"component": None, "failed": f"could not deserialize the FMU state: {exc}"}
