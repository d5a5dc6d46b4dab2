"""Calibration per frame and camera from p >= 6 control points (Mössner Eq. 1.3).

Each control point gives two rows of ``A b = r``:

    ( X Y Z 1 0 0 0 0 -xX -xY -xZ ) b = x
    ( 0 0 0 0 X Y Z 1 -yX -yY -yZ ) b = y

solved in the scaled frame of :mod:`.scaling` (Hartley's normalization by default) by total least squares (default:
the right singular vector of the smallest singular value of ``[A | r]``,
Golub & van Loan; the thesis's choice because the image coordinates enter ``A``
as well as ``r``) or by ordinary least squares.  The singular vectors come
from the normal matrix of each (well scaled) system, and from a true SVD for
systems too ill-conditioned for that (see :func:`_solve`).

Every calibration is batched: (N, P, 3) object points, (N, P, 2) image points
and an (N, P) mask of the points used, so a whole recording is one call with
stacked SVDs.  Each calibration reports its singular values, the condition
number of the scaled ``A``, the TLS error bound of Eq. 1.6 and the reprojection
residual of every control point in image units.  A degenerate system (coplanar
or collinear points, coincident points, a rank-deficient ``A``) gives NaN
parameters and the status ``"degenerate"``, never a silent bad answer.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from scipy.stats import chi2

from .model import denominator, project
from .scaling import Scaling

MIN_POINTS = 6
# rho from which a calibration is flagged ill-conditioned.  Not Eq. 1.6's 1/6 (where the bound stops
# being guaranteed): calibrated on the synthetic rig (docs/dlt.md, test_linear_calibration.py), calibrations with
# rho >= 0.5 predict the landmarks' image positions about twice as badly as the rest, those with
# 1/6 <= rho < 0.5 only 1.2 to 1.4 times.
RHO_WARN = 0.5
METHODS = ("tls", "ls")

OK = "ok"
ILL_CONDITIONED = "ill_conditioned"
DEGENERATE = "degenerate"
TOO_FEW = "too_few_points"
USABLE = (OK, ILL_CONDITIONED)


@dataclass
class Calibrations:
    """Results of N calibrations (one per frame and camera), all arrays with leading axis N.

    ``b`` holds the DLT parameters in the user's units (NaN where the status is
    not usable).  ``singular_values`` are those of the scaled ``[A | r]``,
    ``singular_values_A`` those of the scaled ``A``; ``condition`` is
    sigma_1(A) / sigma_11(A).  ``bound_coefficient`` is the factor K of Eq. 1.6
    (relative error of b per unit data error eps); ``eps`` the estimated data
    error (from ``sigma_px`` when known, else from sigma_12); ``error_bound``
    = K eps.  ``residuals`` are measured minus model image coordinates (N, P, 2)
    in image units (also for points not used, as a prediction check; NaN
    where data are missing).  ``rho`` = eps / (sigma_11(A) - sigma_12) is
    the degeneracy measure (Eq. 1.6 needs rho < 1/6).  ``noise_px`` the image
    noise (image units) behind eps: ``sigma_px``, or the level estimated over
    the batch (NaN where each frame's own sigma_12 was used).
    """

    b: np.ndarray
    status: np.ndarray
    n_points: np.ndarray
    singular_values: np.ndarray
    singular_values_A: np.ndarray
    condition: np.ndarray
    bound_coefficient: np.ndarray
    eps: np.ndarray
    error_bound: np.ndarray
    bound_valid: np.ndarray
    residuals: np.ndarray
    mask: np.ndarray
    scaling: Scaling
    b_scaled: np.ndarray
    method: str = "tls"
    rho: np.ndarray | None = None
    notes: list[str] = field(default_factory=list)
    noise_px: float = float("nan")

    def __len__(self) -> int:
        return self.b.shape[0]

    @property
    def usable(self) -> np.ndarray:
        return np.isin(self.status, USABLE)

    @property
    def rms(self) -> np.ndarray:
        """RMS of the x and y residual components per calibration (image units)."""
        r = np.where(self.mask[..., None], self.residuals, 0.0)
        n = 2 * np.maximum(self.mask.sum(axis=1), 1)
        with np.errstate(invalid="ignore"):
            out = np.sqrt(np.sum(r ** 2, axis=(1, 2)) / n)
        return np.where(self.usable, out, np.nan)


def design(Xs: np.ndarray, xs: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A (N, 2P, 11) and r (N, 2P) of Eq. 1.3, rows of unused points zero."""
    N, P = mask.shape
    m = mask.astype(float)
    X1 = np.concatenate([Xs, np.ones((N, P, 1))], axis=-1) * m[..., None]
    A = np.zeros((N, P, 2, 11))
    A[:, :, 0, 0:4] = X1
    A[:, :, 1, 4:8] = X1
    A[:, :, 0, 8:11] = -xs[..., 0:1] * X1[..., :3]
    A[:, :, 1, 8:11] = -xs[..., 1:2] * X1[..., :3]
    r = xs * m[..., None]
    return A.reshape(N, 2 * P, 11), r.reshape(N, 2 * P)


def _pad_rows(XYZ, xy, mask, min_points):
    """Zero rows so that every system has at least 2 * min_points rows (full singular spectrum)."""
    P = mask.shape[1]
    if P >= min_points:
        return XYZ, xy, mask
    extra = min_points - P
    N = mask.shape[0]
    return (np.concatenate([XYZ, np.zeros((N, extra, 3))], axis=1),
            np.concatenate([xy, np.zeros((N, extra, 2))], axis=1),
            np.concatenate([mask, np.zeros((N, extra), dtype=bool)], axis=1))


SQUARING_SAFE = 1e-6   # sigma_11(A) / sigma_1(A) above which the normal matrix keeps the digits needed


def _solve(A, r, C, method, rcond):
    """Singular values of [A | r] and A and the solution, for all systems at once.

    Fast path: the eigen-decomposition of the 12 x 12 normal matrix C^T C (squares the
    condition number, harmless for the scaled systems: sigma_11/sigma_1 ~ 1e-2).  Systems whose
    A is worse conditioned than ``SQUARING_SAFE`` (an unscaled system, a near-degenerate one) are
    solved again by the SVD of C itself (Golub & van Loan), as the thesis insists."""
    N = C.shape[0]
    G = np.matmul(np.swapaxes(C, 1, 2), C)
    lam, V = np.linalg.eigh(G)                               # ascending
    lamA = np.linalg.eigvalsh(G[:, :11, :11])
    sC = np.sqrt(np.clip(lam[:, ::-1], 0.0, None))
    sA = np.sqrt(np.clip(lamA[:, ::-1], 0.0, None))
    if method == "tls":
        v = V[:, :, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            b_s = -v[:, :11] / v[:, 11:12]
    with np.errstate(divide="ignore", invalid="ignore"):
        slow = ~(sA[:, 10] > SQUARING_SAFE * sA[:, 0])
    if method == "ls":                       # normal equations A^T A b = A^T r (regular rows only)
        G11 = np.where(slow[:, None, None], np.eye(11), G[:, :11, :11])
        b_s = np.linalg.solve(G11, G[:, :11, 11:12])[..., 0]
    if np.any(slow):
        sC[slow], sA[slow], b_s[slow] = _solve_svd(A[slow], r[slow], C[slow], method, rcond)
    return sC, sA, b_s


def _solve_svd(A, r, C, method, rcond):
    R = np.linalg.qr(C, mode="r") if C.shape[1] > 12 else C
    sA = np.linalg.svd(R[..., :11], compute_uv=False)
    if method == "tls":
        _, sC, Vt = np.linalg.svd(R, full_matrices=False)
        v = Vt[:, -1, :]
        with np.errstate(divide="ignore", invalid="ignore"):
            b_s = -v[:, :11] / v[:, 11:12]
    else:
        sC = np.linalg.svd(R, compute_uv=False)
        U, s, Vt = np.linalg.svd(A, full_matrices=False)
        with np.errstate(divide="ignore", invalid="ignore"):
            coef = np.einsum("nmk,nm->nk", U, r) / s
        coef = np.where(s > rcond * s[:, :1], coef, 0.0)
        b_s = np.einsum("nkj,nk->nj", Vt, coef)
    return sC, sA, b_s


def calibrate(XYZ: np.ndarray, xy: np.ndarray, mask: np.ndarray | None = None, *,
              method: str = "tls", scaling: str = "hartley", sigma_px: float | None = None,
              min_points: int = MIN_POINTS, rcond: float = 1e-10,
              rho_degenerate: float = 1.0, rho_warn: float = RHO_WARN) -> Calibrations:
    """Calibrate N cameras at once (Eq. 1.3, scaled as :mod:`.scaling` says; default Hartley's normalization).

    ``XYZ`` (N, P, 3) object and ``xy`` (N, P, 2) image coordinates of the
    control points, ``mask`` (N, P) the points to use (default: all finite).

    Degeneracy is judged by rho = eps / (sigma_11(A) - sigma_12([A | r])), the
    data error against the gap that Eq. 1.6 needs (its validity condition is
    rho < 1/6): ``"degenerate"`` (NaN) when rho >= ``rho_degenerate`` or A
    has lost rank numerically (sigma_11(A) <= ``rcond`` sigma_1(A)), e.g. for
    coplanar, collinear or coincident points or all points but one in a plane;
    ``"ill_conditioned"`` (values kept, flagged) when rho >= ``rho_warn`` (default
    :data:`RHO_WARN`, calibrated on the rig; Eq. 1.6 itself needs rho < 1/6, ``bound_valid``).
    eps is the Frobenius norm of the expected perturbation of the scaled
    ``[A | r]`` by image noise of standard deviation ``sigma_px``; when that is
    unknown, the noise level is the lower quartile over the batch of the
    per-calibration estimates from sigma_12 (a noise level, not each frame's
    misfit: a wrongly surveyed control point must show in the residuals, not
    as degeneracy).  A solution whose left 3 x 3 is singular describes no
    camera (the spurious exact fit of a degenerate system) and is degenerate
    too.
    """
    if method not in METHODS:
        raise ValueError(f"calibration method must be one of {METHODS}, got {method!r}")
    XYZ = np.asarray(XYZ, dtype=float)
    xy = np.asarray(xy, dtype=float)
    if XYZ.ndim != 3 or XYZ.shape[-1] != 3 or xy.shape != XYZ.shape[:2] + (2,):
        raise ValueError(f"expected XYZ (N, P, 3) and xy (N, P, 2), got {XYZ.shape} and {xy.shape}")
    finite = np.all(np.isfinite(XYZ), axis=-1) & np.all(np.isfinite(xy), axis=-1)
    mask = finite if mask is None else (np.asarray(mask, dtype=bool) & finite)
    P_in = mask.shape[1]
    XYZ0, xy0, mask0 = XYZ, xy, mask
    XYZ, xy, mask = _pad_rows(np.where(finite[..., None], XYZ, 0.0),
                              np.where(finite[..., None], xy, 0.0), mask, min_points)
    N, P = mask.shape
    n_points = mask.sum(axis=1)

    sc = Scaling.fit(XYZ, xy, mask, scaling)
    Xs = np.where(mask[..., None], sc.objects(XYZ), 0.0)
    xs = np.where(mask[..., None], sc.images(xy), 0.0)
    A, r = design(Xs, xs, mask)
    C = np.concatenate([A, r[..., None]], axis=-1)

    sC, sA, b_s = _solve(A, r, C, method, rcond)

    s1, s11, s12 = sC[:, 0], sC[:, 10], sC[:, 11]
    sA1, sA11 = sA[:, 0], sA[:, 10]
    m_rows = 2 * np.maximum(n_points, 1)
    dof = np.maximum(m_rows - 11, 1)
    row_weight = np.sum(np.where(mask, np.sum(Xs ** 2, axis=-1) + 1.0, 0.0), axis=1)   # sum |X'|^2 + 1
    with np.errstate(divide="ignore", invalid="ignore"):
        condition = sA1 / sA11
        rnorm = np.linalg.norm(r, axis=1)
        K = (9.0 * s1 / (s11 - s12)) * (1.0 / (1.0 - s12 / sA11)) * (1.0 / (rnorm - s12))
        K = np.where((s11 > s12) & (sA11 > s12) & (rnorm > s12), K, np.inf)
        # first order: sigma_12^2 = |dC v|^2 (m - 11) / m with dC v = -c w_i dx_i per row, where
        # v = c (b', -1) is the unit null vector and w_i the denominator of Eq. 1.1 at point i
        c_v = 1.0 / np.sqrt(1.0 + np.sum(b_s ** 2, axis=1))
        w_i = np.where(mask, denominator(b_s, Xs), 0.0)
        own = s12 / (c_v * np.sqrt(2.0 * np.sum(w_i ** 2, axis=1) * dof / m_rows))   # noise, scaled units
        own = np.where(np.isfinite(own), own, np.nan)
        noise_px = float("nan")
        if sigma_px is not None:
            sigma_s = np.full(N, float(sigma_px)) / sc.half_range
            noise_px = float(sigma_px)
        else:
            # a noise level, not the misfit of each frame: the lower quartile over the batch, corrected
            # for the chi distribution (a wrong control point inflates its frames' sigma_12, a
            # spurious exact fit deflates it)
            ok_rows = (n_points >= min_points) & np.isfinite(own)
            if np.sum(ok_rows) >= 4:
                d = float(np.median(dof[ok_rows]))
                level = np.quantile(own[ok_rows] * sc.half_range[ok_rows], 0.25) / np.sqrt(chi2.ppf(0.25, d) / d)
                sigma_s = level / sc.half_range
                noise_px = float(level)
            else:
                sigma_s = np.where(np.isfinite(own), own, 0.0)
        eps = sigma_s * np.sqrt(2.0 * row_weight)
        error_bound = K * eps
        gap = sA11 - s12
        rho = np.where(gap > 0, eps / gap, np.inf)
        bound_valid = rho < 1.0 / 6.0
        # the solution must describe a camera: its left 3 x 3 is regular (a degenerate system's TLS
        # solution can be a rank-one "camera" that maps every point to one image point)
        M = np.stack([b_s[:, 0:3], b_s[:, 4:7], b_s[:, 8:11]], axis=1)
        camera_like = np.abs(np.linalg.det(np.where(np.isfinite(M), M, 0.0))) / np.prod(
            np.linalg.norm(M, axis=2), axis=1)

    status = np.full(N, OK, dtype=object)
    status[rho >= rho_warn] = ILL_CONDITIONED
    degenerate = ((sA11 <= rcond * sA1) | (rho >= rho_degenerate) | ~(camera_like > 1e-3)
                  | ~np.all(np.isfinite(b_s), axis=1))
    status[degenerate] = DEGENERATE
    status[n_points < min_points] = TOO_FEW
    usable = np.isin(status, USABLE)
    b_s = np.where(usable[:, None], b_s, np.nan)
    b = sc.unscale_dlt(b_s)
    b = np.where(usable[:, None], b, np.nan)

    mask0 = mask0[:, :P_in]
    residuals = reprojection_residuals(b_s, sc, XYZ0, xy0)
    return Calibrations(b=b, status=status, n_points=n_points, singular_values=sC,
                        singular_values_A=sA, condition=condition, bound_coefficient=K,
                        eps=eps, error_bound=error_bound, bound_valid=bound_valid,
                        residuals=residuals, mask=mask0, scaling=sc, b_scaled=b_s, method=method,
                        rho=rho, noise_px=noise_px)


def reprojection_residuals(b_scaled: np.ndarray, sc: Scaling, XYZ: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Measured minus model image coordinates (N, P, 2), computed in the scaled frame.

    Every point with data gets a residual, also those not used for the
    calibration (their prediction: a check); NaN only where data are missing.
    """
    with np.errstate(invalid="ignore", divide="ignore"):
        pred = project(b_scaled, sc.objects(XYZ))
        res = (sc.images(xy) - pred) * sc.half_range[:, None, None]
    return res


def geometry_hints(XYZ: np.ndarray, ids, tol: float = 1e-6) -> list[str]:
    """Why a set of control points may be degenerate (coincident, collinear, coplanar).

    ``XYZ`` (p, 3) are the points of one failed calibration, ``ids`` their names.
    Used only to explain a failure; the detection itself is by singular values.
    """
    hints: list[str] = []
    XYZ = np.asarray(XYZ, dtype=float)
    ids = list(ids)
    p = len(ids)
    if p == 0:
        return hints
    span = float(np.max(np.ptp(XYZ, axis=0))) or 1.0
    d = np.linalg.norm(XYZ[:, None] - XYZ[None], axis=-1)
    i, j = np.nonzero(np.triu(d < tol * span, 1))
    if i.size:
        hints.append("coincident points " + ", ".join(f"{ids[a]}={ids[b]}" for a, b in zip(i, j)))
    if p >= 3:
        s = np.linalg.svd(XYZ - XYZ.mean(axis=0), compute_uv=False)
        if s[1] < tol * s[0]:
            hints.append("all points on one straight line")
        elif s[2] < tol * s[0]:
            hints.append("all points in one plane")
        elif p >= 6:
            # points off the best plane through all others: fewer than two leave no 3-D information
            for leave in range(p):
                rest = np.delete(XYZ, leave, axis=0)
                sr = np.linalg.svd(rest - rest.mean(axis=0), compute_uv=False)
                if sr[2] < tol * sr[0]:
                    hints.append(f"all points except {ids[leave]} in one plane")
                    break
    return hints
