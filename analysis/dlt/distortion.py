"""Radial lens distortion as an extension of the 11-parameter DLT (Mössner Sec. 1.2).

The thesis omits distortion models (Marzan & Karara's did not improve its
setups); here it is an option, off by default, and the diagnosis effect
``lens_distortion``.  The model is OpenCV's radial part in the normalized
coordinates of the pinhole that the DLT parameters describe:

    x_d = c + (x - c) (1 + k1 r^2 + k2 r^4),    r^2 = x_n^2 + y_n^2,

with x the undistorted DLT projection (Eq. 1.1), c = (u0, v0) the principal
point and (x_n, y_n) = K^-1 (x, 1) the coordinates in focal lengths (K from
the parameters; ``k1``, ``k2`` are dimensionless and the same numbers as
OpenCV's).  r^2 is invariant under the isotropic image scaling of
:mod:`.scaling`, so the same k apply in the scaled frame.  The functions use
only arithmetic and ``sqrt``, so they accept complex input (the complex-step
derivatives of :mod:`.refine`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model import project

TERMS = {"k1": 1, "k1k2": 2}


@dataclass(frozen=True)
class RadialDistortion:
    """Which radial terms to fit: ``"k1"`` or ``"k1k2"`` (one set per camera)."""

    terms: str = "k1"

    def __post_init__(self):
        if self.terms not in TERMS:
            raise ValueError(f"distortion terms must be one of {sorted(TERMS)}, got {self.terms!r}")

    @property
    def n(self) -> int:
        return TERMS[self.terms]

    @property
    def names(self) -> tuple[str, ...]:
        return ("k1",) if self.n == 1 else ("k1", "k2")


def pinhole(b: np.ndarray) -> tuple[np.ndarray, ...]:
    """(u0, v0, fx, fy, s) of K = [[fx, s, u0], [0, fy, v0], [0, 0, 1]] from b (..., 11).

    From the rows m1, m2, m3 of the left 3 x 3 of P by dot products only
    (m3 = lambda r3, m2 = lambda (fy r2 + v0 r3), m1 = lambda (fx r1 + s r2 + u0 r3)).
    """
    m1, m2, m3 = b[..., 0:3], b[..., 4:7], b[..., 8:11]
    l2 = np.sum(m3 * m3, axis=-1)
    u0 = np.sum(m1 * m3, axis=-1) / l2
    v0 = np.sum(m2 * m3, axis=-1) / l2
    fy = np.sqrt(np.sum(m2 * m2, axis=-1) / l2 - v0 * v0)
    s = (np.sum(m1 * m2, axis=-1) / l2 - u0 * v0) / fy
    fx = np.sqrt(np.sum(m1 * m1, axis=-1) / l2 - u0 * u0 - s * s)
    return u0, v0, fx, fy, s


def distortion_centre(b, centre):
    """The distortion centre (..., 2): ``centre`` when given, else the principal point of ``b``."""
    if centre is None:
        u0, v0, *_ = pinhole(b)
        return np.stack([u0, v0], axis=-1)
    return np.broadcast_to(centre, np.broadcast_shapes(np.shape(b)[:-1], np.shape(centre)[:-1]) + (2,))


def radius2(xy: np.ndarray, b: np.ndarray, centre: np.ndarray | None = None) -> np.ndarray:
    """r^2 (..., n) of image points (..., n, 2) in focal lengths from the distortion centre.

    The centre is ``centre`` (..., 2) when given, else the principal point of b.
    """
    u0, v0, fx, fy, s = pinhole(b)
    c = distortion_centre(b, centre)[..., None, :]
    yn = (xy[..., 1] - c[..., 1]) / fy[..., None]
    xn = (xy[..., 0] - c[..., 0] - s[..., None] * yn) / fx[..., None]
    return xn * xn + yn * yn


def _factor(r2, k):
    factor = 1.0 + k[..., 0:1] * r2
    if k.shape[-1] > 1:
        factor = factor + k[..., 1:2] * r2 * r2
    return factor[..., None]


def distort(xy: np.ndarray, b: np.ndarray, k: np.ndarray, centre: np.ndarray | None = None) -> np.ndarray:
    """Distorted image points (..., n, 2) from undistorted ones; ``k`` (..., m) with m = 1 or 2."""
    k = np.asarray(k)
    c = distortion_centre(b, centre)[..., None, :]
    return c + (xy - c) * _factor(radius2(xy, b, centre), k)


def project_distorted(b: np.ndarray, XYZ: np.ndarray, k: np.ndarray | None,
                      centre: np.ndarray | None = None) -> np.ndarray:
    """Eq. 1.1 followed by the radial distortion (k None: the plain DLT)."""
    xy = project(b, XYZ)
    return xy if k is None else distort(xy, b, k, centre)


def undistort(xy_d: np.ndarray, b: np.ndarray, k: np.ndarray, centre: np.ndarray | None = None,
              iterations: int = 30) -> np.ndarray:
    """Invert :func:`distort` by fixed-point iteration (converges for |k r^2| well below 1)."""
    k = np.asarray(k)
    xy = np.array(xy_d, dtype=float)
    c = distortion_centre(b, centre)[..., None, :]
    for _ in range(iterations):
        xy = c + (xy_d - c) / _factor(radius2(xy, b, centre), k)
    return xy
