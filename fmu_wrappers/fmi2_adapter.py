"""The FMI 2.0 co-simulation binding of a ``Component`` (pythonfmu 0.7).

An FMU's entry script defines one class ``class <ModelIdentifier>(Fmi2Adapter)``
with ``component_class`` set (``build.py`` writes these scripts).  pythonfmu's
defaults that are replaced here: variables with units (``<UnitDefinitions>``
and ``unit`` attributes, which pythonfmu 0.7 cannot write), outputs declared
``initial="calculated"`` without a start value (every component computes its
outputs when initialization ends; FMI 2.0 section 2.2.7), the FMU state holding the component's complete
state instead of the registered variables only, and guarded entry points
(``adapter.py``).
"""
from __future__ import annotations

from xml.etree.ElementTree import SubElement

from pythonfmu import Boolean, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Status

from .adapter import ComponentAdapter, guard_value_access
from .units import DIMENSIONLESS, insert_unit_definitions

_TYPES = {"real": Real, "integer": Integer, "boolean": Boolean, "string": String}


class Fmi2Adapter(ComponentAdapter, Fmi2Slave):
    """Base of every skisnow FMI 2.0 slave; subclasses set ``component_class``."""

    def __init__(self, **kwargs):
        Fmi2Slave.__init__(self, **kwargs)
        self._init_component()
        c = self.component
        self.author = "skisnow"
        self.default_experiment = DefaultExperiment(start_time=0.0, stop_time=c.default_stop_time,
                                                    step_size=c.default_step)
        for var in c.variables:
            kwargs = dict(causality=getattr(Fmi2Causality, var.causality),
                          variability=getattr(Fmi2Variability, var.variability),
                          description=var.description or None,
                          getter=self._getter(var), setter=self._setter(var))
            if var.causality == "output":
                kwargs["initial"] = Fmi2Initial.calculated
            self.register_variable(_TYPES[var.kind](var.name, **kwargs), nested=False)
        self._real_names = {vr: v.name for vr, v in self.vars.items() if isinstance(v, Real)}

    # -- reals: read and written every communication step, straight to the component (adapter.py) --
    def get_real(self, vrs):
        return self._fast_get(self._real_names, Fmi2Slave.get_real, vrs, float("nan"))

    def set_real(self, vrs, values):
        self._fast_set(self._real_names, Fmi2Slave.set_real, vrs, values)

    # -- logging ----------------------------------------------------------------------
    def _log_error(self, message: str) -> None:
        self.log(message, Fmi2Status.error)

    def _log_info(self, message: str) -> None:
        self.log(message, Fmi2Status.ok)

    # -- model description with units ---------------------------------------------------
    def to_xml(self, model_options=None):
        root = super().to_xml(model_options or {})
        units = {v.name: v.unit for v in self.component.variables}
        for element in root.iter("ScalarVariable"):
            unit = units.get(element.get("name"), DIMENSIONLESS)
            real = element.find("Real")
            if real is not None and unit != DIMENSIONLESS:
                real.set("unit", unit)
        insert_unit_definitions(root, [v.unit for v in self.component.variables if v.kind == "real"])
        # outputs computed at initialization are initial unknowns (pythonfmu 0.7 does not list them)
        structure = root.find("ModelStructure")
        calculated = [str(i + 1) for i, e in enumerate(root.iter("ScalarVariable"))
                      if e.get("causality") == "output" and e.get("initial") == "calculated"]
        if calculated:
            unknowns = SubElement(structure, "InitialUnknowns")
            for index in calculated:
                SubElement(unknowns, "Unknown", attrib={"index": index})
        return root


# every other get/set logs instead of raising (see adapter.py)
guard_value_access(Fmi2Adapter, Fmi2Slave,
                   getters={"get_integer": 0, "get_boolean": False, "get_string": ""},
                   setters=("set_integer", "set_boolean", "set_string"))

