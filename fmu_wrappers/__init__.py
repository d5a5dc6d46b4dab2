"""skisnow's FMI co-simulation components and the co-simulation master.

Layers inside this package (each uses only the ones above it):

* ``component``, ``units``, ``state_bytes``: an FMI-version-free component
  (variables with units and variability, stepping, state save/restore) and its
  serialization;
* ``exudyn_stepper``, ``exudyn_component``: the base for Exudyn-backed components;
* ``mass_spring``, ``skier``: concrete components;
* ``fmi2_adapter``, ``fmi3_adapter``: the pythonfmu / pythonfmu3 bindings;
* ``catalog``, ``build``: which FMUs exist and how they are built;
* ``coupling_acceleration``, ``master``, ``convergence``, ``turn``: the co-simulation master on fmpy
  (with IQN-ILS for iterated steps) and its studies.
"""
import os as _os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")
