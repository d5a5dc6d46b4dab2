"""Point-mass identification of snow friction and drag area (Mössner ch. 2, abstracts 6.1 and 6.6).

Layers, each one job:

- ``geometry``: the constraint - fall-line profile z = h(x), 3-D track
  z = h(x, y), y = y(x), straight traverse on an inclined plane;
- ``forces``: friction laws (constant, velocity, load, piecewise) and drag laws
  (constant, crisis, roberts, schenau, posture, piecewise) behind one interface;
- ``model``: geometry + friction law + drag law, with the variational equations;
- ``solvers``: the ODE in arc length (default, with sensitivities) and the
  index-reduced DAE in Cartesian coordinates (cross-check and synthetic truth);
- ``experiments``: straight runs (photocell times), traverses (positions) and
  3-D paths; residuals in the units of the measurement and the fit;
- ``effects``: the effect ids of docs/cases.md (velocity_friction,
  reynolds_drag, load_friction);
- ``diagnosis``: the straight_run and traverse experiments of ``analysis.diagnosis``
  (registered with it, with the effects, through the ``skisnow.experiments`` entry points);
- ``synthetic``: case generators; ``coverage``: Monte-Carlo interval coverage;
  ``plot``: measured vs fitted and residuals.

Quick use::

    from analysis.cases import load_case
    from analysis.pointmass import experiment_from_case
    exp = experiment_from_case(load_case("analysis/pointmass/data/straight_run_synthetic"))
    fit = exp.fit()                                  # mu, cda, v0 with intervals
    better = exp.fit(effects=["velocity_friction"], start=fit)
"""
from .effects import EFFECTS, ForceLaws, PointMassEffect
from .runs import PathRun, PointMassExperiment, PointMassFit, StraightRun, Traverse, experiment_from_case
from .geometry import GridSurface, InclinedPlane, Profile, QuadraticSurface, Track3D, closed_form
from .model import PointMassModel
from .solvers import (LeftSurfaceError, ModelDomainError, NotReachedError, solve_dae, solve_ode)

__all__ = ["EFFECTS", "ForceLaws", "GridSurface", "InclinedPlane", "LeftSurfaceError", "ModelDomainError", "NotReachedError",
           "PathRun", "PointMassEffect", "PointMassExperiment", "PointMassFit", "PointMassModel", "Profile",
           "QuadraticSurface", "StraightRun", "Track3D", "Traverse", "closed_form", "experiment_from_case",
           "solve_dae", "solve_ode"]
