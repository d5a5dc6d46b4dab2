"""Where the remaining structure lies: the residuals regressed on the experiment's own features.

When no library effect explains what is left (an ``unexplained`` verdict), the residuals of the
final model are regressed, one feature at a time, on every feature the experiment offers
(``experiment.features``: speed, normal force, edge angle, arc length, time, load step, camera,
frame ...): a quadratic in the feature with an intercept per series (the series' own parameters
absorb an offset).  The share
of the residual variance (about each series' mean) that the line explains ranks the features;
the first few carry the structure ("the remaining error grows with speed (64 % of it)").
Where the measured quantity integrates a local cause (photocell times integrate a missing force
twice: ``Experiment.local_order``), the residuals' differences of that order are regressed.
Features that are constant within every series (an edge angle per run) are judged by the series'
means instead: the share of the residual variance that lies between the series and follows the
feature.

One feature at a time, not a joint regression: along one run speed, time and position rise
together, and the shares say which of them the residuals follow most closely, not a
decomposition.  The shares of noise-only residuals are small (about 1/n per feature).

The shares describe; :func:`feature_trends` tests.  It asks of every feature whether a quadratic
in it explains part of the residuals beyond what the model's own parameters take up (the columns of
its Jacobian), under the model's AR(1) noise, by an F test that does not use the declared sigma
(:func:`.suspicion.trend_suspicions` turns the smallest p-value, Bonferroni over the features, into
an ``unexplained`` verdict).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..fitting.distributions import f_sf

TOP = 3
TREND_DEGREE = 2      # the feature-trend test: a quadratic in the feature, as the shares above


@dataclass(frozen=True)
class FeatureShare:
    feature: str          # "speed", "speed^2"
    share: float          # of the residual variance about the series' means (0..1)
    slope: float          # residual change per unit of the (standardized) feature: its sign says grows / falls
    unit: str = ""

    @property
    def trend(self) -> str:
        return "grows" if self.slope > 0 else "falls"

    def to_dict(self) -> dict:
        return {"feature": self.feature, "share": self.share, "trend": self.trend, "unit": self.unit}


def _series_means(r, labels):
    out = np.zeros_like(r)
    for g in np.unique(labels):
        sel = labels == g
        out[sel] = r[sel].mean()
    return out


def local_differences(values: np.ndarray, labels: np.ndarray, order: int, centre: bool) -> tuple[np.ndarray, np.ndarray]:
    """Within each series: ``order``-th differences (``centre``: the centred moving average of the same
    width instead, for features), and the series label of each."""
    out, lab = [], []
    for g in dict.fromkeys(labels.tolist()):
        v = values[labels == g]
        if v.size <= order:
            continue
        if order == 0:
            d = v
        elif centre:
            d = np.convolve(v, np.ones(order + 1) / (order + 1), mode="valid")
        else:
            d = np.diff(v, order)
        out.append(d)
        lab.append(np.full(d.size, g))
    if not out:
        return np.zeros(0), np.zeros(0)
    return np.concatenate(out), np.concatenate(lab)


def feature_shares(experiment, model) -> list[FeatureShare]:
    """Every feature with the share of ``model``'s residual variance it explains, best first.

    ``experiment.local_order`` (default 0): how often the measured quantity integrates a local cause
    (photocell times and positions integrate a missing force twice): the residuals' differences of
    that order within each series are regressed instead, against the features' centred means."""
    feats = experiment.features(model.values, list(model.effect_objects))
    mask = np.asarray(model.mask, dtype=bool)
    order = int(getattr(experiment, "local_order", 0))
    labels_all = np.asarray(experiment.groups)[mask]
    r, labels = local_differences(np.asarray(model.residuals, dtype=float)[mask], labels_all, order, centre=False)
    if r.size < 5:
        return []
    units = getattr(experiment, "FEATURE_UNITS", {})
    centred = r - _series_means(r, labels)
    tss_within = float(centred @ centred)
    tss_all = float(((r - r.mean()) @ (r - r.mean())))
    out = []
    for name, values in feats.items():
        try:
            x = np.asarray(values, dtype=float)
        except (TypeError, ValueError):      # a label feature (camera names): no line through it
            continue
        if x.shape != mask.shape or not np.all(np.isfinite(x[mask])):
            continue
        x, _ = local_differences(x[mask], labels_all, order, centre=True)
        if not np.ptp(x) > 0:
            continue
        out.append(_share(name, x, r, centred, labels, tss_within, tss_all, units.get(name, "")))
    out = [s for s in out if s is not None]
    out.sort(key=lambda s: -s.share)
    return out


