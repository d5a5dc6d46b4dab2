"""Planar motion with one camera (Mössner abstract 6.4; "a special version for planar motion").

The 2-D DLT maps plane coordinates (u, v) to the image (8 parameters):

    x = (c1 u + c2 v + c3) / (c7 u + c8 v + 1),   y = (c4 u + c5 v + c6) / (c7 u + c8 v + 1),

calibrated per frame from p >= 4 control points on (or near) the snow, by TLS
with the thesis's scaling, batched like the 3-D calibration.  Image points of
the skis are mapped back to the plane and lifted onto a surface model of the
slope ("3d coordinates of the ski points were obtained from the 3d model of the
slope").  The plane is the best fit through the control points
(:class:`PlaneFrame`); a surface is the plane itself (:class:`PlaneSurface`),
a height grid (:class:`HeightGrid`) or any ``z = f(x, y)``.

With a 3-D calibrated camera (11 parameters) the image ray itself can be cut
with the surface instead (:func:`intersect_surface`): two rows of Eq. 1.4
plus the surface equation, solved by Newton for all points at once.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.interpolate import RegularGridInterpolator

from .linear_calibration import DEGENERATE, ILL_CONDITIONED, OK, TOO_FEW, USABLE

MIN_POINTS_2D = 4


@dataclass
class PlaneFrame:
    """An orthonormal frame on the best plane through points: origin, in-plane axes e1, e2, normal n.

    e1 follows the steepest descent of the plane projected on it (the fall line
    when z is vertical), n points upward.
    """

    origin: np.ndarray
    e1: np.ndarray
    e2: np.ndarray
    n: np.ndarray

    @classmethod
    def fit(cls, XYZ: np.ndarray) -> "PlaneFrame":
        XYZ = np.asarray(XYZ, dtype=float)
        if XYZ.shape[0] < 3:
            raise ValueError(f"a plane needs at least 3 points, got {XYZ.shape[0]}")
        origin = XYZ.mean(axis=0)
        _, s, Vt = np.linalg.svd(XYZ - origin)
        if s[1] < 1e-9 * s[0]:
            raise ValueError("the points lie on a line; no plane can be fitted")
        n = Vt[2] * (1.0 if Vt[2, 2] >= 0 else -1.0)
        down = np.array([0.0, 0.0, -1.0])
        e1 = down - np.dot(down, n) * n
        if np.linalg.norm(e1) < 1e-9:                      # horizontal plane: x axis
            e1 = np.array([1.0, 0.0, 0.0]) - n[0] * n
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(n, e1)
        return cls(origin, e1, e2, n)

    def to_plane(self, XYZ: np.ndarray) -> np.ndarray:
        """(u, v, w) (..., 3): in-plane coordinates and height above the plane."""
        d = np.asarray(XYZ, dtype=float) - self.origin
        return np.stack([d @ self.e1, d @ self.e2, d @ self.n], axis=-1)

    def from_plane(self, uvw: np.ndarray) -> np.ndarray:
        uvw = np.asarray(uvw, dtype=float)
        w = uvw[..., 2:3] if uvw.shape[-1] > 2 else 0.0
        return self.origin + uvw[..., 0:1] * self.e1 + uvw[..., 1:2] * self.e2 + w * self.n


class PlaneSurface:
    """The plane of a :class:`PlaneFrame` as a slope model."""

    def __init__(self, frame: PlaneFrame):
        if abs(frame.n[2]) < 1e-9:
            raise ValueError("a vertical plane is no height field z = f(x, y)")
        self.frame = frame

    def __call__(self, x, y):
        n, o = self.frame.n, self.frame.origin
        return o[2] - (n[0] * (np.asarray(x) - o[0]) + n[1] * (np.asarray(y) - o[1])) / n[2]


class HeightGrid:
    """A surveyed slope: heights z[i, j] at (x[i], y[j]), cubic interpolation inside the grid."""

    def __init__(self, x, y, z, method: str = "cubic"):
        self._f = RegularGridInterpolator((np.asarray(x, float), np.asarray(y, float)), np.asarray(z, float),
                                          method=method, bounds_error=False, fill_value=np.nan)

    def __call__(self, x, y):
        x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        return self._f(np.stack([x.ravel(), y.ravel()], axis=-1)).reshape(x.shape)


Surface = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass
class PlanarCalibrations:
    """N 2-D calibrations: c (N, 8) (NaN where not usable), status, singular values, residuals."""

    c: np.ndarray
    status: np.ndarray
    n_points: np.ndarray
    singular_values: np.ndarray
    condition: np.ndarray
    residuals: np.ndarray

    @property
    def usable(self) -> np.ndarray:
        return np.isin(self.status, USABLE)


def homography(c: np.ndarray) -> np.ndarray:
    """3 x 3 matrices (..., 3, 3) of 2-D DLT parameters (..., 8)."""
    one = np.ones(c.shape[:-1] + (1,))
    return np.concatenate([c, one], axis=-1).reshape(c.shape[:-1] + (3, 3))


def project_plane(c: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Image points (..., n, 2) of plane points (..., n, 2)."""
    H = homography(np.asarray(c))
    h = np.concatenate([uv, np.ones(uv.shape[:-1] + (1,))], axis=-1)
    p = np.einsum("...ij,...nj->...ni", H, h)
    return p[..., :2] / p[..., 2:3]


