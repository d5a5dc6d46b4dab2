"""Force submodels of the point mass: friction laws and drag laws, one interface each."""
from .drag import (DRAG_LAWS, ConstantDrag, CrisisDrag, DragLaw, PiecewiseDrag, PostureDrag,
                   RobertsDrag, SchenauDrag, make_drag)
from .friction import (FRICTION_LAWS, ConstantFriction, FrictionLaw, LoadFriction, PiecewiseFriction,
                       VelocityFriction, make_friction)
from .segments import TimeSegments

__all__ = ["DRAG_LAWS", "FRICTION_LAWS", "ConstantDrag", "ConstantFriction", "CrisisDrag", "DragLaw",
           "FrictionLaw", "LoadFriction", "PiecewiseDrag", "PiecewiseFriction", "PostureDrag",
           "RobertsDrag", "SchenauDrag", "TimeSegments", "VelocityFriction", "make_drag", "make_friction"]
