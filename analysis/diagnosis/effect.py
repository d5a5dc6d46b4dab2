"""Physical effects as first-class objects (docs/cases.md, "Effect library").

An effect is something a base model may lack: velocity-dependent friction, a
drag crisis, lens distortion, hypoplastic snow.  Like PyBaMM's submodel options
(``no_sei`` / ``sei_growth``) the model with and without an effect share all
code; the effect object only carries what the diagnosis needs to know about it:

- ``id``: the stable id of docs/cases.md (users pick their own);
- ``experiments``: the case kinds it applies to;
- ``parameters``: what it adds, with start values and bounds;
- ``signature``: the feature its residuals show against (speed, normal force,
  edge angle, image radius, penetration depth, load step, ...);
- ``explanation``: a short paragraph citing the thesis's equation;
- ``null_values``: the parameter values that switch the effect off (the base
  model is the effect at these values).  A null value on a bound (a penetration
  e = 0 with e >= 0) makes the likelihood-ratio test one-sided: its p-value
  comes from the chi-bar-squared mixture (see :mod:`.ranking`);
- ``starts``: further start values of the parameters (one tuple per start, in
  the order of ``parameters``): effect fits have local minima;
- ``distinguish``: what measurement tells this effect apart from look-alikes
  (reported when two effects explain the same residuals);
- ``undefined_at_null``: parameters that mean nothing when the effect is off (the
  critical speed of a drag crisis whose drop is 0).  The likelihood ratio is then
  a maximum over them and neither chi-square nor the mixture holds (Davies 1987):
  its p-value comes from a parametric bootstrap (see :mod:`.nuisance`);
- ``constrains``: the effect *restricts* the current model instead of extending it
  (DLT parameters smoothed over time have fewer effective parameters than one
  calibration per frame).  It is judged by ΔAIC and by the reversed
  likelihood-ratio test of the restriction (see :mod:`.ranking`);
- ``physical``: (name, lower, upper) ranges the parameters may take in the physics the effect
  describes (narrower than the fit's bounds); a fitted value outside, or one the fit pushes to a
  bound, makes the diagnosis suspicious (:mod:`.suspicion`).

Parameters may be indexed per series or camera: an estimate ``k1[cam1]`` belongs
to the effect parameter ``k1`` (one copy per camera, each counted by AIC and by
the likelihood-ratio test).

One hook changes the model, for every kind: :meth:`Effect.apply` ``(values, model) -> model``
returns the kind's model with the effect's submodel switched on or changed (PyBaMM's
submodel options), and every experiment builds its model with :func:`apply_effects`,
the base model first, then each effect in order.  What ``model`` is belongs to the
kind: the point mass's friction and drag laws (``analysis.pointmass.effects.ForceLaws``),
the turn track's radius factors (``analysis.track.effects.TrackModel``), the DLT
calibrator's options (``analysis.dlt.effects.DLTModel``), the ski on snow
(``exudyn_models.ski_load.effects.SkiLoadModel``).  ``values`` holds the parameter
values (name -> value) of the point the model is evaluated at; it is None where the
model is built once for every value, its submodels taking their parameters when
evaluated (the point mass's laws, the DLT calibrator).  Each kind's effect class
(``effect_class`` of its experiment) says what its ``apply`` gets.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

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
    null_values: tuple[float, ...] = ()
    starts: tuple[tuple[float, ...], ...] = ()
    distinguish: str = ""
    undefined_at_null: tuple[str, ...] = ()
    constrains: bool = False
    #: how far the real law may differ from this effect's law, as a share of the change the effect
    #: makes to the model: an effect added after it must gain more than that (:func:`.decision.beyond_model_error`)
    shape_uncertainty: float = 0.1
    #: (parameter name, lower, upper): the physically sensible range of a parameter (:mod:`.suspicion`)
    physical: tuple[tuple[str, float, float], ...] = ()

    def __post_init__(self):
        if not isinstance(self.id, str) or not self.id.strip():
            raise ValueError(f"an effect needs a non-empty string id, got {self.id!r}")
        if isinstance(self.experiments, str):
            object.__setattr__(self, "experiments", (self.experiments,))
        k = len(self.parameters)
        if self.null_values and len(self.null_values) != k:
            raise ValueError(f"effect '{self.id}': {len(self.null_values)} null value(s) for {k} parameter(s)")
        for start in self.starts:
            if len(start) != k:
                raise ValueError(f"effect '{self.id}': a start has {len(start)} value(s) for {k} parameter(s)")
        unknown = set(self.undefined_at_null) - {p.name for p in self.parameters}
        if unknown:
            raise ValueError(f"effect '{self.id}': undefined_at_null names {sorted(unknown)}, not its parameters")
        unknown = {r[0] for r in self.physical} - {p.name for p in self.parameters}
        if unknown:
            raise ValueError(f"effect '{self.id}': physical names {sorted(unknown)}, not its parameters")
        for p, v in zip(self.parameters, self.null_values):
            if not p.lower <= v <= p.upper:
                raise ValueError(f"effect '{self.id}': null value {v} of {p.name} outside [{p.lower}, {p.upper}]")

    def applies_to(self, experiment: str) -> bool:
        return experiment in self.experiments

    def apply(self, values: Mapping[str, float] | None, model: Any) -> Any:
        """The kind's ``model`` with this effect in it (the one hook; see the module docstring).

        ``values``: parameter values (name -> value), or None where the kind's model takes its
        parameters when evaluated.  Return a new model; never change the one given."""
        raise NotImplementedError(f"effect '{self.id}' does not say how it changes the model: "
                                  "give its class an apply(values, model)")

    def needs(self, experiment) -> str | None:
        """Why this effect cannot be applied to ``experiment``'s data (None: it can), e.g. a
        sidecut depth the case does not give."""
        return None

    @property
    def parameter_names(self) -> list[str]:
        return [p.name for p in self.parameters]

    @property
    def null(self) -> dict[str, float]:
        """Parameter values at which the effect is off ({} when not declared)."""
        return dict(zip(self.parameter_names, self.null_values))

    def physical_range(self, name: str) -> tuple[float, float] | None:
        """The declared physical range of parameter ``name`` (None: not declared)."""
        for n, lo, hi in self.physical:
            if n == name:
                return float(lo), float(hi)
        return None

    def owns(self, name: str) -> bool:
        """Is ``name`` one of the effect's parameters, or an indexed copy of one (``k1[cam1]``)?"""
        base = name.split("[", 1)[0]
        return base in self.parameter_names and (base == name or name.endswith("]"))

    def on_bound(self) -> dict[str, bool]:
        """For each parameter: does its null value lie on one of its bounds?"""
        out = {}
        for p, v in zip(self.parameters, self.null_values):
            out[p.name] = bool((math.isfinite(p.lower) and v == p.lower) or (math.isfinite(p.upper) and v == p.upper))
        return out

    def start_dicts(self) -> list[dict[str, float]]:
        """The parameters' own start values first, then the declared further starts."""
        first = {p.name: p.start for p in self.parameters}
        return [first] + [dict(zip(self.parameter_names, s)) for s in self.starts]


def effect_ids(effects: Sequence[Effect]) -> list[str]:
    return [e.id for e in effects]


def apply_effects(effects: Sequence[Effect], model: Any, values: Mapping[str, float] | None = None) -> Any:
    """``model`` with every effect applied in order through :meth:`Effect.apply`."""
    for effect in effects:
        model = effect.apply(values, model)
    return model
