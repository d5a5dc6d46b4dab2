"""Speed of the time simulation: the sledge on two flexible skis, and the ski FMU's overhead.

1. The sledge on two skis of 24 ObjectANCFBeam elements each, soft snow
   (elastic, k = 6.25e6 N/m^3; and hypoplastic), friction and the snow wall,
   released at 3 m/s on 13 deg: 3 s of simulated time.  Baseline measured in
   the same run (over 0.3 s): Exudyn's full Newton (Jacobian every iteration),
   relative tolerance 1e-8, time step 1 ms.
   Compared: modified Newton with the Jacobian kept over iterations and steps,
   tolerance 1e-4 and 1e-3, steps of 2, 5 and (elastic) 10 ms; and the elastic 5 ms run with the
   snow object's part of the Newton matrix renewed at every update (``snow_jacobian_reuse = 0``,
   as before; by default it is kept for up to 2 updates in a row, see docs/dynamics.md).
   Printed: real-time factor (simulated s per CPU s of this process: on a
   shared machine the wall time also counts the other jobs), cost per
   simulated second relative to the baseline, Newton iterations and Jacobians
   per step, and the heading after 3 s against the 2 ms run.  The hypoplastic sledge also with the
   groove's grid at 1 cm (as before), and on grids of 10, 5, 2.5 and 1.25 mm (the heading after 3 s
   against the finest).
2. The ski FMU at a 1 ms communication step: the model stepped directly
   (``ExudynStepper.step`` on the component's system, the Jacobian kept across
   communication points: the baseline), the same with the Jacobian renewed at
   every communication point (as before ``reuse_jacobian``), the component
   (``SkiComponent.step``: inputs, step, outputs), the FMI 2.0 FMU through
   fmpy's low-level API (setReal, doStep, getReal).  They run side by side in
   blocks of 10 steps, timed by the process's CPU time; the ratios are medians
   of the blocks' ratios.
3. The coupled turn of ``skisnow cosim`` (skier FMU + the flexible ski FMU,
   its defaults: 16 elements, elastic snow), 0.3 s, Gauss-Seidel with constant
   extrapolation: the binding loads to the ski at 1 and 5 ms, the leg in the
   ski's step at 5 and 10 ms; CPU time with the start and of the stepping alone.

Run: ``python benchmarks/bench_dynamics.py`` (several minutes on one core; ``--fmu-only``: parts 2 and 3).
"""
from __future__ import annotations

import math
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from exudyn_models.dynamics import Sledge, simulate, solver_settings  # noqa: E402
from exudyn_models.snow.groove import GROOVE_CELL  # noqa: E402
from exudyn_models.foundation import CoulombFriction, SideGuidance  # noqa: E402
from exudyn_models.ski import preset  # noqa: E402
from exudyn_models.snow import ElasticSnow, HypoplasticSnow  # noqa: E402

ELEMENTS = 24


def progress(message):
    print(message, file=sys.stderr, flush=True)


def sledge(snow, groove_cell=GROOVE_CELL):
    s = Sledge(preset("4.1-H"), snow, elements=ELEMENTS, friction=CoulombFriction(0.05),
               guidance=SideGuidance(100e3), groove_cell=groove_cell)
    s.settle()
    s.release(3.0)
    return s


def run(snow, duration, step, repeat=1, snow_jacobian_reuse=None, groove_cell=GROOVE_CELL, **settings):
    """Best of ``repeat`` runs (CPU time of this process; the machine is shared); states recorded every 20 ms.
    ``snow_jacobian_reuse``: the sledge's setting (SnowContactSystem), default its own; ``groove_cell`` [m]:
    the node spacing of the hypoplastic snow's memory."""
    best = None
    for _ in range(repeat):
        s = sledge(snow, groove_cell)
        if snow_jacobian_reuse is not None:
            s.snow_jacobian_reuse = snow_jacobian_reuse
        cfg = solver_settings(step, **settings)
        t0 = time.process_time()
        r = simulate(s, duration, step, settings=cfg, observe_every=max(1, int(round(0.05 / step))),
                     record_every=max(1, int(round(0.02 / step))))
        cpu = time.process_time() - t0
        best = cpu if best is None else min(best, cpu)
    cpu = best
    steps = max(r.solver_stats["steps"], 1)
    return {"rt": duration / cpu, "cost": cpu / duration, "newton": r.solver_stats["newton_iterations"] / steps,
            "jacobians": r.solver_stats["jacobians"] / steps, "heading": s.frame_state()["heading"]}


