"""Lieu and Mote's empirical strength of ice against an edged ski (Mössner Eq. 4.5).

    F = (16120 / sin^3.7(theta) - 15510) * (39.37 d)^(0.7 - 0.37 theta)   [N/m]

with the penetration depth d in m (39.37 d is d in inches) and the edge angle
theta in *degrees*, as the thesis prints it ("Eindringtiefe von d [m] und einem
Kantwinkel von theta [deg]").  For snow the authors give the factor 0.02.

Read literally the exponent 0.7 - 0.37 theta is about -24 at theta = 67 deg, which
makes F astronomically large below one inch of penetration and vanishingly small
above it.  ``exponent_angle="rad"`` evaluates the exponent with theta in radians
(0.7 - 0.37 * 1.17 = 0.27 at 67 deg), the reading under which Sec. 4.4.2's
conclusion (snow is sheared at the end of the measured turn) holds; see
docs/turns.md.  The factor in front always uses sin(theta) of the angle itself.
"""
from __future__ import annotations

import numpy as np

from ._checks import angle_array, length_array, positive_array

SNOW_FACTOR = 0.02
"""Lieu and Mote's correction factor from ice to snow (Sec. 4.2.1)."""

METRES_TO_INCHES = 39.37


def lieu_mote_strength(depth, edge_angle, *, medium: str = "snow", exponent_angle: str = "deg"):
    """Edge load per unit length [N/m] that ice (``medium="ice"``) or snow (factor
    0.02, ``medium="snow"``) can carry at penetration ``depth`` [m] and
    ``edge_angle`` [rad] (Eq. 4.5).  ``exponent_angle`` "deg" (as printed) or "rad"."""
    d = length_array(positive_array(depth, "depth"), "depth")
    theta = angle_array(edge_angle, "edge_angle", lower=0.0, upper=np.pi / 2)
    if np.any(theta <= 0):
        raise ValueError(f"edge_angle must be > 0 (Eq. 4.5 divides by sin(theta)), got {edge_angle!r}")
    factors = {"ice": 1.0, "snow": SNOW_FACTOR}
    if medium not in factors:
        raise ValueError(f"medium must be 'ice' or 'snow', got {medium!r}")
    units = {"deg": np.degrees(theta), "rad": theta}
    if exponent_angle not in units:
        raise ValueError(f"exponent_angle must be 'deg' (as printed) or 'rad', got {exponent_angle!r}")
    exponent = 0.7 - 0.37 * units[exponent_angle]
    with np.errstate(over="ignore"):
        F = (16120.0 / np.sin(theta) ** 3.7 - 15510.0) * (METRES_TO_INCHES * d) ** exponent
    F = factors[medium] * F
    return float(F) if F.ndim == 0 else F
