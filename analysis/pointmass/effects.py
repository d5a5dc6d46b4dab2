"""The effect library of straight runs and traverses (docs/cases.md, stable ids).

Each effect names the submodel slot it changes and the law it puts there; the
model with and without it share all code (:func:`resolve_submodels`).

- ``velocity_friction``: mu -> mu + mu1 v (Eq. 2.3); off at mu1 = 0; signature: speed.
- ``reynolds_drag``: the drag area falls by a fitted fraction f around a fitted
  critical speed, a smooth drag crisis (Eq. 2.9/2.10); off at f = 0, where the
  critical speed means nothing (its p-value comes from the bootstrap); signature: speed.
- ``load_friction``: friction force mu N (N/N0)^(n-1), n fitted; off at n = 1;
  signature: normal force.

A user's effect is a :class:`PointMassEffect` whose :meth:`~PointMassEffect.laws`
returns the friction and drag laws with the effect in them (a new drag model in
a few lines: wrap the drag law it is given).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

from ..diagnosis import Effect
from .forces import (CrisisDrag, DragLaw, FrictionLaw, LoadFriction, VelocityFriction, make_drag,
                     make_friction)

EXPERIMENTS = ("straight_run", "traverse")


@dataclass(frozen=True)
class PointMassEffect(Effect):
    """An effect of the point-mass model: which submodel ``slot`` it changes to which ``law``."""

    slot: str = ""
    law: str = ""

    def laws(self, friction: FrictionLaw, drag: DragLaw) -> tuple[FrictionLaw, DragLaw]:
        """The friction and drag laws with this effect added (the hook of a user's effect;
        the built-in effects are resolved by id in :func:`resolve_submodels`)."""
        raise NotImplementedError(f"effect '{self.id}' has no laws()")


def _extra(law_parameters, base_parameters):
    names = {p.name for p in base_parameters}
    return tuple(p for p in law_parameters if p.name not in names)


VELOCITY_FRICTION = PointMassEffect(
    id="velocity_friction", experiments=EXPERIMENTS, slot="friction", law="velocity",
    parameters=_extra(VelocityFriction().parameters, make_friction("constant").parameters),
    null_values=(0.0,), starts=((-1e-3,), (1e-3,)), signature="speed",
    physical=(("mu1", -0.01, 0.01),),   # |mu1| v = 0.2 at 20 m/s: four times a waxed ski's mu (Sec. 2.6.1)
    explanation="Snow friction that grows (or falls) linearly with speed, F = (mu + mu1 v) N "
                "(Mössner, Eq. 2.3): melt-water lubrication changes with speed.  Off at mu1 = 0.",
    distinguish="a run over another speed range at a similar load (a traverse, where the normal force "
                "is constant), or runs at several speeds on the same slope")
REYNOLDS_DRAG = PointMassEffect(
    id="reynolds_drag", experiments=EXPERIMENTS, slot="drag", law="crisis",
    parameters=_extra(CrisisDrag().parameters, make_drag("constant").parameters),
    null_values=(0.0, 10.0), starts=((0.3, 6.0), (0.3, 14.0)), undefined_at_null=("v_crit",),
    # a cylinder's C_d falls by about 3/4 at the crisis; a body of several segments by less (Sec. 2.3);
    # v_crit: within the speeds the run covers (FrictionExperiment.physical_range)
    physical=(("drag_drop", 0.0, 0.8), ("v_crit", 1.0, 40.0)),
    signature="speed",
    explanation="The drag area falls by a fraction f around a critical speed (drag crisis of the "
                "body's cylinders at Re about 2-4e5; Roberts' steps Eq. 2.10, Schenau's k1(v) Eq. 2.9), "
                "modelled as CdA (1 - f S((v - v_crit)/w)), S the logistic step, w = 1 m/s.  Off at f = 0, "
                "where v_crit means nothing: its p-value comes from a parametric bootstrap.",
    distinguish="a run that stays long below and long above the critical speed, or a wind-tunnel "
                "measurement of the drag area against speed")
LOAD_FRICTION = PointMassEffect(
    id="load_friction", experiments=EXPERIMENTS, slot="friction", law="load",
    parameters=_extra(LoadFriction().parameters, make_friction("constant").parameters),
    null_values=(1.0,), starts=((0.6,), (1.6,)), signature="normal_force",
    physical=(("load_n", 0.3, 2.5),),
    explanation="Friction not proportional to the load, F = mu N (N/N0)^(n-1) with N0 = m g instead of "
                "Coulomb's F = mu N (Mössner, Eq. 2.1): "
                "the contact area and melt water do not scale with N (Mössner, Sec. 2.3: 'the "
                "dependence assumed in Eq 2.3 for the load is doubtful').  Off at n = 1.",
    distinguish="a profile where speed and normal force do not rise together (a compression or a crest "
                "passed at speed, where N peaks while the speed keeps rising)")

EFFECTS = {e.id: e for e in (VELOCITY_FRICTION, REYNOLDS_DRAG, LOAD_FRICTION)}


def effect_id(effect) -> str:
    return effect.id if isinstance(effect, Effect) else str(effect)


def resolve_submodels(friction, drag, effects: Sequence) -> tuple[FrictionLaw, DragLaw]:
    """The friction and drag laws for the options plus the effects (ids or :class:`PointMassEffect`
    objects; built-in effects by id, a user's through its :meth:`~PointMassEffect.laws`, in order)."""
    ids = [effect_id(e) for e in effects]
    own = [e for e in effects if isinstance(e, PointMassEffect) and e.id not in EFFECTS]
    unknown = [i for i in ids if i not in EFFECTS and i not in {e.id for e in own}]
    if unknown:
        raise ValueError(f"unknown effect(s) {unknown} for a point-mass model; known: {sorted(EFFECTS)}")
    if len(set(ids)) != len(ids):
        raise ValueError(f"effect listed twice: {ids}")
    effects = [i for i in ids if i in EFFECTS]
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
    for effect in own:
        law, drag_law = effect.laws(law, drag_law)
    return law, drag_law
