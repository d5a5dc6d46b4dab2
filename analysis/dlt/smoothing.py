"""Smoothing over time for moving cameras (seed abstract 6.2, Sec. 3.2.2).

- :class:`ParameterSmoothing`: the DLT parameters of each camera are smooth
  functions of time when the camera pans, tilts and zooms smoothly; each of
  b1..b11 is approximated by a smoothing spline.  Frames that could not be
  calibrated (fewer than six control points, degenerate) get the spline's
  value: the interpolation through hidden control points of abstract 6.2.
  Frames with obviously wrong parameters can be dropped first
  (``outlier_threshold``, robust z-score).  This is the diagnosis effect
  ``camera_motion``.
- :class:`ImageSmoothing`: the digitized image coordinates of every point in
  every camera smoothed over the frames where it was digitized.
- :class:`TrajectorySmoothing`: reconstructed 3-D trajectories with cubic or
  quintic splines and their velocities and accelerations.

The smoothing parameter is chosen by generalized cross-validation unless
``lam`` (or csaps' ``p``) is given; times are frame / frame_rate in seconds
when the frame rate is known, else frame numbers.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .splines import SmoothingSpline


def _spline(degree, lam, p):
    return SmoothingSpline(degree, lam=lam, p=p)


@dataclass
class SmoothedSeries:
    """Smoothed values at ``times`` (T, q); ``lam``, ``edf`` per column; dropped outlier times."""

    times: np.ndarray
    values: np.ndarray
    lam: np.ndarray
    edf: np.ndarray
    outliers: np.ndarray = field(default_factory=lambda: np.zeros(0))
    fitted: bool = True


@dataclass(frozen=True)
class ParameterSmoothing:
    """Smoothing splines of the DLT parameters over time (abstract 6.2; effect ``camera_motion``).

    ``min_frames``: fewer usable calibrations than this leave a camera
    unsmoothed (reported).  ``outlier_threshold``: frames whose parameters lie
    further than this many robust standard deviations from a first smooth are
    dropped and interpolated ("omitting time steps with obviously wrong DLT
    parameters"); None keeps all.
    """

    lam: float | None = None
    p: float | None = None
    degree: int = 3
    min_frames: int = 8
    outlier_threshold: float | None = None

    def smooth(self, t: np.ndarray, b: np.ndarray, t_out: np.ndarray) -> SmoothedSeries:
        """Fit b (T, 11) at times t (rows with NaN are ignored) and evaluate at ``t_out``.

        Times outside the range of the usable frames give NaN (no extrapolation).
        """
        good = np.all(np.isfinite(b), axis=1)
        t_out = np.asarray(t_out, dtype=float)
        if good.sum() < self.min_frames:
            return SmoothedSeries(t_out, np.full((t_out.size, b.shape[1]), np.nan),
                                  np.full(b.shape[1], np.nan), np.full(b.shape[1], np.nan), fitted=False)
        spline = _spline(self.degree, self.lam, self.p)
        tg, bg = t[good], b[good]
        fit = spline.fit(tg, bg)
        outliers = np.zeros(0)
        if self.outlier_threshold is not None:
            res = bg - fit(tg)
            med = np.median(res, axis=0)
            mad = 1.4826 * np.median(np.abs(res - med), axis=0)
            z = np.abs(res - med) / np.where(mad > 0, mad, np.inf)
            bad = np.any(z > self.outlier_threshold, axis=1)
            if bad.any() and (~bad).sum() >= self.min_frames:
                outliers = tg[bad]
                fit = spline.fit(tg[~bad], bg[~bad])
        values = fit(t_out)
        lo, hi = fit.t_range
        inside = (t_out >= lo - 1e-9 * max(1.0, abs(lo))) & (t_out <= hi + 1e-9 * max(1.0, abs(hi)))
        values = np.where(inside[:, None], values, np.nan)
        return SmoothedSeries(t_out, values, fit.lam, fit.edf, outliers)


@dataclass(frozen=True)
class ImageSmoothing:
    """Smoothing splines of the digitized image coordinates over time (abstract 6.2).

    ``which``: ``"all"`` points, only ``"control"`` points or only
    ``"landmarks"`` (landmarks and checkpoints).  Series shorter than
    ``min_frames`` stay as digitized.
    """

    lam: float | None = None
    p: float | None = None
    degree: int = 3
    which: str = "all"
    min_frames: int = 8

    def __post_init__(self):
        if self.which not in ("all", "control", "landmarks"):
            raise ValueError(f"image smoothing 'which' must be all, control or landmarks, got {self.which!r}")

    def apply(self, obs, t: np.ndarray) -> tuple[np.ndarray, dict]:
        """Smoothed image coordinates (n, 2) for the observations ``obs`` at times ``t`` (n,).

        Returns the new coordinates and a summary (series smoothed, left as digitized).
        """
        from .observations import CONTROL, group

        xy = obs.xy.copy()
        role = obs.role[obs.point]
        chosen = np.ones(len(obs), dtype=bool)
        if self.which == "control":
            chosen = role == CONTROL
        elif self.which == "landmarks":
            chosen = role != CONTROL
        rows = np.flatnonzero(chosen & np.all(np.isfinite(xy), axis=1))
        key = obs.camera[rows].astype(np.int64) * len(obs.ids) + obs.point[rows]
        _, index = group(key)
        spline = _spline(self.degree, self.lam, self.p)
        n_smoothed, short, edf = 0, 0, []
        for line in index:
            r = rows[line[line >= 0]]
            order = np.argsort(t[r])
            r = r[order]
            if r.size < self.min_frames or np.any(np.diff(t[r]) <= 0):
                short += 1
                continue
            fit = spline.fit(t[r], xy[r])
            xy[r] = fit(t[r])
            n_smoothed += 1
            edf.append(float(np.mean(fit.edf)))
        return xy, {"series_smoothed": n_smoothed, "series_left": short,
                    "mean_edf": float(np.mean(edf)) if edf else None}


@dataclass(frozen=True)
class TrajectorySmoothing:
    """Cubic (``degree=3``) or quintic (``degree=5``) smoothing of 3-D trajectories."""

    degree: int = 5
    lam: float | None = None
    p: float | None = None
    min_frames: int = 8

    def smooth(self, t: np.ndarray, XYZ: np.ndarray) -> dict[str, np.ndarray] | None:
        """Positions, velocities and accelerations (T, 3) at the times ``t`` (NaN rows ignored).

        Returns None when fewer than ``min_frames`` positions are finite.
        """
        good = np.all(np.isfinite(XYZ), axis=1)
        if good.sum() < max(self.min_frames, 3 if self.degree == 3 else 5):
            return None
        fit = _spline(self.degree, self.lam, self.p).fit(t[good], XYZ[good])
        lo, hi = fit.t_range
        inside = ((t >= lo) & (t <= hi))[:, None]
        out = {name: np.where(inside, fit(t, nu), np.nan)
               for name, nu in (("position", 0), ("velocity", 1), ("acceleration", 2))}
        out["lam"] = fit.lam
        out["edf"] = fit.edf
        return out
