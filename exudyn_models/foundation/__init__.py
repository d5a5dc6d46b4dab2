"""The snow foundation: where the running surface meets the snow (Eq. 5.7, f3, m3)."""
from .foundation import SnowFoundation, SurfaceState
from .kinematics import PointMaps
from .width import WidthIntegral, contact_segment, contact_segment_integral, fixed_points_integral

__all__ = ["PointMaps", "SnowFoundation", "SurfaceState", "WidthIntegral", "contact_segment",
           "contact_segment_integral", "fixed_points_integral"]
