"""Howe's carved-turn formulas: turn radii, forces, the skiing equation, sideslip and
shear strength (seed chapter 4 and Sec. 5.1-5.2).  SI units, angles in radians."""
from .forces import (G_SEED, TurnForces, lateral_force, lateral_to_normal_ratio, normal_force,
                     sideslips, turn_forces)
from .sidecut import (depth_difference, edge_offset, penetration_from_turn_radius, sidecut_depth,
                   ski_radius, turn_radius_hard, turn_radius_soft, turn_radius_soft_snow_depth)
from .shear_strength import SNOW_FACTOR, lieu_mote_strength
from .skiing_equation import (NoCarvedTurnError, SkiingEquationSolution, carving_speed_range,
                              solve_skiing_equation, solve_skiing_equation_angulation)

__all__ = ["G_SEED", "NoCarvedTurnError", "SNOW_FACTOR", "SkiingEquationSolution", "TurnForces",
           "carving_speed_range", "depth_difference", "edge_offset", "lateral_force",
           "lateral_to_normal_ratio", "lieu_mote_strength", "normal_force",
           "penetration_from_turn_radius", "sidecut_depth", "sideslips", "ski_radius",
           "solve_skiing_equation", "solve_skiing_equation_angulation", "turn_forces",
           "turn_radius_hard", "turn_radius_soft", "turn_radius_soft_snow_depth"]
