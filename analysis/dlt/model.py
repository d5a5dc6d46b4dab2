"""The 11-parameter direct linear transformation (Mössner Eq. 1.1 = Eq. 6.2).

    x = (b1 X + b2 Y + b3 Z + b4) / (b9 X + b10 Y + b11 Z + 1)
    y = (b5 X + b6 Y + b7 Z + b8) / (b9 X + b10 Y + b11 Z + 1)

``b`` is an array whose last axis holds b1..b11; every function here is
batched over the leading axes.  The same transformation as a 3 x 4 camera
matrix is ``P = [[b1 b2 b3 b4], [b5 b6 b7 b8], [b9 b10 b11 1]]``; the camera
centre, the optical axis and the pinhole intrinsics follow from ``P``
(Hartley & Zisserman, ch. 6) and are what the thesis relates the ten free
parameters to (camera position, orientation, zoom, image centre).
"""
from __future__ import annotations

import numpy as np

N_PARAMS = 11


def matrix_from_dlt(b: np.ndarray) -> np.ndarray:
    """3 x 4 camera matrices (..., 3, 4) from DLT parameters (..., 11)."""
    b = np.asarray(b)
    one = np.ones(b.shape[:-1] + (1,), dtype=b.dtype)
    return np.concatenate([b, one], axis=-1).reshape(b.shape[:-1] + (3, 4))


def dlt_from_matrix(P: np.ndarray) -> np.ndarray:
    """DLT parameters (..., 11) of camera matrices (..., 3, 4), normalized by P[2, 3].

    P[2, 3] is the depth of the object origin seen from the camera (times a scale);
    a camera whose principal plane passes through the object origin has no
    11-parameter form and gives non-finite values.
    """
    P = np.asarray(P)
    flat = P.reshape(P.shape[:-2] + (12,))
    with np.errstate(divide="ignore", invalid="ignore"):
        return flat[..., :11] / flat[..., 11:12]


def project(b: np.ndarray, XYZ: np.ndarray) -> np.ndarray:
    """Image coordinates (..., n, 2) of object points (..., n, 3) by Eq. 1.1.

    ``b`` has shape (..., 11) and broadcasts against the leading axes of ``XYZ``.
    """
    b = np.asarray(b)[..., None, :]
    X, Y, Z = XYZ[..., 0], XYZ[..., 1], XYZ[..., 2]
    w = b[..., 8] * X + b[..., 9] * Y + b[..., 10] * Z + 1.0
    x = (b[..., 0] * X + b[..., 1] * Y + b[..., 2] * Z + b[..., 3]) / w
    y = (b[..., 4] * X + b[..., 5] * Y + b[..., 6] * Z + b[..., 7]) / w
    return np.stack([x, y], axis=-1)


def project_jacobian(b: np.ndarray, XYZ: np.ndarray) -> np.ndarray:
    """d(x, y)/d(b1..b11) (..., n, 2, 11) of :func:`project`, in closed form from Eq. 1.1.

    With w = b9 X + b10 Y + b11 Z + 1: dx/d(b1..b4) = (X, Y, Z, 1) / w, dy/d(b5..b8) the same,
    and d(x, y)/d(b9..b11) = -(x, y) (X, Y, Z) / w.
    """
    xy = project(b, XYZ)
    X = np.broadcast_to(XYZ, xy.shape[:-1] + (3,))
    w = denominator(b, XYZ)[..., None]
    h = np.concatenate([X, np.ones_like(X[..., :1])], axis=-1) / w        # (..., n, 4)
    J = np.zeros(xy.shape + (11,), dtype=np.result_type(h, xy))
    J[..., 0, 0:4] = h
    J[..., 1, 4:8] = h
    J[..., :, 8:11] = -xy[..., :, None] * h[..., None, :3]
    return J


def denominator(b: np.ndarray, XYZ: np.ndarray) -> np.ndarray:
    """b9 X + b10 Y + b11 Z + 1 (..., n): the point's depth over the depth of the origin."""
    b = np.asarray(b)[..., None, :]
    return b[..., 8] * XYZ[..., 0] + b[..., 9] * XYZ[..., 1] + b[..., 10] * XYZ[..., 2] + 1.0


def camera_centre(b: np.ndarray) -> np.ndarray:
    """Camera position (..., 3): the null vector of P, M C = -(b4, b8, 1)."""
    P = matrix_from_dlt(b)
    return np.linalg.solve(P[..., :3], -P[..., 3:4])[..., 0]


def optical_axis(b: np.ndarray) -> np.ndarray:
    """Unit viewing direction (..., 3), from the camera into the scene: sign(det M) m3."""
    P = matrix_from_dlt(b)
    M = P[..., :3]
    m3 = M[..., 2, :]
    sign = np.sign(np.linalg.det(M))[..., None]
    return sign * m3 / np.linalg.norm(m3, axis=-1, keepdims=True)


def intrinsics(b: np.ndarray) -> dict[str, np.ndarray]:
    """Principal point (u0, v0), focal lengths (fx, fy) in image units and skew angle.

    From the rows m1, m2, m3 of M (left 3 x 3 of P): u0 = m1.m3 / |m3|^2,
    v0 = m2.m3 / |m3|^2, fy = |m2 x m3| / |m3|^2, fx = |m1 x m3| sin(theta) / |m3|^2,
    where theta is the angle between the image axes; theta = 90 deg exactly when
    the Hatze relation (Eq. 1.2) holds.
    """
    P = matrix_from_dlt(b)
    m1, m2, m3 = P[..., 0, :3], P[..., 1, :3], P[..., 2, :3]
    n3 = np.sum(m3 * m3, axis=-1)
    u0 = np.sum(m1 * m3, axis=-1) / n3
    v0 = np.sum(m2 * m3, axis=-1) / n3
    c13 = np.cross(m1, m3)
    c23 = np.cross(m2, m3)
    a13 = np.linalg.norm(c13, axis=-1)
    a23 = np.linalg.norm(c23, axis=-1)
    cos_theta = np.sum(c13 * c23, axis=-1) / (a13 * a23)
    sin_theta = np.sqrt(np.clip(1.0 - cos_theta ** 2, 0.0, 1.0))
    return {"u0": u0, "v0": v0, "fx": a13 * sin_theta / n3,
            "fy": a23 / n3, "skew_deg": np.degrees(np.arcsin(np.clip(cos_theta, -1, 1)))}


def translate(b: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """DLT parameters for object coordinates measured from ``origin`` (..., 3).

    With X = X' + origin, P' = P T(origin), renormalized so that the
    denominator is 1 at the new origin.
    """
    P = matrix_from_dlt(b)
    origin = np.asarray(origin, dtype=float)
    P2 = P.copy()
    P2[..., :, 3] = P[..., :, 3] + np.einsum("...ij,...j->...i", P[..., :, :3], origin)
    return dlt_from_matrix(P2)
