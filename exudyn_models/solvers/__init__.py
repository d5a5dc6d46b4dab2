"""Solvers: Exudyn statics of the ski on snow, and the independent scipy BVP (Eq. 5.8/5.9)."""
from .running_surface import NoTurnRadiusError, RunningSurface
from .scipy_bvp import BVPSolution, SeedBVP
from .static import ConvergenceError, StaticSolution, solve_for_edging_torque, solve_static

__all__ = ["BVPSolution", "ConvergenceError", "NoTurnRadiusError", "RunningSurface", "SeedBVP",
           "StaticSolution", "solve_for_edging_torque", "solve_static"]
