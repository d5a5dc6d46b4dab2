"""Smoothing splines of measured trajectories, differentiated analytically (seed 3.2.2, 3.2.4, 6.4).

The thesis smoothed displacement data with cubic smoothing splines (MATLAB
csaps, p = 0.999) and remarks that "MATLAB does not provide smoothing quintic
splines"; accelerations need smooth second derivatives, so the default here
is the quintic smoothing spline of FITPACK (:func:`scipy.interpolate.make_splrep`,
k = 5) with the residual target sum (y - s)^2 = n sigma^2.  When sigma is not
known it is estimated per column from fourth differences of the data (robust
median estimate).  ``degree=3`` gives the cubic smoothing spline of
:func:`scipy.interpolate.make_smoothing_spline` (generalized cross validation).
The GCV parameter is found here (:func:`gcv_lambdas`) for all columns at once:
they share the times, so one eigendecomposition of the penalty serves them all.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import BSpline, make_smoothing_spline, make_splrep
from scipy.optimize import minimize_scalar

_D4 = np.array([1.0, -4.0, 6.0, -4.0, 1.0]) / math.sqrt(70.0)   # unit-variance fourth difference


def noise_level(y: np.ndarray) -> np.ndarray:
    """Noise standard deviation per column from fourth differences (1.4826 x median |d|)."""
    y = np.asarray(y, dtype=float)
    if y.ndim == 1:
        y = y[:, None]
    if y.shape[0] < 8:
        raise ValueError(f"need at least 8 samples to estimate the noise, got {y.shape[0]}")
    d = np.apply_along_axis(lambda c: np.convolve(c, _D4, mode="valid"), 0, y)
    return 1.4826 * np.median(np.abs(d - np.median(d, axis=0)), axis=0)


GCV_EIGEN_MAX = 2000     # samples up to which the GCV parameter is found by eigendecomposition


def gcv_lambdas(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The GCV smoothing parameter of the cubic smoothing spline of each column of ``y`` (n x m).

    The spline minimizes sum (y_i - f(t_i))^2 + lam int f''^2 (the parameter of
    :func:`scipy.interpolate.make_smoothing_spline`).  Its fitted values are
    (I + lam K)^-1 y with K = Q R^-1 Q^T (Q the second divided differences, R the
    tridiagonal Gram matrix of the natural spline's second derivatives; Green &
    Silverman 1994, Sec. 2.1).  With K = V diag(d) V^T and z = V^T y:
    GCV(lam) = n sum (s_k z_k)^2 / (sum s_k)^2, s_k = lam d_k / (1 + lam d_k),
    minimized over lam in (0, n) as scipy does (bounded Brent).
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float).reshape(t.size, -1)
    n = t.size
    h = np.diff(t)
    Q = np.zeros((n, n - 2))
    j = np.arange(n - 2)
    Q[j, j] = 1.0 / h[:-1]
    Q[j + 1, j] = -1.0 / h[:-1] - 1.0 / h[1:]
    Q[j + 2, j] = 1.0 / h[1:]
    R = np.diag((h[:-1] + h[1:]) / 3.0) + np.diag(h[1:-1] / 6.0, 1) + np.diag(h[1:-1] / 6.0, -1)
    K = Q @ np.linalg.solve(R, Q.T)
    d, V = np.linalg.eigh(0.5 * (K + K.T))
    d = np.clip(d, 0.0, None)
    Z2 = (V.T @ y) ** 2

    def gcv(lam, z2):
        s = lam * d / (1.0 + lam * d)
        return n * float(np.sum(s * s * z2)) / float(np.sum(s)) ** 2

    return np.array([minimize_scalar(gcv, bounds=(0.0, n), method="bounded", args=(Z2[:, k],)).x
                     for k in range(y.shape[1])])


@dataclass
class SmoothedTrajectory:
    """One smoothing spline per column; ``traj(t, nu)`` gives the nu-th time derivative."""

    splines: list[BSpline]
    sigma: np.ndarray          # noise level used per column (nan for GCV)
    degree: int
    t_range: tuple[float, float]

    def __call__(self, t, nu: int = 0) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        return np.column_stack([(s if nu == 0 else s.derivative(nu))(t) for s in self.splines])


def smooth_trajectories(t, y, *, sigma=None, degree: int = 5, lam: float | None = None,
                        name: str = "trajectory") -> SmoothedTrajectory:
    """Smooth every column of ``y`` (n samples x m) over strictly increasing times ``t``.

    ``sigma``: noise standard deviation (scalar or one per column, units of y);
    estimated from the data when None (degree 5) or replaced by GCV (degree 3).
    ``lam``: fixed smoothing parameter of the cubic spline (degree 3 only).
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if y.ndim == 1:
        y = y[:, None]
    if degree not in (3, 5):
        raise ValueError(f"degree must be 3 or 5, got {degree}")
    if t.ndim != 1 or t.size != y.shape[0]:
        raise ValueError(f"{name}: {t.size} times for {y.shape[0]} samples")
    if t.size < 2 * degree + 2:
        raise ValueError(f"{name}: {t.size} samples are too few for a degree-{degree} smoothing spline "
                         f"(need {2 * degree + 2})")
    steps = np.diff(t)
    if np.any(~(steps > 0)):
        i = int(np.flatnonzero(~(steps > 0))[0]) + 1
        raise ValueError(f"{name}: times must increase strictly (sample {i}: {t[i - 1]:g} -> {t[i]:g} s)")
    if not np.all(np.isfinite(y)):
        i = int(np.flatnonzero(~np.all(np.isfinite(y), axis=1))[0])
        raise ValueError(f"{name}: sample {i} (t = {t[i]:g} s) is not finite")
    m = y.shape[1]
    if sigma is None and degree == 3:
        sig = np.full(m, np.nan)
    elif sigma is None:
        sig = noise_level(y)
    else:
        sig = np.broadcast_to(np.asarray(sigma, dtype=float), (m,)).copy()
        if np.any(~(sig > 0)):
            raise ValueError(f"{name}: sigma must be > 0, got {sigma}")
    splines = []
    lams = None
    if degree == 3 and sigma is None and lam is None and t.size <= GCV_EIGEN_MAX:
        lams = gcv_lambdas(t, y)
    for j in range(m):
        if degree == 3 and (sigma is None or lam is not None):
            splines.append(make_smoothing_spline(t, y[:, j], lam=lam if lams is None else float(lams[j])))
        else:
            # a noise-free column (sigma 0) would be interpolated: keep a tiny floor
            s_target = t.size * max(sig[j], 1e-12 * (np.ptp(y[:, j]) + 1e-300)) ** 2
            splines.append(make_splrep(t, y[:, j], k=degree, s=s_target))
    return SmoothedTrajectory(splines=splines, sigma=sig, degree=degree, t_range=(float(t[0]), float(t[-1])))
