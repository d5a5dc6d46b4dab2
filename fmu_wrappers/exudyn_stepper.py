"""Advance an assembled Exudyn system one communication step at a time, with exact save/restore.

A co-simulation master asks a component to integrate from ``t`` to ``t + dt``
with its inputs held constant, and it may roll the component back to an
earlier communication point.  ``ExudynStepper`` keeps one implicit Exudyn
solver (``exu.MainSolverImplicitSecondOrder``) alive and restarts it at each
communication point from the stored state, the pattern of
``exudyn.interactive.InteractiveDialog`` (Exudyn 1.13).  Two restart modes:

* ``keep_accelerations=False`` (default, "consistent restart"): at every
  communication point the accelerations are computed from the equations of
  motion with the new inputs (``computeInitialAccelerations``), exactly what
  ``exu.SolveDynamic`` does when called once per communication step.  The
  integrator then solves the ODE with piecewise-constant inputs from
  consistent data at every restart, the best basis for co-simulation.
* ``keep_accelerations=True`` ("continue"): the accelerations of the end of
  the previous step are kept.  With the trapezoidal rule / Newmark
  (``spectralRadius = 1``) the stepped run is then identical to one
  uninterrupted ``exu.SolveDynamic`` run over the same internal steps with a
  piecewise-constant load, but the trapezoidal rule carries an O(h) error into
  every step after an input jump (the kept acceleration belongs to the old
  input).

With generalized-alpha (``spectralRadius < 1``) the solver's algorithmic
accelerations cannot be set from Python in Exudyn 1.13 (``GetAAlgorithmic``
returns a copy); each restart begins them at the (kept or computed)
accelerations.  Either way a step is exactly reproducible: restoring a saved
state and repeating the step gives the same numbers (unless the Jacobian is
kept, below).

``reuse_jacobian=True`` (only with ``keep_accelerations``): Exudyn's
``SolveSteps`` starts every call with a new Jacobian, so a restart at each
communication point renews it even under modified Newton.  Kept, the
Jacobian of the last Newton update carries over to the next communication
step (the stepper clears Exudyn's request in the first step's pre-step
function, unless Exudyn itself asked for an update at the end of the last
step) and modified Newton renews it only when the iteration stops
contracting, as in one uninterrupted run.  The converged result is the same
within the Newton tolerance.  The first step after ``set_state`` computes a
new Jacobian.  With ``exact_restore=True`` (default) so does the first step
after ``get_state``, so a restored state continues exactly as it did the
first time (the kept Jacobian is not part of the state); with
``exact_restore=False`` the Jacobian is kept across a save too (for masters
that save every step in case they must roll back), and a restored state
continues within the Newton tolerance of its first continuation.  (With ``keep_accelerations=False`` Exudyn
builds the start accelerations' system in the Jacobian's storage, so there
is nothing to keep.)

The state (``get_state``/``set_state``) is a dict of float arrays:
``ode2``, ``ode2_t``, ``ode2_tt``, ``ode1``, ``ae``, ``data`` and ``time``.
"""
from __future__ import annotations

import math

import exudyn as exu
import numpy as np

STATE_KEYS = ("ode2", "ode2_t", "ode2_tt", "ode1", "ae", "data")


class StepFailed(RuntimeError):
    """Exudyn could not complete a communication step; the system is back at the start of the step."""


def quiet_settings(spectral_radius: float = 1.0, adaptive_step: bool = True) -> exu.SimulationSettings:
    """Simulation settings for stepping inside an FMU: no files, no console output.

    ``spectral_radius = 1`` gives the trapezoidal rule; use ``< 1`` for
    numerical damping of high frequencies.  With ``adaptive_step`` Exudyn may
    shorten internal steps inside a communication step when Newton or a
    contact (discontinuous) iteration fails; the communication step itself is
    never changed, and a step that fails even so raises ``StepFailed``.
    """
    settings = exu.SimulationSettings()
    settings.solution.file.write = False
    settings.solution.sensors.active = False
    settings.timeIntegration.verboseMode = 0
    settings.timeIntegration.stepInformation = 0
    settings.timeIntegration.adaptiveStep = adaptive_step
    settings.timeIntegration.generalizedAlpha.spectralRadius = spectral_radius
    settings.show.computationTime = False
    settings.show.statistics = False
    return settings


