"""The effect library of straight runs and traverses (shared/CASES.md, stable ids).

Each effect names the submodel slot it changes and the law it puts there; the
model with and without it share all code (:func:`resolve_submodels`).

- ``velocity_friction``: mu -> mu + mu1 v (Eq. 2.3); signature: speed.
- ``reynolds_drag``: the drag area falls by a fitted fraction around a fitted
  critical speed, a smooth drag crisis (Eq. 2.9/2.10); signature: speed.
- ``load_friction``: friction force mu N (N/N0)^(n-1), n fitted; signature: normal force.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

from ..diagnosis import Effect, register_effect
from .forces import (CrisisDrag, DragLaw, FrictionLaw, LoadFriction, VelocityFriction, make_drag,
                     make_friction)

EXPERIMENTS = ("straight_run", "traverse")


@dataclass(frozen=True)
class PointMassEffect(Effect):
    """An effect of the point-mass model: which submodel ``slot`` it changes to which ``law``."""

    slot: str = ""
    law: str = ""


def _extra(law_parameters, base_parameters):
    names = {p.name for p in base_parameters}
    return tuple(p for p in law_parameters if p.name not in names)


VELOCITY_FRICTION = PointMassEffect(
    id="velocity_friction", experiments=EXPERIMENTS, slot="friction", law="velocity",
    parameters=_extra(VelocityFriction().parameters, make_friction("constant").parameters),
    signature="speed",
    explanation="Snow friction that grows (or falls) linearly with speed, F = (mu + mu1 v) N "
                "(seed Eq. 2.3): melt-water lubrication changes with speed.",
    excludes=())
REYNOLDS_DRAG = PointMassEffect(
    id="reynolds_drag", experiments=EXPERIMENTS, slot="drag", law="crisis",
    parameters=_extra(CrisisDrag().parameters, make_drag("constant").parameters),
    signature="speed",
    explanation="The drag area falls by a fraction f around a critical speed (drag crisis of the "
                "body's cylinders at Re about 2-4e5; Roberts' steps Eq. 2.10, Schenau's k1(v) Eq. 2.9), "
                "modelled as CdA (1 - f S((v - v_crit)/w)).")
LOAD_FRICTION = PointMassEffect(
    id="load_friction", experiments=EXPERIMENTS, slot="friction", law="load",
    parameters=_extra(LoadFriction().parameters, make_friction("constant").parameters),
    signature="normal_force",
    explanation="Friction not proportional to the load, F = mu N (N/N0)^(n-1) with N0 = m g: "
                "the contact area and melt water do not scale with N (seed Sec. 2.3: 'the "
                "dependence assumed in Eq 2.3 for the load is doubtful').")

EFFECTS = {e.id: e for e in (VELOCITY_FRICTION, REYNOLDS_DRAG, LOAD_FRICTION)}


def register() -> None:
    for effect in EFFECTS.values():
        register_effect(effect, replace=True)


def resolve_submodels(friction, drag, effects: Sequence[str]) -> tuple[FrictionLaw, DragLaw]:
    """The friction and drag laws for the options plus the effect ids (applied in order)."""
    unknown = [e for e in effects if e not in EFFECTS]
    if unknown:
        raise ValueError(f"unknown effect(s) {unknown} for a point-mass model; known: {sorted(EFFECTS)}")
    if len(set(effects)) != len(effects):
        raise ValueError(f"effect listed twice: {list(effects)}")
    friction_names = [e for e in effects if EFFECTS[e].slot == "friction"]
    drag_names = [e for e in effects if EFFECTS[e].slot == "drag"]
    if isinstance(friction, FrictionLaw):
        law = friction
        if "velocity_friction" in friction_names:
            raise ValueError("velocity_friction replaces the friction coefficient; "
                             "give friction by name to combine it with effects")
    else:
        names = [friction] if isinstance(friction, str) or friction is None else list(friction)
        names = [n for n in names if n is not None]
        if "velocity_friction" in friction_names:
            names = [n for n in names if n != "constant"] + ["velocity"]
        law = make_friction(list(dict.fromkeys(names)) or None)
    if "load_friction" in friction_names and not isinstance(law, LoadFriction):
        law = LoadFriction(law)
    drag_law = make_drag(drag)
    if drag_names and not isinstance(drag_law, CrisisDrag):
        drag_law = CrisisDrag(drag_law)
    return law, drag_law
