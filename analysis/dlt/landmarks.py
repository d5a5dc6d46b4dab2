"""Reprojection residuals of the points no calibration uses: landmarks and checkpoints (Eq. 1.4).

Every landmark and checkpoint seen by k >= 2 calibrated cameras in a frame is reconstructed
from all of them (Eq. 1.4, reweighted toward image-space least squares); its residuals are each
camera's measured image point minus the projection of that reconstruction (Eq. 1.1, through the
lens model when the calibration has one), image units, 2k values.  They test what the control
points cannot: that the cameras agree about the points that move.  A camera whose frames are
exposed late agrees with the others about every static point and disagrees about the skier; its
control-point residuals do not show it.

How large they should be.  In frame f, with image noise sigma in every digitized point and the
calibrations' own errors (covariance sigma^2 N_j^-1 of camera j's least-squares calibration,
N_j = J_b' J_b with J_b the Jacobian of Eq. 1.1 with respect to b1..b11 at the frame's control
points), the residuals r of all points of the frame have to first order

    Cov r = sigma^2 Q (I + G N^-1 G') Q',    Q = blockdiag(I - P_i),  P_i = J_i (J_i' J_i)^-1 J_i',

with J_i = dx/dX (2k x 3) the reconstruction's Jacobian of point i and G = dx/db (all points of
the frame against the eleven parameters of each camera).  The calibration error of a camera is
shared by all points of its frame, so the frame is whitened as a whole: :class:`Whitening` keeps
W_f = L^-1 B' with B = blockdiag(B_i), B_i an orthonormal basis of the range of I - P_i (2k_i - 3
columns, turned to the nearest of the point's basis in its previous frame), and L L' = B' Cov r B /
sigma^2 (Cholesky); z = W r has independent components of variance sigma^2 when the model holds
(the three coordinates of each reconstruction taken out), and each component belongs to one point
(its own residual less what the earlier points of the frame predict of it through the shared
calibration errors), so that the components of a point form a series along its track.  Two cameras
leave one component per point and frame: the disagreement across the epipolar lines.  Calibrations of different frames are independent (the
base model calibrates every frame on its own).

:func:`point_views` gathers the observations; :func:`reproject` reconstructs them, optionally
with every camera seeing the point displaced by ``shifts`` (a camera exposed dt late sees
X + dt V + dt^2 A / 2, :func:`sync_shifts`); :func:`trajectory_motion` gives V and A from
quintic smoothing splines of the reconstructed tracks
(:class:`~analysis.dlt.smoothing.TrajectorySmoothing`, Sec. 3.2.2).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .distortion import distort
from .model import project, translate
from .observations import CONTROL, LANDMARK, Observations, group
from .linear_reconstruction import reconstruct
from .smoothing import TrajectorySmoothing

REFINE = 2          # reweighting passes of Eq. 1.4 toward image-space least squares


@dataclass
class PointViews:
    """The landmark and checkpoint observations of a recording, one row per (frame, id).

    ``frame`` (N,), ``point`` (N,) id codes of the observations, ``role`` (N,), ``rows`` (N, K)
    observation rows per camera (-1: not seen), ``mask`` (N, K) seen by that camera in a frame
    it has a calibration for; only rows seen by two or more calibrated cameras are kept.
    """

    frame: np.ndarray
    point: np.ndarray
    role: np.ndarray
    rows: np.ndarray
    mask: np.ndarray
    cameras: list[str]
    ids: list[str]

    def __len__(self) -> int:
        return int(self.frame.size)

    @property
    def n_cameras(self) -> np.ndarray:
        return self.mask.sum(axis=1)

    @property
    def n_components(self) -> np.ndarray:
        """Independent residual components per row: 2k - 3."""
        return 2 * self.n_cameras - 3

    def id_of(self, i: int) -> str:
        return self.ids[int(self.point[i])]


def point_views(obs: Observations, calibration) -> PointViews:
    """Rows (frame, id) of the landmarks and checkpoints seen by at least two calibrated cameras,
    ordered by id and frame."""
    K = len(calibration.cameras)
    code = {c: i for i, c in enumerate(calibration.cameras)}
    cam = np.array([code.get(c, -1) for c in obs.cameras])[obs.camera]
    sel = np.flatnonzero((obs.role[obs.point] != CONTROL) & (cam >= 0) & np.all(np.isfinite(obs.xy), axis=1))
    have = np.all(np.isfinite(calibration.lookup(obs.frame[sel], cam[sel])), axis=1)
    sel = sel[have]
    key = obs.point[sel].astype(np.int64) * (int(obs.frame.max(initial=0)) + 1) + obs.frame[sel]
    keys, index = group(key)
    rows = np.full((keys.size, K), -1, dtype=int)
    g, j = np.nonzero(index >= 0)
    r = sel[index[g, j]]
    rows[g, cam[r]] = r
    mask = rows >= 0
    keep = mask.sum(axis=1) >= 2
    rows, mask = rows[keep], mask[keep]
    first = rows[np.arange(rows.shape[0]), np.argmax(mask, axis=1)]
    point = obs.point[first]
    return PointViews(frame=obs.frame[first].astype(int), point=point.astype(int), role=obs.role[point],
                      rows=rows, mask=mask, cameras=list(calibration.cameras), ids=list(obs.ids))


@dataclass
class Reprojection:
    """Reconstructed points (N, 3) at the reference time, residuals (N, K, 2) measured minus model
    in image units (NaN for cameras that do not see the point), the b used (N, K, 11), ``ok`` (N,)."""

    XYZ: np.ndarray
    residuals: np.ndarray
    b: np.ndarray
    ok: np.ndarray


def control_centroid(obs: Observations) -> np.ndarray:
    ctrl = obs.XYZ[obs.role == CONTROL]
    return np.nanmean(ctrl, axis=0) if ctrl.size else np.zeros(3)


def _lens(views: PointViews, calibration):
    """Distortion coefficients (N, K, nk) and centres (N, K, 2) per view, or (None, None)."""
    if not calibration.distortion:
        return None, None
    nk = len(next(iter(calibration.distortion.values())))
    k = np.array([calibration.distortion.get(c, np.zeros(nk)) for c in calibration.cameras])
    cen = np.array([calibration.centres[c] for c in calibration.cameras])
    N = len(views)
    return np.broadcast_to(k, (N,) + k.shape), np.broadcast_to(cen, (N,) + cen.shape)


def inputs(views: PointViews, obs: Observations, calibration):
    """DLT parameters (N, K, 11), measured (N, K, 2) and undistorted (N, K, 2) image points."""
    N, K = views.mask.shape
    b = np.full((N, K, 11), np.nan)
    xy = np.full((N, K, 2), np.nan)
    xu = np.full((N, K, 2), np.nan)
    g, c = np.nonzero(views.mask)
    r = views.rows[g, c]
    bq = calibration.lookup(obs.frame[r], c)
    b[g, c] = bq
    xy[g, c] = obs.xy[r]
    xu[g, c] = calibration.undistort(obs.xy[r], bq, c)
    return b, xy, xu


def image_model(b: np.ndarray, XYZ: np.ndarray, views: PointViews, calibration) -> np.ndarray:
    """Model image points (N, K, 2) of points XYZ (N, 3) in every view (Eq. 1.1 and the lens)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        x = project(b, XYZ[:, None, None, :])[..., 0, :]                 # (N, K, 2)
        k, cen = _lens(views, calibration)
        if k is not None:
            x = distort(x[..., None, :], b, k, cen)[..., 0, :]
    return x


