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

from ..output import check_folder
from . import add_parents_argument, say
from .snow_options import add_snow_arguments, snow_from_arguments

SUMMARY = "sledge-summary.json"
DEFAULT_OUT = "skisnow-output/sledge"
OUTPUTS = ("sledge.png", "sledge.csv", SUMMARY)


def register(subparsers) -> None:
    p = subparsers.add_parser("sledge", help="release the sledge on two flexible skis on a slope and plot its track")
    p.add_argument("--ski", default="4.1-H", help="ski preset (default 4.1-H, Head Cyber Space of Tab. 4.1)")
    add_snow_arguments(p)
    p.add_argument("--p-ult", type=float, default=100e3, help="ultimate shear pressure of the snow [Pa]")
    p.add_argument("--friction", type=float, default=0.05, help="snow friction coefficient")
    p.add_argument("--edge-deg", type=float, default=None,
                   help="edge angle of both skis [deg], above 0 and below 90 (default: the thesis's sledge, "
                        "Mössner Sec. 4.3.1)")
    p.add_argument("--slope-deg", type=float, default=13.0, help="slope inclination [deg]")
    p.add_argument("--heading-deg", type=float, default=20.0, help="track angle at the release [deg] (0: traverse)")
    p.add_argument("--speed", type=float, default=3.0, help="speed at the release [m/s]")
    p.add_argument("--mass", type=float, default=75.0, help="sledge mass with skis [kg]")
    p.add_argument("--time", type=float, default=3.0, help="simulated time [s]")
    p.add_argument("--step", type=float, default=5e-3, help="time step [s]")
    p.add_argument("--elements", type=int, default=24, help="ANCF elements per ski")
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
    from exudyn_models.dynamics.sledge import EDGE_ANGLE
    from exudyn_models.foundation import CoulombFriction, SideGuidance
    from exudyn_models.ski import preset

    for name in ("p_ult", "mass", "time", "step"):
        _positive(name.replace("_", "-"), getattr(args, name))
    edge = EDGE_ANGLE.default if args.edge_deg is None else math.radians(args.edge_deg)
    if EDGE_ANGLE.check(edge):
        raise ValueError(f"--edge-deg must lie in ({math.degrees(EDGE_ANGLE.lower):g}, "
                         f"{math.degrees(EDGE_ANGLE.upper):g}), got {args.edge_deg:g} ({EDGE_ANGLE.reference})")
    snow = snow_from_arguments(args)
    if not 0 <= args.slope_deg < 60:
        raise ValueError(f"--slope-deg must lie in [0, 60), got {args.slope_deg}")
    if args.speed < 0 or args.friction < 0:
        raise ValueError("--speed and --friction must be >= 0")
    out = check_folder(args.out, "--out", parents=args.parents or args.out == DEFAULT_OUT)
    clash = [n for n in OUTPUTS if (out / n).exists()]
    if clash and not (out / SUMMARY).is_file() and not args.overwrite:
        raise FileExistsError(f"{out} already holds {', '.join(clash)} not written by 'skisnow sledge'; "
                              f"choose another --out or pass --overwrite")
    sledge = Sledge(preset(args.ski), snow, mass=args.mass, edge_angle=edge,
                    slope=math.radians(args.slope_deg), heading=math.radians(args.heading_deg),
                    elements=args.elements, friction=CoulombFriction(args.friction) if args.friction else None,
                    guidance=SideGuidance(args.p_ult))
    print(f"settling the sledge ({args.elements} elements per ski, {snow.describe()})", file=sys.stderr)
    try:
        sledge.settle()
        sledge.release(args.speed)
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
