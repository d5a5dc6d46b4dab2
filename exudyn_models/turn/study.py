"""The carved turn as a study model for ``skisnow sweep`` (analysis.studies).

One point is one quasi-static carved turn (Sec. 5.2) of a ski design on a snow
in a skiing situation.  Design parameters: the ski (preset), its sidecut radius
(skis A and B of Tab. 5.1 are rebuilt with another waist), EI and GJ scale
factors, camber and binding position (skis A and B), the snow (``snow_law``, one
of the registered laws without memory, and a ``snow_<constant>`` parameter per
constant those laws declare: ``snow_k`` is the hardness k of Eq. 5.6) and its
ultimate shear pressure, speed, mass, slope and traverse angle (0: schussing;
these conditions, the mesh and their ranges are the declarations of
:mod:`.knobs`, which ``skisnow turn`` reads too).  A point
whose turn has no carved solution, or does not converge, is returned with
``converged = False`` and the reason.

The mesh is refined by doubling from ``elements`` until r, Mx and phi change by
at most 0.5 % (``refine = "yes"``, the default; the mesh used and the change on
the last doubling are outputs); ``refine = "no"`` solves on ``elements`` only.

The built model is cached per process (per ski design and snow); every turn
starts from the same initial state, so results do not depend on which worker
ran which points before.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from analysis.studies import StudyModel, StudyOutput, StudyParameter, register_model
from analysis.howe import NoCarvedTurnError, turn_radius_hard

from ..ski import PRESETS, preset
from ..ski.presets import RECONSTRUCTION, tab_5_1_ski
from ..snow import LAWS, ElasticSnow, ShearLimit, law_class, snow_law
from ..solvers import ConvergenceError
from .carved_turn import CarvedTurnSolver, TurnConditions
from .knobs import ELEMENTS, MASS, SHEAR_LIMIT, SLOPE_DEG, SPEED, TRAVERSE_DEG


@lru_cache(maxsize=16)
def _ski(name: str, sidecut_radius: float, camber: float, binding_shift: float, EI_scale: float, GJ_scale: float):
    if name in RECONSTRUCTION and (sidecut_radius > 0 or camber >= 0 or binding_shift != 0):
        shape = dict(RECONSTRUCTION[name])
        if camber >= 0:
            shape["camber"] = camber
        shape["mount_offset"] += binding_shift
        ski = tab_5_1_ski(name, **shape, radius=sidecut_radius if sidecut_radius > 0 else None)
    elif sidecut_radius > 0 or camber >= 0 or binding_shift != 0:
        raise ValueError(f"sidecut_radius, camber and binding_shift can be changed for skis "
                         f"{sorted(RECONSTRUCTION)} only, not '{name}'")
    else:
        ski = preset(name)
    return ski.scaled(EI=EI_scale, GJ=GJ_scale) if (EI_scale, GJ_scale) != (1.0, 1.0) else ski


@lru_cache(maxsize=8)
def _solver(ski_key: tuple, snow_key: tuple, shear_limit: float, model: str, elements: int,
            refine: bool = True) -> CarvedTurnSolver:
    law, constants = snow_key
    return CarvedTurnSolver(_ski(*ski_key), snow_law(law, **dict(constants)), model=model, elements=elements,
                            shear_limit=ShearLimit(shear_limit), refine=refine, sensitivity=False)


def snow_key(point: dict) -> tuple:
    """(law name, ((constant, value), ...)) of a point: its ``snow_law`` with the ``snow_<constant>``
    values of that law's constants."""
    name = point.get("snow_law", ElasticSnow.name)
    cls = law_class(name)
    return name, tuple((k.name, float(point.get(f"snow_{k.name}", k.default))) for k in cls.constants)


def evaluate(point: dict) -> dict:
    """One carved turn; see the module docstring for the parameters."""
    ski_key = (point["ski"], float(point["sidecut_radius"]), float(point["camber"]),
               float(point["binding_shift"]), float(point["EI_scale"]), float(point["GJ_scale"]))
    solver = _solver(ski_key, snow_key(point), float(point["shear_limit"]), point["model"],
                     int(point["elements"]), point.get("refine", "yes") == "yes")
    traverse = float(point["traverse_deg"])
    conditions = TurnConditions.from_degrees(point["mass"], point["speed"], point["slope_deg"],
                                             None if traverse == 0 else traverse)
    try:
        turn = solver.solve(conditions)
    except (NoCarvedTurnError, ConvergenceError) as exc:
        return {"converged": False, "reason": str(exc)}
    run = turn.running
    ski = solver.ski
    return {"r": turn.radius, "phi_deg": math.degrees(turn.edge_angle), "Fz": turn.Fz, "Mx": turn.Mx,
            "L": turn.lateral, "contact_ratio": run.contact_ratio, "max_pressure": run.max_pressure,
            "max_penetration": run.max_penetration, "penetration_depth": run.penetration_depth(),
            "skid": bool(turn.exceeds_shear_limit), "ski_radius": ski.sidecut_radius,
            "r_hard": float(turn_radius_hard(ski.sidecut_radius, turn.edge_angle)), "converged": True,
            "mesh_elements": turn.elements if turn.elements is not None else 0,
            "mesh_change": max(turn.discretization[q] for q in ("r", "Mx", "phi")) if turn.discretization else -1.0}