def reproject(views: PointViews, obs: Observations, calibration, shifts: np.ndarray | None = None,
              data=None) -> Reprojection:
    """Reconstruct every row from all its cameras (Eq. 1.4) and return the reprojection residuals.
    ``shifts`` (N, K, 3) [m]: camera j sees the point at X + shifts[:, j] (a camera exposed at
    another time than the reference); the reconstruction X is the point at the reference time.
    ``data``: the :func:`inputs` of these views (computed when None)."""
    b, xy, xu = inputs(views, obs, calibration) if data is None else data
    m = views.mask[..., None]
    if shifts is not None:
        b = np.where(m, translate(np.where(m, b, 0.0), np.where(m, shifts, 0.0)), np.nan)
    rec = reconstruct(b, xu, views.mask, origin=control_centroid(obs), refine=REFINE, diagnostics=False)
    residuals = np.where(m, xy - image_model(b, rec.XYZ, views, calibration), np.nan)
    return Reprojection(XYZ=rec.XYZ, residuals=residuals, b=b, ok=rec.ok)


def _jacobians(b: np.ndarray, XYZ: np.ndarray, origin: np.ndarray):
    """dx/dX (N, K, 2, 3) and dx/db (N, K, 2, 11) of Eq. 1.1 for points XYZ (N, 3), in the object
    frame at ``origin`` (b translated there, so that the columns are of similar size)."""
    bo = translate(b, origin)
    Xo = np.broadcast_to((XYZ - origin)[:, None, :], b.shape[:-1] + (3,))
    X, Y, Z = Xo[..., 0], Xo[..., 1], Xo[..., 2]
    w = bo[..., 8] * X + bo[..., 9] * Y + bo[..., 10] * Z + 1.0
    x = (bo[..., 0] * X + bo[..., 1] * Y + bo[..., 2] * Z + bo[..., 3]) / w
    y = (bo[..., 4] * X + bo[..., 5] * Y + bo[..., 6] * Z + bo[..., 7]) / w
    JX = np.stack([bo[..., 0:3] - x[..., None] * bo[..., 8:11],
                   bo[..., 4:7] - y[..., None] * bo[..., 8:11]], axis=-2) / w[..., None, None]
    Xh = np.concatenate([Xo, np.ones(Xo.shape[:-1] + (1,))], axis=-1)
    zeros4 = np.zeros_like(Xh)
    gx = np.concatenate([Xh, zeros4, -x[..., None] * Xo], axis=-1)
    gy = np.concatenate([zeros4, Xh, -y[..., None] * Xo], axis=-1)
    Jb = np.stack([gx, gy], axis=-2) / w[..., None, None]
    return JX, Jb


