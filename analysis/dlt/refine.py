"""Nonlinear calibration from the linear solution (seed abstract 6.2, Sec. 1.2).

Minimizes the image residuals of Eq. 6.2 in its rational form (image units),
starting from the linear calibration of Eq. 1.3, optionally

- subject to the Hatze relation (Eq. 6.3, ``constraint=True``): Newton's
  method on the Karush-Kuhn-Tucker system (sequential quadratic programming
  with the exact Hessian of the constraint), as the seed proposes;
- with radial lens distortion shared by all frames of a camera
  (:mod:`.distortion`): the per-frame blocks are eliminated by a Schur
  complement so that a recording of thousands of frames costs a few stacked
  11 x 11 solves per iteration, and the covariance of (k1, k2) follows from
  the same Schur complement.

Work happens in each calibration's scaled frame (:mod:`.scaling`); the
Jacobian with respect to the DLT parameters is exact (complex step).
Calibrations that do not converge are reported and get NaN, never a
half-finished answer.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import hatze
from .calibrate import Calibrations, reprojection_residuals
from .distortion import _centre, project_distorted, radius2
from .model import project

_H = 1e-30   # complex step


@dataclass
class Refinement:
    """Refined calibrations (N rows like the linear ones) and shared distortion per group.

    ``k`` (G, nk) and ``k_covariance`` (G, nk, nk) are per group (camera);
    ``sigma`` the residual standard deviation in image units; ``residuals``
    (N, P, 2) image units; ``converged`` (N,).
    """

    b: np.ndarray
    b_scaled: np.ndarray
    residuals: np.ndarray
    converged: np.ndarray
    k: np.ndarray
    k_covariance: np.ndarray
    sigma: float
    iterations: int
    n_observations: int
    n_parameters: int
    constraint: bool
    notes: list[str] = field(default_factory=list)


def _predict(b, Xs, k, gi, cs):
    return project_distorted(b, Xs, None if k.shape[1] == 0 else k[gi], cs)


def refine(lin: Calibrations, XYZ: np.ndarray, xy: np.ndarray, *, constraint: bool = False,
           n_distortion: int = 0, groups: np.ndarray | None = None, k0: np.ndarray | None = None,
           centres: np.ndarray | None = None, max_iter: int = 50, xtol: float = 1e-10,
           sigma_px: float | None = None) -> Refinement:
    """Refine the usable calibrations of ``lin`` (see the module docstring).

    ``groups`` (N,) integer codes of the camera of every calibration (frames of
    one camera share k); ``n_distortion`` 0, 1 (k1) or 2 (k1, k2); ``centres``
    (G, 2) the distortion centre of every group in image units (default: the
    principal point of each frame's parameters).
    """
    N, P = lin.mask.shape
    sc = lin.scaling
    use = np.flatnonzero(lin.usable)
    groups = np.zeros(N, dtype=int) if groups is None else np.asarray(groups, dtype=int)
    nk = int(n_distortion)
    G = int(groups.max()) + 1 if N else 0
    k = np.zeros((G, nk)) if k0 is None else np.array(k0, dtype=float).reshape(G, nk)
    b_out = np.full((N, 11), np.nan)
    conv_out = np.zeros(N, dtype=bool)
    notes: list[str] = []
    if use.size == 0:
        return Refinement(b_out, b_out.copy(), np.full((N, P, 2), np.nan), conv_out, k,
                          np.full((G, nk, nk), np.nan), float("nan"), 0, 0, 0, constraint, notes)

    sub = sc.take(use)
    m = lin.mask[use]
    Xs = np.where(m[..., None], sub.objects(XYZ[use, :P]), 0.0)
    xs = np.where(m[..., None], sub.images(xy[use, :P]), 0.0)
    h = sub.half_range[:, None, None]
    gi = groups[use]
    # each calibration is its own damping group unless distortion couples a camera's frames
    dgroup = gi if nk else np.arange(use.size)
    nD = G if nk else use.size
    present = np.bincount(gi, minlength=G) > 0
    b = lin.b_scaled[use].copy()
    n = use.size
    cs = None if centres is None else (np.asarray(centres, dtype=float)[gi] - sub.centre) / sub.half_range[:, None]
    mw = m[..., None].astype(float)

    def residual(b_, k_):
        return ((xs - _predict(b_, Xs, k_, gi, cs)) * h * mw).reshape(n, 2 * P)

    def group_cost(r):
        return np.bincount(dgroup, weights=np.sum(r * r, axis=1), minlength=nD)

    r = residual(b, k)
    cost = group_cost(r)
    mu = np.full(nD, 0.0 if constraint else 1e-6)
    nu = np.zeros(n)
    done = np.zeros(n, dtype=bool)
    it = 0
    S = None
    for it in range(1, max_iter + 1):
        Jb = np.empty((n, 2 * P, 11))
        kc = k.astype(complex)
        for j in range(11):
            bc = b.astype(complex)
            bc[:, j] += 1j * _H
            Jb[..., j] = (_predict(bc, Xs, kc, gi, cs).imag / _H * h * mw).reshape(n, 2 * P)
        Nbb = np.einsum("nri,nrj->nij", Jb, Jb)
        gb = np.einsum("nri,nr->ni", Jb, r)
        if nk:
            xu = project(b, Xs)
            c = _centre(b, cs)[:, None, :]
            r2 = radius2(xu, b, cs)[..., None]
            Jk = np.stack([(xu - c) * r2 ** (q + 1) for q in range(nk)], axis=-1)
            Jk = (Jk * h[..., None] * mw[..., None]).reshape(n, 2 * P, nk)
            Nbk = np.einsum("nri,nrj->nij", Jb, Jk)
            Nkk = np.einsum("nri,nrj->nij", Jk, Jk)
            gk = np.einsum("nri,nr->ni", Jk, r)
        damp = mu[dgroup][:, None, None] * (np.diagonal(Nbb, axis1=1, axis2=2)[:, None, :] * np.eye(11))
        if constraint:
            E = np.zeros((n, 12, 12))
            E[:, :11, :11] = Nbb + damp + nu[:, None, None] * hatze.hessian(b)
            a = hatze.gradient(b)
            E[:, :11, 11] = a
            E[:, 11, :11] = a
            rho = np.concatenate([gb, -hatze.relation(b)[:, None]], axis=1)
            F = np.concatenate([Nbk, np.zeros((n, 1, nk))], axis=1) if nk else None
        else:
            E, rho = Nbb + damp, gb
            F = Nbk if nk else None
        if nk:
            EinvF = np.linalg.solve(E, F)
            Einvr = np.linalg.solve(E, rho[..., None])[..., 0]
            S = np.zeros((G, nk, nk))
            t = np.zeros((G, nk))
            np.add.at(S, gi, Nkk - np.einsum("nri,nrj->nij", F, EinvF))
            np.add.at(t, gi, gk - np.einsum("nri,nr->ni", F, Einvr))
            S[~present] = np.eye(nk)
            diagS = np.diagonal(S, axis1=1, axis2=2)[:, None, :] * np.eye(nk)
            Sd = S + (0.0 if constraint else 1.0) * mu[:, None, None] * diagS
            dk = np.linalg.solve(Sd, t[..., None])[..., 0]
            sol = Einvr - np.einsum("nij,nj->ni", EinvF, dk[gi])
        else:
            dk = np.zeros((G, nk))
            sol = np.linalg.solve(E, rho[..., None])[..., 0]
        db = sol[:, :11]
        b_try, k_try = b + db, k + dk
        r_try = residual(b_try, k_try)
        if constraint:
            accept = np.ones(nD, dtype=bool)
            nu = sol[:, 11]
        else:
            cost_try = group_cost(r_try)
            accept = np.isfinite(cost_try) & (cost_try <= cost * (1 + 1e-12))
            cost = np.where(accept, cost_try, cost)
            mu = np.where(accept, mu / 3.0, mu * 5.0)
        acc = accept[dgroup]
        b = np.where(acc[:, None], b_try, b)
        r = np.where(acc[:, None], r_try, r)
        if nk:
            k = np.where(accept[:, None], k_try, k)
        step = np.linalg.norm(db, axis=1) / (np.linalg.norm(b, axis=1) + xtol)
        kstep = (np.linalg.norm(dk, axis=1) / (np.linalg.norm(k, axis=1) + 1e-3))[gi] if nk else 0.0
        now = (step < xtol) & (kstep < xtol) & acc
        if constraint:
            now &= np.abs(hatze.cosine(b)) < 1e-12
        # no step lowers the cost any more: the minimum within rounding
        now |= mu[dgroup] > 1e8
        done |= now
        if np.all(done):
            break

    converged = done & np.all(np.isfinite(b), axis=1)
    if nk:
        # a camera's k is only trusted when all of its frames converged
        bad_groups = np.unique(gi[~converged])
        converged &= ~np.isin(gi, bad_groups)
        if bad_groups.size:
            k[bad_groups] = np.nan
    if not np.all(converged):
        notes.append(f"{int(np.sum(~converged))} calibration(s) did not converge in {max_iter} iterations")
    n_obs = int(2 * m.sum())
    n_par = int(11 * n - (n if constraint else 0) + G * nk)
    rss = float(np.sum(r[converged] ** 2))
    dof = n_obs - n_par
    sigma = sigma_px if sigma_px is not None else (np.sqrt(rss / dof) if dof > 0 else float("nan"))
    cov = np.full((G, nk, nk), np.nan)
    if nk and S is not None:
        with np.errstate(invalid="ignore"):
            good = np.all(np.isfinite(S), axis=(1, 2)) & present & np.all(np.isfinite(k), axis=1)
            cov[good] = sigma ** 2 * np.linalg.inv(S[good])

    b_s = np.full((N, 11), np.nan)
    b_s[use[converged]] = b[converged]
    conv_out[use] = converged
    b_out = sc.unscale_dlt(b_s)
    b_out = np.where(conv_out[:, None], b_out, np.nan)
    cs_all = None if centres is None else (np.asarray(centres, dtype=float)[groups] - sc.centre) / sc.half_range[:, None]
    res = _residuals_all(b_s, sc, XYZ[:, :P], xy[:, :P], k, groups, cs_all)
    return Refinement(b=b_out, b_scaled=b_s, residuals=res, converged=conv_out, k=k, k_covariance=cov,
                      sigma=float(sigma), iterations=it, n_observations=n_obs, n_parameters=n_par,
                      constraint=constraint, notes=notes)


def _residuals_all(b_s, sc, XYZ, xy, k, groups, cs):
    """Measured minus model (N, P, 2) in image units for every point with data."""
    if k.shape[1] == 0:
        return reprojection_residuals(b_s, sc, XYZ, xy)
    with np.errstate(invalid="ignore", divide="ignore"):
        pred = project_distorted(b_s, sc.objects(XYZ), k[groups], cs)
        return (sc.images(xy) - pred) * sc.half_range[:, None, None]
