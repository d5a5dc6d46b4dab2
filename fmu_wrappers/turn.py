"""The coupled turn: the skier FMU loads a ski FMU at the binding, the ski answers with the binding motion.

Coupling (Gauss-Seidel, the skier steps first):

* skier -> ski: the binding loads; for a ski FMU with the ski contract these
  are the inputs of the same names that it has among ``binding_force_normal``,
  ``binding_force_lateral``, ``edging_torque``, ``edge_angle``;
* ski -> skier: ``binding_displacement`` and ``binding_velocity`` (along the
  load axis, into the snow), and ``turn_radius`` if the ski estimates it.

With ``leg = "ski"`` (a ski FMU with the drive 'leg', as ``SkisnowSki``) the
leg's spring and damper are evaluated inside the ski's step instead: the skier
sends its body motion ``com_displacement``, ``com_velocity`` (and the edge
angle), the ski sends back ``leg_force`` besides the binding motion.  The stiff,
damped leg is then implicit on the ski's side and the explicit part of the
coupling acts on the skier's mass: stable at communication steps where the
binding-load coupling is not (docs/fmu.md, "The coupled turn").

The flexible ski FMU ``SkisnowSki`` (``ski.py``) has the ski contract; its
start (speed, slope, track angle, edge angle and normal force) is matched to
the skier's initial equilibrium (``ski_contract_start``).  The stand-in
``SkisnowMassSpring`` with the preset ``rigid_ski_on_snow`` (a rigid ski on
linearized snow, see ``mass_spring.py``) is coupled by ``binding_force -> force``
and ``position/velocity -> binding_displacement/velocity``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from fmpy import read_model_description

from .master import CoSimResult, CoSimulation, Connection, Slave
from .mass_spring import PRESETS
from .skier import SkierComponent, load_demand

SKI_INPUTS = ("binding_force_normal", "binding_force_lateral", "edging_torque", "edge_angle")
SKI_OUTPUTS = ("binding_displacement", "binding_velocity", "turn_radius")
STAND_IN = (("skier.binding_force", "ski.force"), ("ski.position", "skier.binding_displacement"),
            ("ski.velocity", "skier.binding_velocity"))
#: the coupling with the leg in the ski: skier -> ski and ski -> skier
LEG_INPUTS = ("com_displacement", "com_velocity", "edge_angle")
LEG_OUTPUTS = ("leg_force",) + SKI_OUTPUTS
LEGS = ("auto", "skier", "ski")
#: the leg's parameters, the skier's, that the ski needs with drive 'leg'
LEG_PARAMETERS = ("leg_stiffness", "leg_damping", "angulation", "edge_lever")


def _causalities(fmu: str | Path) -> dict[str, str]:
    """Variable name -> causality, from the FMU's model description."""
    return {v.name: v.causality for v in read_model_description(str(fmu)).modelVariables}


def _offers_leg(causality: dict[str, str]) -> bool:
    return (causality.get("drive") == "parameter" and causality.get("leg_force") == "output"
            and all(causality.get(n) == "input" for n in LEG_INPUTS[:2])
            and all(causality.get(n) == "parameter" for n in LEG_PARAMETERS))


def has_leg_drive(ski_fmu: str | Path) -> bool:
    """True when ``ski_fmu`` can evaluate the skier's leg in its own step (drive 'leg')."""
    return _offers_leg(_causalities(ski_fmu))


def turn_connections(ski_fmu: str | Path, leg: str = "skier") -> tuple[list[Connection], str]:
    """The connections for ``ski_fmu`` and which interface it offers ('ski contract', 'leg in the ski'
    or 'stand-in'); ``leg = "ski"`` asks for the leg in the ski (``has_leg_drive``)."""
    causality = _causalities(ski_fmu)
    if leg == "ski":
        if not _offers_leg(causality):
            raise ValueError(f"ski FMU {ski_fmu} cannot evaluate the leg in its step: it needs the parameter "
                             f"drive, the inputs {', '.join(LEG_INPUTS[:2])}, the output leg_force and the "
                             f"parameters {', '.join(LEG_PARAMETERS)}")
        conns = [Connection(f"skier.{n}", f"ski.{n}") for n in LEG_INPUTS if causality.get(n) == "input"]
        conns += [Connection(f"ski.{n}", f"skier.{n}") for n in LEG_OUTPUTS if causality.get(n) == "output"]
        return conns, "leg in the ski"
    outputs = [n for n in SKI_OUTPUTS if causality.get(n) == "output"]
    if {"binding_displacement", "binding_velocity"} <= set(outputs):
        conns = [Connection(f"skier.{n}", f"ski.{n}") for n in SKI_INPUTS if causality.get(n) == "input"]
        if not conns:
            raise ValueError(f"ski FMU {ski_fmu} has none of the binding-load inputs {', '.join(SKI_INPUTS)}")
        conns += [Connection(f"ski.{n}", f"skier.{n}") for n in outputs]
        return conns, "ski contract"
    if causality.get("force") == "input" and causality.get("position") == "output" \
            and causality.get("velocity") == "output":
        return [Connection(s, t) for s, t in STAND_IN], "stand-in"
    raise ValueError(f"ski FMU {ski_fmu} offers neither the ski contract (outputs "
                     f"{', '.join(SKI_OUTPUTS[:2])}) nor the stand-in interface (input force, outputs "
                     f"position, velocity)")


