"""``skisnow turn`` and ``skisnow tables``: the quasi-static carved turn of Sec. 5.2."""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

from ..output import check_claim, check_file, check_folder, claim_outputs, output_folder
from exudyn_models.turn.knobs import ELEMENTS, MASS, SHEAR_LIMIT, SLOPE_DEG, SPEED, TRAVERSE_DEG

from . import add_parents_argument, say
from .knob_options import add_knob_argument, check_knob_argument
from .snow_options import add_snow_arguments, snow_from_arguments


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "turn", help="one quasi-static carved turn (Mössner, Sec. 5.2): radius, loads, pressure",
        description="Solve the carved turn of a ski at a speed, slope and traverse angle; print the "
                    "Tab. 5.2/5.3 row and write the pressure map, edge pressure, projected edge and "
                    "contact area (Fig. 5.8-5.13).")
    p.add_argument("--ski", default="A", help="preset (A, B, 4.1-V, ...) or a ski CSV with the ski_load columns")
    add_knob_argument(p, SPEED)
    add_knob_argument(p, TRAVERSE_DEG, "--traverse")
    add_knob_argument(p, SLOPE_DEG, "--slope")
    add_knob_argument(p, MASS)
    add_snow_arguments(p, memoryless=True, law_help="snow law (the quasi-static turn loads the snow once: "
                                                    "laws without memory)")
    p.add_argument("--snow-law", help="a snow-law JSON file (e.g. from 'skisnow material snowtest --law-json'); "
                                      "replaces --snow and --snow-<constant>")
    add_knob_argument(p, SHEAR_LIMIT, "--shear-limit", default=None, note="not checked")
    p.add_argument("--model", choices=("exudyn", "seed"), default="exudyn",
                   help="exudyn: geometrically exact ANCF beam (default); 'seed': the thesis's model (Mössner), linear beam theory")
    add_knob_argument(p, ELEMENTS)
    p.add_argument("--no-refine", action="store_true",
                   help="solve on --elements only (no doubling; the discretization error is not estimated)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout instead of the table row")
    p.add_argument("--output", help="folder for the figures (default skisnow-output/turn)")
    p.add_argument("--no-plots", action="store_true", help="write no figures")
    p.add_argument("--overwrite", action="store_true", help="replace files skisnow did not write")
    add_parents_argument(p)
    p.set_defaults(func=run_turn)

    t = subparsers.add_parser(
        "tables", help="regenerate Mössner's Tab. 5.2-5.4 beside the printed values",
        description="Solve every load case of Tab. 5.2-5.4 (skis A and B, 9 and 10 m/s, beta = 45, 90, "
                    "135 deg and schussing, m = 80 kg, slope 20 deg, k = 6.25e6 N/m^3) and print them "
                    "beside Mössner's values with the differences.")
    t.add_argument("--model", choices=("exudyn", "seed", "both"), default="exudyn",
                   help="which ski model to solve (default exudyn; 'seed', the thesis's model (Mössner), takes about a minute)")
    t.add_argument("--no-refine", action="store_true",
                   help="exudyn model on 32 elements only (no doubling until converged)")
    t.add_argument("--json", help="write all cells as JSON to this file")
    t.add_argument("--overwrite", action="store_true", help="replace an existing JSON file")
    add_parents_argument(t)
    t.set_defaults(func=run_tables)


def _ski(spec: str):
    from exudyn_models.ski import PRESETS, Ski, preset

    path = Path(spec)
    if spec not in PRESETS and spec.upper() not in PRESETS and (path.suffix.lower() == ".csv" or path.exists()):
        return Ski.from_csv(path)
    return preset(spec)


FIGURES = ["pressure_map.png", "edge_pressure.png", "projected_edge.png", "contact_area.png"]


