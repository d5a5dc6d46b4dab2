"""FMU overhead per communication step against direct stepping of the same Exudyn model.

Baseline (measured in the same run): the mass-spring Exudyn system stepped
directly with ``ExudynStepper`` (set the load, step).  Compared with it:

* the component (``MassSpringComponent.step``: input checks, outputs);
* the FMU through fmpy's low-level API (setReal, doStep, getReal), FMI 2.0 and 3.0;
* the FMU with a state save per step (what the master does for rollback);
* ``exu.SolveDynamic`` called once per communication step (the naive direct way).

Printed: time per communication step, ratio to the baseline, and the FMU's
added time per step.  The ski target (FMU overhead < 10 % at a 1 ms step) is
judged by that added time against the cost of one ski step.

Run: ``python benchmarks/bench_fmu.py`` (about 20 s).
"""
from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import exudyn as exu  # noqa: E402
import numpy as np  # noqa: E402

from fmu_wrappers.build import build_fmu  # noqa: E402
from fmu_wrappers.mass_spring import MassSpringComponent  # noqa: E402

DT = 1e-3          # communication step (s)
STEPS = 2000
PARAMS = dict(mass=2.0, stiffness=800.0, damping=2.0, initial_position=0.01)


def component(internal):
    c = MassSpringComponent()
    for k, v in {**PARAMS, "max_internal_step": internal}.items():
        c.set(k, v)
    c.initialize()
    return c


def bench_direct_stepper(internal):
    c = component(internal)                 # reuse its assembled system, step the stepper directly
    mbs, load, stepper = c.system.mbs, c.system.handles["load"], c.stepper
    t0 = time.perf_counter()
    for k in range(STEPS):
        mbs.SetLoadParameter(load, "load", np.sin(k * DT))
        stepper.step(DT)
        mbs.systemData.GetODE2Coordinates()
    return (time.perf_counter() - t0) / STEPS


def bench_component(internal):
    c = component(internal)
    t0 = time.perf_counter()
    for k in range(STEPS):
        c.set("force", np.sin(k * DT))
        c.step(c.time, DT)
        c.get("position")
    return (time.perf_counter() - t0) / STEPS


def bench_solve_dynamic(internal):
    c = component(internal)
    mbs, load, s = c.system.mbs, c.system.handles["load"], c.system.settings
    s.timeIntegration.generalizedAlpha.computeInitialAccelerations = True
    n = max(1, int(round(DT / internal)))
    steps = STEPS // 4
    t0 = time.perf_counter()
    for k in range(steps):
        mbs.SetLoadParameter(load, "load", np.sin(k * DT))
        s.timeIntegration.startTime, s.timeIntegration.endTime = k * DT, (k + 1) * DT
        s.timeIntegration.numberOfSteps = n
        exu.SolveDynamic(mbs, s, updateInitialValues=True)
    return (time.perf_counter() - t0) / steps


def bench_fmu(path, internal, save_state=False):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "fmu_wrappers"))
    from fmu_test_driver import Driver
    d = Driver(path)
    try:
        d.set(**PARAMS, max_internal_step=internal)
        d.init()
        vr_force, vr_pos = [d.vr["force"]], [d.vr["position"]]
        fmu = d.fmu
        set_real = fmu.setReal if d.version == 2 else fmu.setFloat64
        get_real = fmu.getReal if d.version == 2 else fmu.getFloat64
        t0 = time.perf_counter()
        for k in range(STEPS):
            if save_state:
                state = d.get_state()
            set_real(vr_force, [np.sin(k * DT)])
            fmu.doStep(k * DT, DT)
            get_real(vr_pos)
            if save_state:
                (fmu.freeFMUstate if d.version == 2 else fmu.freeFMUState)(state)
        return (time.perf_counter() - t0) / STEPS
    finally:
        d.close()


def bench_two_components():
    """Baseline of the master: the two-mass oscillator as two components, Gauss-Seidel in plain Python."""
    from fmu_wrappers.convergence import DEFAULTS as p
    a, b = MassSpringComponent(), MassSpringComponent()
    for c, values in ((a, dict(mass=p["m1"], stiffness=p["k1"], damping=p["c1"], initial_position=p["x1"])),
                      (b, dict(mass=p["m2"], stiffness=p["k2"], damping=p["c2"]))):
        for k, v in {**values, "max_internal_step": 1e-4}.items():
            c.set(k, v)
        c.initialize()
    t0 = time.perf_counter()
    for k in range(STEPS):
        a.set("force", b.get("spring_force"))
        a.step(a.time, DT)
        b.set("base_position", a.get("position"))
        b.set("base_velocity", a.get("velocity"))
        b.step(b.time, DT)
    return (time.perf_counter() - t0) / STEPS


def bench_master(path, **kw):
    from fmu_wrappers.convergence import two_mass_cosimulation
    sim, _ = two_mass_cosimulation(path, max_internal_step=1e-4)
    t0 = time.perf_counter()
    sim.run(STEPS * DT, step=DT, **kw)
    return (time.perf_counter() - t0) / STEPS


def best_of(fn, *args, repeat=3, **kw):
    return min(fn(*args, **kw) for _ in range(repeat))


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        fmi2 = build_fmu("mass_spring", tmp, 2)
        fmi3 = build_fmu("mass_spring", tmp, 3)
        print(f"communication step {DT * 1e3:g} ms, {STEPS} steps, best of 3; one core", file=sys.stderr)
        for internal in (1e-3, 1e-4):
            n = int(round(DT / internal))
            base = best_of(bench_direct_stepper, internal)
            rows = [("direct ExudynStepper (baseline)", base),
                    ("MassSpringComponent.step", best_of(bench_component, internal)),
                    ("FMU FMI 2.0 via fmpy (set, doStep, get)", best_of(bench_fmu, fmi2, internal)),
                    ("FMU FMI 3.0 via fmpy", best_of(bench_fmu, fmi3, internal)),
                    ("FMU FMI 2.0 + getFMUstate every step", best_of(bench_fmu, fmi2, internal, save_state=True)),
                    ("exu.SolveDynamic once per step", best_of(bench_solve_dynamic, internal))]
            print(f"\n{n} internal step(s) of {internal * 1e3:g} ms per communication step")
            print(f"{'':44s} {'us/step':>9s} {'ratio':>7s} {'added us':>9s}")
            for label, t in rows:
                print(f"{label:44s} {t * 1e6:9.1f} {t / base:7.2f} {(t - base) * 1e6:9.1f}")
        base = best_of(bench_two_components)
        rows = [("two components, Gauss-Seidel in Python (baseline)", base),
                ("master, two FMI 2.0 FMUs, no state saving", best_of(bench_master, fmi2, retry_on_discard=False)),
                ("master, two FMI 2.0 FMUs, states saved (rollback)", best_of(bench_master, fmi2)),
                ("master, linear extrapolation, 2 extra sweeps", best_of(bench_master, fmi2, extrapolation="linear",
                                                                        iterations=2, tolerance=0.0))]
        print("\ntwo-mass oscillator, 10 internal steps per 1 ms communication step, per macro step "
              "(incl. start-up)")
        print(f"{'':52s} {'us/step':>9s} {'ratio':>7s}")
        for label, t in rows:
            print(f"{label:52s} {t * 1e6:9.1f} {t / base:7.2f}")
        print("\nFor the ski: the added time per step above, divided by the ski's own cost per 1 ms step,\n"
              "is the FMU overhead (e.g. 3.3 ms per step for a 32-element ski at 0.3x real time).")


if __name__ == "__main__":
    main()
