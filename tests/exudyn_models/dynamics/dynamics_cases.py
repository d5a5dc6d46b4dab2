"""Small systems shared by the dynamics tests (coarse meshes, short times: see benchmarks for long runs)."""
import math

import numpy as np

from exudyn_models.dynamics import DrivenSki
from exudyn_models.foundation import CoulombFriction, SideGuidance
from exudyn_models.ski import preset
from exudyn_models.snow import ElasticSnow

K_SOFT = 6.25e6          # N/m^3, the seed's "rather soft snow" (Sec. 5.2)


def driven(snow=None, *, elements=8, friction=0.05, p_ult=100e3, turn_radius="ski", **kw):
    ski = DrivenSki(preset("A"), snow or ElasticSnow(K_SOFT), speed=10.0, edge_angle=math.radians(20.0),
                    elements=elements, friction=CoulombFriction(friction) if friction else None,
                    guidance=SideGuidance(p_ult) if p_ult else None, turn_radius=turn_radius, **kw)
    return ski


def dense(trip, n):
    K = np.zeros((n, n))
    np.add.at(K, (trip[:, 0].astype(int), trip[:, 1].astype(int)), trip[:, 2])
    return K