class ExudynStepper:
    """Step an assembled ``mbs`` by communication steps of any length.

    Each communication step ``dt`` is split into ``ceil(dt / max_internal_step)``
    equal internal steps.  ``step`` raises ``StepFailed`` (with Exudyn's own
    message) and leaves the system at the start of the step when Newton fails
    or the result is not finite.
    """

    def __init__(self, mbs: exu.MainSystem, settings: exu.SimulationSettings,
                 max_internal_step: float, start_time: float = 0.0, keep_accelerations: bool = False,
                 reuse_jacobian: bool = False, exact_restore: bool = True):
        if not (max_internal_step > 0 and math.isfinite(max_internal_step)):
            raise ValueError(f"max_internal_step must be a positive number of seconds, got {max_internal_step!r}")
        if reuse_jacobian and not keep_accelerations:
            raise ValueError("reuse_jacobian needs keep_accelerations=True (a consistent restart computes "
                             "the start accelerations in the Jacobian's storage)")
        self.mbs = mbs
        self.settings = settings
        self.max_internal_step = float(max_internal_step)
        self.time = float(start_time)
        self.keep_accelerations = bool(keep_accelerations)
        self.reuse_jacobian = bool(reuse_jacobian)
        self.exact_restore = bool(exact_restore)
        self.solver = exu.MainSolverImplicitSecondOrder()
        #: the next step keeps the solver's factorized Jacobian (set after each successful step)
        self._keep_jacobian = False
        if self.reuse_jacobian:
            self._wrap_pre_step()
        ti = settings.timeIntegration
        ti.startTime = self.time
        ti.endTime = self.time + self.max_internal_step
        ti.numberOfSteps = 1
        # computes the initial accelerations from the equations of motion (once)
        if not self.solver.InitializeSolver(mbs, settings):
            raise StepFailed(f"Exudyn could not initialize the solver: {self.solver.GetErrorString()}")
        self._accelerations = np.array(mbs.systemData.GetODE2Coordinates_tt(exu.ConfigurationType.Current))
        ti.generalizedAlpha.computeInitialAccelerations = not self.keep_accelerations
        ti.generalizedAlpha.resetAccelerations = False
        self._store_as_initial()

    # -- stepping -----------------------------------------------------------------
    def internal_steps(self, dt: float) -> int:
        """Number of equal internal steps for a communication step ``dt`` (at least one)."""
        return max(1, int(math.ceil(dt / self.max_internal_step * (1.0 - 1e-12))))

    def step(self, dt: float) -> None:
        """Integrate from ``self.time`` to ``self.time + dt`` (inputs already applied to ``mbs``)."""
        if not (dt > 0 and math.isfinite(dt)):
            raise StepFailed(f"the communication step must be a positive finite time, got {dt!r} s")
        ti = self.settings.timeIntegration
        ti.startTime = self.time
        ti.endTime = self.time + dt
        ti.numberOfSteps = self.internal_steps(dt)
        sd = self.mbs.systemData
        cur = exu.ConfigurationType.Current
        self.solver.InitializeSolverInitialConditions(self.mbs, self.settings)   # initial -> current
        if self.keep_accelerations:
            sd.SetODE2Coordinates_tt(self._accelerations, cur)
        ok = self.solver.SolveSteps(self.mbs, self.settings)
        self._keep_jacobian = False
        # Exudyn's own request for the next step (modified Newton asks for one after a poor step)
        wants_update = bool(self.solver.conv.jacobianUpdateRequested)
        message = "" if ok else self.solver.GetErrorString() or "the solver did not converge"
        if ok:
            state = sd.GetSystemState(cur)
            accelerations = np.array(sd.GetODE2Coordinates_tt(cur))
            if not (all(np.all(np.isfinite(a)) for a in state) and np.all(np.isfinite(accelerations))):
                ok, message = False, "the solution is not finite (NaN or infinity)"
        if not ok:
            self._back_to_start()
            raise StepFailed(f"Exudyn could not integrate from t = {self.time:.9g} s "
                             f"to {self.time + dt:.9g} s with {int(ti.numberOfSteps)} internal steps: "
                             f"{message.strip()}")
        self.time = self.time + dt
        self._accelerations = accelerations
        self._keep_jacobian = self.reuse_jacobian and not wants_update
        sd.SetSystemState(state, exu.ConfigurationType.Initial)       # the next restart point
        if self.keep_accelerations:
            sd.SetODE2Coordinates_tt(accelerations, exu.ConfigurationType.Initial)

    def _wrap_pre_step(self) -> None:
        """Put a pre-step function in front of the system's own (if any) that, in the first internal
        step of a communication step, withdraws the Jacobian update ``SolveSteps`` requests."""
        own = self.mbs.GetPreStepUserFunction()          # Exudyn 1.13: {'function': f, 'type': 'Python'}
        if isinstance(own, dict):
            if own.get("type", "Python") != "Python" and own.get("function") not in (None, 0):
                raise ValueError("reuse_jacobian cannot be combined with a compiled (symbolic) pre-step function")
            own = own.get("function")
        own = own if callable(own) else None
        conv = self.solver.conv

        def pre_step(mbs, t):
            if self._keep_jacobian:
                conv.jacobianUpdateRequested = False
                self._keep_jacobian = False
            return own(mbs, t) if own is not None else True

        self.mbs.SetPreStepUserFunction(pre_step)

    def _back_to_start(self) -> None:
        """After a failed step: the current configuration := the restart point (initial configuration)."""
        sd = self.mbs.systemData
        cur = exu.ConfigurationType.Current
        sd.SetSystemState(sd.GetSystemState(exu.ConfigurationType.Initial), cur)
        sd.SetODE2Coordinates_tt(self._accelerations, cur)
        sd.SetTime(self.time, cur)

    @property
    def accelerations(self) -> np.ndarray:
        """ODE2 accelerations at the current time (a copy)."""
        return self._accelerations.copy()

    # -- state ----------------------------------------------------------------------
    def _current_arrays(self) -> dict[str, np.ndarray]:
        sd = self.mbs.systemData
        cur = exu.ConfigurationType.Current
        ode2, ode2_t, ode1, ae, data = sd.GetSystemState(cur)
        return {"ode2": np.array(ode2), "ode2_t": np.array(ode2_t),
                "ode2_tt": np.array(sd.GetODE2Coordinates_tt(cur)),
                "ode1": np.array(ode1), "ae": np.array(ae), "data": np.array(data)}

    def _store_as_initial(self) -> None:
        """Copy the current state to Exudyn's initial configuration (the restart point)."""
        sd = self.mbs.systemData
        state = sd.GetSystemState(exu.ConfigurationType.Current)
        sd.SetSystemState(state, exu.ConfigurationType.Initial)
        sd.SetODE2Coordinates_tt(self._accelerations, exu.ConfigurationType.Initial)

    def get_state(self) -> dict[str, np.ndarray]:
        """A deep copy of everything the next step depends on (with ``exact_restore`` the next step
        renews the Jacobian)."""
        if self.exact_restore:
            self._keep_jacobian = False
        state = self._current_arrays()
        state["ode2_tt"] = self._accelerations.copy()
        state["time"] = np.array([self.time])
        return state

    def sizes(self) -> dict[str, int]:
        sd = self.mbs.systemData
        return {"ode2": sd.ODE2Size(), "ode2_t": sd.ODE2Size(), "ode2_tt": sd.ODE2Size(),
                "ode1": sd.ODE1Size(), "ae": sd.AEsize(), "data": sd.DataSize()}

    def set_state(self, state: dict[str, np.ndarray]) -> None:
        """Restore a state from ``get_state``; raises ``ValueError`` if it does not fit this system."""
        sizes = self.sizes()
        for key in STATE_KEYS + ("time",):
            if key not in state:
                raise ValueError(f"the saved Exudyn state has no '{key}' array")
        for key, n in sizes.items():
            got = np.asarray(state[key]).size
            if got != n:
                raise ValueError(f"the saved Exudyn state has {got} '{key}' values, this system has {n}")
        arrays = {k: np.array(state[k], dtype=float) for k in STATE_KEYS}
        sd = self.mbs.systemData
        system_state = [arrays["ode2"], arrays["ode2_t"], arrays["ode1"], arrays["ae"], arrays["data"]]
        for config in (exu.ConfigurationType.Current, exu.ConfigurationType.Initial):
            sd.SetSystemState(system_state, config)
            sd.SetODE2Coordinates_tt(arrays["ode2_tt"], config)
        self._accelerations = arrays["ode2_tt"]
        self._keep_jacobian = False
        self.time = float(np.asarray(state["time"]).ravel()[0])
        sd.SetTime(self.time, exu.ConfigurationType.Current)
