"""Which part of the sledge's Newton matrix ages between updates: the snow object's or the beams'?

The elastic sledge of bench_dynamics.py (24 ObjectANCFBeam elements per ski, 10 ms, tolerance
1e-3) integrated with a Newton-matrix function of our own
(``MainSolverImplicitSecondOrder.SetUserFunctionComputeNewtonJacobian``, Exudyn 1.13) that
assembles the matrix as Exudyn does (ODE2 Jacobian with the factors -beta h^2 and -gamma h, the
mass matrix times (1 - alpha_m)/(1 - alpha_f), the constraint Jacobian with its algebraic block
scaled by 1/(beta h^2)) and then keeps parts of it:

* ``full``: everything anew (must reproduce Exudyn's own run: same iterations, same heading);
* ``snow``: only the snow object's part anew, the rest kept (a full update when a second one is
  asked for within the same step);
* ``stale-snow``: everything anew but the snow object's part, kept from the first update;
* ``rotated-beams``: the beams' part of the first update turned with the sledge's rotation since
  then (T K T^T), the snow's part anew.

Printed per mode: updates and Newton iterations per step, the heading at the end, the CPU time.
Run: ``python benchmarks/study_newton_matrix_parts.py [duration_s]`` (default 0.5 s; a few
minutes on one core).  Results: docs/dynamics.md, "Where the time goes per step now".
"""
from __future__ import annotations

import math
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import exudyn as exu  # noqa: E402
import numpy as np  # noqa: E402

from exudyn_models.dynamics import Sledge, solver_settings  # noqa: E402
from exudyn_models.foundation import CoulombFriction, SideGuidance  # noqa: E402
from exudyn_models.ski import preset  # noqa: E402
from exudyn_models.snow import ElasticSnow  # noqa: E402

STEP = 10e-3
MODES = ("exudyn", "full", "snow", "stale-snow", "rotated-beams")


def dense(trip: np.ndarray, n: int) -> np.ndarray:
    out = np.zeros((n, n))
    np.add.at(out, (trip[:, 0].astype(int), trip[:, 1].astype(int)), trip[:, 2])
    return out


def run(mode: str, duration: float) -> str:
    s = Sledge(preset("4.1-H"), ElasticSnow(6.25e6), elements=24, friction=CoulombFriction(0.05),
               guidance=SideGuidance(100e3))
    s.settle()
    s.release(3.0)
    s.snow_jacobian_reuse = 0
    n = s.n_coordinates
    snow_part = {}                     # the snow object's triplets of Exudyn's last call

    def recording_jacobian(mbs, t, item, q, q_t, f2, f2t):
        snow_part["trip"] = s.combined_jacobian(s.q_ref + np.asarray(q), np.asarray(q_t), t, -f2, -f2t)
        return s._jacobian(mbs, t, item, q, q_t, f2, f2t)

    kept = {"rest": None, "h": None, "step": -1, "first": None}
    counts = {"full": 0, "snow": 0}

    def newton_matrix(solver, mbs, settings):
        h = solver.it.currentStepSize
        beta, gamma, a_m, a_f = solver.newmarkBeta, solver.newmarkGamma, solver.alphaM, solver.alphaF
        scal, gamma_p = beta * h * h, gamma / (h * beta)
        index = solver.it.currentStepIndex
        snow_only = (mode == "snow" and kept["rest"] is not None and kept["h"] == h and kept["step"] != index)
        kept["step"] = index
        if snow_only:
            q = np.asarray(mbs.systemData.GetODE2Coordinates())[:n]
            q_t = np.asarray(mbs.systemData.GetODE2Coordinates_t())[:n]
            trip = s.combined_jacobian(s.q_ref + q, q_t, solver.it.currentTime, scal, gamma_p * scal)
            solver.SetSystemJacobian(kept["rest"] + dense(trip, kept["rest"].shape[0]))
            counts["snow"] += 1
            return True
        solver.ComputeJacobianODE2RHS(mbs, -scal, -gamma_p * scal, -scal, 0)
        solver.ComputeJacobianAE(mbs, 1.0, gamma_p, 1.0, False)
        J = solver.GetSystemJacobian()
        M = solver.GetSystemMassMatrix()
        m = M.shape[0]
        J[m:, m:] *= 1.0 / scal
        J[:m, :m] += (1 - a_m) / (1 - a_f) * M
        snow = dense(snow_part["trip"], J.shape[0])
        kept["rest"], kept["h"] = J - snow, h
        R = np.asarray(mbs.GetNodeOutput(s.body_node, exu.OutputVariableType.RotationMatrix)).reshape(3, 3)
        first = kept["first"]
        if first is None or first["h"] != h:
            kept["first"] = {"J": J.copy(), "snow": snow, "R": R, "h": h}
        elif mode == "stale-snow":
            J = J - snow + first["snow"]
        elif mode == "rotated-beams":
            T = np.kron(np.eye(n // 3), R @ first["R"].T)
            beams = (first["J"] - first["snow"])[:n, :n]
            J[:n, :n] = T @ beams @ T.T + snow[:n, :n]
        solver.SetSystemJacobian(J)
        counts["full"] += 1
        return True

    settings = solver_settings(STEP, newton_tolerance=1e-3)
    sd = s.mbs.systemData
    cur, ini = exu.ConfigurationType.Current, exu.ConfigurationType.Initial
    sd.SetSystemState(sd.GetSystemState(cur), ini)
    sd.SetODE2Coordinates_tt(sd.GetODE2Coordinates_tt(cur), ini)
    ti = settings.timeIntegration
    steps = int(round(duration / STEP))
    ti.startTime, ti.endTime, ti.numberOfSteps = 0.0, steps * STEP, steps
    solver = exu.MainSolverImplicitSecondOrder()
    if mode != "exudyn":
        s.mbs.SetObjectParameter(s.snow_object, "jacobianUserFunction", recording_jacobian)
        solver.SetUserFunctionComputeNewtonJacobian(s.mbs, newton_matrix)
    s.step_start = 0.0
    t0 = time.process_time()
    try:
        ok = solver.InitializeSolver(s.mbs, settings) and solver.SolveSteps(s.mbs, settings)
        failure = "" if ok else f"fails at t = {float(sd.GetTime()):.3g} s"
    except Exception as exc:      # our callbacks' errors come back as Exudyn errors
        failure = f"fails at t = {float(sd.GetTime()):.3g} s ({type(exc).__name__})"
    cpu = time.process_time() - t0
    k = max(int(solver.it.currentStepIndex), 1)
    return (f"{mode:14s} updates/step {solver.it.newtonJacobiCount / k:.3f} (full {counts['full']}, snow only "
            f"{counts['snow']}), Newton/step {solver.it.newtonStepsCount / k:.2f}, heading "
            f"{math.degrees(s.frame_state()['heading']):.4f} deg, {cpu:.1f} s CPU {failure}")


if __name__ == "__main__":
    duration = float(sys.argv[1]) if len(sys.argv) > 1 else 0.5
    print(f"Elastic sledge, 24 elements per ski, h = {STEP * 1e3:g} ms, tolerance 1e-3, {duration:g} s")
    for mode in MODES:
        print(run(mode, duration), flush=True)