def _check_arguments(args) -> None:
    """Every option's declared range and the output folder, before the solve."""
    kmh = args.speed / 3.6
    check_knob_argument(SPEED, args.speed, "--speed",
                        f" (in km/h? {args.speed:g} km/h = {kmh:.3g} m/s)" if SPEED.check(kmh) is None else "")
    check_knob_argument(MASS, args.mass, "--mass", " (in grams? give kilograms)" if args.mass > MASS.upper else "")
    check_knob_argument(SLOPE_DEG, args.slope_deg, "--slope")
    check_knob_argument(TRAVERSE_DEG, args.traverse_deg, "--traverse")
    if not args.snow_law:
        snow_from_arguments(args)             # the constants' declared ranges, before the solve
    else:
        given = [f"--snow-{c.replace('_', '-')}" for c in args.snow_constant_names
                 if getattr(args, f"snow_{c}") is not None]
        if given:
            raise ValueError(f"--snow-law {args.snow_law} replaces {', '.join(given)}: give one or the other")
    if args.shear_limit is not None:
        check_knob_argument(SHEAR_LIMIT, args.shear_limit, "--shear-limit", default=None)
    check_knob_argument(ELEMENTS, args.elements, "--elements")
    if not args.no_plots:
        folder = check_folder(args.output or Path("skisnow-output") / "turn", "--output",
                              parents=args.parents or not args.output)
        check_claim(folder, FIGURES, overwrite=args.overwrite)


def _conditions(args):
    from exudyn_models.turn import TurnConditions

    traverse = None if args.traverse_deg == 0 else args.traverse_deg
    return TurnConditions.from_degrees(args.mass, args.speed, args.slope_deg, traverse)


def run_turn(args) -> int:
    from analysis.howe import NoCarvedTurnError, turn_radius_hard, turn_radius_soft
    from exudyn_models.snow import ShearLimit, snow_law_from_file
    from exudyn_models.solvers import ConvergenceError
    from exudyn_models.turn import CarvedTurnSolver

    _check_arguments(args)
    ski = _ski(args.ski)
    snow = snow_law_from_file(args.snow_law) if args.snow_law else snow_from_arguments(args)
    shear = ShearLimit(args.shear_limit) if args.shear_limit is not None else None
    conditions = _conditions(args)
    started = time.perf_counter()
    solver = CarvedTurnSolver(ski, snow, model=args.model, elements=args.elements, shear_limit=shear,
                              refine=not args.no_refine,
                              progress=None if args.json else say)
    try:
        turn = solver.solve(conditions)
    except (NoCarvedTurnError, ConvergenceError) as exc:
        if args.json:
            print(json.dumps({"converged": False, "reason": str(exc)}))
        else:
            print(f"skisnow: no carved turn: {exc}", file=sys.stderr)
        return 1
    out = turn.to_dict()
    out.update(ski=ski.name, model=args.model, snow=snow.describe(), seconds=time.perf_counter() - started)
    if not args.snow_law:
        out.update({f"snow_{name}": value for name, value in snow.parameters().items()})
    if conditions.traverse is not None:
        R, D = ski.sidecut_radius, ski.sidecut_depth
        out["r_hard"] = float(turn_radius_hard(R, turn.edge_angle))
        out["r_soft"] = float(turn_radius_soft(R, D, turn.running.penetration_depth(), turn.edge_angle))
    if not args.no_plots:
        out["figures"] = [str(p) for p in _figures(turn, ski.name, args)]
    if args.json:
        print(json.dumps(out, allow_nan=False, default=lambda v: None))
        return 0
    print(_row(out))
    if "figures" in out:
        print("figures: " + ", ".join(out["figures"]))
    return 0


