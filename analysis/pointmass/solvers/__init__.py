"""Solvers of the point-mass model: the ODE in arc length (default) and the index-reduced DAE."""
from .dae import DaeSolution, solve_dae
from .ode import solve_ode
from .trajectory import LeftSurfaceError, ModelDomainError, NotReachedError, StopInfo, Trajectory

__all__ = ["DaeSolution", "LeftSurfaceError", "ModelDomainError", "NotReachedError", "StopInfo",
           "Trajectory", "solve_dae", "solve_ode"]