def calibration_normals(obs: Observations, calibration, origin: np.ndarray) -> np.ndarray:
    """N = J_b' J_b (G, 11, 11) of every calibration slot at its used control points, in the object
    frame at ``origin`` (NaN for slots without parameters)."""
    b = calibration.b
    used = calibration.used_points
    G, P = used.shape
    XYZ = np.where((used >= 0)[..., None], obs.XYZ[np.maximum(used, 0)], 0.0)
    bb = np.where(calibration.usable[:, None], b, 0.0)
    _, Jb = _jacobians(np.broadcast_to(bb[:, None, :], (G, P, 11)).reshape(-1, 1, 11),
                       XYZ.reshape(-1, 3), origin)                   # (G P, 1, 2, 11)
    Jb = np.where((used >= 0).reshape(-1, 1, 1, 1) & np.isfinite(Jb), Jb, 0.0).reshape(G, P, 2, 11)
    Nm = np.einsum("gpri,gprj->gij", Jb, Jb)
    Nm[~calibration.usable] = np.nan
    return Nm


class Whitening:
    """The frame-wise whitening z = W_f r of the module docstring, fixed at one calibration.

    ``frame``, ``point`` (id code), ``column`` (which of the point's 2k - 3) and ``cameras_seen`` (a bit
    per camera) (M,) say what every component is; :meth:`apply` maps residuals (N, K, 2) to
    z (M,) (NaN where a residual is missing), :meth:`residuals_of` maps z back to the residuals
    of least norm that give it (for simulated data).
    """

    def __init__(self, views: PointViews, obs: Observations, calibration, XYZ: np.ndarray):
        N, K = views.mask.shape
        origin = control_centroid(obs)
        Nm = calibration_normals(obs, calibration, origin)
        b, _, _ = inputs(views, obs, calibration)
        ok = np.all(np.isfinite(XYZ), axis=1)
        JX, Jb = _jacobians(np.where(views.mask[..., None], b, 0.0), np.where(ok[:, None], XYZ, 0.0), origin)
        C = len(calibration.cameras)
        slot = {int(f) * C + int(c): g for g, (f, c) in enumerate(zip(calibration.frames, calibration.camera_codes))}
        # per point: the projector I - P_i on its observed coordinates (rows of unseen cameras zero)
        m2 = np.repeat(views.mask, 2, axis=1)                             # (N, 2K)
        J = np.where(m2[..., None], JX.reshape(N, 2 * K, 3), 0.0)
        Q = (np.eye(2 * K) - J @ np.linalg.pinv(J)) * m2[:, :, None] * m2[:, None, :]
        Gb = np.where(views.mask[..., None, None], Jb, 0.0)                # (N, K, 2, 11)
        self.blocks: list[tuple[np.ndarray, np.ndarray]] = []      # (flat indices into (N, K, 2), W_f)
        frames, points, columns, patterns = [], [], [], []
        previous: dict = {}           # (point, cameras) -> (frame, basis) of its last frame
        for f in np.unique(views.frame):
            rows = np.flatnonzero((views.frame == f) & ok)
            if rows.size == 0:
                continue
            n = rows.size
            # the frame's residuals stacked (n 2K); the calibration error of camera j enters every point
            Qf = np.zeros((n * 2 * K, n * 2 * K))
            for a, i in enumerate(rows):
                Qf[a * 2 * K:(a + 1) * 2 * K, a * 2 * K:(a + 1) * 2 * K] = Q[i]
            G = np.zeros((n, K, 2, K, 11))
            Ninv = np.zeros((K, 11, K, 11))
            for j in range(K):
                g = slot.get(int(f) * C + j)
                if g is None or not np.all(np.isfinite(Nm[g])):
                    continue
                d = 1.0 / np.sqrt(np.diagonal(Nm[g]))
                Ninv[j, :, j, :] = d[:, None] * np.linalg.inv(Nm[g] * d[:, None] * d) * d
                G[:, j, :, j, :] = Gb[rows, j]
            G = G.reshape(n * 2 * K, K * 11)
            S = Qf @ (np.eye(n * 2 * K) + G @ Ninv.reshape(K * 11, K * 11) @ G.T) @ Qf.T
            seen = np.flatnonzero(m2[rows].reshape(-1))
            # per point an orthonormal basis of the range of I - P_i (2k - 3 columns), turned to the
            # nearest of its basis in the point's previous frame (the same cameras): a component then
            # means the same from frame to frame, and the components form series along the tracks
            B = np.zeros((n * 2 * K, int(np.sum(views.n_components[rows]))))
            col = 0
            for a, i in enumerate(rows):
                dims = np.flatnonzero(m2[i])
                lam_q, V = np.linalg.eigh(Q[i][np.ix_(dims, dims)])
                Bi = V[:, ::-1][:, :int(views.n_components[i])]
                key = (int(views.point[i]), tuple(views.mask[i]))
                before = previous.get(key)
                if before is not None and before[0] == int(f) - 1:
                    U_, _, Vt = np.linalg.svd(Bi.T @ before[1])
                    Bi = Bi @ (U_ @ Vt)
                else:                       # a track's first frame: each column's largest entry positive
                    Bi = Bi * np.where(Bi[np.argmax(np.abs(Bi), axis=0), np.arange(Bi.shape[1])] < 0, -1.0, 1.0)
                previous[key] = (int(f), Bi)
                B[a * 2 * K + dims, col:col + Bi.shape[1]] = Bi
                points.append(np.full(Bi.shape[1], int(views.point[i])))
                columns.append(np.arange(Bi.shape[1]))
                patterns.append(np.full(Bi.shape[1], int(np.sum(views.mask[i] * 2 ** np.arange(K)))))
                col += Bi.shape[1]
            # z = L^-1 B' r with L L' = B' S B: independent, unit variance (S = B (B' S B) B')
            L = np.linalg.cholesky(0.5 * (B.T @ S @ B + (B.T @ S @ B).T))
            W = np.linalg.solve(L, B.T)[:, seen]
            flat = (rows[:, None] * 2 * K + np.arange(2 * K)[None, :]).reshape(-1)[seen]
            self.blocks.append((flat, W))
            frames.append(np.full(W.shape[0], f))
        self.shape = (N, K, 2)
        self.frame = np.concatenate(frames) if frames else np.zeros(0, dtype=int)
        self.point = np.concatenate(points) if points else np.zeros(0, dtype=int)
        self.column = np.concatenate(columns) if columns else np.zeros(0, dtype=int)
        self.cameras_seen = np.concatenate(patterns) if patterns else np.zeros(0, dtype=int)

    def __len__(self) -> int:
        return int(self.frame.size)

    def apply(self, residuals: np.ndarray) -> np.ndarray:
        r = residuals.reshape(-1)
        return np.concatenate([W @ r[flat] for flat, W in self.blocks]) if self.blocks else np.zeros(0)

    def residuals_of(self, z: np.ndarray) -> np.ndarray:
        out = np.zeros(int(np.prod(self.shape)))
        start = 0
        for flat, W in self.blocks:
            m = W.shape[0]
            out[flat] = np.linalg.pinv(W) @ z[start:start + m]
            start += m
        return out.reshape(self.shape)