def bench_sledge():
    rows = []
    progress("sledge baseline: full Newton, tolerance 1e-8, 1 ms, 0.3 s")
    base = run(ElasticSnow(6.25e6), 0.3, 1e-3, snow_jacobian_reuse=0, modified_newton=False, newton_tolerance=1e-8,
               spectral_radius=0.8)
    rows.append(("elastic, full Newton, tol 1e-8, h = 1 ms (0.3 s)", base))
    for step, tol in ((2e-3, 1e-4), (5e-3, 1e-4), (5e-3, 1e-3), (10e-3, 1e-3)):
        progress(f"sledge elastic, modified Newton, tolerance {tol:g}, h = {step * 1e3:g} ms, 3 s")
        rows.append((f"elastic, modified Newton, tol {tol:g}, h = {step * 1e3:g} ms (3 s)",
                     run(ElasticSnow(6.25e6), 3.0, step, repeat=2, newton_tolerance=tol)))
    progress("sledge hypoplastic, h = 5 ms, 3 s")
    rows.append(("hypoplastic, modified Newton, tol 1e-3, h = 5 ms (3 s)",
                 run(HypoplasticSnow(6.25e6), 3.0, 5e-3, newton_tolerance=1e-3)))
    progress("sledge hypoplastic, h = 5 ms, 3 s, the groove's grid at 1 cm (before)")
    rows.append(("  the same hypoplastic, groove grid 1 cm (before)",
                 run(HypoplasticSnow(6.25e6), 3.0, 5e-3, groove_cell=0.01, newton_tolerance=1e-3)))
    progress("sledge elastic, tol 1e-3, h = 5 ms, 3 s, the snow's Jacobian renewed with the rest (before)")
    rows.append(("  the same elastic 5 ms, tol 1e-3, snow Jacobian never kept",
                 run(ElasticSnow(6.25e6), 3.0, 5e-3, repeat=2, snow_jacobian_reuse=0, newton_tolerance=1e-3)))
    print(f"\nSledge on two skis of {ELEMENTS} ObjectANCFBeam elements, soft snow, released at 3 m/s on 13 deg")
    print(f"{'configuration':58s} {'x real time':>11s} {'cost/baseline':>13s} {'Newton/step':>11s} "
          f"{'Jac/step':>8s} {'heading(3 s)':>12s}")
    for name, row in rows:
        heading = (f"{math.degrees(row['heading']):.3f} deg" if "3 s" in name or "never kept" in name
                   or "before" in name else "")
        print(f"{name:58s} {row['rt']:11.3f} {row['cost'] / base['cost']:13.3f} {row['newton']:11.2f} "
              f"{row['jacobians']:8.3f} {heading:>12s}")
    h2, h5, h5l, h10 = (rows[k][1]["heading"] for k in (1, 2, 3, 4))
    print(f"heading after 3 s against 2 ms: 5 ms {math.degrees(h5l - h2):+.4f} deg, 10 ms "
          f"{math.degrees(h10 - h2):+.4f} deg; Newton tolerance 1e-3 against 1e-4 (5 ms): "
          f"{math.degrees(h5l - h5):+.5f} deg (of {math.degrees(h2 - math.radians(20.0)):.2f} deg turned)")
    hypo = rows[5][1]
    for step, row, heading in (("5 ms", rows[3][1], h5l), ("10 ms", rows[4][1], h10)):
        accurate = abs(math.degrees(heading - h2)) <= 0.2
        print(f"target elastic, {step}, tol 1e-3: >= 3x real time ({row['rt']:.2f}x): "
              f"{'met' if row['rt'] >= 3.0 else 'not met'}; heading within 0.2 deg of the 2 ms run "
              f"({abs(math.degrees(heading - h2)):.3f} deg): {'met' if accurate else 'not met'}")
    print(f"target hypoplastic >= 1x real time ({hypo['rt']:.2f}x): {'met' if hypo['rt'] >= 1.0 else 'not met'}")
    coarse = rows[6][1]
    print(f"the groove's grid at {GROOVE_CELL * 1e3:g} mm: hypoplastic {hypo['rt'] / coarse['rt']:.3f}x as fast as "
          f"at 1 cm ({coarse['rt']:.3f}x real time), heading {math.degrees(hypo['heading'] - coarse['heading']):+.3f} deg")
    before = rows[7][1]
    print(f"the snow's part of the Newton matrix kept (elastic, 5 ms, tol 1e-3): {rows[3][1]['rt'] / before['rt']:.3f}x "
          f"as fast as renewed with the rest ({before['rt']:.3f}x real time), heading "
          f"{math.degrees(rows[3][1]['heading'] - before['heading']):+.5f} deg")
    return {GROOVE_CELL: hypo, 0.01: coarse}


