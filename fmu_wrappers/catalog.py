"""The FMUs skisnow builds: short name, component class, model identifiers, what they need.

Each FMU's entry script gets a file name unique to the FMU and FMI version
(``skisnow_mass_spring.py``, ``skisnow_mass_spring_fmi3.py``, ...): pythonfmu
imports the script as a top-level module, and two FMUs whose scripts share a
file name cannot be loaded in one process (the second would get the first's
module).  The ski and sledge FMUs wrap ``exudyn_models.dynamics`` and bundle
``exudyn_models`` and ``analysis`` too.
"""
from __future__ import annotations

import importlib
import re
from dataclasses import dataclass

from .component import Component


@dataclass(frozen=True)
class FmuSpec:
    name: str                 # command-line name
    component: str            # "module:Class"
    identifier: str           # FMI 2.0 model identifier (= FMU file stem); FMI 3.0 appends "Fmi3"
    packages: tuple[str, ...] = ("fmu_wrappers",)   # project packages bundled into the FMU
    runtime: tuple[str, ...] = ("numpy",)           # what the importing Python must have installed

    def model_identifier(self, fmi_version: int) -> str:
        return self.identifier if fmi_version == 2 else f"{self.identifier}Fmi{fmi_version}"

    def script_name(self, fmi_version: int) -> str:
        """Unique module file name of the FMU's entry script (snake case of the identifier)."""
        return re.sub(r"(?<!^)(?=[A-Z])", "_", self.model_identifier(fmi_version)).lower() + ".py"

    def component_class(self) -> type[Component]:
        module, _, cls = self.component.partition(":")
        return getattr(importlib.import_module(module), cls)


CATALOG: dict[str, FmuSpec] = {spec.name: spec for spec in (
    FmuSpec("mass_spring", "fmu_wrappers.mass_spring:MassSpringComponent", "SkisnowMassSpring",
            runtime=("numpy", "exudyn")),
    FmuSpec("skier", "fmu_wrappers.skier:SkierComponent", "SkisnowSkier",
            packages=("fmu_wrappers", "analysis")),     # analysis.knobs: the declarations (skier_knobs.py)
    FmuSpec("ski", "fmu_wrappers.ski:SkiComponent", "SkisnowSki",
            packages=("fmu_wrappers", "exudyn_models", "analysis"), runtime=("numpy", "scipy", "exudyn")),
    FmuSpec("sledge", "fmu_wrappers.sledge:SledgeComponent", "SkisnowSledge",
            packages=("fmu_wrappers", "exudyn_models", "analysis"), runtime=("numpy", "scipy", "exudyn")),
)}


def spec(name: str) -> FmuSpec:
    """The catalog entry ``name``; ``ValueError`` naming the known ones otherwise."""
    if name not in CATALOG:
        raise ValueError(f"unknown FMU '{name}'; known: {', '.join(CATALOG)}")
    return CATALOG[name]
