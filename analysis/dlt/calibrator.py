"""Calibrating a whole recording: every frame of every camera in one batched call.

:class:`Calibrator` is configured in its constructor (scikit-learn style) and
``fit(observations)`` returns a :class:`CalibrationResult`.  The submodels are
switched by options, each with its "off" default:

- ``method`` "tls" (seed) or "ls"; ``scaling`` "hartley" (default), "seed", "isotropic" or "none";
- ``hatze``: the constrained calibration of Eq. 1.2 / 6.3 (Newton, abstract 6.2);
- ``refine``: the linear solution refined to least squares in image space (Gauss-Newton,
  :mod:`.refine`; always done with ``distortion`` or ``hatze``), the maximum-likelihood
  fit of Eq. 1.1 under image noise;
- ``distortion``: radial k1 (and k2) per camera, fitted jointly with every frame's DLT
  (diagnosis effect ``lens_distortion``); its centre ``centres=`` per camera, or the image
  centre from ``image_size=``, or estimated with k under a prior (``centre_sd=``; without any
  of the three a wide prior around the median linear principal point);
- ``smoothing``: a :class:`~analysis.dlt.smoothing.ParameterSmoothing` of the DLT
  parameters over time (effect ``camera_motion``);
- ``exclude``: control point ids not to use (effect ``control_point_error``);
  their positions are then estimated from the calibrated cameras
  (``refit_excluded``), so that the residuals cover the same observations as
  without the exclusion and the surveyed coordinates can be compared.

The result always carries the residual of every control point observation in
image units (x and y separately) with its features: frame, camera, id, image
radius from the distortion centre (image units and focal lengths).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np
from scipy import stats

from ..fitting import Estimate
from . import linear_calibration as cal
from .distortion import RadialDistortion, pinhole, project_distorted, undistort
from .issues import Issue, id_list, where
from .observations import CHECK, CONTROL, Observations, gather, group
from .linear_reconstruction import reconstruct
from .refine import Refinement, refine
from .smoothing import ParameterSmoothing

INTERPOLATED = "interpolated"
NOT_CONVERGED = "not_converged"
NO_CONTROL = "too_few_points"
WORST_SHOWN = 3          # frames named in a camera's ill-conditioning warning


@dataclass
class ResidualTable:
    """One row per control point (or checkpoint) observation in a calibrated frame.

    ``rx``, ``ry`` measured minus model in image units; ``radius`` distance from
    the camera's distortion centre (image units), ``radius_norm`` the same in
    focal lengths; ``used`` whether the point entered the calibration.
    """

    frame: np.ndarray
    camera: np.ndarray
    id: np.ndarray
    role: np.ndarray
    x: np.ndarray
    y: np.ndarray
    rx: np.ndarray
    ry: np.ndarray
    radius: np.ndarray
    radius_norm: np.ndarray
    used: np.ndarray
    slot: np.ndarray | None = None     # row of the (frame, camera) calibration in the result

    def __len__(self) -> int:
        return int(self.frame.size)

    def select(self, keep) -> "ResidualTable":
        return ResidualTable(**{k: (None if getattr(self, k) is None else getattr(self, k)[keep])
                                for k in self.__dataclass_fields__})

    @property
    def control(self) -> "ResidualTable":
        """Rows of control points (used or excluded); checkpoints left out."""
        return self.select(self.role == "control")

    def vector(self) -> np.ndarray:
        """All residual components (x and y separately), image units."""
        return np.concatenate([self.rx, self.ry])

    def rms(self) -> float:
        v = self.vector()
        return float(np.sqrt(np.mean(v ** 2))) if v.size else float("nan")

    def by_id(self) -> dict[str, dict[str, float]]:
        """RMS and median length of the residual, and the number of observations, per id (image units)."""
        out = {}
        ids = self.id.astype(str)
        mag = np.hypot(self.rx, self.ry)
        for pid in np.unique(ids):
            s = ids == pid
            out[str(pid)] = {"rms_px": float(np.sqrt(np.mean(np.concatenate([self.rx[s], self.ry[s]]) ** 2))),
                             "median_px": float(np.median(mag[s])), "n": int(s.sum())}
        return out

    def columns(self) -> dict[str, list]:
        return {"frame": self.frame.tolist(), "camera": self.camera.tolist(), "id": self.id.tolist(),
                "role": self.role.tolist(), "used": [int(u) for u in self.used],
                "x": self.x.tolist(), "y": self.y.tolist(), "rx": self.rx.tolist(), "ry": self.ry.tolist(),
                "radius": self.radius.tolist(), "radius_norm": self.radius_norm.tolist()}


@dataclass
class CalibrationResult:
    """Calibrations of every (frame, camera) slot of a recording.

    ``b`` (G, 11) are the parameters used for reconstruction (after refinement
    and smoothing; NaN where none), ``status`` (G,) their state,
    ``linear`` the linear solutions with singular values, condition numbers
    and Eq. 1.6 bounds.  ``distortion`` maps camera -> k (nk,),
    ``centres`` camera -> distortion centre; ``parameters`` holds the fitted
    effect parameters with intervals (``k1[cam]``, ``X[id]`` ...);
    ``n_parameters`` counts the parameters fitted (effective degrees of
    freedom when smoothing).
    """

    frames: np.ndarray
    camera_codes: np.ndarray
    cameras: list[str]
    b: np.ndarray
    status: np.ndarray
    linear: cal.Calibrations
    n_control: np.ndarray
    used_points: np.ndarray          # (G, W) codes into id_names of the control points used, -1 padded
    id_names: list[str]
    residuals: ResidualTable
    issues: list[Issue]
    parameters: dict[str, Estimate] = field(default_factory=dict)
    distortion: dict[str, np.ndarray] = field(default_factory=dict)
    centres: dict[str, np.ndarray] = field(default_factory=dict)
    refinement: Refinement | None = None
    smoothing: dict[str, dict] = field(default_factory=dict)
    excluded_fit: dict[str, dict] = field(default_factory=dict)
    n_parameters: float = 0.0
    options: dict = field(default_factory=dict)

    @property
    def camera(self) -> np.ndarray:
        return np.array(self.cameras, dtype=object)[self.camera_codes]

    def ids_of(self, g: int) -> tuple[str, ...]:
        """The control points used in slot ``g``."""
        row = self.used_points[g]
        return tuple(self.id_names[i] for i in row[row >= 0])

    @property
    def usable(self) -> np.ndarray:
        return np.all(np.isfinite(self.b), axis=1)

    @property
    def control_rms_px(self) -> float:
        """RMS over all x and y residuals of the control points used, image units."""
        r = self.residuals
        if r is None:
            return float("nan")
        return r.select(r.used & (r.role == "control")).rms()

    @property
    def rms(self) -> float:
        """RMS over all control point observations (used and excluded), image units."""
        return float("nan") if self.residuals is None else self.residuals.control.rms()

    def lookup(self, frames: np.ndarray, camera_codes: np.ndarray) -> np.ndarray:
        """Parameters (n, 11) for (frame, camera code) pairs; NaN where there is no calibration."""
        C = len(self.cameras)
        key_tab = self.frames.astype(np.int64) * C + self.camera_codes
        key = np.asarray(frames, dtype=np.int64) * C + np.asarray(camera_codes, dtype=np.int64)
        out = np.full(key.shape + (11,), np.nan)
        if key_tab.size == 0:
            return out
        order = np.argsort(key_tab)
        sk = key_tab[order]
        pos = np.clip(np.searchsorted(sk, key), 0, sk.size - 1)
        hit = sk[pos] == key
        out[hit] = self.b[order[pos[hit]]]
        return out

    def undistort(self, xy: np.ndarray, b: np.ndarray, camera_codes: np.ndarray) -> np.ndarray:
        """Image points without lens distortion (identity when distortion is off)."""
        if not self.distortion:
            return xy
        nk = len(next(iter(self.distortion.values())))
        k = np.array([self.distortion.get(c, np.zeros(nk)) for c in self.cameras])[camera_codes]
        cen = np.array([self.centres[c] for c in self.cameras])[camera_codes]
        out = undistort(xy[:, None, :], b, k, cen)[:, 0, :]
        return np.where(np.isfinite(out), out, xy)

    def suspect_points(self, threshold: float = 3.0) -> list[dict]:
        """Control ids whose median residual length exceeds ``threshold`` times the median over ids.

        Medians, so that a few frames spoilt by the wrong point do not make their other points
        suspect (least squares spreads a wrong point's error over its frame).
        """
        if self.residuals is None:
            return []
        per = self.residuals.control.by_id()
        if not per:
            return []
        med = float(np.median([v["median_px"] for v in per.values()]))
        out = [{"id": k, **v, "ratio": v["median_px"] / med if med > 0 else math.inf}
               for k, v in per.items() if med > 0 and v["median_px"] > threshold * med]
        return sorted(out, key=lambda d: -d["ratio"])

    def table(self) -> dict[str, list]:
        """One row per (frame, camera): b1..b11, status and the linear diagnostics."""
        lin = self.linear
        cols: dict[str, list] = {"frame": self.frames.tolist(), "camera": self.camera.tolist(),
                                 "status": self.status.tolist(), "n_points": self.n_control.tolist()}
        for j in range(11):
            cols[f"b{j + 1}"] = self.b[:, j].tolist()
        if lin is None:           # read from a table: no diagnostics
            return cols
        cols["condition"] = lin.condition.tolist()
        cols["rho"] = lin.rho.tolist()
        cols["tls_bound_coefficient"] = lin.bound_coefficient.tolist()
        cols["tls_error_bound"] = lin.error_bound.tolist()
        r = self.residuals
        sel = r.used & (r.role == "control")
        pos = r.slot[sel]
        sums = np.bincount(pos, weights=r.rx[sel] ** 2 + r.ry[sel] ** 2, minlength=self.frames.size)
        counts = 2 * np.bincount(pos, minlength=self.frames.size)
        rms = np.where(counts > 0, np.sqrt(sums / np.maximum(counts, 1)), np.nan)
        cols["rms_px"] = rms.tolist()
        return cols


class Calibrator:
    """Calibration of a recording (Eq. 1.3 per frame and camera, options as in the module docstring).

    ``centres``: distortion centre per camera (image units); default the image centre when
    ``image_size`` (width, height) is given, else estimated jointly with k around the median
    principal point of the camera's linear calibrations if it lies within the range of its
    digitized points, else around the middle of that range, with a Gaussian prior of half that
    range (:meth:`_centre_sd`).  ``centre_sd`` (image units):
    estimate the centres jointly with k, with a Gaussian prior of this standard deviation around
    the given or default ones.  ``frame_rate`` [1/s]
    sets the time axis of the smoothing (frames when None).  ``noise_level_px`` (image units):
    without a declared ``sigma_px``, the image noise that judges which frames are degenerate
    (the data error of Eq. 1.6) instead of the level estimated from this batch, so that refits
    of one recording (outliers left out) judge its frames alike.
    """

    def __init__(self, *, method: str = "tls", scaling: str = "hartley", min_points: int = cal.MIN_POINTS,
                 exclude: Sequence[str] = (), refit_excluded: bool = True,
                 distortion: RadialDistortion | str | None = None,
                 centres: Mapping[str, Sequence[float]] | None = None, hatze: bool = False,
                 centre_sd: float | None = None,
                 image_size: Sequence[float] | None = None,
                 smoothing: ParameterSmoothing | None = None, sigma_px: float | None = None,
                 noise_level_px: float | None = None,
                 frame_rate: float | None = None, refine: bool = False):
        if method not in cal.METHODS:
            raise ValueError(f"calibration method must be one of {cal.METHODS}, got {method!r}")
        if min_points < cal.MIN_POINTS:
            raise ValueError(f"min_points must be at least {cal.MIN_POINTS} (11 parameters), got {min_points}")
        self.method, self.scaling, self.min_points = method, scaling, int(min_points)
        self.exclude = tuple(exclude)
        self.refit_excluded = refit_excluded
        self.distortion = RadialDistortion(distortion) if isinstance(distortion, str) else distortion
        self.centres = {k: np.asarray(v, dtype=float) for k, v in (centres or {}).items()}
        if centre_sd is not None and not float(centre_sd) > 0:
            raise ValueError(f"centre_sd must be a positive number of image units, got {centre_sd!r}")
        self.centre_sd = None if centre_sd is None else float(centre_sd)
        if image_size is not None:
            image_size = tuple(float(v) for v in image_size)
            if len(image_size) != 2 or not all(v > 0 for v in image_size):
                raise ValueError(f"image_size must be (width, height) in image units, got {image_size!r}")
        self.image_size = image_size
        self.hatze = hatze
        self.smoothing = smoothing
        self.sigma_px = sigma_px
        if noise_level_px is not None and not float(noise_level_px) > 0:
            raise ValueError(f"noise_level_px must be a positive number of image units, got {noise_level_px!r}")
        self.noise_level_px = None if noise_level_px is None else float(noise_level_px)
        self.frame_rate = frame_rate
        self.refine = bool(refine)

    def options(self) -> dict:
        return {"method": self.method, "scaling": self.scaling, "min_points": self.min_points,
                "exclude": list(self.exclude), "hatze": self.hatze, "refine": self.refine,
                "distortion": None if self.distortion is None else self.distortion.terms,
                "centre_sd": self.centre_sd,
                "image_size": None if self.image_size is None else list(self.image_size),
                "smoothing": None if self.smoothing is None else
                {"lam": self.smoothing.lam, "p": self.smoothing.p, "degree": self.smoothing.degree,
                 "outlier_threshold": self.smoothing.outlier_threshold}}

    # -- the steps ----------------------------------------------------------------------
    def fit(self, obs: Observations, skip: np.ndarray | None = None) -> CalibrationResult:
        """Calibrate every (frame, camera) of ``obs``.  ``skip`` (one flag per observation): control
        point observations left out of the calibrations (outliers of a diagnosis); they keep their
        residual rows (``used`` False) as predictions."""
        issues: list[Issue] = []
        C = len(obs.cameras)
        excluded = set(self.exclude)
        unknown = sorted(i for i in excluded if i not in obs.ids or obs.role[obs.ids.index(i)] != CONTROL)
        if unknown:
            issues.append(Issue("excluded", f"excluded id(s) {id_list(unknown)} are not control points; ignored",
                                ids=tuple(unknown)))
        excl_codes = obs.id_codes(sorted(excluded - set(unknown)))
        role = obs.role[obs.point]
        survey = np.isin(role, (CONTROL, CHECK))
        use_row = (role == CONTROL) & ~np.isin(obs.point, excl_codes)
        if skip is not None:
            skip = np.asarray(skip, dtype=bool)
            if skip.shape != use_row.shape:
                raise ValueError(f"skip needs one flag per observation ({use_row.size}), got {skip.shape}")
            use_row &= ~skip

        # one slot per (frame, camera) that has any observation
        slot_key = obs.frame.astype(np.int64) * C + obs.camera
        keys, index = group(slot_key, min_width=1)
        frames, cams = keys // C, (keys % C).astype(int)
        valid = index >= 0
        XYZ = gather(obs.XYZ[obs.point], index)
        xy = gather(obs.xy, index)
        mask = valid & gather(use_row, index) & np.all(np.isfinite(XYZ), axis=-1)
        lin = cal.calibrate(XYZ, xy, mask, method=self.method, scaling=self.scaling,
                            sigma_px=self.sigma_px if self.sigma_px is not None else self.noise_level_px,
                            min_points=self.min_points)
        status = lin.status.copy()
        b = lin.b.copy()
        residuals = lin.residuals
        used_points = np.where(mask, gather(obs.point, index), -1)
        ids_of = lambda g: tuple(obs.ids[i] for i in used_points[g][used_points[g] >= 0])
        issues += self._linear_issues(obs, lin, frames, cams, ids_of, XYZ, mask)

        centres = self._centres(obs, lin.b, cams)
        result = CalibrationResult(frames=frames, camera_codes=cams, cameras=list(obs.cameras), b=b,
                                   status=status, linear=lin, n_control=lin.n_points[:keys.size],
                                   used_points=used_points, id_names=list(obs.ids), residuals=None,
                                   issues=issues,
                                   options=self.options())
        nk = 0 if self.distortion is None else self.distortion.n
        n_par = float(np.sum(lin.usable) * 11)
        if nk or self.hatze or self.refine:
            cen = np.array([centres[c] for c in obs.cameras]) if nk else None
            sd = self._centre_sd(obs) if nk else None
            ref = refine(lin, XYZ, xy, constraint=self.hatze, n_distortion=nk, groups=cams,
                         centres=cen, centre_sd=sd, sigma_px=self.sigma_px)
            bad = lin.usable & ~ref.converged
            what = ("Hatze-constrained " if self.hatze else "") + ("joint distortion " if nk else "nonlinear ")
            for g in np.flatnonzero(bad):
                rest = "; no parameters for this frame"
                if ref.dropped is not None and ref.dropped[g]:
                    rest = "; the frame is left out and the camera's other frames are fitted without it"
                issues.append(Issue(NOT_CONVERGED, f"{where(int(frames[g]), obs.cameras[cams[g]])}: the "
                                    f"{what}calibration did not converge{rest}", int(frames[g]),
                                    obs.cameras[cams[g]], ids_of(g)))
            status = np.where(bad, NOT_CONVERGED, status)
            b = ref.b
            residuals = ref.residuals
            result.refinement = ref
            n_par = float(ref.n_parameters)
            if nk:
                if ref.centres is not None and sd is not None:
                    centres = {c: ref.centres[j] for j, c in enumerate(obs.cameras)}
                result.distortion = {c: ref.k[j] for j, c in enumerate(obs.cameras)}
                result.centres = {c: centres[c] for c in obs.cameras}
                result.parameters.update(self._k_estimates(ref, obs.cameras, self.distortion))

        if self.smoothing is not None:
            b, status, n_smooth = self._smooth(obs, frames, cams, b, status, issues, result, XYZ, xy, mask)
            n_par = n_smooth + (len(obs.cameras) * nk)
            residuals = None
        result.b, result.status = b, status
        if residuals is None:
            residuals = self._residuals(XYZ, xy, b, cams, result, obs)
        result.residuals = self._residual_table(obs, index, valid, survey, use_row, residuals, frames,
                                                cams, b, XYZ, xy, centres)
        if excl_codes.size and self.refit_excluded:
            n_par += self._refit_excluded(obs, excl_codes, result)
        result.n_parameters = n_par
        result.issues = issues
        return result

    def _centres(self, obs: Observations, b_lin: np.ndarray, cams: np.ndarray) -> dict[str, np.ndarray]:
        """Distortion centre (or the prior mean of an estimated one) per camera (image units): given
        (``centres``), else the image centre (``image_size``), else the median principal point of the camera's linear calibrations when
        it lies inside the range of the camera's digitized points, else the middle of that range.
        (With ten points near the image centre the linear principal point is poorly determined and
        can lie far outside the image; a centre there makes k converge to a wrong value.)"""
        out = {}
        for j, c in enumerate(obs.cameras):
            if c in self.centres:
                out[c] = self.centres[c]
                continue
            if self.image_size is not None:
                out[c] = 0.5 * np.asarray(self.image_size)
                continue
            xy = obs.xy[(obs.camera == j) & np.all(np.isfinite(obs.xy), axis=1)]
            if not xy.size:
                out[c] = np.zeros(2)
                continue
            lo, hi = xy.min(axis=0), xy.max(axis=0)
            out[c] = 0.5 * (lo + hi)
            b = b_lin[(cams == j) & np.all(np.isfinite(b_lin), axis=1)]
            if len(b):
                u0, v0, *_ = pinhole(b)
                pp = np.array([np.nanmedian(u0), np.nanmedian(v0)])
                if np.all(np.isfinite(pp)) and np.all((pp > lo) & (pp < hi)):
                    out[c] = pp
        return out

    def _centre_sd(self, obs: Observations):
        """The prior standard deviation (image units) of the centres estimated with k: ``centre_sd``
        when given; None (the centres held) when a centre or the image size is given; else per camera
        half the larger side of the range of its digitized points (a prior that only keeps the centre
        near the image where the distortion is too weak to locate it): the default centre, the median
        linear principal point, is moved by the distortion itself (about 40 image units at k1 = -0.11
        on a wide lens), and k1 about a centre held there comes out 8 % off."""
        if self.centre_sd is not None:
            return self.centre_sd
        if self.image_size is not None or any(c in self.centres for c in obs.cameras):
            return None
        out = np.ones(len(obs.cameras))
        for j in range(len(obs.cameras)):
            xy = obs.xy[(obs.camera == j) & np.all(np.isfinite(obs.xy), axis=1)]
            if xy.size:
                out[j] = max(0.5 * float(np.max(np.ptp(xy, axis=0))), 1.0)
        return out

    def _linear_issues(self, obs, lin, frames, cams, ids_of, XYZ, mask) -> list[Issue]:
        issues = []
        for g in np.flatnonzero(~lin.usable):
            f, c, ids = int(frames[g]), obs.cameras[cams[g]], ids_of(g)
            st = lin.status[g]
            if st == cal.TOO_FEW:
                n = len(ids)
                what = "no control points" if n == 0 else f"only {n} control point{'s' if n > 1 else ''} ({id_list(ids)})"
                msg = f"{where(f, c)}: {what}; at least {self.min_points} are needed, this frame is not calibrated"
                issues.append(Issue("too_few_control_points", msg, f, c, ids))
            else:
                hints = cal.geometry_hints(XYZ[g][mask[g]], ids)
                msg = (f"{where(f, c)}: the control points {id_list(ids)} give a degenerate system "
                       f"(condition number {lin.condition[g]:.3g}, data error / singular gap "
                       f"rho = {lin.rho[g]:.3g} >= 1)"
                       + (f": {'; '.join(hints)}" if hints else "") + "; this frame is not calibrated")
                issues.append(Issue("degenerate", msg, f, c, ids))
        # ill-conditioned calibrations: one warning per camera with the count and the worst frames
        for j, c in enumerate(obs.cameras):
            sel = np.flatnonzero((lin.status == cal.ILL_CONDITIONED) & (cams == j))
            if not sel.size:
                continue
            n_cal = int(np.sum(lin.usable & (cams == j)))
            worst = sel[np.argsort(-lin.rho[sel])][:WORST_SHOWN]
            shown = ", ".join(f"frame {int(frames[g])} (rho {lin.rho[g]:.2f}, {id_list(ids_of(g), 6)})" for g in worst)
            msg = (f"camera {c}: {sel.size} of {n_cal} calibrated frames have nearly degenerate control points "
                   f"(data error / singular gap rho >= {cal.RHO_WARN:g}, Eq. 1.6); on such frames the calibrated "
                   f"camera typically places points about twice as far from their true images as on the "
                   f"others (docs/dlt.md); worst: {shown}")
            issues.append(Issue("ill_conditioned", msg, None, c, tuple(sorted({i for g in sel for i in ids_of(g)}))))
        return issues

    @staticmethod
    def _k_estimates(ref: Refinement, cameras, spec: RadialDistortion) -> dict[str, Estimate]:
        dof = ref.n_observations - ref.n_parameters
        q95 = stats.t.ppf(0.975, dof) if dof > 0 else math.inf
        q90 = stats.t.ppf(0.95, dof) if dof > 0 else math.inf
        out = {}
        for j, c in enumerate(cameras):
            for q, name in enumerate(spec.names):
                v = float(ref.k[j, q])
                se = float(np.sqrt(ref.k_covariance[j, q, q])) if np.isfinite(ref.k_covariance[j, q, q]) else math.inf
                out[f"{name}[{c}]"] = Estimate(v, se, (v - q90 * se, v + q90 * se), (v - q95 * se, v + q95 * se),
                                               unit="", identifiable=bool(np.isfinite(se) and se < 1.0))
        return out

    def _smooth(self, obs, frames, cams, b, status, issues, result, XYZ, xy, mask):
        rate = self.frame_rate or 1.0
        ctrl = obs.XYZ[obs.role == CONTROL]
        origin = np.nanmean(ctrl, axis=0) if ctrl.size else np.zeros(3)
        out_b = b.copy()
        out_status = status.copy()
        edf_total = 0.0
        for j, c in enumerate(obs.cameras):
            s = np.flatnonzero(cams == j)
            t = frames[s] / rate
            series = self.smoothing.smooth(t, b[s], t, origin=origin, control=(XYZ[s], xy[s], mask[s]))
            if not series.fitted:
                issues.append(Issue("outside_smoothing", f"camera {c}: only {int(np.sum(np.isfinite(b[s, 0])))} "
                                    f"calibrated frames, fewer than {self.smoothing.min_frames}; its parameters "
                                    "are not smoothed", camera=c))
                edf_total += 11 * float(np.sum(np.isfinite(b[s, 0])))
                continue
            edf_total += float(np.sum(series.edf))
            filled = np.all(np.isfinite(series.values), axis=1)
            newly = filled & ~np.all(np.isfinite(b[s]), axis=1)
            out_b[s] = series.values
            out_status[s[newly]] = INTERPOLATED
            lost = ~filled
            for g in s[lost]:
                issues.append(Issue("outside_smoothing", f"{where(int(frames[g]), c)}: outside the calibrated "
                                    "frames of this camera; the smoothed parameters are not extrapolated",
                                    int(frames[g]), c))
            for tt in series.outliers:
                f = int(round(tt * rate))
                issues.append(Issue("outlier_frame", f"{where(f, c)}: DLT parameters far from the smooth "
                                    "course of the camera; dropped and interpolated", f, c))
            result.smoothing[c] = {"lam": series.lam.tolist(), "edf": series.edf.tolist(),
                                   "outlier_frames": [int(round(tt * rate)) for tt in series.outliers]}
        return out_b, out_status, edf_total

    def _residuals(self, XYZ, xy, b, cams, result, obs):
        k = None
        cen = None
        if result.distortion:
            k = np.array([result.distortion[c] for c in obs.cameras])[cams]
            cen = np.array([result.centres[c] for c in obs.cameras])[cams]
        with np.errstate(invalid="ignore", divide="ignore"):
            return xy - project_distorted(b, XYZ, k, cen)

    def _residual_table(self, obs, index, valid, survey, use_row, residuals, frames, cams, b, XYZ, xy,
                        centres) -> ResidualTable:
        usable = np.all(np.isfinite(b), axis=1)
        g, p = np.nonzero(valid & gather(survey, index, fill=False) & usable[:, None])
        rows = index[g, p]
        res = residuals[g, p]
        keep = np.all(np.isfinite(res), axis=1)
        g, p, rows, res = g[keep], p[keep], rows[keep], res[keep]
        cen = np.array([centres[c] for c in obs.cameras])[cams[g]]
        d = obs.xy[rows] - cen
        radius = np.hypot(d[:, 0], d[:, 1])
        with np.errstate(invalid="ignore"):
            _, _, fx, fy, _ = pinhole(b[g])
            f = np.sqrt(np.abs(fx * fy))
        role = np.where(obs.role[obs.point[rows]] == CONTROL, "control", "check").astype(object)
        return ResidualTable(frame=frames[g], camera=np.array(obs.cameras, dtype=object)[cams[g]],
                             id=np.array(obs.ids, dtype=object)[obs.point[rows]], role=role,
                             x=obs.xy[rows, 0], y=obs.xy[rows, 1], rx=res[:, 0], ry=res[:, 1],
                             radius=radius, radius_norm=radius / f, used=use_row[rows], slot=g)

    def _refit_excluded(self, obs, codes, result) -> float:
        """Estimate the positions of excluded control points from all their observations."""
        rows = np.flatnonzero(np.isin(obs.point, codes) & np.all(np.isfinite(obs.xy), axis=1))
        bq = result.lookup(obs.frame[rows], obs.camera[rows])
        ok = np.all(np.isfinite(bq), axis=1)
        rows, bq = rows[ok], bq[ok]
        if rows.size == 0:
            return 0.0
        xyu = result.undistort(obs.xy[rows], bq, obs.camera[rows])
        pid, index = group(obs.point[rows])
        B = gather(bq, index)
        XY = gather(xyu, index)
        rec = reconstruct(B, XY, index >= 0, origin=np.nanmean(obs.XYZ[obs.role == CONTROL], axis=0), refine=2)
        r = result.residuals
        sigma = self.sigma_px or (result.control_rms_px if np.isfinite(result.control_rms_px) else 1.0)
        n_par = 0.0
        for i, code in enumerate(pid):
            name = obs.ids[code]
            if rec.status[i] != "ok":
                result.issues.append(Issue("not_reconstructed", f"excluded control point {name}: seen in fewer "
                                           "than two calibrated views, its position cannot be estimated",
                                           ids=(name,)))
                continue
            X = rec.XYZ[i]
            se = sigma * rec.dop[i]
            q = stats.norm.ppf(0.975)
            q9 = stats.norm.ppf(0.95)
            for a, axis in enumerate("XYZ"):
                result.parameters[f"{axis}[{name}]"] = Estimate(float(X[a]), float(se[a]),
                                                                (X[a] - q9 * se[a], X[a] + q9 * se[a]),
                                                                (X[a] - q * se[a], X[a] + q * se[a]), unit="m")
            surveyed = obs.XYZ[code]
            ctrl = np.flatnonzero(obs.role == CONTROL)
            dists = np.linalg.norm(obs.XYZ[ctrl] - X, axis=1)
            nearest = obs.ids[ctrl[np.argmin(dists)]]
            result.excluded_fit[name] = {"fitted": X.tolist(), "surveyed": surveyed.tolist(),
                                         "difference_m": float(np.linalg.norm(X - surveyed)),
                                         "nearest_control_id": nearest,
                                         "nearest_distance_m": float(np.min(dists))}
            # residuals of this point's observations against its fitted position
            sel = (r.id.astype(str) == name)
            if sel.any():
                gi = r.slot[sel]
                k = cen = None
                if result.distortion:
                    k = np.array([result.distortion[c] for c in result.cameras])[result.camera_codes[gi]]
                    cen = np.array([result.centres[c] for c in result.cameras])[result.camera_codes[gi]]
                pred = project_distorted(result.b[gi], np.broadcast_to(X, (gi.size, 1, 3)), k, cen)[:, 0]
                r.rx[sel] = r.x[sel] - pred[:, 0]
                r.ry[sel] = r.y[sel] - pred[:, 1]
            n_par += 3.0
        return n_par
