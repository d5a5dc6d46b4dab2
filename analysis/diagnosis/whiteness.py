"""Is what is left over noise?  Noise level, noise correlation, outliers, whiteness tests.

Residuals come in *series* (one per group: a run's track, a load step's
penetration profile, a camera's frames), each in its natural order.  The noise
model of the diagnosis is a stationary AR(1) process within each series and
independent series:

    r_1 ~ N(0, sigma^2),   r_t | r_(t-1) ~ N(rho r_(t-1), sigma^2 (1 - rho^2)),

with sigma the marginal standard deviation (the case's ``[noise]`` value when
known) and 0 <= rho <= RHO_MAX.  rho = 0 is white noise.  Every model's
likelihood is maximized over rho (and sigma when unknown), so that correlated
measurement noise (a wavy snow surface under the survey points) is not taken
for a missing effect.

Tests on residuals, each a p-value small when structure is left:

- variance: sum r^2 / sigma^2 against its null distribution (sigma known only); with residual
  *blocks* (measurements of different kinds: a DLT recording's control points and its
  landmarks) one test per block, a further block with sigma unknown by an F test of its mean
  square against the first block's;
- Ljung-Box on the AR(1) innovations (lags pooled over the series), one-sided
  for positive autocorrelation (the trace of smooth structure);
- runs test (Wald-Wolfowitz) on the signs of the innovations (too few runs).

Noise estimation without a model: :func:`robust_sigma` from the median
absolute first difference (insensitive to smooth structure and to outliers);
:func:`find_outliers` flags isolated points far from their neighbours' median.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize_scalar

from ..fitting.distributions import chi2_sf, f_sf, norm_cdf, norm_ppf, norm_sf
from .chi_bar_squared import mixture_p_value

RHO_MAX = 0.95
ROBUST_SE = 1.4       # relative standard error of robust_sigma x sqrt(second differences), white noise
MAD_TO_SIGMA = 1.0 / norm_ppf(0.75)   # 1.4826


def series(groups: np.ndarray, mask: np.ndarray | None = None) -> list[np.ndarray]:
    """Index arrays of each series (consecutive equal group labels keep their order)."""
    groups = np.asarray(groups)
    idx = np.arange(groups.size) if mask is None else np.flatnonzero(mask)
    lab = groups[idx]
    if lab.dtype.kind in "iubU" or (lab.dtype.kind == "f" and not np.any(np.isnan(lab))):
        # sorted once (thousands of short series: a DLT recording's tracks), in order of first appearance
        _, first, inv = np.unique(lab, return_index=True, return_inverse=True)
        inv = inv.reshape(-1)
        parts = np.split(idx[np.argsort(inv, kind="stable")], np.cumsum(np.bincount(inv))[:-1])
        return [parts[k] for k in np.argsort(first, kind="stable")]
    out = []
    for g in dict.fromkeys(lab.tolist()):
        out.append(idx[lab == g])
    return out


# -- the AR(1) likelihood ------------------------------------------------------------
def _layout(parts: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(order, series number, position within the series) of the components of ``parts`` laid end
    to end (a DLT recording has thousands of short series: its statistics are a few gathers)."""
    if not parts:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty, empty
    order = np.concatenate(parts).astype(np.int64, copy=False)
    sizes = np.fromiter((ix.size for ix in parts), dtype=np.int64, count=len(parts))
    sid = np.repeat(np.arange(len(parts)), sizes)
    pos = np.arange(order.size) - np.repeat(np.cumsum(sizes) - sizes, sizes)
    return order, sid, pos