def ski_contract_start(ski_fmu, skier_parameters: dict) -> dict:
    """Start parameters of a ski FMU with the ski contract that match the skier's start: speed,
    slope, track angle, and the edge angle and normal force of the skier's initial equilibrium;
    and ``exact_restore`` false: the master saves every step in case it must roll back, and keeping
    the ski's Jacobian across those saves costs bitwise round trips, not accuracy (docs/dynamics.md).
    Only those the ski FMU declares."""
    declared = {name for name, causality in _causalities(ski_fmu).items() if causality == "parameter"}
    defaults = {v.name: v.start for v in SkierComponent.variables}
    p = {**defaults, **skier_parameters}
    beta = p["initial_track_angle"]
    a_l, a_n = load_demand(p["speed"], p["turn_radius"], beta, p["slope_angle"], p["gravity"])
    lean = math.atan2(a_l, a_n) if p["start_in_equilibrium"] else 0.0
    edge = lean + p["angulation"]
    load = p["mass"] * math.hypot(a_l, a_n) if p["start_in_equilibrium"] else 0.0
    start = {"speed": p["speed"], "slope_angle": p["slope_angle"], "initial_track_angle": beta,
             "initial_edge_angle": edge, "initial_normal_force": load * math.cos(p["angulation"]),
             "exact_restore": False}
    return {k: v for k, v in start.items() if k in declared}


def initial_binding_displacement(ski_fmu, ski_parameters: dict) -> float | None:
    """The binding displacement a skisnow ski FMU starts with (its component initialized here with
    the same parameters), or None for a foreign FMU."""
    import json
    import zipfile

    from .build import MARKER
    from .catalog import CATALOG
    try:
        with zipfile.ZipFile(ski_fmu) as z:
            info = json.loads(z.read(MARKER))
        spec = CATALOG[info["skisnow_fmu"]]
    except (KeyError, OSError, ValueError, zipfile.BadZipFile):
        return None
    component = spec.component_class()()
    if "binding_displacement" not in component.spec:
        return None
    for name, value in ski_parameters.items():
        component.set(name, value)
    component.initialize()
    return float(component.get("binding_displacement"))


@dataclass
class TurnRun:
    result: CoSimResult
    connections: list[Connection]
    interface: str
    skier_parameters: dict
    ski_parameters: dict


def half_turn_time(speed: float, turn_radius: float) -> float:
    """Time for beta to run from 0 to 180 deg: pi r / v (s)."""
    return math.pi * turn_radius / speed


