"""``skisnow fmu build OUT_DIR`` writes the FMUs; ``skisnow fmu check FMU`` says whether this machine can
run one (and what is missing; exit code 2 if it cannot); ``skisnow cosim`` runs the coupled skier-ski turn.

``skisnow cosim`` couples the skier FMU with a ski FMU (``--ski``; default:
the stand-in ``SkisnowMassSpring`` with the preset ``rigid_ski_on_snow``),
writes ``turn.png``, ``turn.csv`` and ``cosim-summary.json`` into the output
folder, and with ``--study`` also the master's convergence study on the
two-mass oscillator (``convergence.png``, ``convergence.txt``).
"""
from __future__ import annotations

import json
import math
import sys
import tempfile
from pathlib import Path

from exudyn_models.turn.knobs import SLOPE_DEG as TURN_SLOPE_DEG
from fmu_wrappers import skier_knobs as SKIER

from . import add_parents_argument
from .knob_options import add_knob_argument, check_knob_argument

# the skier's angles at the command line in degrees; the slope of the thesis's turns (Sec. 5.3) by default
SLOPE_DEG = SKIER.SLOPE_ANGLE.in_degrees(default=TURN_SLOPE_DEG.default)
ANGULATION_DEG = SKIER.ANGULATION.in_degrees()

SUMMARY = "cosim-summary.json"
DEFAULT_COSIM_OUT = "skisnow-output/cosim"


def register(subparsers) -> None:
    fmu = subparsers.add_parser("fmu", help="build skisnow's FMI co-simulation FMUs")
    fmu_sub = fmu.add_subparsers(dest="fmu_command", metavar="COMMAND")
    build = fmu_sub.add_parser("build", help="write the .fmu files into OUT_DIR")
    build.add_argument("out_dir", metavar="OUT_DIR", help="folder for the .fmu files")
    build.add_argument("--fmi", type=int, nargs="+", default=[2], choices=[2, 3],
                       help="FMI version(s) to build (default: 2)")
    build.add_argument("--only", nargs="+", metavar="NAME", help="build only these FMUs (see 'skisnow fmu list')")
    build.add_argument("--overwrite", action="store_true", help="replace files that skisnow did not write")
    build.add_argument("--no-bundle", action="store_true",
                       help="do not bundle the skisnow packages (the importing Python must have skisnow)")
    build.add_argument("--no-c-layer", action="store_true",
                       help="do not compile the C layer that lets hosts without Python (C/C++ simulators) run the "
                            "FMUs; they then run only in Python-based hosts such as fmpy (docs/fmu.md)")
    add_parents_argument(build)
    build.set_defaults(func=run_build)
    check = fmu_sub.add_parser("check", help="can this machine run FMU? names the Python and packages it needs "
                                             "and what is missing (exit code 2 if it cannot run)")
    check.add_argument("fmu", metavar="FMU", help="a .fmu file built by 'skisnow fmu build'")
    check.set_defaults(func=run_check)
    listing = fmu_sub.add_parser("list", help="list the FMUs skisnow can build")
    listing.set_defaults(func=run_list)
    fmu.set_defaults(func=lambda args: (fmu.print_help(), 2)[1])

    cosim = subparsers.add_parser("cosim", help="co-simulate the skier FMU with a ski FMU through a turn")
    cosim.add_argument("--ski", metavar="FMU", help="ski FMU (default: the stand-in rigid ski on snow)")
    cosim.add_argument("--skier", metavar="FMU", help="skier FMU (default: skisnow's SkisnowSkier)")
    cosim.add_argument("--step", type=float, default=1e-3, help="communication step [s] (default 0.001)")
    cosim.add_argument("--stop-time", type=float, help="end time [s] (default: half a turn, pi r / v)")
    cosim.add_argument("--extrapolation", choices=["constant", "linear"], default="linear")
    cosim.add_argument("--iterations", type=int, default=0, help="extra Gauss-Seidel sweeps per step")
    cosim.add_argument("--acceleration", choices=["none", "iqn-ils"], default="none",
                       help="how iterated sweeps update the coupling values: none (the latest outputs) or "
                            "iqn-ils (interface quasi-Newton; for stiff couplings at larger --step)")
    cosim.add_argument("--leg", choices=["auto", "skier", "ski"], default="auto",
                       help="where the skier's leg spring and damper are evaluated: skier (binding loads go "
                            "to the ski), ski (in the ski's step: stable at --step 5e-3 and more; needs a ski "
                            "FMU with the drive 'leg', as SkisnowSki) or auto (ski where the ski FMU can; "
                            "docs/fmu.md, 'The coupled turn')")
    add_knob_argument(cosim, SKIER.SPEED, note="0 needs --stop-time")
    add_knob_argument(cosim, SKIER.TURN_RADIUS)
    add_knob_argument(cosim, SLOPE_DEG, "--slope-deg")
    add_knob_argument(cosim, SKIER.MASS)
    add_knob_argument(cosim, ANGULATION_DEG, "--angulation-deg")
    cosim.add_argument("--study", action="store_true",
                       help="also run the master's convergence study on the two-mass oscillator")
    cosim.add_argument("--out", default=DEFAULT_COSIM_OUT, help=f"output folder (default {DEFAULT_COSIM_OUT})")
    cosim.add_argument("--overwrite", action="store_true", help="replace files that skisnow did not write")
    add_parents_argument(cosim)
    cosim.set_defaults(func=run_cosim)


