"""``skisnow sledge``: the thesis's sledge on two flexible skis, released on a slope (Sec. 4.3.1, abstract 6.7).

Writes ``sledge.png`` (track, turn radius along it against Howe's r_H,
sideslip and speed, penetration), ``sledge.csv`` (every observation over
time) and ``sledge-summary.json`` (start and end radii, assumptions) into the
output folder.  Degrees only here, at the edge.
"""
from __future__ import annotations

import json
import math
import sys

from exudyn_models.dynamics import knobs as K

from ..output import check_folder
from . import add_parents_argument, say
from .knob_options import add_knob_argument, check_knob_argument
from .snow_options import add_snow_arguments, snow_from_arguments

SUMMARY = "sledge-summary.json"
DEFAULT_OUT = "skisnow-output/sledge"
OUTPUTS = ("sledge.png", "sledge.csv", SUMMARY)

#: the options made from the declarations of exudyn_models/dynamics/knobs.py: (knob at the user's edge, flag)
KNOB_OPTIONS = ((K.P_ULT, "--p-ult"), (K.FRICTION, "--friction"), (K.EDGE_ANGLE.in_degrees(), "--edge-deg"),
                (K.SLOPE_ANGLE.in_degrees(), "--slope-deg"), (K.INITIAL_TRACK_ANGLE.in_degrees(), "--heading-deg"),
                (K.INITIAL_SPEED, "--speed"), (K.MASS, "--mass"), (K.TRACK_WIDTH, "--track-width"),
                (K.COM_HEIGHT, "--com-height"), (K.SLEDGE_ELEMENTS, "--elements"))


def register(subparsers) -> None:
    p = subparsers.add_parser("sledge", help="release the sledge on two flexible skis on a slope and plot its track")
    p.add_argument("--ski", default="4.1-H", help="ski preset (default 4.1-H, Head Cyber Space of Tab. 4.1)")
    add_snow_arguments(p)
    for knob, flag in KNOB_OPTIONS:
        add_knob_argument(p, knob, flag)
    p.add_argument("--time", type=float, default=3.0, help="simulated time [s]")
    p.add_argument("--step", type=float, default=5e-3, help="time step [s]")
    p.add_argument("--out", default=DEFAULT_OUT, help=f"output folder (default {DEFAULT_OUT})")
    p.add_argument("--overwrite", action="store_true", help="replace files that skisnow did not write")
    add_parents_argument(p)
    p.set_defaults(func=run)


def _positive(name: str, value: float) -> None:
    if not (value > 0 and math.isfinite(value)):
        raise ValueError(f"--{name} must be a positive number, got {value!r}")


def run(args) -> int:
    import numpy as np

    from exudyn_models.dynamics import SettlingError, SimulationError, Sledge, simulate
    from exudyn_models.dynamics.plots import key_figures, plot_sledge, sledge_table
    from exudyn_models.foundation import CoulombFriction, SideGuidance
    from exudyn_models.ski import preset

    for name in ("time", "step"):
        _positive(name, getattr(args, name))
    for knob, flag in KNOB_OPTIONS:
        check_knob_argument(knob, getattr(args, knob.name), flag)
    snow = snow_from_arguments(args)
    out = check_folder(args.out, "--out", parents=args.parents or args.out == DEFAULT_OUT)
    clash = [n for n in OUTPUTS if (out / n).exists()]
    if clash and not (out / SUMMARY).is_file() and not args.overwrite:
        raise FileExistsError(f"{out} already holds {', '.join(clash)} not written by 'skisnow sledge'; "
                              f"choose another --out or pass --overwrite")
    sledge = Sledge(preset(args.ski), snow, mass=args.mass, edge_angle=math.radians(args.edge_angle_deg),
                    slope=math.radians(args.slope_angle_deg), heading=math.radians(args.initial_track_angle_deg),
                    track_width=args.track_width, com_height=args.com_height, elements=args.elements,
                    friction=CoulombFriction(args.friction) if args.friction else None,
                    guidance=SideGuidance(args.p_ult) if args.p_ult else None)
    print(f"settling the sledge ({args.elements} elements per ski, {snow.describe()})", file=sys.stderr)
    try:
        sledge.settle()
        sledge.release(args.initial_speed)
        result = simulate(sledge, args.time, args.step, observe_every=max(1, int(round(0.01 / args.step))),
                          progress=say)
    except (SettlingError, SimulationError) as exc:
        print(f"skisnow: error: {exc}", file=sys.stderr)
        return 1
    out.mkdir(parents=True, exist_ok=True)
    plot_sledge(result, sledge, out / "sledge.png")
    header, table = sledge_table(result)
    np.savetxt(out / "sledge.csv", table, delimiter=",", header=",".join(header), comments="")
    info = key_figures(result, sledge)
    (out / SUMMARY).write_text(json.dumps(info, indent=2))
    print(f"outer track radius {info['outer_track_radius_first_third_m']:.2f} m at the start, "
          f"{info['outer_track_radius_last_third_m']:.2f} m at the end (Howe r_H = {info['howe_radius_m']:.2f} m); "
          f"sideslip {info['final_sideslip_deg']:.1f} deg")
    print(f"wrote {out / 'sledge.png'}, {out / 'sledge.csv'}, {out / SUMMARY}")
    return 0
