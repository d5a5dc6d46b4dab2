"""Nonlinear calibration from the linear solution (Mössner abstract 6.2, Sec. 1.2).

Minimizes the image residuals of Eq. 6.2 in its rational form (image units),
starting from the linear calibration of Eq. 1.3, optionally

- subject to the Hatze relation (Eq. 6.3, ``constraint=True``): Newton's
  method on the Karush-Kuhn-Tucker system (sequential quadratic programming
  with the exact Hessian of the constraint), as the thesis proposes; together
  with a shared distortion the KKT steps are damped like the free ones and
  accepted by the exact merit function cost + M |cos| (the undamped step
  diverges at k1 = -0.3);
- with radial lens distortion shared by all frames of a camera
  (:mod:`.distortion`), fitted jointly with every frame's DLT parameters
  (Levenberg-Marquardt, one damping per camera): the per-frame blocks are
  eliminated by a Schur complement so that a recording of thousands of frames
  costs a few stacked 11 x 11 solves per iteration, and the covariance of the
  shared parameters follows from the same Schur complement.  The distortion
  centre is given per camera, or estimated with a Gaussian prior around a
  given one (``centre_sd``; counted by its effective parameters).

Work happens in each calibration's scaled frame (:mod:`.scaling`); the
Jacobians are exact: in closed form for the plain DLT, by complex step with
distortion.  Convergence is judged per frame and per
camera as in MINPACK / ``scipy.optimize.least_squares``: the relative cost
reduction of an accepted step below ``ftol``, or the relative step below
``xtol``, or the largest cosine between the residual and a Jacobian column
below ``gtol``.  With the distortion centre free, the Gauss-Newton matrix
lacks the k-centre cross term of the Hessian that the residuals weigh (the
centre acts through k), so the iteration converges only linearly along that
valley; there a camera's fit also ends when an accepted step lowers its
chi-square (cost over the current residual variance per degree of freedom)
by less than ``CHI2_TOL`` = 1e-4, far below any likelihood ratio the
diagnosis resolves (noise-free data keep the tolerances above, since their
residual variance falls with the cost).  When a camera has not converged within ``max_iter``
iterations, the frames that still move by far the most (relative step above
``OUTLIER_STEP`` times the camera's median) are dropped (NaN, reported) and
the rest of the camera is fitted on without them; without such a frame the
camera gets another ``max_iter`` iterations, at most ``max_rounds`` times in
all.  A camera is never given up for one frame.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import hatze
from .linear_calibration import Calibrations, calibrate, reprojection_residuals
from .distortion import project_distorted
from .model import project_jacobian

_H = 1e-30   # complex step
OUTLIER_STEP = 10.0   # a frame moving this many times more than its camera's median is the one not converging
CHI2_TOL = 1e-4       # with the centre free: the chi-square change of an accepted step that ends a camera's fit


@dataclass
class Refinement:
    """Refined calibrations (N rows like the linear ones) and shared distortion per group.

    ``k`` (G, nk) and ``k_covariance`` (G, nk, nk) are per group (camera);
    ``sigma`` the residual standard deviation in image units; ``residuals``
    (N, P, 2) image units; ``converged`` (N,).  ``centres`` (G, 2) the
    distortion centres in image units (fitted when estimated; None without
    distortion), ``centre_covariance`` (G, 2, 2) when estimated; ``dropped``
    (N,) the calibrations that did not converge and were left out of their
    camera's fit (a subset of ``~converged``).  ``n_parameters`` counts an estimated centre
    by its effective parameters under the prior, 2 - tr(posterior / prior covariance) per camera
    (0 where the distortion is too weak to locate it, 2 where the data fix it).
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
    n_parameters: float
    constraint: bool
    notes: list[str] = field(default_factory=list)
    centres: np.ndarray | None = None
    centre_covariance: np.ndarray | None = None
    dropped: np.ndarray | None = None


