"""Static settling: the start of a time simulation in equilibrium on the snow.

A time simulation starts from the static equilibrium of the system on the
snow under its start loads (Exudyn's static Newton solver, from a rigid guess
sunk until the snow carries the load), with whatever temporary constraints
hold the motions that statics cannot fix (a sledge on a slope slides, a ski's
lateral position on a flat snow surface is indifferent).  The equilibrium
becomes Exudyn's initial configuration, the snow under it keeps its groove,
and the initial velocities are set.
"""
from __future__ import annotations

import exudyn as exu
import numpy as np
from scipy.optimize import brentq

from .snow_system import SnowContactSystem


class SettlingError(RuntimeError):
    """The system has no static equilibrium on the snow from the start configuration (message says why)."""


def sink_until_carried(system: SnowContactSystem, load: float, max_depth: float = 0.5) -> float:
    """Depth d [m] by which the rigid skis must be lowered (along z) so that the snow carries
    ``load`` [N] along z (all skis together)."""
    q0 = system.q_ref.copy()
    pos = np.concatenate([s.offset + 9 * np.arange(s.n_nodes) + 2 for s in system.skis])
    zero = np.zeros(system.n_coordinates)

    def carried(d):
        q = q0.copy()
        q[pos] -= d
        loads, _ = system.foundation.dynamic_loads(q, zero, 0.0)
        W = system.foundation.maps.weight
        return float(np.sum(W * loads.normal[0][:, 2]))

    top = 0.0
    w, c = system.foundation.w, system.foundation.c
    # lowest point of the running surfaces at rest relative to the binding level
    for s in system.skis:
        top = max(top, float(np.max(np.abs(np.sin(s.placement.edge_angle)) * w - c * np.cos(s.placement.edge_angle))))
    if load <= 0:
        return -top
    lo = -top
    hi = lo + 1e-3
    while carried(hi) < load:
        hi = lo + 2.0 * (hi - lo)
        if hi - lo > max_depth:
            raise SettlingError(f"the snow cannot carry {load:.1f} N even with the skis sunk {max_depth} m "
                                f"({system.snow.describe()})")
    return brentq(lambda d: carried(d) - load, lo, hi, xtol=1e-10)


def solve_settled(system: SnowContactSystem, guess: np.ndarray, *, tolerance: float = 1e-9,
                  load_steps: int = 1) -> None:
    """Static solve from the displacement ``guess`` (full ODE2 vector); the result becomes the
    current and initial configuration, the groove keeps the snow's deformation."""
    sd = system.mbs.systemData
    sd.SetODE2Coordinates(guess, configuration=exu.ConfigurationType.Initial)
    s = exu.SimulationSettings()
    s.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    s.staticSolver.newton.relativeTolerance = tolerance
    s.staticSolver.newton.absoluteTolerance = 1e-7
    s.staticSolver.newton.maxIterations = 50
    s.staticSolver.numberOfLoadSteps = load_steps
    s.staticSolver.adaptiveStep = True
    s.staticSolver.verboseMode = 0
    s.solution.file.write = False
    s.solution.sensors.active = False
    s.show.statistics = False
    s.show.computationTime = False
    system.static_solve = True
    try:
        ok = system.mbs.SolveStatic(s)
        message = "" if ok else "Newton did not converge"
    except Exception as exc:   # Exudyn raises its own errors (and ours from the callbacks)
        from .simulate import exudyn_message
        ok, message = False, f"{type(exc).__name__}: {exudyn_message(exc)}"
    finally:
        system.static_solve = False
    if not ok:
        raise SettlingError(f"static settling on the snow failed: {message}")
    system.multiplier_sign = 1.0
    # the static solver's load steps ran its own clock to 1: the time simulation starts at 0
    for config in (exu.ConfigurationType.Current, exu.ConfigurationType.Initial):
        sd.SetTime(0.0, config)
    system.step_start = 0.0
    state = sd.GetSystemState(exu.ConfigurationType.Current)
    sd.SetSystemState(state, exu.ConfigurationType.Initial)
    if system.groove is not None:
        system.groove.clear()
    if system.guidance is not None:
        from ..foundation import WallState
        system.foundation.wall = WallState.empty(len(system.foundation.maps))
    system.commit(float(sd.GetTime()))
    system.forget_snow_jacobian()


def set_initial_velocities(system: SnowContactSystem, velocities: np.ndarray) -> None:
    sd = system.mbs.systemData
    for config in (exu.ConfigurationType.Initial, exu.ConfigurationType.Current):
        sd.SetODE2Coordinates_t(np.asarray(velocities, dtype=float), configuration=config)
