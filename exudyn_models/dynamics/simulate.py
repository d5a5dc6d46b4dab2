"""Time integration of a snow contact system: Exudyn's implicit generalized-alpha solver, with a record.

``simulate(system, duration, step)`` runs one ``exu.MainSolverImplicitSecondOrder``
from the system's current state (settled, released, or where an earlier run
ended) for ``duration`` seconds in equal
steps (the system's own hooks run around every step: the frame of a carving
ski before it, the snow's memory after it) and records after every step: the time, all ODE2 coordinates
and velocities (every ``record_every`` steps), the snow's work (every step,
for the energy balance) and the system's own observations (``observe()``,
every ``observe_every`` steps).  A step Exudyn cannot take (Newton fails even
with its adaptive step reduction) raises ``SimulationError``: nothing that
looks like a result comes back.
"""
from __future__ import annotations

import math
import time as _time
from typing import Callable

import exudyn as exu

from .results import DynamicsResult
from .snow_system import SnowContactSystem, solver_settings


class SimulationError(RuntimeError):
    """The time integration failed; the message says when and why."""


def exudyn_message(exc: Exception) -> str:
    """The informative lines of an Exudyn error (which wraps our callbacks' exceptions)."""
    lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
    keep = [ln for ln in lines if not ln.startswith(("At:", "/", "File ", "^")) and "site-packages" not in ln]
    return " ".join(keep[:3])


def simulate(system: SnowContactSystem, duration: float, step: float, *, spectral_radius: float = 0.5,
             record_every: int = 1, observe_every: int = 10, energy: bool = False,
             modified_newton: bool = True, newton_tolerance: float = 1e-4,
             progress: Callable[[str], None] | None = None,
             settings: exu.SimulationSettings | None = None) -> DynamicsResult:
    """Integrate ``system`` for ``duration`` [s] with time step ``step`` [s]; return the record.

    ``progress``, when given, is called about every 2 s of wall time with a line saying how far the
    run is and how fast (in multiples of real time); the model itself prints nothing.
    """
    if not (duration > 0 and math.isfinite(duration)):
        raise ValueError(f"duration must be a positive number of seconds, got {duration!r}")
    if not (step > 0 and step <= duration):
        raise ValueError(f"time step must lie in (0, duration = {duration}] s, got {step!r}")
    for name, value in (("record_every", record_every), ("observe_every", observe_every)):
        if not (isinstance(value, int) and value >= 1):
            raise ValueError(f"{name} must be a positive number of steps, got {value!r}")
    n_steps = int(round(duration / step))
    if abs(n_steps * step - duration) > 1e-9 * duration:
        raise ValueError(f"duration {duration} s is not a whole number of steps of {step} s")
    s = settings or solver_settings(step, spectral_radius=spectral_radius, newton_tolerance=newton_tolerance,
                                    modified_newton=modified_newton)
    sd = system.mbs.systemData
    # continue from where the system is (after settling, or after an earlier run)
    cur, ini = exu.ConfigurationType.Current, exu.ConfigurationType.Initial
    sd.SetSystemState(sd.GetSystemState(cur), ini)
    sd.SetODE2Coordinates_tt(sd.GetODE2Coordinates_tt(cur), ini)
    t0 = float(sd.GetTime(cur))
    ti = s.timeIntegration
    ti.startTime, ti.endTime, ti.numberOfSteps = t0, t0 + n_steps * step, n_steps
    record = DynamicsResult.start(system, energy=energy)
    clock = {"steps": 0, "t": t0, "wall": _time.perf_counter(), "last": _time.perf_counter()}

    def observer(t):
        if t <= clock["t"]:              # Exudyn's call at initialization
            return
        k = clock["steps"] = clock["steps"] + 1
        clock["t"] = t
        last = k == n_steps
        record.add(system, t, state=(k % record_every == 0) or last, observe=(k % observe_every == 0) or last)
        if progress is not None and _time.perf_counter() - clock["last"] > 2.0:
            clock["last"] = _time.perf_counter()
            rate = (t - t0) / (clock["last"] - clock["wall"])
            progress(f"t = {t:.3f} s of {t0 + n_steps * step:.3f} s ({rate:.2f} x real time)")

    solver = exu.MainSolverImplicitSecondOrder()
    system.step_start = t0
    system.forget_snow_jacobian()            # a new solver starts with a new Newton matrix, all of it
    system.observers.append(observer)
    reuse = system.snow_jacobian_reuse
    if not s.timeIntegration.newton.useModifiedNewton:
        system.snow_jacobian_reuse = 0       # full Newton: all of the matrix at every iteration
    try:
        if not solver.InitializeSolver(system.mbs, s):
            raise SimulationError(f"Exudyn could not initialize the time integration: {solver.GetErrorString()}")
        record.add(system, t0, state=True, observe=True)
        ok = solver.SolveSteps(system.mbs, s)
        message = "" if ok else (solver.GetErrorString() or "the solver did not converge")
    except SimulationError:
        raise
    except Exception as exc:         # errors from our callbacks come back as Exudyn errors
        ok, message = False, f"{type(exc).__name__}: {exudyn_message(exc)}"
    finally:
        system.observers.remove(observer)
        system.snow_jacobian_reuse = reuse
    t_reached = float(sd.GetTime())
    if not ok:
        raise SimulationError(f"time integration failed at t = {t_reached:.6g} s (step {step:g} s): {message.strip()}")
    record.wall_time = _time.perf_counter() - clock["wall"]
    record.calls = dict(system.calls)
    it = solver.it
    record.solver_stats = {"steps": int(it.currentStepIndex), "newton_iterations": int(it.newtonStepsCount),
                           "jacobians": int(it.newtonJacobiCount),
                           "rejected_modified_newton": int(it.rejectedModifiedNewtonSteps)}
    return record.finish()
