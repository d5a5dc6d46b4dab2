"""The equivalent ODE in arc length with its variational equations (the default solver).

Integrates (q, v) and, on request, the sensitivities S = d(q, v)/dp (Mössner Eq.
2.26-2.28 generalized to every submodel) with an explicit Runge-Kutta method of
order 8 (DOP853, dense output).  The integration restarts at the break times of
piecewise-constant coefficients, so that every window has a smooth right-hand
side.  Terminal events: the skier reaches ``q_stop`` (or the end of the track),
comes to rest (v = 0), or would leave the surface (the normal force per unit
mass from the constraint changes sign): these are reported in
``Trajectory.stop``, never integrated through.

The sensitivities are error-controlled at tolerances of their own
(``sensitivity_atol``, default 1e-6 in their units, e.g. m per unit of mu, and
``sensitivity_rtol``, default 1e-7): a Jacobian needs about six digits, and their
right-hand side contains the third derivative of the profile, which jumps at the
knots of a tabulated profile, where holding them to the states' 1e-9 costs about
twice the steps (most of them rejected at a knot) for digits nobody uses; the
states keep rtol/atol.  (On the 342 m run of the benchmark with load_friction:
1262 -> 731 evaluations, every column of the Jacobian within 3e-5 of its value
at 1e-12, the photocell times within 2e-3 of the timing noise.)
"""
from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

from .trajectory import StopInfo, Trajectory


def solve_ode(model, p, *, t_end: float, q_stop: float | None = None, sensitivities: bool = True,
              rtol: float = 1e-9, atol: float = 1e-9, method: str = "DOP853",
              sensitivity_atol: float = 1e-6, sensitivity_rtol: float = 1e-7) -> Trajectory:
    """Integrate ``model`` with parameter vector ``p`` from t = 0 to ``t_end`` or a terminal event.

    ``rtol``/``atol`` hold for the states (q, v), ``max(rtol, sensitivity_rtol)`` and
    ``max(atol, sensitivity_atol)`` for the sensitivities."""
    p = np.asarray(p, dtype=float)
    p_list = p.tolist()
    geom = model.geometry
    g = model.g
    q_end = geom.q_end if q_stop is None else min(q_stop, geom.q_end)
    stop_reason_at_q = "reached" if q_stop is not None and q_stop <= geom.q_end else "end_of_geometry"
    y = model.initial_state(p, sensitivities)
    tolerance = np.full(y.size, max(atol, sensitivity_atol))
    tolerance[:2] = atol
    relative = np.full(y.size, max(rtol, sensitivity_rtol))
    relative[:2] = rtol
    if method in ("Radau", "BDF"):     # their step control takes one relative tolerance only
        relative = rtol
    if not np.isfinite(t_end) or t_end <= 0:
        raise ValueError(f"t_end must be a finite time > 0, got {t_end}")

    def ev_stopped(t, yy):
        return yy[1]
    ev_stopped.terminal, ev_stopped.direction = True, -1

    def ev_left(t, yy):
        return geom.local(yy[0], yy[1], g)[8]
    ev_left.terminal, ev_left.direction = True, -1

    def ev_end(t, yy):
        return yy[0] - q_end
    ev_end.terminal, ev_end.direction = True, 1

    events = [ev_end, ev_stopped, ev_left] if math.isfinite(q_end) else [ev_stopped, ev_left]
    reasons = ([stop_reason_at_q, "stopped", "left_surface"] if math.isfinite(q_end)
               else ["stopped", "left_surface"])
    if geom.local(y[0], y[1], g)[8] < 0:
        return _stopped_at_start(model, p, sensitivities, "left_surface", y)

    edges = [0.0] + [b for b in model.breakpoints if 0.0 < b < t_end] + [float(t_end)]
    windows, t_steps, q_steps = [], [0.0], [float(y[0])]
    nfev = 0
    stop = None
    for t0, t1 in zip(edges[:-1], edges[1:]):
        tw = 0.5 * (t0 + t1)
        rhs = lambda t, yy, tw=tw: model.rhs(t, tw, yy.tolist(), p_list, sensitivities)
        sol = solve_ivp(rhs, (t0, t1), y, method=method, rtol=relative, atol=tolerance,
                        dense_output=True, events=events)
        nfev += sol.nfev
        if sol.status < 0:
            raise RuntimeError(f"the ODE integrator failed at t = {sol.t[-1]:.6g} s: {sol.message}")
        windows.append((t0, float(sol.t[-1]), sol.sol))
        t_steps.extend(sol.t[1:].tolist())
        q_steps.extend(sol.y[0, 1:].tolist())
        y = sol.y[:, -1]
        if sol.status == 1:
            for reason, t_ev, y_ev in zip(reasons, sol.t_events, sol.y_events):
                if t_ev.size:
                    stop = StopInfo(reason, float(t_ev[0]), float(y_ev[0][0]), float(y_ev[0][1]))
                    break
            break
    if stop is None:
        stop = StopInfo("time", float(t_end), float(y[0]), float(y[1]))
    return Trajectory(model=model, p=p, windows=windows, t_steps=np.array(t_steps),
                      q_steps=np.maximum.accumulate(np.array(q_steps)), stop=stop,
                      sensitivities=sensitivities, nfev=nfev)


def _stopped_at_start(model, p, sensitivities, reason, y):
    const = lambda t, y=y: (y if np.ndim(t) == 0 else np.repeat(y[:, None], np.size(t), axis=1))
    return Trajectory(model=model, p=p, windows=[(0.0, 0.0, const)], t_steps=np.array([0.0, 0.0]),
                      q_steps=np.array([y[0], y[0]]), stop=StopInfo(reason, 0.0, float(y[0]), float(y[1])),
                      sensitivities=sensitivities)