def refine(lin: Calibrations, XYZ: np.ndarray, xy: np.ndarray, *, constraint: bool = False,
           n_distortion: int = 0, groups: np.ndarray | None = None, k0: np.ndarray | None = None,
           centres: np.ndarray | None = None, centre_sd: float | np.ndarray | None = None,
           max_iter: int = 40, ftol: float = 1e-10, xtol: float = 1e-10, gtol: float = 1e-8,
           max_rounds: int = 3, sigma_px: float | None = None,
           b_start: np.ndarray | None = None) -> Refinement:
    """Refine the usable calibrations of ``lin`` (see the module docstring).

    ``groups`` (N,) integer codes of the camera of every calibration (frames of
    one camera share k); ``n_distortion`` 0, 1 (k1) or 2 (k1, k2); ``centres``
    (G, 2) the distortion centre of every group in image units (default: the
    middle of the range of the group's image points, i.e. the image centre of
    a camera whose digitized points cover its image); ``centre_sd`` (image
    units, scalar or (G,)): estimate the centres with a Gaussian prior of this
    standard deviation around ``centres`` (None: keep them fixed).  ``b_start`` (N, 11): scaled
    start values instead of the linear ones (NaN rows: the linear ones).
    """
    N, P = lin.mask.shape
    sc = lin.scaling
    use = np.flatnonzero(lin.usable)
    groups = np.zeros(N, dtype=int) if groups is None else np.asarray(groups, dtype=int)
    nk = int(n_distortion)
    G = int(groups.max()) + 1 if N else 0
    est_c = bool(nk) and centre_sd is not None
    ns = nk + (2 if est_c else 0)                    # shared parameters per group: k (and the centre)
    k = np.zeros((G, nk)) if k0 is None else np.array(k0, dtype=float).reshape(G, nk)
    if nk:
        c0 = _default_centres(xy, lin.mask, groups, G) if centres is None else np.asarray(centres, float).reshape(G, 2)
    else:
        c0 = np.zeros((G, 2))
    theta = np.concatenate([k, c0], axis=1) if est_c else k.copy()
    b_out = np.full((N, 11), np.nan)
    conv_out = np.zeros(N, dtype=bool)
    drop_out = np.zeros(N, dtype=bool)
    notes: list[str] = []
    if use.size == 0:
        return Refinement(b_out, b_out.copy(), np.full((N, P, 2), np.nan), conv_out, k,
                          np.full((G, nk, nk), np.nan), float("nan"), 0, 0, 0, constraint, notes,
                          c0 if nk else None, None, drop_out)

    sub = sc.take(use)
    m = lin.mask[use]
    Xs = np.where(m[..., None], sub.objects(XYZ[use, :P]), 0.0)
    xs = np.where(m[..., None], sub.images(xy[use, :P]), 0.0)
    h = sub.half_range[:, None, None]
    gi = groups[use]
    n = use.size
    # each calibration is its own damping group unless distortion couples a camera's frames
    dgroup = gi if nk else np.arange(n)
    nD = G if nk else n
    mw = m[..., None].astype(float)
    obs_f = 2.0 * m.sum(axis=1)                      # observations per frame
    sd = None
    if est_c:
        # the prior in units of the residuals: sigma (c - c0) / sd
        prior_sigma = float(sigma_px) if sigma_px is not None else _noise_level(lin)
        sd = np.broadcast_to(np.asarray(centre_sd, dtype=float), (G,)).astype(float)
        if np.any(~(sd > 0)):
            raise ValueError(f"centre_sd must be positive (image units), got {centre_sd!r}")

    def split(th):
        kk = th[..., :nk]
        cc = th[..., nk:nk + 2] if est_c else np.asarray(c0, dtype=th.dtype)
        return kk, cc

    def predict(b_, th):
        if nk == 0:
            return project_distorted(b_, Xs, None)
        kk, cc = split(th)
        cs = (cc[..., gi, :] - sub.centre) / sub.half_range[:, None]
        return project_distorted(b_, Xs, kk[..., gi, :], cs)

    def residual(b_, th):
        """(..., n, 2 P) for b_ (..., n, 11) and th (..., G, ns): leading axes evaluate a batch."""
        res = (xs - predict(b_, th)) * h * mw
        return res.reshape(res.shape[:-3] + (n, 2 * P))

    def prior_res(th):
        if not est_c:
            return np.zeros((G, 0))
        return prior_sigma * (th[:, nk:] - c0) / sd[:, None]

    def frame_cost(r):
        return np.sum(r * r, axis=1)

    def group_cost(fc, th):
        out = np.bincount(dgroup, weights=np.where(act, fc, 0.0), minlength=nD)
        if est_c:
            out = out + np.sum(prior_res(th) ** 2, axis=1)
        return out

    b = lin.b_scaled[use].copy()
    if b_start is not None:
        bs = np.asarray(b_start, dtype=float)[use]
        b = np.where(np.all(np.isfinite(bs), axis=1)[:, None], bs, b)
    b0, theta0 = b.copy(), theta.copy()
    # the Hatze constraint alone: Newton on the KKT system (Mössner abstract 6.2); with a shared distortion
    # the KKT steps are damped (Levenberg-Marquardt) and judged by the exact (l1) merit cost + M |cos|
    newton = constraint and not nk
    if constraint and nk:
        # M: 1e4 times each frame's initial cost per unit |cos| (an exact penalty needs M above the multiplier)
        M = 1e4 * (np.sum(np.where(m[..., None], (xs - project_distorted(b, Xs, None)) * h, 0.0) ** 2,
                          axis=(1, 2)) + 1e-300)

    def merit(fc_, b_):
        if not (constraint and nk):
            return None
        return np.bincount(dgroup, weights=np.where(act, fc_ + M * np.abs(hatze.cosine(b_)), 0.0), minlength=nD)

    act = np.ones(n, dtype=bool)            # frames still in the fit
    dropped = np.zeros(n, dtype=bool)
    r = residual(b, theta)
    fc = frame_cost(r)
    cost = group_cost(fc, theta)
    S = None
    it_total = 0
    f_done = np.zeros(n, dtype=bool)
    g_done = np.zeros(nD, dtype=bool)
    nu = np.zeros(n)
    for rnd in range(max_rounds):
        mu = np.full(nD, 0.0 if newton else 1e-3)
        g_done |= np.bincount(dgroup, weights=act.astype(float), minlength=nD) == 0
        for it in range(1, max_iter + 1):
            it_total += 1
            if nk:
                # all 11 complex steps in one batch: bc[j] = b + i h e_j
                bc = b.astype(complex) + 1j * _H * np.eye(11)[:, None, :]
                Jb = np.moveaxis(-(residual(bc, theta.astype(complex)).imag / _H), 0, -1)
            else:
                Jb = (project_jacobian(b, Xs) * (h * mw)[..., None]).reshape(n, 2 * P, 11)   # -d residual / db
            Jb[~act] = 0.0
            Nbb = np.einsum("nri,nrj->nij", Jb, Jb)
            Nbb[~act] = np.eye(11)
            gb = np.einsum("nri,nr->ni", Jb, r)
            if ns:
                tc = theta.astype(complex) + 1j * _H * np.eye(ns)[:, None, :]
                Js = np.moveaxis(-(residual(b.astype(complex), tc).imag / _H), 0, -1)
                Js[~act] = 0.0
                Nbs = np.einsum("nri,nrj->nij", Jb, Js)
                Nss_f = np.einsum("nri,nrj->nij", Js, Js)
                gs_f = np.einsum("nri,nr->ni", Js, r)
            damp = mu[dgroup][:, None, None] * (np.diagonal(Nbb, axis1=1, axis2=2)[:, None, :] * np.eye(11))
            if constraint:
                E = np.zeros((n, 12, 12))
                E[:, :11, :11] = Nbb + damp + nu[:, None, None] * hatze.hessian(b)
                a = np.where(act[:, None], hatze.gradient(b), 0.0)
                E[:, :11, 11] = a
                E[:, 11, :11] = a
                E[~act, 11, 11] = 1.0
                rho = np.concatenate([gb, np.where(act, -hatze.relation(b), 0.0)[:, None]], axis=1)
                F = np.concatenate([Nbs, np.zeros((n, 1, ns))], axis=1) if ns else None
            else:
                E, rho = Nbb + damp, gb
                F = Nbs if ns else None
            # gradient test (MINPACK's gtol: cosine between the residual and each Jacobian column)
            rn = np.sqrt(fc)
            with np.errstate(invalid="ignore", divide="ignore"):
                cos_b = np.abs(gb) / (np.linalg.norm(Jb, axis=1) * rn[:, None])
            cos_b = np.where(np.isfinite(cos_b), cos_b, 0.0)
            if constraint:
                # the Lagrangian's gradient J^T r - nu a, judged the same way
                cos_b = np.abs(gb - nu[:, None] * hatze.gradient(b)) / (np.linalg.norm(Jb, axis=1) * rn[:, None] + 1e-300)
            f_grad = np.max(cos_b, axis=1) <= gtol
            if ns:
                EinvF = np.linalg.solve(E, F)
                Einvr = np.linalg.solve(E, rho[..., None])[..., 0]
                S = np.zeros((G, ns, ns))
                t = np.zeros((G, ns))
                gs = np.zeros((G, ns))
                Jsn2 = np.zeros((G, ns))
                np.add.at(S, gi, Nss_f - np.einsum("nri,nrj->nij", F, EinvF))
                np.add.at(t, gi, gs_f - np.einsum("nri,nr->ni", F, Einvr))
                np.add.at(gs, gi, gs_f)
                np.add.at(Jsn2, gi, np.sum(Js ** 2, axis=1))
                if est_c:
                    w = (prior_sigma / sd) ** 2
                    pr = prior_res(theta)
                    S[:, nk:, nk:] += w[:, None, None] * np.eye(2)
                    t[:, nk:] -= (prior_sigma / sd)[:, None] * pr
                    gs[:, nk:] -= (prior_sigma / sd)[:, None] * pr
                    Jsn2[:, nk:] += w[:, None]
                gpres = np.bincount(gi, weights=np.where(act, fc, 0.0), minlength=G)
                if est_c:
                    gpres = gpres + np.sum(prior_res(theta) ** 2, axis=1)
                present_g = np.bincount(gi, weights=act.astype(float), minlength=G) > 0
                S[~present_g] = np.eye(ns)
                t[~present_g] = 0.0
                with np.errstate(invalid="ignore", divide="ignore"):
                    cos_s = np.abs(gs) / np.sqrt(Jsn2 * gpres[:, None])
                s_grad = np.all(np.where(np.isfinite(cos_s), cos_s, 0.0) <= gtol, axis=1)
                diagS = np.diagonal(S, axis1=1, axis2=2)[:, None, :] * np.eye(ns)
                Sd = S + (0.0 if newton else 1.0) * mu[:, None, None] * diagS
                dth = np.linalg.solve(Sd, t[..., None])[..., 0]
                dth[g_done] = 0.0
                sol = Einvr - np.einsum("nij,nj->ni", EinvF, dth[gi])
            else:
                dth = np.zeros((G, 0))
                s_grad = np.ones(G, dtype=bool)
                sol = np.linalg.solve(E, rho[..., None])[..., 0]
            frozen = g_done[dgroup] | ~act
            db = np.where(frozen[:, None], 0.0, sol[:, :11])
            b_try, th_try = b + db, theta + dth
            r_try = residual(b_try, th_try)
            fc_try = frame_cost(r_try)
            cost_try = group_cost(fc_try, th_try)
            if newton:
                accept = np.ones(nD, dtype=bool)
                nu = np.where(frozen, nu, sol[:, 11])
            elif constraint:
                phi, phi_try = merit(fc, b), merit(fc_try, b_try)
                accept = np.isfinite(phi_try) & (phi_try <= phi)
                mu = np.where(accept, np.maximum(mu / 3.0, 1e-12), mu * 5.0)
                nu = np.where(accept[dgroup] & ~frozen, sol[:, 11], nu)
            else:
                accept = np.isfinite(cost_try) & (cost_try <= cost)
                mu = np.where(accept, np.maximum(mu / 3.0, 1e-12), mu * 5.0)
            accept &= ~g_done
            acc = accept[dgroup] & act
            # the other tests (on the accepted step): relative cost reduction and relative step
            with np.errstate(invalid="ignore", divide="ignore"):
                f_cost = acc & (np.abs(fc - fc_try) <= ftol * fc)
                g_cost = accept & (np.abs(cost - cost_try) <= ftol * cost)
                if not nk and not constraint:
                    # MINPACK's ftol test on a rejected step too: the actual and the predicted
                    # reduction (Gauss-Newton model) both within ftol of the cost, i.e. at the
                    # minimum to rounding (else each such frame costs some 20 more rejections)
                    pred = 2.0 * np.einsum("ni,ni->n", db, gb) - np.einsum("ni,nij,nj->n", db, Nbb, db)
                    f_cost |= ~acc & act & (np.abs(fc - fc_try) <= ftol * fc) & (pred <= ftol * fc)
            if est_c:
                # with the centre free: an accepted step that lowers the camera's chi-square by less
                # than CHI2_TOL (in its current residual variance) ends the camera's fit
                var_g = cost / np.maximum(np.bincount(dgroup, weights=np.where(act, obs_f - 11.0, 0.0),
                                                      minlength=nD) - ns, 1.0)
                g_chi2 = accept & (cost - cost_try <= CHI2_TOL * var_g)
                g_cost |= g_chi2
            rel_step = np.linalg.norm(db, axis=1) / (xtol + np.linalg.norm(b, axis=1))
            f_step = acc & (rel_step <= xtol)
            if ns:
                g_step = accept & (np.linalg.norm(dth, axis=1) <= xtol * (xtol + np.linalg.norm(theta, axis=1)))
            else:
                g_step = np.ones(G, dtype=bool)
            b = np.where(acc[:, None], b_try, b)
            r = np.where(acc[:, None], r_try, r)
            fc = np.where(acc, fc_try, fc)
            cost = np.where(accept, np.where(np.isfinite(cost_try), cost_try, cost), cost)
            if ns:
                theta = np.where(accept[:, None], th_try, theta)
            frame_ok = f_grad | f_cost | f_step
            if constraint:
                frame_ok &= np.abs(hatze.cosine(b)) < 1e-12
            # the shared parameters of a camera (none: always)
            shared_ok = (s_grad | g_cost | g_step) if ns else np.ones(G, dtype=bool)
            f_done = (f_done & g_done[dgroup]) | ~act | (frame_ok & (shared_ok[gi] if nk else True))
            if est_c:
                f_done |= g_chi2[dgroup] & ((np.abs(hatze.cosine(b)) < 1e-12) if constraint else True)
            # no step lowers the cost any more: a minimum within rounding
            stalled = mu > 1e12
            f_done |= stalled[dgroup]
            all_in = np.bincount(dgroup, weights=(~f_done).astype(float), minlength=nD) == 0
            g_done |= all_in & (shared_ok if nk else True) | stalled
            if np.all(g_done):
                break
        # frames that did not converge: dropped, the rest of the camera fitted again without them
        if np.all(g_done) or not nk:
            break
        # a camera that has not converged: its frames that still move by far the most (relative step
        # above OUTLIER_STEP times the camera's median) or went non-finite are dropped; the others
        # get another max_iter iterations
        moving = act & ~g_done[dgroup]
        med = np.array([np.median(rel_step[moving & (dgroup == d)]) if np.any(moving & (dgroup == d)) else 0.0
                        for d in range(nD)])
        bad = moving & ((rel_step > OUTLIER_STEP * med[dgroup]) | ~np.isfinite(rel_step)
                        | ~np.all(np.isfinite(b), axis=1))
        if not np.any(bad):
            continue
        act &= ~bad
        dropped |= bad
        hit = np.unique(dgroup[bad])
        g_done[hit] = False
        f_done[act & ~g_done[dgroup]] = False
        # the camera is fitted again from its start without the dropped frames
        again = np.isin(dgroup, hit)
        b[again] = b0[again]
        theta[hit] = theta0[hit]
        nu[again] = 0.0
        r = residual(b, theta)
        fc = frame_cost(r)
        cost = group_cost(fc, theta)

    converged = act & f_done & np.all(np.isfinite(b), axis=1)
    if nk:
        converged &= g_done[gi]
        bad_groups = np.flatnonzero(~g_done & (np.bincount(gi, minlength=G) > 0))
        if bad_groups.size:
            theta[bad_groups] = np.nan
            notes.append(f"the shared distortion of {bad_groups.size} camera(s) did not converge")
    if not np.all(converged):
        notes.append(f"{int(np.sum(~converged))} calibration(s) did not converge in {max_iter} iterations")
    k = theta[:, :nk]
    c_fit = theta[:, nk:nk + 2] if est_c else (c0 if nk else None)
    n_obs = int(2 * m[converged].sum())
    r = r[:, :2 * P]                               # image residuals (prior rows left out)
    rss = float(np.sum(r[converged] ** 2))
    dof = n_obs - int(11 * converged.sum() - (converged.sum() if constraint else 0) + G * ns)
    sigma = sigma_px if sigma_px is not None else (np.sqrt(rss / dof) if dof > 0 else float("nan"))
    cov = np.full((G, nk, nk), np.nan)
    ccov = np.full((G, 2, 2), np.nan) if est_c else None
    edf_c = np.full(G, 2.0)
    if ns and S is not None:
        with np.errstate(invalid="ignore"):
            good = np.all(np.isfinite(S), axis=(1, 2)) & np.all(np.isfinite(theta), axis=1) & \
                (np.bincount(gi, weights=converged.astype(float), minlength=G) > 0)
            if np.any(good):
                S_inv = np.linalg.inv(S[good])
                full = sigma ** 2 * S_inv
                cov[good] = full[:, :nk, :nk]
                if est_c:
                    ccov[good] = full[:, nk:, nk:]
                    # effective parameters of a centre under its prior: 2 - tr(posterior / prior covariance)
                    edf_c[good] = 2.0 - (prior_sigma / sd[good]) ** 2 * np.trace(S_inv[:, nk:, nk:], axis1=1, axis2=2)
    n_par = float(11 * converged.sum() - (converged.sum() if constraint else 0) + G * nk
                  + (float(np.sum(np.clip(edf_c, 0.0, 2.0))) if est_c else 0.0))

    b_s = np.full((N, 11), np.nan)
    b_s[use[converged]] = b[converged]
    conv_out[use] = converged
    drop_out[use] = dropped & ~converged
    b_out = sc.unscale_dlt(b_s)
    b_out = np.where(conv_out[:, None], b_out, np.nan)
    cs_all = None
    if nk:
        cs_all = (np.where(np.isfinite(c_fit), c_fit, c0)[groups] - sc.centre) / sc.half_range[:, None]
    res = _residuals_all(b_s, sc, XYZ[:, :P], xy[:, :P], k, groups, cs_all)
    return Refinement(b=b_out, b_scaled=b_s, residuals=res, converged=conv_out, k=k, k_covariance=cov,
                      sigma=float(sigma), iterations=it_total, n_observations=n_obs, n_parameters=n_par,
                      constraint=constraint, notes=notes, centres=c_fit, centre_covariance=ccov,
                      dropped=drop_out)


