"""The effect library of the ski_load experiment (docs/cases.md: nonlinear_snow, hypoplastic_snow,
stiffness_scale; Mössner ch. 5, abstracts 6.5, 6.7).

The model an effect changes is a :class:`SkiLoadModel`, what the snow and the ski are;
every effect changes it through the one hook of
:class:`~analysis.diagnosis.effect.Effect`, ``apply(values, model) -> model``, at the
parameter ``values`` (name -> value).  The experiment (:mod:`.experiment`) builds the
ski on that snow.  No Exudyn here.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable

from analysis.diagnosis import Effect
from analysis.fitting import Parameter

from ..snow import ElasticSnow, HypoplasticSnow, NonlinearSnow, SnowLaw

EXPERIMENTS = ("ski_load",)
THRESHOLD_RAMP = 1e-3      # m: the threshold a of p = a + b e is spread over the first millimetre


@dataclass(frozen=True)
class SkiLoadModel:
    """What base and effects together say about the snow and the ski."""

    k: float                               # N/m^3: elastic stiffness (the b of p = a + b e)
    threshold: float = 0.0                 # Pa: a of p = a + b e
    unloading_ratio: float | None = None   # unloading / loading stiffness (None: reversible snow)
    stiffness_scale: float = 1.0           # factor on EI and GJ
    law: Callable[["SkiLoadModel"], SnowLaw] | None = None   # a user's own snow law

    def snow_law(self) -> SnowLaw:
        if self.law is not None:
            virgin = self.law(self)
        elif self.threshold > 0:
            virgin = NonlinearSnow(self.threshold, self.k, ramp=THRESHOLD_RAMP)
        else:
            virgin = ElasticSnow(self.k)
        if self.unloading_ratio is None:
            return virgin
        return HypoplasticSnow(self.k, unloading_ratio=self.unloading_ratio, virgin=virgin)


@dataclass(frozen=True)
class SkiLoadEffect(Effect):
    """An effect of the ski_load model: ``apply(values, model)`` returns the :class:`SkiLoadModel`
    changed at the parameter ``values`` (name -> value)."""


@dataclass(frozen=True)
class NonlinearSnowEffect(SkiLoadEffect):
    def apply(self, values, model):
        return replace(model, threshold=values["a"])


@dataclass(frozen=True)
class HypoplasticSnowEffect(SkiLoadEffect):
    def apply(self, values, model):
        return replace(model, unloading_ratio=values["unloading_ratio"])

    def needs(self, experiment):
        if not experiment.has_unloading:
            return ("hypoplastic_snow needs an unloading step (a load below an earlier one): under "
                    "loading alone it is the elastic law")
        return None


@dataclass(frozen=True)
class StiffnessScaleEffect(SkiLoadEffect):
    def apply(self, values, model):
        return replace(model, stiffness_scale=values["stiffness_scale"])


NONLINEAR_SNOW = NonlinearSnowEffect(
    id="nonlinear_snow", experiments=EXPERIMENTS,
    parameters=(Parameter("a", 2000.0, 0.0, 1.0e5, "Pa", "pressure threshold of p = a + b e"),),
    null_values=(0.0,), starts=((1.0e4,),), signature="penetration",
    physical=(("a", 0.0, 4.0e4),),
    explanation="The penetration tests of abstract 6.5 give p = a + b e (a = c1 beta + c2 H + c3 beta^2 H, "
                "b = c4 H) instead of p = k e: the snow resists with a threshold pressure a as soon as it is "
                f"touched (spread over the first {THRESHOLD_RAMP * 1e3:g} mm here, see NonlinearSnow.ramp); "
                "b takes the base model's k.",
    distinguish="loads over a wide range: the threshold matters most where the ski barely penetrates")

HYPOPLASTIC_SNOW = HypoplasticSnowEffect(
    id="hypoplastic_snow", experiments=EXPERIMENTS,
    parameters=(Parameter("unloading_ratio", 2.0, 1.0, 10.0, "",
                          "unloading stiffness / loading stiffness"),),
    null_values=(1.0,), starts=((5.0,),), signature="unloading",
    physical=(("unloading_ratio", 1.0, 10.0),),
    explanation="Compacted snow is not elastic: it keeps its deformation (abstract 6.7; Eq. 5.6's 'during "
                "unloading the snow remains in its deformed state').  First loading follows p = k e, "
                "unloading and reloading a line unloading_ratio times stiffer down to the permanent set.",
    distinguish="a loading/unloading cycle: loading alone never shows it")

STIFFNESS_SCALE = StiffnessScaleEffect(
    id="stiffness_scale", experiments=EXPERIMENTS,
    parameters=(Parameter("stiffness_scale", 1.3, 0.2, 5.0, "", "factor on the ski's EI and GJ"),),
    null_values=(1.0,), starts=((0.75,),), signature="x",
    physical=(("stiffness_scale", 0.5, 2.0),),
    explanation="The ski is stiffer or softer than its table says: EI(x) and GJ(x) times one factor "
                "(Ski.scaled); a bending test (Eq. 5.5) measures EI directly.",
    distinguish="penetration far from the binding (shovel and tail), where the ski's stiffness shapes "
                "the profile, or a bending test of the ski (Eq. 5.5)")

EFFECTS = {e.id: e for e in (NONLINEAR_SNOW, HYPOPLASTIC_SNOW, STIFFNESS_SCALE)}