def _howe_curves(columns: dict) -> list:
    """Howe's r_hard = R cos(phi) (Eq. 5.3) per ski radius in the results, and r_soft (Eq. 5.4)
    with the model's penetration depth along the points."""
    from analysis.howe import turn_radius_soft

    curves = []
    radii = np.asarray(columns.get("ski_radius", []), dtype=float)
    phi = np.asarray(columns.get("phi_deg", []), dtype=float)
    depth = np.asarray(columns.get("penetration_depth", []), dtype=float)
    if radii.shape != phi.shape:      # outputs without ski_radius (or phi_deg): no reference curves
        return curves
    if depth.shape != phi.shape:      # without penetration_depth: r_hard only
        depth = np.full(phi.shape, np.nan)
    ok = np.isfinite(radii) & np.isfinite(phi)
    for R in sorted(set(np.round(radii[ok], 3))):
        grid = np.linspace(0.0, 85.0, 171)
        curves.append((grid.tolist(), (R * np.cos(np.radians(grid))).tolist(), f"Howe r_hard, R = {R:g} m"))
        sel = ok & np.isclose(radii, R, atol=1e-3) & np.isfinite(depth)
        if sel.sum() >= 2:
            order = np.argsort(phi[sel])
            p, e = phi[sel][order], depth[sel][order]
            D = 1.6 ** 2 / (8 * R)
            soft = turn_radius_soft(R, D, e, np.radians(p))
            curves.append((p.tolist(), np.asarray(soft).tolist(), f"Howe r_soft (Eq. 5.4, model e), R = {R:g} m"))
    return curves


def snow_parameters() -> tuple[StudyParameter, ...]:
    """``snow_law`` (the registered laws without memory: the quasi-static turn loads the snow once)
    and ``snow_<constant>`` for each of their declared constants, read from the law registry."""
    laws = tuple(name for name, cls in LAWS.items() if not cls.has_memory)
    knobs: dict[str, StudyParameter] = {}
    for name in laws:
        for knob in LAWS[name].constants:
            knobs.setdefault(knob.name, knob.renamed(f"snow_{knob.name}"))
    return (StudyParameter("snow_law", ElasticSnow.name, kind="choice", choices=laws,
                           description="snow law (docs/ski.md)"),) + tuple(knobs.values())


def parameters() -> tuple[StudyParameter, ...]:
    """The study's parameters; the snow's are read anew from the law registry on each use."""
    return BEFORE_SNOW + snow_parameters() + AFTER_SNOW


BEFORE_SNOW = (
    StudyParameter("ski", "A", kind="choice", choices=tuple(sorted(PRESETS)), description="ski preset"),
    SPEED, MASS, SLOPE_DEG, TRAVERSE_DEG,
)
AFTER_SNOW = (
    SHEAR_LIMIT,
    StudyParameter("sidecut_radius", 0.0, "m", 0.0, 100.0, description="0: the preset's own"),
    StudyParameter("EI_scale", 1.0, "", 0.05, 20.0),
    StudyParameter("GJ_scale", 1.0, "", 0.05, 20.0),
    StudyParameter("camber", -1.0, "m", -1.0, 0.02, description="camber height; -1: the preset's own"),
    StudyParameter("binding_shift", 0.0, "m", -0.2, 0.2, description="binding moved forward (+)"),
    StudyParameter("model", "exudyn", kind="choice", choices=("exudyn", "seed")),
    ELEMENTS,
    StudyParameter("refine", "yes", kind="choice", choices=("yes", "no"),
                   description="double the mesh until r, Mx, phi change <= 0.5 %"),
)


CARVED_TURN = register_model(StudyModel(
    name="carved_turn",
    evaluate=evaluate,
    version="3",
    description="quasi-static carved turn of a flexible ski on snow (Mössner, Sec. 5.2)",
    parameters=parameters,
    outputs=(
        StudyOutput("r", "m", description="turn radius"),
        StudyOutput("phi_deg", "deg", description="edge angle, Eq. 5.11"),
        StudyOutput("Fz", "N", description="total force T = Fz, Eq. 5.13"),
        StudyOutput("Mx", "N m", description="edging torque"),
        StudyOutput("L", "N", description="lateral force, Eq. 5.10"),
        StudyOutput("contact_ratio", "", description="A_c / A (Tab. 5.4)"),
        StudyOutput("max_pressure", "Pa"),
        StudyOutput("max_penetration", "m"),
        StudyOutput("penetration_depth", "m", description="e of Eq. 5.4"),
        StudyOutput("skid", kind="bool", description="max pressure above the shear limit"),
        StudyOutput("ski_radius", "m", description="R of the ski, Eq. 5.2"),
        StudyOutput("r_hard", "m", description="Howe, Eq. 5.3"),
        StudyOutput("mesh_elements", kind="int", description="beam elements of the result (0: the thesis's model, --model seed)"),
        StudyOutput("mesh_change", description="largest relative change of r, Mx, phi on the last doubling (error estimate; -1: not refined)"),
        StudyOutput("converged", kind="bool"),
    ),
    plots=(
        {"kind": "scatter", "x": "phi_deg", "y": "r", "by": "ski", "reference": "howe",
         "title": "turn radius against edge angle, with Howe's r_hard and r_soft"},
        {"kind": "scatter", "x": "speed", "y": "max_pressure", "by": "ski",
         "title": "maximum pressure against speed"},
        {"kind": "boundary", "x": "phi_deg", "y": "snow_k", "flag": "skid", "band": [40.0, 70.0],
         "band_label": "Brown: hold/skid switch between 40 and 70 deg", "logy": True},
    ),
    references={"howe": _howe_curves},
))