def run_turn(skier_fmu, ski_fmu, stop_time: float | None = None, step: float = 1e-3,
             extrapolation: str = "linear", iterations: int = 0, skier_parameters: dict | None = None,
             ski_parameters: dict | None = None, speed: float = 10.0, turn_radius: float = 15.0,
             progress=None, acceleration: str = "none", leg: str = "auto") -> TurnRun:
    """Couple skier and ski through one turn (default: beta from 0 to 180 deg); ``iterations`` and
    ``acceleration`` as in :meth:`~fmu_wrappers.master.CoSimulation.run`.  ``leg``: where the
    skier's leg is evaluated, "skier" (the binding loads go to the ski), "ski" (in the ski's step,
    module docstring) or "auto" (in the ski where it can, ``has_leg_drive``)."""
    if not (speed > 0 and turn_radius > 0):
        raise ValueError(f"speed and turn radius must be > 0, got {speed!r} m/s and {turn_radius!r} m")
    if leg not in LEGS:
        raise ValueError(f"leg must be one of {', '.join(LEGS)}, got {leg!r}")
    if leg == "auto":
        leg = "ski" if "leg_in_ski" in _causalities(skier_fmu) and has_leg_drive(ski_fmu) else "skier"
    connections, interface = turn_connections(ski_fmu, leg)
    skier_p = dict(skier_parameters or {})
    skier_p.update(speed=speed, turn_radius=turn_radius)
    ski_p = dict(ski_parameters or {})
    if interface != "stand-in":
        start_p = ski_contract_start(ski_fmu, skier_p)
        if interface == "leg in the ski":       # the skier's leg, evaluated by the ski
            defaults = {v.name: v.start for v in SkierComponent.variables}
            skier_p["leg_in_ski"] = True
            start_p.update(drive="leg", **{n: skier_p.get(n, defaults[n]) for n in LEG_PARAMETERS})
        ski_p = {**start_p, **ski_p}
        start = initial_binding_displacement(ski_fmu, ski_p)
        if start is not None:           # the skier's equilibrium start needs the binding's start
            skier_p.setdefault("binding_displacement", start)
    if interface == "stand-in":
        ski_p.setdefault("preset", "rigid_ski_on_snow")
        if ski_p["preset"] in PRESETS and PRESETS[ski_p["preset"]]:
            # start at the static penetration under the initial load demand
            defaults = {v.name: v.start for v in SkierComponent.variables}
            p = {**defaults, **skier_p}
            a_l, a_n = load_demand(speed, turn_radius, p["initial_track_angle"], p["slope_angle"], p["gravity"])
            static = p["mass"] * math.hypot(a_l, a_n) / PRESETS[ski_p["preset"]]["stiffness"]
            # an upright skier with an unloaded leg starts on an unloaded ski
            ski_p.setdefault("initial_position", static if p["start_in_equilibrium"] else 0.0)
        # the skier's equilibrium start needs the binding's initial displacement
        skier_p.setdefault("binding_displacement", ski_p.get("initial_position", 0.0))
    stop = stop_time if stop_time is not None else half_turn_time(speed, turn_radius)
    sim = CoSimulation([Slave("skier", skier_fmu, skier_p), Slave("ski", ski_fmu, ski_p)], connections)
    result = sim.run(stop, step=step, extrapolation=extrapolation, iterations=iterations, progress=progress,
                     acceleration=acceleration)
    return TurnRun(result, connections, interface, skier_p, ski_p)


def plot_turn(run: TurnRun, path: str | Path) -> Path:
    """Track, binding load against the load demand (Eq. 4.3), angles, and the binding motion."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    r, t = run.result, run.result.time
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    ax = axes[0, 0]
    ax.plot(r["skier.track_x"], r["skier.track_y"])
    ax.set_aspect("equal", adjustable="datalim")
    ax.invert_yaxis()
    ax.set_xlabel("X along the slope's horizontal [m]")
    ax.set_ylabel("Y down the fall line [m]")
    ax.set_title("track of the skier")
    ax = axes[0, 1]
    ax.plot(t, r["skier.binding_force"], label="binding force F (co-simulation)")
    ax.plot(t, r["skier.load_demand"], "--", label="load demand R = m g_e (Eq. 4.3)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("force [N]")
    ax.legend(fontsize=8)
    ax.set_title("load on the binding")
    ax = axes[1, 0]
    for name, label in (("lean_angle", "lean"), ("equilibrium_lean_angle", "equilibrium lean"),
                        ("edge_angle", "edge angle")):
        ax.plot(t, np.degrees(r[f"skier.{name}"]), label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("angle [deg]")
    ax.legend(fontsize=8)
    ax.set_title("lean into the turn")
    ax = axes[1, 1]
    ax.plot(t, 1e3 * r["skier.binding_displacement"], label="binding displacement (from the ski)")
    ax.plot(t, 1e3 * (r["skier.com_displacement"] - r["skier.binding_displacement"]), label="leg compression")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("[mm]")
    ax.legend(fontsize=8)
    ax.set_title(f"binding motion ({run.interface}{' ski' if run.interface == 'stand-in' else ''})")
    fig.suptitle(f"coupled skier-ski turn: H = {np.median(r.step_sizes):.3g} s, {r.extrapolation} extrapolation")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
