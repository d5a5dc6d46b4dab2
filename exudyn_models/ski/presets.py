"""Preset skis of the seed.

Ski A and ski B of Tab. 5.1 (Sec. 5.2): projected length l = 1.79 m, contact
length L = 1.60 m, sidecut D = 20.5 / 15.0 mm, mass 3.8 / 3.7 kg, EI max 763 /
631 N m^2 and mean 246 / 235 N m^2 with ski A having the softer ends, GJ = 1.2 EI.
Fig. 5.6 (geometry) and Fig. 5.7 (EI) are not numeric, so the profiles are
*reconstructions*: ski A "more waisted, with wider shovel and tail" and "thicker
than ski B"; EI a bell over the binding plate matching max and mean exactly.
Tab. 5.1 is not consistent with Eq. 5.2: L^2/(8D) gives R = 15.61 / 21.33 m,
not 15.8 / 20.9 m.  The seed's own computations used R = 15.8 / 20.9 m (Tab.
5.3's r_hard column is R cos(phi) with them), so the presets keep L = 1.60 m and
R and have D = L^2/(8R) = 20.25 / 15.31 mm instead of 20.5 / 15.0 mm.

The four skis V, B, A, H of Tab. 4.1 (Völkl RS P20, Blizzard Carver, Atomic RS
Arc, Head Cyber Space) are known by widths, contact length K and ski length only;
their stiffness is not given, so they get a generic carving-ski EI profile.
"""
from __future__ import annotations

from typing import Callable

from .build import ski_from_summary, stiffness_profile
from .ski import Ski

_RECONSTRUCTED = ("profiles reconstructed from Tab. 5.1 summary values (Fig. 5.6/5.7 are not numeric)",)


def _waist_for_radius(radius: float, tail: float, shovel: float, contact_length: float = 1.60) -> float:
    """Waist width that gives the ski radius R = L^2 / (8 D) with D = (T + S - 2W)/4."""
    D = contact_length ** 2 / (8.0 * radius)
    return (tail + shovel - 4.0 * D) / 2.0


def ski_A() -> Ski:
    """Ski A of Tab. 5.1 (reconstructed profiles)."""
    return ski_from_summary(
        contact_length=1.60, length=1.79, tail_width=0.100, shovel_width=0.110,
        waist_width=_waist_for_radius(15.80, 0.100, 0.110),
        mass=3.8, EI=lambda x: stiffness_profile(x, peak=763.0, mean=246.0, tail_end=30.0, shovel_end=12.0),
        thickness=lambda x: _thickness(x, 0.022, 0.008), name="A", notes=_RECONSTRUCTED)


def ski_B() -> Ski:
    """Ski B of Tab. 5.1 (reconstructed profiles)."""
    return ski_from_summary(
        contact_length=1.60, length=1.79, tail_width=0.088, shovel_width=0.104,
        waist_width=_waist_for_radius(20.90, 0.088, 0.104),
        mass=3.7, EI=lambda x: stiffness_profile(x, peak=631.0, mean=235.0, tail_end=60.0, shovel_end=30.0),
        thickness=lambda x: _thickness(x, 0.019, 0.008), name="B", notes=_RECONSTRUCTED)


def _thickness(x, d_max, d_end):
    import numpy as np
    x = np.asarray(x, dtype=float)
    u = np.clip(np.where(x < 0, x / x[0], x / x[-1]), 0.0, 1.0)
    return d_end + (d_max - d_end) * np.cos(0.5 * np.pi * u) ** 2


PRESETS: dict[str, Callable[[], Ski]] = {"A": ski_A, "B": ski_B}


def preset(name: str) -> Ski:
    """A preset ski by name (case-insensitive)."""
    key = name.upper() if name.upper() in PRESETS else name
    try:
        return PRESETS[key]()
    except KeyError:
        raise ValueError(f"unknown ski preset '{name}'; presets: {sorted(PRESETS)}") from None