def map_to_plane(c: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Plane coordinates (..., n, 2) of image points (..., n, 2): the inverse of the 2-D DLT."""
    Hi = np.linalg.inv(homography(np.asarray(c)))
    h = np.concatenate([xy, np.ones(xy.shape[:-1] + (1,))], axis=-1)
    p = np.einsum("...ij,...nj->...ni", Hi, h)
    return p[..., :2] / p[..., 2:3]


def calibrate_planar(uv: np.ndarray, xy: np.ndarray, mask: np.ndarray | None = None, *,
                     method: str = "tls", min_points: int = MIN_POINTS_2D,
                     rcond: float = 1e-10) -> PlanarCalibrations:
    """Calibrate N 2-D DLTs at once from plane (N, P, 2) and image (N, P, 2) points.

    Scaling as in the 3-D case (plane origin at the centroid, image to [-1, 1]);
    ``"degenerate"`` when the 8th singular value of the scaled system is below
    ``rcond`` times the first (three points on a line, coincident points).
    """
    uv = np.asarray(uv, dtype=float)
    xy = np.asarray(xy, dtype=float)
    finite = np.all(np.isfinite(uv), axis=-1) & np.all(np.isfinite(xy), axis=-1)
    mask = finite if mask is None else (np.asarray(mask, bool) & finite)
    N, P = mask.shape
    if P < min_points:
        pad = min_points - P
        uv = np.concatenate([uv, np.zeros((N, pad, 2))], axis=1)
        xy = np.concatenate([xy, np.zeros((N, pad, 2))], axis=1)
        mask = np.concatenate([mask, np.zeros((N, pad), bool)], axis=1)
        P = min_points
    m = mask[..., None]
    cnt = np.maximum(mask.sum(axis=1), 1)[:, None]
    o = np.where(m, uv, 0).sum(axis=1) / cnt
    hi, lo = np.where(m, xy, -np.inf).max(axis=1), np.where(m, xy, np.inf).min(axis=1)
    ctr = np.where(np.isfinite(hi + lo), 0.5 * (hi + lo), 0.0)
    h = 0.5 * np.max(hi - lo, axis=1)
    h = np.where(np.isfinite(h) & (h > 0), h, 1.0)
    us = np.where(m, uv - o[:, None], 0.0)
    xs = np.where(m, (xy - ctr[:, None]) / h[:, None, None], 0.0)
    w = mask.astype(float)
    A = np.zeros((N, P, 2, 8))
    U1 = np.concatenate([us, np.ones((N, P, 1))], axis=-1) * w[..., None]
    A[:, :, 0, 0:3] = U1
    A[:, :, 1, 3:6] = U1
    A[:, :, 0, 6:8] = -xs[..., 0:1] * us
    A[:, :, 1, 6:8] = -xs[..., 1:2] * us
    A = A.reshape(N, 2 * P, 8)
    r = xs.reshape(N, 2 * P)
    if method == "tls":
        _, s, Vt = np.linalg.svd(np.concatenate([A, r[..., None]], axis=-1), full_matrices=False)
        v = Vt[:, -1]
        with np.errstate(divide="ignore", invalid="ignore"):
            cs = -v[:, :8] / v[:, 8:9]
    elif method == "ls":
        U, s, Vt = np.linalg.svd(A, full_matrices=False)
        with np.errstate(divide="ignore", invalid="ignore"):
            cs = np.einsum("nkj,nk->nj", Vt, np.where(s > rcond * s[:, :1], np.einsum("nmk,nm->nk", U, r) / s, 0))
        s = np.concatenate([s, np.zeros((N, 1))], axis=1)
    else:
        raise ValueError(f"planar calibration method must be 'tls' or 'ls', got {method!r}")
    sA = np.linalg.svd(A, compute_uv=False)
    with np.errstate(divide="ignore"):
        condition = sA[:, 0] / sA[:, -1]
    status = np.full(N, OK, dtype=object)
    status[condition > 1e6] = ILL_CONDITIONED
    bad = (sA[:, -1] <= rcond * sA[:, 0]) | ~np.all(np.isfinite(cs), axis=1)
    status[bad] = DEGENERATE
    status[mask.sum(axis=1) < min_points] = TOO_FEW
    usable = np.isin(status, USABLE)
    # back to the user's units: H = T_img^-1 H' T_uv
    Hs = homography(np.where(usable[:, None], cs, 0.0))
    Ti = np.zeros((N, 3, 3))
    Ti[:, 0, 0] = Ti[:, 1, 1] = h
    Ti[:, :2, 2] = ctr
    Ti[:, 2, 2] = 1
    Tu = np.tile(np.eye(3), (N, 1, 1))
    Tu[:, :2, 2] = -o
    H = Ti @ Hs @ Tu
    with np.errstate(divide="ignore", invalid="ignore"):
        c = (H.reshape(N, 9) / H[:, 2, 2][:, None])[:, :8]
    c = np.where(usable[:, None], c, np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        res = xy - project_plane(c, uv)
    P0 = finite.shape[1]
    res = np.where(finite[..., None], res[:, :P0], np.nan)
    return PlanarCalibrations(c=c, status=status, n_points=mask.sum(axis=1), singular_values=s,
                              condition=condition, residuals=res)


def lift(uv: np.ndarray, frame: PlaneFrame, surface: Surface | None = None, *,
         iterations: int = 30, tol: float = 1e-10) -> np.ndarray:
    """3-D points (..., 3) on ``surface`` whose orthogonal projection onto the plane is ``uv`` (..., 2).

    Newton on the height t above the plane: z(O + u e1 + v e2 + t n) = f(x, y).
    Without a surface the points stay in the plane.  Points where Newton fails
    (outside a height grid) are NaN.
    """
    uv = np.asarray(uv, dtype=float)
    base = frame.from_plane(np.concatenate([uv, np.zeros(uv.shape[:-1] + (1,))], axis=-1))
    if surface is None:
        return base
    t = np.zeros(uv.shape[:-1])
    n = frame.n
    h = 1e-6
    for _ in range(iterations):
        P = base + t[..., None] * n
        g = P[..., 2] - surface(P[..., 0], P[..., 1])
        P2 = P + h * n
        dg = (P2[..., 2] - surface(P2[..., 0], P2[..., 1]) - g) / h
        step = np.where(np.abs(dg) > 1e-12, g / dg, np.nan)
        t = t - step
        if np.all(~np.isfinite(step) | (np.abs(step) < tol)):
            break
    out = base + t[..., None] * n
    return np.where(np.isfinite(t)[..., None], out, np.nan)


def intersect_surface(b: np.ndarray, xy: np.ndarray, surface: Surface, *, start: np.ndarray | None = None,
                      iterations: int = 30, tol: float = 1e-10) -> np.ndarray:
    """Where the image rays of one 3-D calibrated camera meet the slope (..., 3).

    ``b`` (..., 11) DLT parameters, ``xy`` (..., 2) image points; the two rows of
    Eq. 1.4 and z = f(x, y) are solved by Newton from ``start`` (default: the
    ray's intersection with the horizontal plane z = f(0, 0)).  Non-converged
    points are NaN.
    """
    b = np.asarray(b, dtype=float)
    xy = np.asarray(xy, dtype=float)
    x, y = xy[..., 0:1], xy[..., 1:2]
    B = np.stack([b[..., 0:3] - x * b[..., 8:11], b[..., 4:7] - y * b[..., 8:11]], axis=-2)   # (..., 2, 3)
    c = np.stack([x[..., 0] - b[..., 3], y[..., 0] - b[..., 7]], axis=-1)                     # (..., 2)
    if start is None:
        z0 = float(np.asarray(surface(np.array(0.0), np.array(0.0))))
        M = np.concatenate([B, np.broadcast_to(np.array([0.0, 0.0, 1.0]), B.shape[:-2] + (1, 3))], axis=-2)
        rhs = np.concatenate([c, np.full(c.shape[:-1] + (1,), z0)], axis=-1)
        s = np.linalg.solve(M, rhs[..., None])[..., 0]
    else:
        s = np.broadcast_to(np.asarray(start, float), B.shape[:-2] + (3,)).copy()
    h = 1e-6
    done = np.zeros(s.shape[:-1], bool)
    for _ in range(iterations):
        f = surface(s[..., 0], s[..., 1])
        fx = (surface(s[..., 0] + h, s[..., 1]) - f) / h
        fy = (surface(s[..., 0], s[..., 1] + h) - f) / h
        J = np.concatenate([B, np.stack([-fx, -fy, np.ones_like(fx)], axis=-1)[..., None, :]], axis=-2)
        F = np.concatenate([np.einsum("...ij,...j->...i", B, s) - c, (s[..., 2] - f)[..., None]], axis=-1)
        with np.errstate(invalid="ignore"):
            ds = np.linalg.solve(J, F[..., None])[..., 0]
        s = s - ds
        done = np.linalg.norm(ds, axis=-1) < tol * (1 + np.linalg.norm(s, axis=-1))
        if np.all(done | ~np.isfinite(ds).all(axis=-1)):
            break
    return np.where((done & np.all(np.isfinite(s), axis=-1))[..., None], s, np.nan)


class PlanarReconstructor:
    """One camera, motion on the slope (abstract 6.4): per frame a 2-D DLT from the control
    points (in the plane frame fitted to all control points), every landmark mapped to the plane
    and lifted onto ``surface`` (default: that plane).

    ``reconstruct(obs)`` returns arrays frame, id, X, Y, Z, status ("ok", "too_few_points",
    "degenerate") and the per-frame calibrations; control points off the plane by more than
    ``max_offset`` [m] are reported (they spoil a 2-D DLT) but used.
    """

    def __init__(self, camera: str, *, surface: Surface | None = None, method: str = "tls",
                 max_offset: float = 0.05):
        self.camera, self.surface, self.method, self.max_offset = camera, surface, method, max_offset

    def reconstruct(self, obs) -> dict:
        from .observations import CONTROL, gather, group

        if self.camera not in obs.cameras:
            raise ValueError(f"camera {self.camera!r} is not in the recording (cameras {obs.cameras})")
        j = obs.cameras.index(self.camera)
        ctrl_codes = np.flatnonzero(obs.role == CONTROL)
        frame_pl = PlaneFrame.fit(obs.XYZ[ctrl_codes])
        offset = np.abs(frame_pl.to_plane(obs.XYZ[ctrl_codes])[:, 2])
        notes = [f"control point {obs.ids[c]} is {o:.3g} m off the plane of the control points"
                 for c, o in zip(ctrl_codes, offset) if o > self.max_offset]
        rows = np.flatnonzero(obs.camera == j)
        is_ctrl = obs.role[obs.point[rows]] == CONTROL
        cr = rows[is_ctrl]
        frames, index = group(obs.frame[cr])
        uv = gather(frame_pl.to_plane(obs.XYZ[obs.point[cr]])[:, :2], index)
        cal = calibrate_planar(uv, gather(obs.xy[cr], index), index >= 0, method=self.method)
        lr = rows[~is_ctrl]
        pos = np.searchsorted(frames, obs.frame[lr])
        pos = np.clip(pos, 0, max(frames.size - 1, 0))
        found = frames.size > 0
        hit = (frames[pos] == obs.frame[lr]) if found else np.zeros(lr.size, bool)
        c = np.full((lr.size, 8), np.nan)
        c[hit] = cal.c[pos[hit]]
        status = np.where(hit, cal.status[pos] if found else "too_few_points", "too_few_points").astype(object)
        with np.errstate(invalid="ignore", divide="ignore"):
            plane_uv = map_to_plane(np.where(np.isfinite(c), c, 0.0), obs.xy[lr][:, None, :])[:, 0]
        ok = np.all(np.isfinite(c), axis=1)
        XYZ = np.full((lr.size, 3), np.nan)
        if ok.any():
            XYZ[ok] = lift(plane_uv[ok], frame_pl, self.surface)
        return {"frame": obs.frame[lr], "id": np.array(obs.ids, dtype=object)[obs.point[lr]],
                "X": XYZ[:, 0], "Y": XYZ[:, 1], "Z": XYZ[:, 2], "status": status,
                "calibrations": cal, "calibrated_frames": frames, "plane": frame_pl, "notes": notes}
