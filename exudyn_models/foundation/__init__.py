"""The snow foundation: where the running surface meets the snow (Eq. 5.7, f3, m3), and,
for time simulation, the tangential snow forces and the moving snow."""
from .foundation import DynamicLoads, SnowFoundation, SurfaceState, concatenate_maps, kinematic_derivatives
from .kinematics import PointMaps
from .snow_frame import CarvingFrame, StillSnow, slope_gravity
from .traction import CoulombFriction, SideGuidance, TractionTerms, WallState
from .width import WidthIntegral, contact_segment, contact_segment_integral, fixed_points_integral

__all__ = ["CarvingFrame", "CoulombFriction", "DynamicLoads", "PointMaps", "SideGuidance", "SnowFoundation",
           "StillSnow", "SurfaceState", "TractionTerms", "WallState", "WidthIntegral", "concatenate_maps", "contact_segment",
           "contact_segment_integral", "fixed_points_integral", "kinematic_derivatives", "slope_gravity"]
