"""The effect library of turn tracks (docs/cases.md: penetration, effective_radius, sideslip).

The base model of a carved turn at edge angle phi is Howe's radius on a rigid
plane, r = R cos(phi) (Eq. 4.10 = 5.3), constant along the track.  The model an
effect changes is a :class:`TrackModel`, the factors on that radius; every effect
multiplies it by a factor that may depend on the run (edge angle, speed) and on
the arc length s along the track from the first surveyed point:

    r(s) = R cos(phi) * prod_effects factor(values, run, s).

The one hook is :meth:`~analysis.diagnosis.effect.Effect.apply`; a
:class:`TrackEffect`'s ``apply(values, model)`` puts its ``radius_factor`` into the
model, so a user's effect only says the factor::

    class SpeedRadius(TrackEffect):
        def radius_factor(self, values, run, s):
            return 1.0 + values["c_v"] * (run.speed - 10.0)
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np

from ..diagnosis import Effect
from ..fitting import Parameter

EXPERIMENTS = ("turn_track",)


@dataclass(frozen=True)
class RunInfo:
    """What an effect may use about one run."""

    run: int
    edge_angle: float          # phi [rad]
    speed: float | None        # [m/s] when the runs table has it
    sidecut_radius: float      # R [m]
    sidecut_depth: float | None  # D [m] when known
    slope: float               # [rad]
    length: float              # surveyed arc length of the run [m]

    @property
    def howe_radius(self) -> float:
        """r = R cos(phi) [m] (Eq. 4.10 = 5.3)."""
        return self.sidecut_radius * float(np.cos(self.edge_angle))


@dataclass(frozen=True)
class TrackModel:
    """The turn-track model an effect changes: the factors on Howe's radius, each a function of
    one run and the arc lengths ``s`` [m] along it, r(s) = R cos(phi) * prod factor(run, s)."""

    factors: tuple[Callable[[RunInfo, np.ndarray], np.ndarray], ...] = ()

    def times(self, factor: Callable[[RunInfo, np.ndarray], np.ndarray]) -> "TrackModel":
        """This model with one more factor on the radius."""
        return TrackModel(self.factors + (factor,))

    def radius(self, run: RunInfo, s: np.ndarray) -> np.ndarray:
        """r(s) [m] of one run at arc lengths ``s`` [m]."""
        r = np.full_like(s, run.howe_radius)
        for factor in self.factors:
            r = r * np.asarray(factor(run, s), dtype=float)
        return r


@dataclass(frozen=True)
class TrackEffect(Effect):
    """An effect of the turn-track model: a factor on the turn radius."""

    def apply(self, values: Mapping[str, float], model: TrackModel) -> TrackModel:
        """The model with :meth:`radius_factor` at ``values`` on its radius."""
        return model.times(lambda run, s: self.radius_factor(values, run, s))

    def radius_factor(self, values, run: RunInfo, s: np.ndarray) -> np.ndarray:
        """Factor on r(s) [-] for one run at arc lengths ``s`` [m] (values: name -> value)."""
        raise NotImplementedError(f"effect '{self.id}' has no radius_factor")


@dataclass(frozen=True)
class Penetration(TrackEffect):
    def radius_factor(self, values, run, s):
        phi, D = run.edge_angle, run.sidecut_depth
        return np.full_like(s, 1.0 / (1.0 + values["e"] / D * np.sin(phi) * np.cos(phi)))

    def needs(self, experiment):
        if experiment.sidecut_depth is None:
            return "penetration needs the sidecut depth D ([known] sidecut_depth) for Eq. 5.4"
        return None


@dataclass(frozen=True)
class EffectiveRadius(TrackEffect):
    def radius_factor(self, values, run, s):
        return np.full_like(s, values["radius_scale"])


@dataclass(frozen=True)
class Sideslip(TrackEffect):
    def radius_factor(self, values, run, s):
        return np.maximum(1.0 + values["radius_growth"] * s, 0.05)


PENETRATION = Penetration(
    id="penetration", experiments=EXPERIMENTS,
    parameters=(Parameter("e", 0.005, 0.0, 0.2, "m",
                          "penetration difference waist - shovel/tail, normal to the running surface"),),
    null_values=(0.0,), starts=((0.02,),), signature="edge_angle",
    # the thesis's radii 65-85 % of Howe's need e of about one sidecut depth (2 cm, Sec. 4.5.1)
    physical=(("e", 0.0, 0.05),),
    explanation="Howe on soft snow: the waist sinks deeper than shovel and tail, and the turn tightens, "
                "r = R cos(phi) / (1 + (e/D) sin(phi) cos(phi)) (Mössner, Eq. 5.4 = 4.9 with d = e cos(phi)); "
                "the thesis explains the radii 65-85 % of Howe's by penetration (Sec. 4.5.1).",
    distinguish="runs at several edge angles: penetration shortens the radius by (e/D) sin(phi) cos(phi), "
                "most near 45 deg, while a scaled ski radius shortens it by the same factor at every edge angle")

EFFECTIVE_RADIUS = EffectiveRadius(
    id="effective_radius", experiments=EXPERIMENTS,
    parameters=(Parameter("radius_scale", 1.0, 0.2, 5.0, "", "factor on the sidecut radius R"),),
    null_values=(1.0,), starts=((0.8,), (1.25,)), signature="howe_radius",
    physical=(("radius_scale", 0.5, 2.0),),
    explanation="The ski turns on a circle of another radius than its sidecut: R -> f R (the bent ski's "
                "edge is not the arc of Eq. 5.2, or the contact length differs from the nominal one); "
                "r = f R cos(phi).",
    distinguish="runs at several edge angles (a scale acts alike at every angle) and a measured sidecut")

SIDESLIP = Sideslip(
    id="sideslip", experiments=EXPERIMENTS,
    parameters=(Parameter("radius_growth", 0.005, 0.0, 0.5, "1/m",
                          "relative growth of the radius per metre of track"),),
    null_values=(0.0,), starts=((0.02,),), signature="arc_length",
    physical=(("radius_growth", 0.0, 0.1),),
    explanation="The ski skids sideways and the radius grows along the track, r(s) = R cos(phi) (1 + g s) "
                "from the first surveyed point (Mössner, Sec. 4.4.1 and 4.5.1: on the sled runs at 18 deg 'the "
                "radius is constant or grows', which the thesis puts down to sideslip at the small edge angle).",
    distinguish="long tracks: a growing radius bends the residuals along the arc length, a constant "
                "factor does not")

EFFECTS = {e.id: e for e in (PENETRATION, EFFECTIVE_RADIUS, SIDESLIP)}