def bench_groove(cells=(0.01, 5e-3, 2.5e-3, 1.25e-3), measured=None):
    """The hypoplastic sledge (5 ms, tol 1e-3, 3 s) on groove grids of ``cells`` [m]: speed, Newton's
    work and the heading after 3 s against the finest grid.  ``measured``: {cell: row} of ``run``
    already taken in this run with these settings (bench_sledge's), not run again."""
    print("\nHypoplastic sledge, 5 ms, tol 1e-3, 3 s, on groove grids of node spacing h")
    measured = measured or {}
    rows = []
    for cell in cells:
        if cell not in measured:
            progress(f"hypoplastic sledge, groove grid {cell * 1e3:g} mm")
        rows.append((cell, measured.get(cell) or run(HypoplasticSnow(6.25e6), 3.0, 5e-3, groove_cell=cell,
                                                     newton_tolerance=1e-3)))
    finest = rows[-1][1]["heading"]
    print(f"{'h [mm]':>7s} {'x real time':>11s} {'Newton/step':>11s} {'Jac/step':>8s} {'heading(3 s)':>12s} "
          f"{'- finest':>9s}")
    for cell, row in rows:
        print(f"{cell * 1e3:7.2f} {row['rt']:11.3f} {row['newton']:11.2f} {row['jacobians']:8.3f} "
              f"{math.degrees(row['heading']):8.3f} deg {math.degrees(row['heading'] - finest):+9.3f}")


