"""Reconstruction of object points from k >= 2 calibrated cameras (Mössner Eq. 1.4).

Each camera j with DLT parameters b^j and image point (x^j, y^j) gives two rows

    (b1 - x b9, b2 - x b10, b3 - x b11) s = x - b4
    (b5 - y b9, b6 - y b10, b7 - y b11) s = y - b8

of ``B s = c``, solved by least squares (default) or total least squares.
Batched over points: b (N, K, 11), xy (N, K, 2), mask (N, K) of the cameras
that see each point.  ``origin`` shifts the object frame before solving (the
parameters are renormalized so that each camera's denominator is 1 there,
which balances the rows of the cameras); ``refine`` reweights the rows by the
denominators at the current estimate, so that the least-squares residuals
approach image units.  The angle between the optical axes is reported
because small angles inflate the error along them (Mössner Tab. 1.2).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model import translate

METHODS = ("ls", "tls")

OK = "ok"
SINGLE_CAMERA = "single_camera"
DEGENERATE = "degenerate"


@dataclass
class Reconstruction:
    """N reconstructed points.

    ``XYZ`` (N, 3), NaN where the status is not ``"ok"``; ``residuals`` (N, K, 2)
    reprojection residuals in image units (measured minus model); ``axis_angle``
    (N,) the angle [rad] between the optical axes of the most nearly orthogonal
    pair of cameras used; ``dop`` (N, 3) the standard deviation of X, Y, Z per
    unit image noise (m per image unit, from (B^T W B)^-1 with rows in image
    units); ``n_cameras`` (N,).
    """

    XYZ: np.ndarray
    status: np.ndarray
    n_cameras: np.ndarray
    residuals: np.ndarray
    axis_angle: np.ndarray
    dop: np.ndarray
    covariance_unit: np.ndarray
    condition: np.ndarray

    @property
    def ok(self) -> np.ndarray:
        return self.status == OK

    @property
    def axis_angle_deg(self) -> np.ndarray:
        return np.degrees(self.axis_angle)


def system(b: np.ndarray, xy: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """B (N, 2K, 3) and c (N, 2K) of Eq. 1.4, rows of unused cameras zero."""
    N, K = mask.shape
    m = mask[..., None].astype(float)
    x, y = xy[..., 0:1], xy[..., 1:2]
    B = np.empty((N, K, 2, 3))
    B[:, :, 0] = (b[..., 0:3] - x * b[..., 8:11]) * m
    B[:, :, 1] = (b[..., 4:7] - y * b[..., 8:11]) * m
    c = np.empty((N, K, 2))
    c[:, :, 0] = (x[..., 0] - b[..., 3]) * mask
    c[:, :, 1] = (y[..., 0] - b[..., 7]) * mask
    return B.reshape(N, 2 * K, 3), c.reshape(N, 2 * K)


def _gram(B, w=None):
    """The six entries (xx, yy, zz, xy, xz, yz) of B^T W B (N, 6), rows weighted by w (N, 2K)."""
    Bw = B if w is None else B * w[..., None]
    x, y, z = Bw[..., 0], Bw[..., 1], Bw[..., 2]
    return np.stack([np.sum(x * x, 1), np.sum(y * y, 1), np.sum(z * z, 1),
                     np.sum(x * y, 1), np.sum(x * z, 1), np.sum(y * z, 1)], axis=1)


def _inverse3(g):
    """Inverse (N, 3, 3) and determinant (N,) of symmetric 3 x 3 matrices given by six entries."""
    a, d, f, b, c, e = (g[:, i] for i in range(6))       # [[a b c] [b d e] [c e f]]
    A = d * f - e * e
    Bc = c * e - b * f
    Cc = b * e - c * d
    det = a * A + b * Bc + c * Cc
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.stack([A, Bc, Cc, Bc, a * f - c * c, b * c - a * e, Cc, b * c - a * e, a * d - b * b],
                       axis=1).reshape(-1, 3, 3) / det[:, None, None]
    return inv, det


def _solve(B, c, method, rcond, w=None):
    """Solution (N, 3), regular mask, condition estimate; LS by the closed-form inverse of B^T W B."""
    if method == "ls":
        g = _gram(B, w)
        Bw = B if w is None else B * (w * w)[..., None]
        rhs = np.sum(Bw * c[..., None], axis=1)
        inv, det = _inverse3(g)
        scale = (g[:, 0] + g[:, 1] + g[:, 2]) / 3.0
        # det / scale^3 is the product of the eigenvalues over their mean cubed: ~ 1 / cond^2 or less
        good = det > rcond * np.maximum(scale, 1e-300) ** 3
        s = np.einsum("nij,nj->ni", np.where(good[:, None, None], inv, 0.0), rhs)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            cond = np.sqrt(np.maximum(scale, 1e-300) ** 3 / np.maximum(det, 1e-300))
        return s, good, cond
    Bw, cw = (B, c) if w is None else (B * w[..., None], c * w)
    C = np.concatenate([Bw, cw[..., None]], axis=-1)
    _, sv, Vt = np.linalg.svd(C, full_matrices=False)
    v = Vt[:, -1, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = -v[:, :3] / v[:, 3:4]
        sB = np.linalg.svd(Bw, compute_uv=False)
        cond = sB[:, 0] / sB[:, -1]
    good = (sv[:, 2] > sv[:, 3] * (1 + 1e-12)) & (sB[:, -1] > np.sqrt(rcond) * sB[:, 0])
    good &= np.all(np.isfinite(s), axis=1)
    return s, good, cond


def reconstruct(b: np.ndarray, xy: np.ndarray, mask: np.ndarray | None = None, *,
                method: str = "ls", origin: np.ndarray | None = None, refine: int = 0,
                rcond: float = 1e-14, diagnostics: bool = True) -> Reconstruction:
    """Solve Eq. 1.4 for N points seen by up to K cameras each.

    ``b`` (N, K, 11) or (K, 11) (the same cameras for every point), ``xy``
    (N, K, 2), ``mask`` (N, K): which cameras see the point (default: finite
    data).  Points seen by fewer than two cameras get the status
    ``"single_camera"``; a (near) singular ``B`` (parallel optical axes) gets
    ``"degenerate"``; both are NaN.  ``diagnostics=False`` skips the
    residuals, precision and axis angles (None in the result): the bare solve.
    """
    if method not in METHODS:
        raise ValueError(f"reconstruction method must be one of {METHODS}, got {method!r}")
    xy = np.asarray(xy, dtype=float)
    b = np.asarray(b, dtype=float)
    if b.ndim == 2:
        b = np.broadcast_to(b, xy.shape[:1] + b.shape)
    if xy.ndim != 3 or xy.shape[-1] != 2 or b.shape != xy.shape[:2] + (11,):
        raise ValueError(f"expected b (N, K, 11) and xy (N, K, 2), got {b.shape} and {xy.shape}")
    finite = np.all(np.isfinite(xy), axis=-1) & np.all(np.isfinite(b), axis=-1)
    mask = finite if mask is None else (np.asarray(mask, dtype=bool) & finite)
    xy0 = np.where(mask[..., None], xy, 0.0)
    b0 = np.where(mask[..., None], b, 0.0)
    N, K = mask.shape
    if origin is not None:
        origin = np.broadcast_to(np.asarray(origin, dtype=float), (N, 3))
        bw = np.where(mask[..., None], translate(b0, origin[:, None, :]), 0.0)
    else:
        origin = np.zeros((N, 3))
        bw = b0

    n_cam = mask.sum(axis=1)
    B, c = system(bw, xy0, mask)
    s, good, cond = _solve(B, c, method, rcond)

    def row_weights(s_):
        w = bw[..., 8] * s_[:, 0:1] + bw[..., 9] * s_[:, 1:2] + bw[..., 10] * s_[:, 2:3] + 1.0   # (N, K)
        w = np.where(mask & np.isfinite(w) & (np.abs(w) > 1e-12), w, 1.0)
        return np.repeat(1.0 / w, 2, axis=1)

    for _ in range(refine):
        s, good2, cond = _solve(B, c, method, rcond, row_weights(s))
        good &= good2

    status = np.full(N, OK, dtype=object)
    status[~good] = DEGENERATE
    status[n_cam < 2] = SINGLE_CAMERA
    ok = good & (n_cam >= 2)
    XYZ = np.where(ok[:, None], s + origin, np.nan)
    if not diagnostics:
        return Reconstruction(XYZ=XYZ, status=status, n_cameras=n_cam, residuals=None, axis_angle=None,
                              dop=None, covariance_unit=None, condition=cond)

    # precision per unit image noise: rows divided by the denominators (image units)
    cov, _ = _inverse3(_gram(B, row_weights(s)))
    cov = np.where(ok[:, None, None], cov, np.nan)
    dop = np.sqrt(np.abs(np.diagonal(cov, axis1=1, axis2=2)))

    with np.errstate(invalid="ignore", divide="ignore"):
        X1 = XYZ[:, None, :]
        den = b[..., 8] * X1[..., 0] + b[..., 9] * X1[..., 1] + b[..., 10] * X1[..., 2] + 1.0
        px = (b[..., 0] * X1[..., 0] + b[..., 1] * X1[..., 1] + b[..., 2] * X1[..., 2] + b[..., 3]) / den
        py = (b[..., 4] * X1[..., 0] + b[..., 5] * X1[..., 1] + b[..., 6] * X1[..., 2] + b[..., 7]) / den
    residuals = np.where(mask[..., None], xy - np.stack([px, py], axis=-1), np.nan)
    angle = axis_angles(b, mask)
    return Reconstruction(XYZ=XYZ, status=status, n_cameras=n_cam, residuals=residuals,
                          axis_angle=angle, dop=np.where(ok[:, None], dop, np.nan),
                          covariance_unit=cov, condition=cond)


def axis_angles(b: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Angle [rad] between the optical axes of the most nearly orthogonal camera pair (N,).

    For two cameras it is simply the angle between their axes (0..pi); with
    more, the pair whose axes are closest to 90 deg apart is reported.  The
    axis of a camera is sign(det M) m3 / |m3| (:func:`analysis.dlt.model.optical_axis`).
    """
    N, K = mask.shape
    if K < 2:
        return np.full(N, np.nan)
    m1, m2, m3 = b[..., 0:3], b[..., 4:7], b[..., 8:11]
    with np.errstate(invalid="ignore", divide="ignore"):
        det = np.sum(m1 * np.cross(m2, m3), axis=-1)
        d = np.sign(det)[..., None] * m3 / np.sqrt(np.sum(m3 * m3, axis=-1, keepdims=True))
    d = np.where(mask[..., None] & np.isfinite(d), d, 0.0)
    if K == 2:
        cos = np.sum(d[:, 0] * d[:, 1], axis=-1)
        angle = np.arccos(np.clip(cos, -1.0, 1.0))
        return np.where(mask.all(axis=1), angle, np.nan)
    cos = np.einsum("nki,nli->nkl", d, d)
    pair = mask[:, :, None] & mask[:, None, :] & ~np.eye(K, dtype=bool)
    score = np.where(pair, np.abs(cos), np.inf)
    flat = score.reshape(N, -1).argmin(axis=1)
    best = np.take_along_axis(cos.reshape(N, -1), flat[:, None], axis=1)[:, 0]
    angle = np.arccos(np.clip(best, -1.0, 1.0))
    return np.where(np.any(pair, axis=(1, 2)), angle, np.nan)