def _share(label, f, r, centred, labels, tss_within, tss_all, unit):
    """Share of the variance explained by a quadratic in the feature (with an intercept per series)."""
    z = (f - f.mean()) / f.std()
    if all(np.ptp(z[labels == g]) == 0 for g in np.unique(labels)):
        # constant within each series: the series' means against the feature, over all the variance
        if tss_all <= 0 or np.unique(labels).size < 3:
            return None
        X = np.column_stack([np.ones_like(z), z] + ([z * z] if np.unique(z).size >= 3 else []))
        coef, *_ = np.linalg.lstsq(X, r, rcond=None)
        e = r - X @ coef
        return FeatureShare(label, max(0.0, 1.0 - float(e @ e) / tss_all), float(coef[1]), unit)
    if tss_within <= 0:
        return None
    cols = [z - _series_means(z, labels), z * z - _series_means(z * z, labels)]
    X = np.column_stack(cols)
    coef, *_ = np.linalg.lstsq(X, centred, rcond=None)
    e = centred - X @ coef
    fitted = X @ coef
    trend = float(np.polyfit(z, fitted, 1)[0]) if np.ptp(z) > 0 else 0.0
    return FeatureShare(label, max(0.0, 1.0 - float(e @ e) / tss_within), trend, unit)


def structure_text(shares, top: int = TOP, unit: str = "") -> str:
    """ "the remaining error grows with speed^2 (64 % of it), ..." """
    if not shares:
        return ""
    parts = [f"{s.trend} with {s.feature} ({100 * s.share:.0f} % of it)" for s in shares[:top]]
    return "the remaining error " + ", ".join(parts)


# -- the feature-trend test ---------------------------------------------------------------
@dataclass(frozen=True)
class FeatureTrend:
    """The F test of one feature: does a quadratic in it explain part of the residuals that the
    model's own parameters and the noise model cannot?"""

    feature: str
    F: float
    dfn: int
    dfd: int
    p: float
    share: float          # of the whitened residuals' sum of squares left by the model's Jacobian (0..1)
    slope: float          # sign: the remaining error grows (> 0) or falls with the feature
    unit: str = ""

    @property
    def trend(self) -> str:
        return "grows" if self.slope > 0 else "falls"


def _difference(m: int, order: int) -> np.ndarray:
    """The (m - order) x m matrix of ``order``-th differences (the identity for order 0)."""
    D = np.eye(m)
    for _ in range(order):
        D = D[1:] - D[:-1]
    return D


def _moving_mean(m: int, order: int) -> np.ndarray:
    """The (m - order) x m matrix of centred means over order + 1 neighbours (:func:`local_differences`)."""
    M = np.zeros((max(m - order, 0), m))
    for i in range(M.shape[0]):
        M[i, i:i + order + 1] = 1.0 / (order + 1)
    return M


