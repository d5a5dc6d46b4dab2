"""Physical effects as first-class objects (shared/CASES.md, "Effect library").

An effect is something a base model may lack: velocity-dependent friction, a
drag crisis, lens distortion, hypoplastic snow.  Like PyBaMM's submodel options
(``no_sei`` / ``sei_growth``) the model with and without an effect share all
code; the effect object only carries what the diagnosis needs to know about it:

- ``id``: the stable id of shared/CASES.md (users pick their own);
- ``experiments``: the case kinds it applies to;
- ``parameters``: what it adds, with start values and bounds;
- ``signature``: the feature its residuals show against (speed, normal force,
  edge angle, image radius, penetration depth, load step, ...);
- ``explanation``: a short paragraph citing the seed's equation.

How an effect changes a model is up to the domain: each domain defines a
subclass with the hook its model calls (a friction law, a drag law, a camera
model, a snow law).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

from ..fitting import Parameter


@dataclass(frozen=True)
class Effect:
    id: str
    experiments: tuple[str, ...]
    parameters: tuple[Parameter, ...] = ()
    signature: str = ""
    explanation: str = ""
    # Effects that describe the same physics in another form (e.g. two friction
    # laws); the diagnosis never adds both.
    excludes: tuple[str, ...] = field(default=())

    def applies_to(self, experiment: str) -> bool:
        return experiment in self.experiments

    @property
    def parameter_names(self) -> list[str]:
        return [p.name for p in self.parameters]


def effect_ids(effects: Sequence[Effect]) -> list[str]:
    return [e.id for e in effects]
