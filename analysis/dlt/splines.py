"""Smoothing splines of odd degree 2m - 1 (cubic m = 2, quintic m = 3) with GCV.

The spline f minimizes  sum_i w_i (y_i - f(t_i))^2 + lam * integral (f^(m)(t))^2 dt,
the natural smoothing spline of Reinsch (cubic) and Woltring's GCVSPL (quintic;
the seed used MATLAB's csaps, cubic only, p = 0.999, Sec. 3.2.2).  It is
computed in the B-spline basis of degree 2m - 1 with a knot at every data
site (above ``max_knots`` sites: knots at quantiles, a penalized regression
spline), in which the minimizer is exact.  One Demmler-Reinsch
diagonalization per time grid serves all columns of ``y`` and every trial
``lam``: the fitted values, the effective degrees of freedom tr(H) and the
generalized cross-validation score GCV = n RSS / (n - tr H)^2 (Craven & Wahba)
cost O(M) per ``lam``.  ``lam`` can be given (same convention as
:func:`scipy.interpolate.make_smoothing_spline`) or, as in csaps, ``p`` with
lam = (1 - p) / p; else GCV chooses it per column.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import BSpline
from scipy.linalg import cholesky, eigh, solve_triangular
from scipy.optimize import minimize_scalar

DEGREES = {3: 2, 5: 3}   # spline degree -> penalized derivative m


@dataclass
class SplineFit:
    """A fitted smoothing spline (one or several columns).

    ``lam`` (q,) is the smoothing parameter in the units of ``t``, ``edf`` (q,)
    the effective number of parameters tr(H), ``gcv`` (q,) the GCV score,
    ``rss`` (q,) the weighted residual sum of squares.  Call it with times (and
    ``nu`` for derivatives) to evaluate; 1-D input data give 1-D output.
    """

    degree: int
    spline: BSpline
    poly: np.ndarray          # (m, q) polynomial part in the normalized time
    t0: float
    dt: float
    lam: np.ndarray
    edf: np.ndarray
    gcv: np.ndarray
    rss: np.ndarray
    n: int
    squeeze: bool
    t_range: tuple[float, float]

    def __call__(self, t, nu: int = 0) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        out = self.spline(t, nu=nu)
        u = (t - self.t0) / self.dt
        pc = self.poly
        for _ in range(nu):
            pc = pc[1:] * np.arange(1, pc.shape[0])[:, None] if pc.shape[0] > 1 else pc[:0]
        if pc.shape[0]:
            pv = sum(np.multiply.outer(u ** j, pc[j]) for j in range(pc.shape[0]))
            out = out + pv / self.dt ** nu
        return out[..., 0] if self.squeeze else out

    @property
    def sigma(self) -> np.ndarray:
        """Noise standard deviation estimated from the residuals: sqrt(RSS / (n - edf))."""
        return np.sqrt(self.rss / np.maximum(self.n - self.edf, 1e-12))


class _Basis:
    """B-spline basis, penalty and Demmler-Reinsch diagonalization for one time grid."""

    def __init__(self, t: np.ndarray, w: np.ndarray, degree: int, max_knots: int):
        m = DEGREES[degree]
        n = t.size
        self.t0 = float(t[0])
        self.dt = float(t[-1] - t[0]) / (n - 1)
        u = (t - self.t0) / self.dt
        inner = u[1:-1] if n <= max_knots else np.quantile(u, np.linspace(0, 1, max_knots)[1:-1])
        k = degree
        aug = np.concatenate([[u[0]] * (k + 1), inner, [u[-1]] * (k + 1)])
        M = aug.size - k - 1
        B = BSpline.design_matrix(u, aug, k).toarray()
        # penalty: Gauss-Legendre on every knot interval, exact for the polynomial integrand
        xg, wg = np.polynomial.legendre.leggauss(k - m + 1)
        brk = np.unique(aug)
        a, b = brk[:-1], brk[1:]
        xq = (0.5 * (b - a)[:, None] * (xg[None] + 1) + a[:, None]).ravel()
        wq = (0.5 * (b - a)[:, None] * wg[None]).ravel()
        D = BSpline(aug, np.eye(M), k).derivative(m)(xq)
        Om = D.T @ (wq[:, None] * D)
        BWB = B.T @ (w[:, None] * B)
        gamma = np.trace(BWB) / np.trace(Om)
        L = cholesky(BWB + gamma * Om, lower=True)
        Kmat = solve_triangular(L, solve_triangular(L, Om, lower=True).T, lower=True)
        d, U = eigh(0.5 * (Kmat + Kmat.T))
        d = np.clip(d, 0.0, None)
        self.e = np.clip(1.0 - gamma * d, 0.0, 1.0)
        self.d = d
        self.T = solve_triangular(L, U, lower=True, trans="T")   # L^-T U (M, M)
        self.Q = B @ self.T                                          # (n, M)
        self.aug, self.k, self.m, self.n, self.u, self.w = aug, k, m, n, u, w

    def lam_units(self, lam_t):
        """Smoothing parameter in normalized time from the one in the units of t."""
        return np.asarray(lam_t, dtype=float) * self.dt ** (1 - 2 * self.m)

    def scores(self, lam_u: np.ndarray, z: np.ndarray, yWy: np.ndarray):
        """RSS, edf and GCV (L, q) for trial lam_u (L,) and projected data z (M, q)."""
        den = self.e[None, :] + lam_u[:, None] * self.d[None, :]           # (L, M)
        inv = 1.0 / den
        z2 = z * z
        # sum_i w_i (y_i - yhat_i)^2 = yWy - 2 sum z^2 / den + sum e z^2 / den^2   (Q^T W Q = diag(e))
        rss = yWy[None] - 2 * inv @ z2 + (self.e[None] * inv * inv) @ z2
        rss = np.maximum(rss, 0.0)
        edf = np.sum(self.e[None] * inv, axis=1)
        gcv = self.n * rss / np.maximum(self.n - edf, 1e-12)[:, None] ** 2
        return rss, edf, gcv


class SmoothingSpline:
    """Smoothing spline of ``degree`` 3 (cubic) or 5 (quintic).

    ``lam`` (units of t^(2m-1) times the data units squared per data unit
    squared, as scipy's) or ``p`` (csaps: lam = (1 - p) / p) fix the smoothing;
    with neither, GCV chooses it per column within [``lam_min``, ``lam_max``]
    (normalized time, spacing 1).
    """

    def __init__(self, degree: int = 3, *, lam: float | None = None, p: float | None = None,
                 max_knots: int = 600, lam_min: float = 1e-10, lam_max: float = 1e14):
        if degree not in DEGREES:
            raise ValueError(f"smoothing spline degree must be 3 (cubic) or 5 (quintic), got {degree}")
        if lam is not None and p is not None:
            raise ValueError("give either lam or p, not both")
        if p is not None and not 0 < p <= 1:
            raise ValueError(f"the csaps smoothing parameter p must be in (0, 1], got {p}")
        if lam is not None and lam < 0:
            raise ValueError(f"the smoothing parameter lam must be >= 0, got {lam}")
        self.degree, self.max_knots = degree, max_knots
        self.lam = (1 - p) / p if p is not None else lam
        self.lam_min, self.lam_max = lam_min, lam_max

    def fit(self, t, y, w=None) -> SplineFit:
        t = np.asarray(t, dtype=float)
        y = np.asarray(y, dtype=float)
        squeeze = y.ndim == 1
        Y = y[:, None] if squeeze else y
        m = DEGREES[self.degree]
        n = t.size
        if Y.shape[0] != n:
            raise ValueError(f"t has {n} values but y has {Y.shape[0]} rows")
        if n < m + 2:
            raise ValueError(f"a degree-{self.degree} smoothing spline needs at least {m + 2} points, got {n}")
        if not np.all(np.diff(t) > 0):
            raise ValueError("the times of a smoothing spline must be strictly increasing")
        if not np.all(np.isfinite(Y)) or not np.all(np.isfinite(t)):
            raise ValueError("smoothing spline data must be finite (drop the missing frames first)")
        w = np.ones(n) if w is None else np.asarray(w, dtype=float)
        if w.shape != (n,) or not np.all(w > 0):
            raise ValueError("smoothing spline weights must be positive, one per point")
        w = w / w.mean()
        basis = _Basis(t, w, self.degree, self.max_knots)
        # polynomial of degree m - 1 (the penalty's null space) removed first: exact, and it
        # keeps the spectral RSS free of cancellation
        V = np.vander(basis.u, m, increasing=True)
        sw = np.sqrt(w)[:, None]
        poly = np.linalg.lstsq(V * sw, Y * sw, rcond=None)[0]
        R = Y - V @ poly
        z = basis.Q.T @ (w[:, None] * R)
        yWy = np.sum(w[:, None] * R * R, axis=0)
        q = Y.shape[1]
        if self.lam is not None:
            lam_u = np.full(q, float(basis.lam_units(self.lam)))
        else:
            lam_u = self._gcv(basis, z, yWy)
        inv = 1.0 / (basis.e[None] + lam_u[:, None] * basis.d[None])      # (q, M)
        coef = basis.T @ (inv.T * z)                                        # (M, q)
        rss = np.empty(q)
        edf = np.empty(q)
        gcv = np.empty(q)
        for j in range(q):
            r_, e_, g_ = basis.scores(lam_u[j:j + 1], z[:, j:j + 1], yWy[j:j + 1])
            rss[j], edf[j], gcv[j] = r_[0, 0], e_[0], g_[0, 0]
        knots_t = basis.aug * basis.dt + basis.t0
        spline = BSpline(knots_t, coef, basis.k, extrapolate=False)
        return SplineFit(degree=self.degree, spline=spline, poly=poly, t0=basis.t0, dt=basis.dt,
                         lam=lam_u / basis.dt ** (1 - 2 * m), edf=edf, gcv=gcv, rss=rss, n=n,
                         squeeze=squeeze, t_range=(float(t[0]), float(t[-1])))

    def _gcv(self, basis: _Basis, z: np.ndarray, yWy: np.ndarray) -> np.ndarray:
        grid = np.logspace(np.log10(self.lam_min), np.log10(self.lam_max), 145)
        _, _, g = basis.scores(grid, z, yWy)
        best = np.argmin(g, axis=0)
        out = np.empty(z.shape[1])
        lg = np.log10(grid)
        for j, i in enumerate(best):
            lo, hi = lg[max(i - 1, 0)], lg[min(i + 1, grid.size - 1)]
            if hi > lo:
                res = minimize_scalar(lambda a: basis.scores(np.array([10.0 ** a]), z[:, j:j + 1],
                                                             yWy[j:j + 1])[2][0, 0],
                                      bounds=(lo, hi), method="bounded", options={"xatol": 1e-4})
                out[j] = 10.0 ** res.x
            else:
                out[j] = grid[i]
        return out


def smooth(t, y, degree: int = 3, **kw) -> SplineFit:
    """Shorthand: ``SmoothingSpline(degree, **kw).fit(t, y)``."""
    w = kw.pop("w", None)
    return SmoothingSpline(degree, **kw).fit(t, y, w)