def bench_fmu(steps=300, dt=1e-3, rounds=30):
    """The three runs advance side by side in ``rounds`` blocks of ``steps / rounds`` steps each
    (same inputs, the order rotated from block to block), timed by this process's CPU time
    (``time.process_time``: other processes on the shared machine do not count).  Ratios: the
    median over the blocks of each block's ratio (the runs of one block see the same load);
    ms/step: the fastest block."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    from fmu_wrappers.build import build_fmu
    from fmu_wrappers.ski import SkiComponent

    params = dict(elements=ELEMENTS, max_internal_step=1e-3)

    def component():
        c = SkiComponent()
        for k, v in params.items():
            c.set(k, v)
        c.initialize()
        return c

    def load(k):
        return 800.0 + 50.0 * math.sin(k * dt)

    direct_c, comp = component(), component()
    model, stepper = direct_c.model, direct_c.stepper
    SkiComponent.reuse_jacobian = False
    renew_c = component()
    SkiComponent.reuse_jacobian = True

    def run_direct(ks):
        for k in ks:
            model.set_loads(load(k), 0.0, 0.0)
            stepper.step(dt)

    def run_renewing(ks):
        for k in ks:
            renew_c.model.set_loads(load(k), 0.0, 0.0)
            renew_c.stepper.step(dt)

    def run_component(ks):
        for k in ks:
            comp.set("binding_force_normal", load(k))
            comp.step(comp.time, dt)
            comp.get("binding_displacement")

    block = steps // rounds
    times = {"direct": [], "renewing": [], "component": [], "fmu": []}
    progress(f"ski FMU overhead: direct stepper (Jacobian kept, renewed), component and FMU (FMI 2.0, fmpy), "
             f"{rounds} blocks")
    with tempfile.TemporaryDirectory() as tmp:
        path = build_fmu("ski", tmp)
        md = read_model_description(str(path))
        vr = {v.name: v.valueReference for v in md.modelVariables}
        folder = extract(str(path))
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier,
                        instanceName="ski")
        fmu.instantiate()
        fmu.setInteger([vr["elements"]], [ELEMENTS])
        fmu.setReal([vr["max_internal_step"]], [1e-3])
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        outs = [vr[n] for n in ("binding_displacement", "binding_velocity", "turn_radius")]
        force = [vr["binding_force_normal"]]

        def run_fmu(ks):
            for k in ks:
                fmu.setReal(force, [load(k)])
                fmu.doStep(currentCommunicationPoint=k * dt, communicationStepSize=dt)
                fmu.getReal(outs)

        runs = [("direct", run_direct), ("renewing", run_renewing), ("component", run_component), ("fmu", run_fmu)]
        for r in range(rounds):
            ks = range(r * block, (r + 1) * block)
            for name, fn in runs[r % 4:] + runs[:r % 4]:
                t0 = time.process_time()
                fn(ks)
                times[name].append((time.process_time() - t0) / block)
        fmu.terminate()
        fmu.freeInstance()

    def ratio(a, b):
        return statistics.median(x / y for x, y in zip(times[a], times[b]))

    print(f"\nSki FMU ({ELEMENTS} elements, elastic snow) at a {dt * 1e3:g} ms communication step, "
          f"{rounds} blocks of {block} steps (CPU time)")
    print(f"{'':44s} {'ms/step':>8s} {'ratio':>7s}")
    for name, label in (("direct", "direct ExudynStepper.step (baseline)"),
                        ("renewing", "direct, Jacobian renewed every step (before)"),
                        ("component", "SkiComponent.step (+ outputs)"),
                        ("fmu", "FMU FMI 2.0 via fmpy (set, doStep, get)")):
        print(f"{label:44s} {min(times[name]) * 1e3:8.3f} {ratio(name, 'direct'):7.3f}")
    overhead = 100 * (ratio("fmu", "direct") - 1)
    print(f"FMU overhead: {overhead:.1f} % against direct stepping "
          f"({100 * (ratio('fmu', 'component') - 1):.1f} % against the component: the FMI layer alone); "
          f"target <= 5 %: {'met' if overhead <= 5.0 else 'not met'}")


def bench_cosim(stop=0.3):
    """The coupled turn (``fmu_wrappers.turn.run_turn``, the defaults of ``skisnow cosim``) with the
    flexible ski FMU, constant extrapolation: the binding loads to the ski (leg "skier") at 1 and
    5 ms, the leg in the ski's step (leg "ski", the default) at 5 and 10 ms with the ski's internal
    step at its default (2 ms) and equal to H.  CPU time of this process (the FMUs run in it) per
    simulated second: of the whole run, and of the stepping alone (between the master's first and
    last progress reports, at 10 % and 100 % of the run: without the start, where both FMUs start
    and the ski is settled twice)."""
    import re

    from fmu_wrappers.build import build_fmu
    from fmu_wrappers.master import MasterError
    from fmu_wrappers.turn import run_turn

    print(f"\nCoupled turn, skier FMU + flexible ski FMU (16 elements, elastic snow), {stop:g} s, "
          "constant extrapolation")
    cases = (("skier", 1e-3, None), ("skier", 5e-3, None), ("ski", 5e-3, None), ("ski", 5e-3, 5e-3),
             ("ski", 1e-2, 1e-2))
    stepping = {}
    with tempfile.TemporaryDirectory() as tmp:
        skier, ski = build_fmu("skier", tmp), build_fmu("ski", tmp)
        for leg, step, internal in cases:
            label = (f"leg in the {leg}, H = {step * 1e3:g} ms, ski's internal step "
                     f"{'2 (default)' if internal is None else f'{internal * 1e3:g}'} ms")
            progress(f"coupled turn, {label}")
            stamps = []

            def stamp(message):
                found = re.search(r"t = (\S+) /", message)
                if found:
                    stamps.append((float(found[1]), time.process_time()))
            t0 = time.process_time()
            try:
                result = run_turn(str(skier), str(ski), stop_time=stop, step=step, extrapolation="constant",
                                  leg=leg, ski_parameters={} if internal is None else {"max_internal_step": internal},
                                  progress=stamp).result
            except MasterError as exc:
                print(f"{label}: fails ({str(exc)[:110]}...)")
                continue
            cpu = time.process_time() - t0
            (t_a, cpu_a), (t_b, cpu_b) = stamps[0], stamps[-1]
            stepping[(leg, step, internal)] = rate = (t_b - t_a) / (cpu_b - cpu_a)
            print(f"{label}: {stop / cpu:.3f}x real time with the start, {rate:.3f}x the stepping alone "
                  f"({len(result.rejected)} rejected steps)")
    fast = [rt for (_, step, _), rt in stepping.items() if step >= 5e-3]
    best = max(fast, default=0.0)
    print(f"target coupled turn >= 1x real time at H >= 5 ms (stepping alone): {'met' if best >= 1.0 else 'not met'}"
          f" (best {best:.3f}x)")


if __name__ == "__main__":
    if "--fmu-only" not in sys.argv:
        bench_groove(measured=bench_sledge())
    bench_fmu()
    bench_cosim()