def _orthonormal(X: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """An orthonormal basis of the column space of ``X`` (columns scaled to unit norm first; singular
    values below ``tol`` of the largest dropped)."""
    if X.size == 0 or X.shape[1] == 0:
        return np.zeros((X.shape[0], 0))
    norms = np.linalg.norm(X, axis=0)
    X = X[:, norms > 0] / norms[norms > 0]
    if X.shape[1] == 0:
        return np.zeros((X.shape[0], 0))
    U, s, _ = np.linalg.svd(X, full_matrices=False)
    return U[:, s > tol * s[0]]


def feature_trends(experiment, model, *, features: dict | None = None) -> list[FeatureTrend]:
    """The F test of every feature of ``experiment`` on ``model``'s residuals, smallest p first.

    Within each series (outliers left out) the residuals r, the model's Jacobian J and the feature's
    columns are taken to ``local_order``-th differences D (:func:`feature_shares`; order 0: the
    residuals themselves) and whitened under the model's noise model, C = D R(rho) D' (R the AR(1)
    correlation of :mod:`.whiteness`, rho the model's): u = L^-1 D r with L L' = C.  Nuisance
    columns N: the whitened Jacobian, what the model's own parameters take up (nothing else: a
    misfit the model cannot make, such as an offset of one series, is structure left).  Columns X:
    the feature and its square (standardized, one coefficient for all series; centred means over
    the differences' width; a feature constant within every series with v values: at most v - 1
    powers).  With P the projection onto X less its part in N, and u~ = u less its part in N,

        F = (|P u~|^2 / q) / ((|u~|^2 - |P u~|^2) / (m - rank N - q)),

    F-distributed with (q, m - rank N - q) degrees of freedom for a right (linearized) model under
    AR(1) noise, whatever sigma is: a declared noise level that is wrong does not change it.
    Features that are not numbers (camera names), not finite where the residuals are used, or
    fully taken up by N are left out; with residual blocks (``experiment.blocks``: measurements of
    different noise) a feature is judged within the block of its first finite value.
    """
    feats = experiment.features(model.values, list(model.effect_objects)) if features is None else features
    mask = np.asarray(model.mask, dtype=bool)
    groups = np.asarray(experiment.groups)
    r_all = np.asarray(model.residuals, dtype=float)
    J_all = model.fit.jacobian
    J_all = np.zeros((r_all.size, 0)) if J_all is None else np.asarray(J_all, dtype=float)
    order = int(getattr(experiment, "local_order", 0))
    rho = float(model.noise.rho)
    blocks = getattr(experiment, "blocks", None)
    units = getattr(experiment, "FEATURE_UNITS", {})
    cache: dict[bytes, tuple] = {}

    def transforms(rows: np.ndarray):
        """Per series of ``rows``: (indices, L^-1 M); the whitened residuals; a basis of the whitened J."""
        key = rows.tobytes()
        if key in cache:
            return cache[key]
        parts, u, A = [], [], []
        idx_all = np.flatnonzero(rows)
        labels = list(dict.fromkeys(groups[idx_all].tolist()))
        for g in labels:
            ix = idx_all[groups[idx_all] == g]
            m = ix.size
            if m - order < 2:
                continue
            D = _difference(m, order)
            R = rho ** np.abs(np.arange(m)[:, None] - np.arange(m)[None, :]) if rho > 0 else np.eye(m)
            L = np.linalg.cholesky(D @ R @ D.T)
            WD = np.linalg.solve(L, D)
            WM = np.linalg.solve(L, _moving_mean(m, order))
            parts.append((ix, WM))
            u.append(WD @ r_all[ix])
            A.append(WD @ J_all[ix])
        if not parts:
            cache[key] = None
            return None
        out = (parts, np.concatenate(u), _orthonormal(np.vstack(A)))
        cache[key] = out
        return out

    results = []
    for name, values in feats.items():
        try:
            x = np.asarray(values, dtype=float)
        except (TypeError, ValueError):
            continue
        if x.shape != mask.shape:
            continue
        rows = mask & np.isfinite(x)
        if blocks is not None and rows.any():     # one kind of measurement: one noise scale
            b = np.asarray(blocks)
            rows &= b == b[np.flatnonzero(rows)[0]]
        if rows.sum() < 5 or not np.ptp(x[rows]) > 0:
            continue
        t = transforms(rows)
        if t is None:
            continue
        parts, u, Q = t
        z = (x - x[rows].mean()) / x[rows].std()
        within = any(np.ptp(z[ix]) > 0 for ix, _ in parts)
        n_values = len({float(z[ix[0]]) for ix, _ in parts})
        degree = TREND_DEGREE if within else min(TREND_DEGREE, n_values - 1)
        if degree < 1:
            continue
        X = np.column_stack([np.concatenate([WM @ (z[ix] ** k) for ix, WM in parts]) for k in range(1, degree + 1)])
        ut = u - Q @ (Q.T @ u)
        Xt = X - Q @ (Q.T @ X)
        keep = np.linalg.norm(Xt, axis=0) > 1e-6 * np.maximum(np.linalg.norm(X, axis=0), 1e-300)
        P = _orthonormal(Xt[:, keep]) if keep.any() else np.zeros((u.size, 0))
        q, m = P.shape[1], u.size
        dfd = m - Q.shape[1] - q
        if q == 0 or dfd < 3:
            continue
        explained = P.T @ ut
        ss_x = float(explained @ explained)
        ss_all = float(ut @ ut)
        if not ss_all > 0:
            continue
        F = (ss_x / q) / (max(ss_all - ss_x, 1e-300) / dfd)
        fitted = P @ explained
        slope = float(np.polyfit(X[:, 0], fitted, 1)[0]) if np.ptp(X[:, 0]) > 0 else 0.0
        results.append(FeatureTrend(name, float(F), int(q), int(dfd), float(f_sf(F, q, dfd)), ss_x / ss_all, slope,
                                    units.get(name, "")))
    results.sort(key=lambda t: t.p)
    return results