def _progress(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def run_list(args) -> int:
    from fmu_wrappers.catalog import CATALOG
    for spec in CATALOG.values():
        print(f"{spec.name:12s} {spec.identifier}.fmu  ({spec.component}; needs {', '.join(spec.runtime)})")
    return 0


def run_build(args) -> int:
    from fmu_wrappers.build import build_all

    from ..output import check_folder

    check_folder(args.out_dir, "OUT_DIR", parents=args.parents)
    paths = build_all(args.out_dir, names=args.only, fmi_versions=tuple(args.fmi), overwrite=args.overwrite,
                      bundle=not args.no_bundle, progress=_progress, c_layer=not args.no_c_layer)
    for path in paths:
        print(path)
    return 0


def run_check(args) -> int:
    from fmu_wrappers.runtime_check import check_fmu
    result = check_fmu(args.fmu)
    print(result.report())
    return 0 if result.can_run else 2


def _check_positive(name: str, value: float) -> None:
    if not (value > 0 and math.isfinite(value)):
        raise ValueError(f"--{name} must be a positive number, got {value!r}")


def _prepare_out(out: Path, names: list[str], overwrite: bool) -> None:
    """Refuse to overwrite files skisnow did not write (no summary of ours in the folder)."""
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(f"output folder {out} is a file")
    ours = (out / SUMMARY).is_file()
    clash = [n for n in names if (out / n).exists()]
    if clash and not ours and not overwrite:
        raise FileExistsError(f"{out} already holds {', '.join(clash)} not written by 'skisnow cosim'; "
                              f"choose another --out or pass --overwrite")
    out.mkdir(parents=True, exist_ok=True)


def run_cosim(args) -> int:
    import numpy as np
    from fmu_wrappers.build import build_fmu
    from fmu_wrappers.master import MasterError
    from fmu_wrappers.turn import plot_turn, run_turn

    _check_positive("step", args.step)
    for knob, flag in ((SKIER.SPEED, "--speed"), (SKIER.TURN_RADIUS, "--turn-radius"),
                       (SLOPE_DEG, "--slope-deg"), (SKIER.MASS, "--mass"), (ANGULATION_DEG, "--angulation-deg")):
        check_knob_argument(knob, getattr(args, knob.name), flag)
    if args.stop_time is not None:
        _check_positive("stop-time", args.stop_time)
    elif args.speed == 0:
        raise ValueError("--speed 0: the skier does not move, so half a turn never ends; give --stop-time")
    if args.iterations < 0:
        raise ValueError(f"--iterations must be >= 0, got {args.iterations}")
    for flag, path in (("--ski", args.ski), ("--skier", args.skier)):
        if path and not Path(path).is_file():
            raise FileNotFoundError(f"{flag}: no such FMU file: {path}")
    from ..output import check_folder

    out = check_folder(args.out, "--out", parents=args.parents or args.out == DEFAULT_COSIM_OUT)
    names = ["turn.png", "turn.csv", SUMMARY] + (["convergence.png", "convergence.txt"] if args.study else [])
    _prepare_out(out, names, args.overwrite)

    with tempfile.TemporaryDirectory(prefix="skisnow_cosim_") as tmp:
        skier = args.skier or str(build_fmu("skier", tmp))
        ski = args.ski or str(build_fmu("mass_spring", tmp))
        _progress(f"coupling {Path(skier).name} with {Path(ski).name}")
        try:
            run = run_turn(skier, ski, stop_time=args.stop_time, step=args.step,
                           extrapolation=args.extrapolation, iterations=args.iterations,
                           acceleration=args.acceleration, speed=args.speed,
                           turn_radius=args.turn_radius, leg=args.leg,
                           skier_parameters=dict(mass=args.mass, slope_angle=math.radians(args.slope_angle_deg),
                                                 angulation=math.radians(args.angulation_deg)),
                           progress=_progress)
        except MasterError as exc:
            print(f"skisnow: error: the co-simulation stopped, nothing written: {exc}.  A smaller --step, "
                  "--leg ski (a ski FMU with the drive 'leg'), or --iterations 3 --acceleration iqn-ils, may "
                  "let it go on (docs/fmu.md, 'Ski contract' and 'The coupled turn')", file=sys.stderr)
            return 1
        result = run.result
        plot_turn(run, out / "turn.png")
        names_out = list(result.values)
        table = np.column_stack([result.time] + [result.values[n] for n in names_out])
        np.savetxt(out / "turn.csv", table, delimiter=",", header=",".join(["time"] + names_out), comments="",
                   fmt="%.17g")       # exact for Real, plain digits for Integer and Boolean (1/0)
        summary = {"skier_fmu": skier if args.skier else "SkisnowSkier (built)",
                   "ski_fmu": ski if args.ski else "SkisnowMassSpring, preset rigid_ski_on_snow (built)",
                   "interface": run.interface, "connections": [c.label for c in run.connections],
                   "steps": int(result.time.size - 1), "stop_time": float(result.time[-1]),
                   "extrapolation": result.extrapolation, "sweeps": int(result.sweeps.sum()),
                   "rejected_steps": len(result.rejected), "stop_reason": result.stop_reason,
                   "terminated_by": [{"slave": e.slave, "time": e.time, "message": e.message}
                                     for e in result.terminated],
                   "coupling_defect": result.coupling_report(),
                   "final": {k: float(v[-1]) for k, v in result.values.items()}}
        if args.study:
            from fmu_wrappers.convergence import convergence_study
            study = convergence_study(str(build_fmu("mass_spring", Path(tmp) / "study")), progress=_progress)
            study.plot(out / "convergence.png")
            (out / "convergence.txt").write_text(
                "Two-mass oscillator split across two FMUs, max error against the closed form [m]\n"
                + study.table() + "\n")
            summary["convergence_orders"] = {k: [float(x) for x in v] for k, v in study.orders().items()}
        (out / SUMMARY).write_text(json.dumps(summary, indent=2))
    print(result.summary())
    print(f"wrote {out / 'turn.png'}, {out / 'turn.csv'}, {out / SUMMARY}"
          + (f", {out / 'convergence.png'}, {out / 'convergence.txt'}" if args.study else ""))
    return 0
