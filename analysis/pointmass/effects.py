"""The effect library of straight runs and traverses (docs/cases.md, stable ids).

The point-mass model is its two force submodels, :class:`ForceLaws` (friction and
drag); every effect changes them through the one hook of
:class:`~analysis.diagnosis.effect.Effect`, ``apply(values, laws) -> laws``, in the
order given (:func:`resolve_submodels`).  ``values`` is None: the laws take their
parameters when the model is evaluated.  The model with and without an effect share all code.

- ``velocity_friction``: mu -> mu + mu1 v (Eq. 2.3); off at mu1 = 0; signature: speed.
- ``reynolds_drag``: the drag area falls by a fitted fraction f around a fitted
  critical speed, a smooth drag crisis (Eq. 2.9/2.10); off at f = 0, where the
  critical speed means nothing (its p-value comes from the bootstrap); signature: speed.
- ``load_friction``: friction force mu N (N/N0)^(n-1), n fitted; off at n = 1;
  signature: normal force.

A user's effect is a :class:`PointMassEffect` whose ``apply`` returns the laws with the
effect in them (a new drag model in a few lines: wrap the drag law it is given,
``replace(laws, drag=MyDrag(laws.drag))``).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence

from ..diagnosis import Effect, apply_effects
from .forces import (ConstantFriction, CrisisDrag, DragLaw, FrictionLaw, LoadFriction, VelocityFriction,
                     make_drag, make_friction)

EXPERIMENTS = ("straight_run", "traverse")


@dataclass(frozen=True)
class ForceLaws:
    """The submodels of the point mass an effect changes: the friction law and the drag law."""

    friction: FrictionLaw
    drag: DragLaw


@dataclass(frozen=True)
class PointMassEffect(Effect):
    """An effect of the point-mass model: ``apply(values, laws)`` returns the :class:`ForceLaws`
    with the effect in them (``values`` is None)."""


@dataclass(frozen=True)
class VelocityFrictionEffect(PointMassEffect):
    """The friction coefficient mu becomes mu + mu1 v (Eq. 2.3), under a load law if there is one."""

    def apply(self, values, laws):
        law = laws.friction
        coefficient = law.base if isinstance(law, LoadFriction) else law
        if isinstance(coefficient, VelocityFriction):
            return laws
        if type(coefficient) is not ConstantFriction or coefficient.parameters != ConstantFriction().parameters:
            raise ValueError("velocity_friction replaces the friction coefficient; "
                             "give friction by name to combine it with effects")
        velocity = VelocityFriction()
        return replace(laws, friction=LoadFriction(velocity) if isinstance(law, LoadFriction) else velocity)


@dataclass(frozen=True)
class LoadFrictionEffect(PointMassEffect):
    """The friction law under a load exponent, mu N (N/N0)^(n-1) (:class:`LoadFriction`)."""

    def apply(self, values, laws):
        return laws if isinstance(laws.friction, LoadFriction) else replace(laws, friction=LoadFriction(laws.friction))

    def needs(self, experiment):
        if experiment.constant_normal_force():
            return ("load_friction needs a normal force that varies along the run; on this "
                    f"{experiment.kind} it is constant (Eq. 2.22: N = m g cos(slope)), so a load exponent only "
                    "rescales mu")
        return None


@dataclass(frozen=True)
class CrisisDragEffect(PointMassEffect):
    """The drag law with a drag crisis (:class:`CrisisDrag`)."""

    def apply(self, values, laws):
        return laws if isinstance(laws.drag, CrisisDrag) else replace(laws, drag=CrisisDrag(laws.drag))


def _extra(law_parameters, base_parameters):
    names = {p.name for p in base_parameters}
    return tuple(p for p in law_parameters if p.name not in names)


VELOCITY_FRICTION = VelocityFrictionEffect(
    id="velocity_friction", experiments=EXPERIMENTS,
    parameters=_extra(VelocityFriction().parameters, make_friction("constant").parameters),
    null_values=(0.0,), starts=((-1e-3,), (1e-3,)), signature="speed",
    physical=(("mu1", -0.01, 0.01),),   # |mu1| v = 0.2 at 20 m/s: four times a waxed ski's mu (Sec. 2.6.1)
    explanation="Snow friction that grows (or falls) linearly with speed, F = (mu + mu1 v) N "
                "(Mössner, Eq. 2.3): melt-water lubrication changes with speed.  Off at mu1 = 0.",
    distinguish="a run over another speed range at a similar load (a traverse, where the normal force "
                "is constant), or runs at several speeds on the same slope")
REYNOLDS_DRAG = CrisisDragEffect(
    id="reynolds_drag", experiments=EXPERIMENTS,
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
LOAD_FRICTION = LoadFrictionEffect(
    id="load_friction", experiments=EXPERIMENTS,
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
    """The friction and drag laws for the options (names or laws, :func:`make_friction`,
    :func:`make_drag`) plus the effects (ids of :data:`EFFECTS` or :class:`PointMassEffect`
    objects), each applied through its ``apply`` in order."""
    ids = [effect_id(e) for e in effects]
    unknown = [i for i, e in zip(ids, effects) if not isinstance(e, PointMassEffect) and i not in EFFECTS]
    if unknown:
        raise ValueError(f"unknown effect(s) {unknown} for a point-mass model; known: {sorted(EFFECTS)}")
    if len(set(ids)) != len(ids):
        raise ValueError(f"effect listed twice: {ids}")
    chosen = [e if isinstance(e, PointMassEffect) else EFFECTS[i] for i, e in zip(ids, effects)]
    laws = apply_effects(chosen, ForceLaws(make_friction(friction), make_drag(drag)))
    return laws.friction, laws.drag
