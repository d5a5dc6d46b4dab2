"""Study models: what a sweep can vary, what it gets back, and the function that computes it.

A study model is a plain description of a point function: the parameters it
takes (unit, default, valid range or choices), the outputs it returns (unit,
kind) and ``evaluate(point: dict) -> dict``, a top-level importable function so
that Dask workers can import it by name.  The engine knows no physics; a domain
registers its models here (``exudyn_models`` registers ``carved_turn``), the same
way domains register effects with :mod:`analysis.diagnosis`.

A model reports non-convergence either by raising, or by returning
``{"converged": False, "reason": "..."}``; either way the point is recorded as
failed with that reason and the other outputs are dropped (a non-converged
solve returns nothing that looks like a result).

Models are found by name after their module has been imported, through the
``skisnow.study_models`` entry-point group of installed packages, or directly as
``"package.module:ATTRIBUTE"`` (a :class:`StudyModel` object).
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

from ..knobs import Knob, knob_named
from ..plugins import EntryPointModules

ENTRY_POINT_GROUP = "skisnow.study_models"
_PLUGINS = EntryPointModules(ENTRY_POINT_GROUP)

OUTPUT_KINDS = ("float", "int", "bool", "str")


#: One input of a study model: the knob declaration of :mod:`analysis.knobs` (a model may take a
#: domain's own declarations, e.g. the snow laws' constants, unchanged or ``renamed``).
StudyParameter = Knob


@dataclass(frozen=True)
class StudyOutput:
    """One result of a study model: ``kind`` is float, int, bool or str."""

    name: str
    unit: str = ""
    kind: str = "float"
    description: str = ""

    def __post_init__(self):
        if self.kind not in OUTPUT_KINDS:
            raise ValueError(f"output '{self.name}': kind must be one of {OUTPUT_KINDS}, got '{self.kind}'")


@dataclass(frozen=True)
class StudyModel:
    """A registered point function with its parameters and outputs.

    ``evaluate`` must be a module-level function (workers import it by name).
    ``version`` enters the identity of a sweep: bump it when the physics
    changes, so that an old output folder is not resumed with new code.
    ``plots`` are default plot descriptions (see :mod:`analysis.studies.plots`)
    and ``references`` named reference curves those plots may draw, each
    ``f(columns: dict[str, list]) -> list[(x, y, label)]``.
    """

    name: str
    evaluate: Callable[[dict], dict]
    parameters: tuple[StudyParameter, ...]
    outputs: tuple[StudyOutput, ...]
    description: str = ""
    version: str = "1"
    plots: tuple[Mapping[str, Any], ...] = ()
    references: Mapping[str, Callable] = field(default_factory=dict)

    def __post_init__(self):
        if callable(self.parameters):
            object.__setattr__(self, "parameters", LiveParameters(self.parameters))
        module = getattr(self.evaluate, "__module__", None)
        qualname = getattr(self.evaluate, "__qualname__", "")
        if module in (None, "__main__") or "<" in qualname:
            raise ValueError(f"study model '{self.name}': evaluate must be a top-level function of an "
                             f"importable module (got {module}:{qualname}); Dask workers import it by name")
        for kind, items in (("parameter", self.parameters), ("output", self.outputs)):
            names = [item.name for item in items]
            twice = sorted({n for n in names if names.count(n) > 1})
            if twice:
                raise ValueError(f"study model '{self.name}': {kind}(s) {twice} declared twice")
        both = sorted(set(self.parameter_names) & set(self.output_names))
        if both:
            raise ValueError(f"study model '{self.name}': {both} are both parameter and output")

    @property
    def parameter_names(self) -> list[str]:
        return [p.name for p in self.parameters]

    @property
    def output_names(self) -> list[str]:
        return [o.name for o in self.outputs]

    @property
    def function_name(self) -> str:
        return f"{self.evaluate.__module__}:{self.evaluate.__qualname__}"

    def parameter(self, name: str) -> StudyParameter:
        return knob_named(self.parameters, name, f"study model '{self.name}'")

    def output(self, name: str) -> StudyOutput:
        for o in self.outputs:
            if o.name == name:
                return o
        raise KeyError(f"study model '{self.name}' has no output '{name}'; its outputs are {self.output_names}")

    def defaults(self) -> dict[str, Any]:
        return {p.name: p.default for p in self.parameters}


class LiveParameters(Sequence):
    """The parameters ``make()`` returns, read anew on each use."""

    def __init__(self, make: Callable[[], Sequence[StudyParameter]]):
        self.make = make

    def __getitem__(self, index):
        return tuple(self.make())[index]

    def __len__(self) -> int:
        return len(tuple(self.make()))

    def __iter__(self):
        return iter(tuple(self.make()))

    def __repr__(self) -> str:
        return f"LiveParameters({tuple(self.make())!r})"


_MODELS: dict[str, StudyModel] = {}


def register_model(model: StudyModel, *, replace: bool = False) -> StudyModel:
    """Make ``model`` available to sweeps under ``model.name``."""
    old = _MODELS.get(model.name)
    if old is not None and old is not model and not replace:
        if old.function_name != model.function_name:
            raise ValueError(f"a study model named '{model.name}' is already registered "
                             f"({old.function_name}); pass replace=True")
    _MODELS[model.name] = model
    return model


def unregister_model(name: str) -> None:
    _MODELS.pop(name, None)


def load_plugins() -> dict[str, str]:
    """Import the modules of the entry-point group once; return import errors by name."""
    return _PLUGINS.load()


def model_names() -> list[str]:
    load_plugins()
    return sorted(_MODELS)


def get_model(name: str) -> StudyModel:
    """The model registered as ``name``, or the object ``"package.module:ATTRIBUTE"``."""
    if ":" in name:
        module_name, _, attribute = name.partition(":")
        try:
            obj = getattr(importlib.import_module(module_name), attribute)
        except (ImportError, AttributeError) as exc:
            raise KeyError(f"cannot load study model '{name}': {type(exc).__name__}: {exc}") from None
        if not isinstance(obj, StudyModel):
            raise KeyError(f"'{name}' is a {type(obj).__name__}, not a StudyModel")
        return obj
    load_plugins()
    try:
        return _MODELS[name]
    except KeyError:
        hint = _PLUGINS.hint(name)
        raise KeyError(f"no study model named '{name}'{hint}; registered: {sorted(_MODELS)}") from None