def _lagged(parts: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(heads, cur, prev): the index of each series' first component, and of the pairs
    (r_t, r_(t-1)) within the series."""
    order, _, pos = _layout(parts)
    within = np.flatnonzero(pos > 0)
    return order[pos == 0], order[within], order[within - 1]


def _ar1_terms(r: np.ndarray, lagged, rho: float) -> tuple[float, int]:
    """Q = sum over series of r_1^2 + sum (r_t - rho r_(t-1))^2 / (1 - rho^2); and n - G."""
    heads, cur, prev = lagged
    x0 = r[heads]
    d = r[cur] - rho * r[prev]
    return float(x0 @ x0) + float(d @ d) / (1.0 - rho * rho), int(cur.size)


def _loglik(r: np.ndarray, lagged, rho: float, sigma: float | None) -> float:
    q, inner = _ar1_terms(r, lagged, rho)
    n = lagged[0].size + inner                   # each series' first component and the pairs after it
    log_det = inner * math.log(1.0 - rho * rho)
    if sigma is None:
        s2 = max(q / n, 1e-300)
        return -0.5 * (n * math.log(2 * math.pi * s2) + log_det + n)
    return -0.5 * (n * math.log(2 * math.pi * sigma ** 2) + log_det + q / sigma ** 2)


def ar1_loglik(r, groups, rho: float, sigma: float | None = None, mask=None) -> float:
    """Gaussian AR(1) log-likelihood of residuals ``r``; sigma None: its ML estimate."""
    r = np.asarray(r, dtype=float)
    return _loglik(r, _lagged(series(groups, mask)), rho, sigma)


def lr_scale(n: int, k: float, sigma_known: bool) -> float:
    """The factor of 2 (l1 - l0) with sigma estimated: (n - k) / n, k the larger model's fitted parameters.

    With sigma profiled out, 2 (l1 - l0) = n log(rss0 / rss1) (white noise), whose mean under the null is
    q n / (n - k) for q tested parameters, not q: rss1 has n - k degrees of freedom.  Times (n - k) / n it
    is (n - k) log(1 + q F / (n - k)) ~ q F, the F test's statistic, chi-square with q degrees of freedom as
    n grows; the factor matters where k is a fair share of n (a DLT per frame: k / n about 1/3).  1 when
    sigma is known.
    """
    if sigma_known or n <= 0:
        return 1.0
    return max(float(n) - float(k), 1.0) / float(n)


@dataclass(frozen=True)
class NoiseFit:
    """The noise model that maximizes the likelihood of one set of residuals."""

    sigma: float          # marginal standard deviation (known, or its ML estimate)
    rho: float            # AR(1) coefficient within series
    sigma_known: bool
    loglik: float
    n: int                # residual components used (outliers excluded)

    @property
    def n_parameters(self) -> int:
        """Noise parameters estimated: rho (when allowed) and sigma when unknown."""
        return int(not self.sigma_known) + 1


def fit_noise(r, groups, *, sigma: float | None = None, correlated: bool = True,
              mask=None) -> NoiseFit:
    """Maximize the AR(1) likelihood over rho in [0, RHO_MAX] (rho = 0 if not ``correlated``)."""
    r = np.asarray(r, dtype=float)
    parts = series(groups, mask)
    n = int(sum(ix.size for ix in parts))
    lagged = _lagged(parts)

    def nll(rho):
        return -_loglik(r, lagged, rho, sigma)

    best_rho, best = 0.0, nll(0.0)
    if correlated and any(ix.size > 2 for ix in parts):
        res = minimize_scalar(nll, bounds=(0.0, RHO_MAX), method="bounded", options={"xatol": 1e-5})
        if res.fun < best:
            best_rho, best = float(res.x), float(res.fun)
    if sigma is None:
        q, _ = _ar1_terms(r, lagged, best_rho)
        s = math.sqrt(max(q / n, 1e-300))
    else:
        s = float(sigma)
    return NoiseFit(sigma=s, rho=best_rho, sigma_known=sigma is not None, loglik=-best, n=n)


def innovations(r, groups, rho: float, mask=None) -> tuple[np.ndarray, np.ndarray]:
    """AR(1)-whitened residuals (unit marginal scale kept) and their series labels."""
    r = np.asarray(r, dtype=float)
    order, sid, pos = _layout(series(groups, mask))
    u = r[order]
    within = np.flatnonzero(pos > 0)
    u[within] = (r[order[within]] - rho * r[order[within - 1]]) / math.sqrt(1.0 - rho * rho)
    return u, sid


def ar1_block(m: int, rho: float) -> np.ndarray:
    """Correlation matrix rho^|i-j| of one series of length m."""
    i = np.arange(m)
    return rho ** np.abs(i[:, None] - i[None, :])


def draw_noise(groups, sigma: float, rho: float, rng: np.random.Generator) -> np.ndarray:
    """One realization of the AR(1) noise model on the residual layout ``groups``."""
    groups = np.asarray(groups)
    out = np.zeros(groups.size)
    for ix in series(groups):
        e = rng.standard_normal(ix.size)
        x = np.empty(ix.size)
        x[0] = e[0]
        for t in range(1, ix.size):
            x[t] = rho * x[t - 1] + math.sqrt(1.0 - rho * rho) * e[t]
        out[ix] = sigma * x
    return out


# -- noise level and outliers without a model ----------------------------------------
def robust_sigma(r, groups, mask=None, ordered: bool = True) -> float:
    """sigma from the median absolute second difference within series, / sqrt(6) (white noise).

    A smooth model error changes second differences little and outliers do not
    move a median, so this estimates the white part of the noise (under AR(1)
    noise it is biased low).  ``ordered`` False: 1.4826 x the median absolute
    deviation from each series' median.
    """
    r = np.asarray(r, dtype=float)
    if not ordered:
        dev = [r[ix] - np.median(r[ix]) for ix in series(groups, mask) if ix.size]
        return float(MAD_TO_SIGMA * np.median(np.abs(np.concatenate(dev)))) if dev else float("nan")
    diffs = [np.diff(r[ix], 2) for ix in series(groups, mask) if ix.size > 2]
    if not diffs:
        return float("nan")
    d = np.concatenate(diffs)
    return float(MAD_TO_SIGMA * np.median(np.abs(d - np.median(d))) / math.sqrt(6.0))


def _local_deviation(x: np.ndarray, j: int, keep: np.ndarray, window: int) -> float:
    """|x_j - prediction| / sqrt(1 + leverage): the prediction a quadratic in the index through
    the 2 ``window`` nearest kept neighbours, the best of the fits that leave one of them out
    (so that a second gross error among the neighbours does not hide or fake this one)."""
    others = np.flatnonzero(keep)
    others = others[others != j]
    if others.size < 5:
        return 0.0
    idx = others[np.argsort(np.abs(others - j), kind="stable")[: 2 * window]]
    best = None
    for drop in range(-1, idx.size):
        use = idx if drop < 0 else np.delete(idx, drop)
        t = (use - j).astype(float)
        X = np.column_stack([np.ones_like(t), t, t * t])
        coef, *_ = np.linalg.lstsq(X, x[use], rcond=None)
        rss = float(np.sum((x[use] - X @ coef) ** 2)) / max(use.size - 3, 1)
        if best is None or rss < best[0] * (0.5 if drop >= 0 else 1.0):
            lev = float(np.linalg.pinv(X.T @ X)[0, 0])
            best = (rss if drop < 0 else rss, coef[0], lev)
    _, pred, lev = best
    return abs(x[j] - pred) / math.sqrt(1.0 + lev)


def _local_deviations(x: np.ndarray, keep: np.ndarray, window: int) -> np.ndarray:
    """:func:`_local_deviation` of every kept point of one series at once (0 for the others): the same
    neighbours, fits and choice among them, the least-squares fits batched through their normal
    equations (a series of thousands of short tracks costs a few array operations per pass)."""
    m = x.size
    out = np.zeros(m)
    kept = np.flatnonzero(keep)
    if kept.size < 6:             # each point needs 5 kept others
        return out
    js = kept
    k = min(2 * window, kept.size - 1)
    # the 2 window nearest kept neighbours of every point (stable by distance, as _local_deviation):
    # they are among the k kept points on either side, taken in the order of the series
    offsets = np.concatenate([np.arange(-k, 0), np.arange(1, k + 1)])
    cand = np.arange(kept.size)[:, None] + offsets                      # (J, 2k) positions in kept
    valid = (cand >= 0) & (cand < kept.size)
    others = kept[np.clip(cand, 0, kept.size - 1)]
    dist = np.where(valid, np.abs(others - js[:, None]), np.iinfo(np.int64).max)
    order = np.argsort(dist, axis=1, kind="stable")[:, :k]
    idx = np.take_along_axis(others, order, axis=1)                     # (J, k)
    t = (idx - js[:, None]).astype(float)
    y = x[idx]
    best_rss = best_pred = best_lev = None
    for drop in range(-1, k):
        use = np.ones(k, dtype=bool) if drop < 0 else np.arange(k) != drop
        tt, yy = t[:, use], y[:, use]
        X = np.stack([np.ones_like(tt), tt, tt * tt], axis=-1)          # (J, n, 3)
        A = np.einsum("jni,jnk->jik", X, X)
        # regular and overdetermined with four or more distinct offsets t (the default window of 3);
        # the pseudo-inverse for the exact and underdetermined fits of smaller windows
        P = np.linalg.inv(A) if int(use.sum()) >= 4 else np.linalg.pinv(A)
        coef = np.einsum("jik,jnk,jn->ji", P, X, yy)
        res = yy - np.einsum("jni,ji->jn", X, coef)
        rss = np.sum(res * res, axis=1) / max(int(use.sum()) - 3, 1)
        if best_rss is None:
            best_rss, best_pred, best_lev = rss, coef[:, 0], P[:, 0, 0]
            continue
        better = rss < best_rss * 0.5
        best_rss = np.where(better, rss, best_rss)
        best_pred = np.where(better, coef[:, 0], best_pred)
        best_lev = np.where(better, P[:, 0, 0], best_lev)
    out[js] = np.abs(x[js] - best_pred) / np.sqrt(1.0 + best_lev)
    return out


def find_outliers(r, groups, sigma: float, *, threshold: float = 5.0, window: int = 3,
                  known: np.ndarray | None = None, ordered: bool = True) -> np.ndarray:
    """Mask of isolated gross errors: points farther than ``threshold`` sigma from a local
    quadratic through their neighbours (``window`` on each side) within each series
    (``ordered`` False: farther than that from the series' median).

    The worst point is flagged first and left out of its neighbours' predictions,
    then the next; at the end every flagged point is judged again against its unflagged
    neighbours; smooth structure (a model error) moves a point together with
    its neighbours and is not flagged.  ``known`` outliers stay flagged and out of
    the neighbours' fits.
    """
    r = np.asarray(r, dtype=float)
    flag = np.zeros(r.size, dtype=bool) if known is None else np.asarray(known, dtype=bool).copy()
    if not (sigma > 0 and math.isfinite(sigma)):
        return flag
    if not ordered:     # no neighbours: farther than threshold sigma from the series' median
        for ix in series(groups):
            x = r[ix]
            flag[ix] |= np.abs(x - np.median(x[~flag[ix]] if (~flag[ix]).any() else x)) > threshold * sigma
        return flag
    for ix in series(groups):
        x = r[ix]
        keep = ~flag[ix]
        while keep.sum() > 5:
            dev = _local_deviations(x, keep, window)
            j = int(np.argmax(dev))
            if dev[j] <= threshold * sigma:
                break
            keep[j] = False
            flag[ix[j]] = True
        # a point flagged early, while gross errors were still among its neighbours, is judged again
        # against the clean neighbours (two errors 3 points apart made an innocent third look off)
        for j in np.flatnonzero(~keep):
            if known is not None and known[ix[j]]:
                continue
            if _local_deviation(x, j, keep, window) <= threshold * sigma:
                keep[j] = True
                flag[ix[j]] = False
    return flag


# -- tests -------------------------------------------------------------------------
def ljung_box(x, labels, lags: int, first: int = 1) -> tuple[float, float, int]:
    """(Q+, p, lags used): the one-sided Ljung-Box test for *positive* autocorrelation.

    c_h is the lag-h autocorrelation pooled over the series (c_h ~ N(0, 1/N_h)
    under white noise, N_h the lag-h pairs); Q+ = sum over the lags h = first ..
    lags with c_h > 0 of N_h c_h^2.  Under white noise each term is 0 or chi2(1)
    with probability 1/2, so Q+ follows the chi-bar-squared mixture
    sum_j C(H, j) 2^-H chi2(j) (H lags), the same mixture as a likelihood-ratio
    test on a boundary (:func:`analysis.diagnosis.chi_bar_squared.mixture_p_value`).
    Smooth structure left by a missing effect gives positive autocorrelation; an
    alternating pattern (negative c_h) is not counted.  ``first = 2`` skips lag 1
    when the residuals were whitened with an estimated AR(1) coefficient.
    """
    x = np.asarray(x, dtype=float)
    labels = np.asarray(labels)
    order, _, pos = _layout(series(labels))
    var = float(x @ x) / max(x.size, 1)
    if var <= 0 or lags < first:
        return 0.0, 1.0, 0
    q, used = 0.0, 0
    for h in range(first, lags + 1):
        late = np.flatnonzero(pos >= h)            # pairs (t - h, t) within a series
        num, pairs = float(x[order[late - h]] @ x[order[late]]), int(late.size)
        if pairs < 4:
            break
        c = num / pairs / var
        if c > 0:
            q += pairs * c * c
        used += 1
    if used == 0:
        return 0.0, 1.0, 0
    return q, mixture_p_value(q, 0, used), used


def runs_test(x, labels) -> tuple[float, float]:
    """(z, p) of the Wald-Wolfowitz runs test on signs, pooled over series; p is the
    lower tail (too few sign changes: residuals that stay on one side)."""
    x = np.asarray(x, dtype=float)
    order, sid, pos = _layout(series(np.asarray(labels)))
    if not order.size:
        return 0.0, 1.0
    s = x[order] > 0
    k = int(sid[-1]) + 1
    m = np.bincount(sid, minlength=k).astype(float)
    npos = np.bincount(sid, weights=s, minlength=k)
    nneg = m - npos
    within = np.flatnonzero(pos > 0)
    changes = np.bincount(sid[within], weights=s[within] != s[within - 1], minlength=k)
    ok = (m >= 2) & (npos > 0) & (nneg > 0)
    m, npos, nneg, changes = m[ok], npos[ok], nneg[ok], changes[ok]
    runs = float(np.sum(1.0 + changes))
    mean = float(np.sum(1.0 + 2.0 * npos * nneg / m))
    var = float(np.sum(2.0 * npos * nneg * (2.0 * npos * nneg - m) / (m * m * (m - 1))))
    if var <= 0:
        return 0.0, 1.0
    z = (runs - mean) / math.sqrt(var)
    return z, float(norm_cdf(z))


def variance_test(r, sigma: float, n_parameters: int, rho: float = 0.0, mask=None) -> tuple[float, float]:
    """(ratio, p): sum r^2 / sigma^2 against (n - k) degrees of freedom; p is the upper tail.

    White noise: chi-square.  AR(1) noise: normal approximation with the variance
    2 n (1 + rho^2) / (1 - rho^2) of a sum of squared AR(1) values.
    """
    r = np.asarray(r, dtype=float)
    if mask is not None:
        r = r[mask]
    n = r.size
    t = float(r @ r) / sigma ** 2
    dof = max(n - n_parameters, 1)
    if rho < 1e-6:
        return t / dof, float(chi2_sf(t, dof))
    sd = math.sqrt(2.0 * n * (1 + rho * rho) / (1 - rho * rho))
    return t / dof, float(norm_sf((t - dof) / sd))


@dataclass
class WhitenessReport:
    """Tests of one set of residuals against the noise model."""

    noise: NoiseFit
    tests: dict[str, dict] = field(default_factory=dict)   # name -> {"statistic", "p_value", "what"}
    alpha: float = 0.01

    @property
    def consistent(self) -> bool:
        """True when no test finds structure at level ``alpha`` (Bonferroni over the tests)."""
        return not self.failed()

    def failed(self) -> list[str]:
        ps = [t["p_value"] for t in self.tests.values() if t.get("p_value") is not None]
        return [name for name, t in self.tests.items()
                if t.get("p_value") is not None and t["p_value"] < self.alpha / max(len(ps), 1)]

    def to_dict(self) -> dict:
        return {"consistent_with_noise": self.consistent, "alpha": self.alpha,
                "sigma": self.noise.sigma, "sigma_known": self.noise.sigma_known, "rho": self.noise.rho,
                "tests": {k: dict(v) for k, v in self.tests.items()}}


def block_tests(r, blocks, *, n_parameters: float, noise: NoiseFit, mask=None) -> dict[str, dict]:
    """One variance test per block of components (``blocks``: a label per component, the first
    label met is the main block).  The main block is tested with the model's ``n_parameters`` fitted parameters,
    every further block with none (the few parameters fitted to it alone are neglected: the
    test is then slightly conservative); with sigma unknown the main block has no test and a
    further block is compared with it: F = (S_b / n_b) / (S_0 / (n_0 - k)), upper tail."""
    r = np.asarray(r, dtype=float)
    blocks = np.asarray(blocks)
    used = np.ones(r.size, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    labels = list(dict.fromkeys(blocks.tolist()))
    out = {}
    main = (blocks == labels[0]) & used
    for i, label in enumerate(labels):
        sel = (blocks == label) & used
        n = int(sel.sum())
        if n == 0:
            continue
        kb = n_parameters if i == 0 else 0
        name = "variance" if i == 0 else f"variance[{label}]"
        if noise.sigma_known:
            ratio, p = variance_test(r[sel], noise.sigma, kb, noise.rho)
            out[name] = {"statistic": ratio, "p_value": p, "n": n,
                         "what": f"{label}: sum of squared residuals / (sigma^2 (n - k)); near 1 for noise"}
        elif i > 0:
            d0 = max(int(main.sum()) - n_parameters, 1)
            f = (float(r[sel] @ r[sel]) / n) / max(float(r[main] @ r[main]) / d0, 1e-300)
            out[name] = {"statistic": f, "p_value": float(f_sf(f, n, d0)), "n": n,
                         "what": f"{label}: mean square over the {labels[0]}' (F test, sigma unknown); near 1 "
                                 "for noise"}
    return out


def whiteness(r, groups, *, n_parameters: int, noise: NoiseFit, mask=None, alpha: float = 0.01,
              lags: int | None = None, ordered: bool = True, blocks=None) -> WhitenessReport:
    """Variance (sigma known), Ljung-Box and runs tests of the residuals ``r`` of a model
    with ``n_parameters`` fitted parameters, under the noise model ``noise``.  ``ordered`` False (the
    components of a series have no natural order): the variance test only.  ``blocks`` (a
    label per component): one variance test per block (:func:`block_tests`)."""
    r = np.asarray(r, dtype=float)
    u, labels = innovations(r, groups, noise.rho, mask)
    lengths = [ix.size for ix in series(groups, mask)]
    if lags is None:
        lags = int(min(10, max(1, np.median(lengths) // 4))) if lengths else 1
    report = WhitenessReport(noise=noise, alpha=alpha)
    if blocks is not None and len(set(np.asarray(blocks).tolist())) > 1:
        report.tests.update(block_tests(r, blocks, n_parameters=n_parameters, noise=noise, mask=mask))
    elif noise.sigma_known:
        ratio, p = variance_test(r, noise.sigma, n_parameters, noise.rho, mask)
        report.tests["variance"] = {"statistic": ratio, "p_value": p,
                                    "what": "sum of squared residuals / (sigma^2 (n - k)); near 1 for noise"}
    if not ordered:
        return report
    first = 2 if noise.rho > 0 else 1
    q, p, used = ljung_box(u, labels, lags + first - 1, first=first)
    report.tests["ljung_box"] = {"statistic": q, "p_value": p, "lags": used,
                                 "what": f"one-sided Ljung-Box (positive autocorrelation) of the AR(1) "
                                         f"innovations, {used} lags from lag {first}"}
    z, p = runs_test(u, labels)
    report.tests["runs"] = {"statistic": z, "p_value": p,
                            "what": "runs test on the signs of the innovations (z < 0: too few runs)"}
    return report


# -- is the declared noise level right? ------------------------------------------------
MISDECLARED_RATIO = 1.5     # model-free noise estimate above this many declared sigmas: misdeclared
MISDECLARED_MIN = 20        # second differences needed to judge it
MISDECLARED_OUTLIER = 5.0   # points this many declared sigmas off their neighbours are left out of the judgement


@dataclass(frozen=True)
class NoiseCheck:
    """The declared noise level against the model-free estimate of :func:`robust_sigma`."""

    declared: float
    robust: float            # model-free estimate (median absolute second difference)
    used: int                # second differences it rests on
    misdeclared: bool
    variance_p: float | None = None   # the base residuals' variance test against the declared sigma

    @property
    def ratio(self) -> float:
        return self.robust / self.declared

    def to_dict(self) -> dict:
        return {"declared_sigma": self.declared, "robust_sigma": self.robust, "ratio": self.ratio,
                "second_differences": self.used, "misdeclared": self.misdeclared,
                "threshold": MISDECLARED_RATIO, "variance_p_value": self.variance_p}


def above_white_part(r, mask, check: NoiseCheck, alpha: float = 0.01, model_error: float = 0.0) -> str | None:
    """When the declared sigma was too low and the diagnosis estimated sigma from the residuals, a smooth
    misfit the library cannot remove would be taken into that estimate.  The final residuals' rms is
    therefore also judged against the white part of the noise found without a model (``check.robust``):
    log(rms / robust) against its standard error sqrt(ROBUST_SE^2 / m + 1 / (2 n)) (m second differences,
    n residuals; ROBUST_SE = 1.4 measured for white Gaussian noise, m = 22 to 299), one-sided at
    ``alpha``; the model's own numerical error (``model_error``, rms: a mesh) is taken out of the rms
    first.  None when the residuals are no larger than the noise; else why they are."""
    mask = np.ones(np.asarray(r).size, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    x = np.asarray(r, dtype=float)[mask]
    if x.size < 5 or not (check.robust > 0) or check.used < 1:
        return None
    rms = float(np.sqrt(max(float(np.mean(x * x)) - float(model_error) ** 2, 0.0)))
    if rms <= check.robust:
        return None
    se = math.sqrt(ROBUST_SE ** 2 / check.used + 1.0 / (2.0 * x.size))
    p = norm_sf(math.log(rms / check.robust) / se)
    if p >= alpha:
        return None
    return (f"the final residuals' rms {rms:.4g}{' (less the numerical error)' if model_error else ''} is "
            f"{rms / check.robust:.2f} x the white part of the noise ({check.robust:.4g}, from second differences "
            f"without a model; p = {p:.2g}): a smooth misfit remains that the estimated sigma would hide")


def check_declared_noise(r, groups, declared: float, mask=None, n_parameters: float | None = None,
                         alpha: float = 0.01) -> NoiseCheck:
    """Is the declared sigma too low?  The white part of the noise estimated without a model
    (:func:`robust_sigma`: smooth model errors hardly change second differences, outliers do not
    move a median) above MISDECLARED_RATIO x the declared sigma says so.  AR(1) noise biases that
    estimate low (second differences of AR(1) noise have variance sigma^2 (6 - 8 rho + 2 rho^2)
    instead of 6 sigma^2), so correlated noise is never taken for misdeclared noise; a declared
    sigma that is too high is not judged (it hides effects, it does not invent them).

    With ``n_parameters`` (of the base model whose residuals ``r`` are) the residuals must also fail
    the variance test against the declared sigma at ``alpha`` (sum r^2 / sigma^2 against chi-square
    with n - k degrees of freedom): on a short series the median of a few second differences
    scatters (22 of them: about 25 %), while residuals whose variance agrees with the declared
    sigma never call it too low.  Both are judged without the gross errors at the declared sigma
    (:func:`find_outliers`, MISDECLARED_OUTLIER sigma off their neighbours): three such points among
    24 photocells spoil a third of the second differences and the variance, and would make right
    noise look misdeclared."""
    gross = find_outliers(r, groups, declared, threshold=MISDECLARED_OUTLIER,
                          known=None if mask is None else ~np.asarray(mask, dtype=bool))
    keep = ~gross
    used = sum(max(ix.size - 2, 0) for ix in series(groups, keep))
    est = robust_sigma(r, groups, keep)
    bad = bool(used >= MISDECLARED_MIN and math.isfinite(est) and est > MISDECLARED_RATIO * declared)
    p = None
    if n_parameters is not None:
        _, p = variance_test(r, declared, n_parameters, 0.0, keep)
        bad = bad and p < alpha
    return NoiseCheck(declared=float(declared), robust=float(est), used=int(used), misdeclared=bad, variance_p=p)