def _default_centres(xy, mask, groups, G):
    """Middle of the range of each group's image points (image units)."""
    out = np.zeros((G, 2))
    for g in range(G):
        pts = xy[groups == g][mask[groups == g]]
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        if pts.size:
            out[g] = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    return out


def _noise_level(lin: Calibrations) -> float:
    """Image noise (image units) from the linear residuals of the usable calibrations."""
    r = np.where(lin.mask[..., None] & lin.usable[:, None, None], lin.residuals, np.nan)
    m = 2 * np.sum(lin.mask[lin.usable])
    dof = m - 11 * int(np.sum(lin.usable))
    rss = float(np.nansum(r ** 2))
    return float(np.sqrt(rss / dof)) if dof > 0 and rss > 0 else 1.0


def _residuals_all(b_s, sc, XYZ, xy, k, groups, cs):
    """Measured minus model (N, P, 2) in image units for every point with data."""
    if k.shape[1] == 0:
        return reprojection_residuals(b_s, sc, XYZ, xy)
    with np.errstate(invalid="ignore", divide="ignore"):
        pred = project_distorted(b_s, sc.objects(XYZ), k[groups], cs)
        return (sc.images(xy) - pred) * sc.half_range[:, None, None]


def calibrate_constrained(XYZ, xy, mask=None, **kw):
    """Linear calibration (Eq. 1.3) followed by the Newton solution of Eqs. 6.2, 6.3.

    Returns the :class:`~analysis.dlt.refine.Refinement` (parameters that satisfy
    Eq. 1.2 and minimize the image residuals) and the linear
    :class:`~analysis.dlt.linear_calibration.Calibrations` it started from.
    """
    lin = calibrate(XYZ, xy, mask, **{k: v for k, v in kw.items() if k in ("method", "scaling", "sigma_px")})
    return refine(lin, XYZ, xy, constraint=True), lin