def _row(d: dict) -> str:
    beta = "schuss" if d["traverse_deg"] is None else f"beta = {d['traverse_deg']:g} deg"
    lines = [f"ski {d['ski']}, v = {d['speed']:g} m/s, {beta}, slope {d['slope_deg']:g} deg, m = {d['mass']:g} kg, "
             f"snow {d['snow']} ({d['model']} model)"]
    lines.append(f"  L = {d['L']:.0f} N   Fz = T = {d['Fz']:.0f} N   Mx = {d['Mx']:.2f} N m   "
                 f"phi = {d['phi_deg']:.2f} deg   r = " + ("inf" if d["r"] is None else f"{d['r']:.2f} m"))
    if d["traverse_deg"] is not None:
        lines.append(f"  r_seq = {d['r_seq']:.2f} m   r_hard = {d['r_hard']:.2f} m   r_soft = {d['r_soft']:.2f} m"
                     f"   (penetration depth e = {1e3 * d['penetration_depth']:.1f} mm)")
    lines.append(f"  contact ratio {d['contact_ratio']:.3f}   max pressure {d['max_pressure'] / 1e3:.0f} kPa "
                 f"at x = {d['max_pressure_x']:.2f} m   max penetration {1e3 * d['max_penetration']:.1f} mm")
    if d.get("elements"):
        e = d.get("discretization_error")
        if e and "r" in e:
            state = "converged" if d["mesh_converged"] else "NOT converged to 0.5 % on doubling"
            lines.append(f"  mesh {d['elements']} elements, {state}: change on doubling from {e['coarse_elements']}: "
                         f"r {100 * e['r']:.2f} %, Mx {100 * e['Mx']:.2f} %, phi {100 * e['phi']:.2f} % "
                         "(estimated discretization error)")
        if e and "failure" in e:
            lines.append(f"  mesh refinement stopped: {e['failure']}")
        if not e:
            lines.append(f"  mesh {d['elements']} elements (not refined: discretization error not estimated)")
    k = d.get("conditioning")
    if k and "failure" in k:
        lines.append(f"  {k['failure']}")
    elif k:
        verdict = (f"SENSITIVE (amplification 1/(1 - s) = {k['amplification']:.1f} >= {k['threshold']:g})"
                   if k["sensitive"] else f"well conditioned (amplification {k['amplification']:.2f})")
        lines.append(f"  radius {verdict}: 1 % in the snow stiffness moves r by {k['elasticity_stiffness']:+.2f} %, "
                     f"1 % in the speed by {k['elasticity_speed']:+.2f} %, 1 % in the mass by "
                     f"{k['elasticity_mass']:+.2f} %")
    if "exceeds_shear_limit" in d:
        verdict = "EXCEEDS it: the carve breaks out (skidding)" if d["exceeds_shear_limit"] else "holds"
        lines.append(f"  shear limit {d['shear_limit'] / 1e3:.0f} kPa: {verdict}")
    return "\n".join(lines)


def _figures(turn, ski_name: str, args):
    from exudyn_models.turn import figures

    folder = output_folder(args.output, "turn", parents=args.parents)
    paths = claim_outputs(folder, FIGURES, overwrite=args.overwrite)
    s = turn.running
    label = "schuss" if turn.conditions.traverse is None else f"beta {math.degrees(turn.conditions.traverse):g} deg"
    figures.pressure_map(s, paths[0], f"ski {ski_name}, {label}: pressure, max {s.max_pressure / 1e3:.0f} kPa")
    figures.edge_pressure([s], [label], paths[1])
    figures.projected_edge([s], [label], paths[2])
    figures.contact_area([s], [label], paths[3])
    return paths


def run_tables(args) -> int:
    from exudyn_models.turn.seed_tables import reproduce_tables

    models = ("exudyn", "seed") if args.model == "both" else (args.model,)
    if args.json:
        check_file(args.json, "--json", parents=args.parents, overwrite=args.overwrite)
    report = {}
    for model in models:
        result = reproduce_tables(model, progress=say, refine=not args.no_refine)
        report[model] = result.to_dict()
        print(result.format())
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)   # checked above (--parents)
        Path(args.json).write_text(json.dumps(report, indent=2, default=lambda v: None) + "\n", encoding="utf-8")
    return 0