def trajectory_motion(views: PointViews, XYZ: np.ndarray, frame_rate: float) -> tuple[np.ndarray, np.ndarray]:
    """Velocity (N, 3) [m/s] and acceleration (N, 3) [m/s^2] of every row from a quintic smoothing
    spline (GCV) of its landmark's reconstructed track; 0 for checkpoints (surveyed, static) and for
    tracks too short to smooth."""
    N = len(views)
    V, A = np.zeros((N, 3)), np.zeros((N, 3))
    smoother = TrajectorySmoothing(degree=5)
    for code in np.unique(views.point[views.role == LANDMARK]):
        sel = np.flatnonzero(views.point == code)
        sel = sel[np.argsort(views.frame[sel])]
        out = smoother.smooth(views.frame[sel] / frame_rate, XYZ[sel])
        if out is None:
            continue
        V[sel] = np.where(np.isfinite(out["velocity"]), out["velocity"], 0.0)
        A[sel] = np.where(np.isfinite(out["acceleration"]), out["acceleration"], 0.0)
    return V, A


def sync_shifts(V: np.ndarray, A: np.ndarray, dt: np.ndarray) -> np.ndarray:
    """Displacements (N, K, 3) [m] of the points each camera sees when camera j is exposed dt[j] [s]
    after the reference time: dt V + dt^2 A / 2 (Taylor to second order of the smoothed track)."""
    dt = np.asarray(dt, dtype=float)[None, :, None]
    return dt * V[:, None, :] + 0.5 * dt * dt * A[:, None, :]
