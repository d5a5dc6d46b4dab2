"""Reconstructing the landmarks and checkpoints of a recording (Mössner Eq. 1.4).

:class:`Reconstructor` takes the observations and a
:class:`~analysis.dlt.calibrator.CalibrationResult` and returns a
:class:`ReconstructionResult`: one 3-D point per frame and id seen by at least
two calibrated cameras, in one batched solve; the angle between the optical
axes and the expected precision per point; the error of every checkpoint
against its surveyed position (Mössner Tab. 1.1, 3.1: "mean errors of a fixed
point"); and an :class:`~analysis.dlt.issues.Issue` for every gap (a point
seen by one camera only, a camera or frame without calibration).
Optionally the trajectories are smoothed (cubic or quintic splines) with
velocities and accelerations.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .calibrator import CalibrationResult
from .issues import Issue, id_list, where
from .observations import CHECK, CONTROL, Observations, group
from .linear_reconstruction import METHODS, reconstruct
from .smoothing import TrajectorySmoothing


@dataclass
class ReconstructionResult:
    """Reconstructed points (arrays of equal length) and checkpoint errors.

    ``points``: frame, id, X, Y, Z [m], status, n_cameras, axis_angle_deg,
    rms_px (reprojection, image units), sigma_X/Y/Z (expected standard
    deviation in m from the image noise), and with trajectory smoothing
    Xs..Zs, vX..vZ [m/s], aX..aZ [m/s^2].  ``check``: per checkpoint id the
    RMS 3-D error ``error`` [m] over the frames where it was reconstructed,
    the thesis's mean absolute errors per axis, the maximum and the count.
    """

    points: dict[str, np.ndarray]
    check: list[dict]
    issues: list[Issue]
    sigma_px: float
    time_unit: str = "frame"
    trajectory: dict = field(default_factory=dict)
    surveyed: dict[str, np.ndarray] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.points["frame"].size)

    def ok(self) -> np.ndarray:
        return self.points["status"] == "ok"

    def point(self, pid: str) -> dict[str, np.ndarray]:
        """Rows of one id, ordered by frame."""
        sel = self.points["id"].astype(str) == pid
        order = np.argsort(self.points["frame"][sel])
        return {k: v[sel][order] for k, v in self.points.items()}

    def columns(self, ok_only: bool = False) -> dict[str, list]:
        sel = self.ok() if ok_only else np.ones(len(self), dtype=bool)
        return {k: v[sel].tolist() for k, v in self.points.items()}


class Reconstructor:
    """Eq. 1.4 for every frame and id: ``method`` "ls" (default) or "tls", ``refine``
    reweighting passes toward image-space least squares, ``trajectory`` an optional
    :class:`~analysis.dlt.smoothing.TrajectorySmoothing` (time in seconds when
    ``frame_rate`` [1/s] is known, else in frames)."""

    def __init__(self, *, method: str = "ls", refine: int = 0, trajectory: TrajectorySmoothing | None = None,
                 frame_rate: float | None = None, sigma_px: float | None = None):
        if method not in METHODS:
            raise ValueError(f"reconstruction method must be one of {METHODS}, got {method!r}")
        self.method, self.refine = method, int(refine)
        self.trajectory, self.frame_rate, self.sigma_px = trajectory, frame_rate, sigma_px

    def options(self) -> dict:
        return {"method": self.method, "refine": self.refine,
                "trajectory": None if self.trajectory is None else
                {"degree": self.trajectory.degree, "lam": self.trajectory.lam, "p": self.trajectory.p}}

    def reconstruct(self, obs: Observations, calibration: CalibrationResult) -> ReconstructionResult:
        issues: list[Issue] = []
        cal_code = {c: i for i, c in enumerate(calibration.cameras)}
        K = len(calibration.cameras)
        rows = np.flatnonzero(obs.role[obs.point] != CONTROL)
        cam_names = np.array(obs.cameras, dtype=object)
        known = np.array([c in cal_code for c in obs.cameras], dtype=bool)
        for j in np.flatnonzero(~known):
            r = rows[obs.camera[rows] == j]
            if r.size:
                fr = np.unique(obs.frame[r])
                issues.append(Issue("unknown_camera", f"camera {obs.cameras[j]}: not in the calibration "
                                    f"(cameras {', '.join(calibration.cameras)}); its {r.size} observation(s) in "
                                    f"{fr.size} frame(s) ({fr.min()}..{fr.max()}) are ignored"
                                    + obs.where(r), camera=obs.cameras[j]))
        rows = rows[known[obs.camera[rows]]]
        code = np.array([cal_code.get(c, -1) for c in obs.cameras])[obs.camera[rows]]
        b = calibration.lookup(obs.frame[rows], code)
        have = np.all(np.isfinite(b), axis=1)
        issues += self._calibration_gaps(obs, calibration, rows, code, have)

        xy = calibration.undistort(obs.xy[rows], b, code)
        pkey = obs.frame[rows].astype(np.int64) * len(obs.ids) + obs.point[rows]
        keys, index = group(pkey)
        N = keys.size
        frames = keys // len(obs.ids)
        pids = keys % len(obs.ids)
        B = np.full((N, K, 11), np.nan)
        XY = np.full((N, K, 2), np.nan)
        g, slot = np.nonzero(index >= 0)
        r_i = index[g, slot]
        B[g, code[r_i]] = b[r_i]
        XY[g, code[r_i]] = xy[r_i]
        mask = np.all(np.isfinite(B), axis=-1) & np.all(np.isfinite(XY), axis=-1)
        control = obs.XYZ[obs.role == CONTROL]
        origin = np.nanmean(control, axis=0) if control.size else None
        rec = reconstruct(B, XY, mask, method=self.method, origin=origin, refine=self.refine)

        sigma = self.sigma_px if self.sigma_px is not None else calibration.control_rms_px
        sq = np.where(mask[..., None] & np.isfinite(rec.residuals), rec.residuals, 0.0) ** 2
        rms = np.sqrt(np.sum(sq, axis=(1, 2)) / np.maximum(2 * mask.sum(axis=1), 1))
        ids = np.array(obs.ids, dtype=object)[pids]
        points = {"frame": frames, "id": ids, "X": rec.XYZ[:, 0], "Y": rec.XYZ[:, 1], "Z": rec.XYZ[:, 2],
                  "status": rec.status, "n_cameras": rec.n_cameras,
                  "axis_angle_deg": rec.axis_angle_deg, "rms_px": np.where(rec.ok, rms, np.nan),
                  "sigma_X": sigma * rec.dop[:, 0], "sigma_Y": sigma * rec.dop[:, 1],
                  "sigma_Z": sigma * rec.dop[:, 2]}
        issues += self._point_gaps(frames, ids, rec, mask, calibration.cameras)
        result = ReconstructionResult(points=points, check=[], issues=issues, sigma_px=float(sigma),
                                      time_unit="s" if self.frame_rate else "frame")
        result.check = self._check_errors(obs, result)
        if self.trajectory is not None:
            self._smooth(obs, result)
        return result

    @staticmethod
    def _calibration_gaps(obs, calibration, rows, code, have) -> list[Issue]:
        issues = []
        C = max(len(calibration.cameras), 1)
        slot_keys = set((calibration.frames.astype(np.int64) * C + calibration.camera_codes).tolist())
        status_of = {(int(f), int(c)): s for f, c, s in
                     zip(calibration.frames, calibration.camera_codes, calibration.status)}
        miss = rows[~have]
        mcode = code[~have]
        if miss.size == 0:
            return issues
        key = obs.frame[miss].astype(np.int64) * C + mcode
        uk, index = group(key)
        for k, line in zip(uk, index):
            r = miss[line[line >= 0]]
            f, c = int(k // C), int(k % C)
            cam = calibration.cameras[c]
            ids = sorted({obs.ids[p] for p in obs.point[r]})
            if int(k) in slot_keys:
                st = status_of[(f, c)]
                msg = (f"{where(f, cam)}: no usable calibration ({st}); ids {id_list(ids)} cannot use this "
                       "camera in this frame")
                issues.append(Issue("no_calibration", msg, f, cam, tuple(ids)))
            else:
                msg = (f"{where(f, cam)}: frame unknown to the calibration of this camera; ids "
                       f"{id_list(ids)} cannot use it" + obs.where(r))
                issues.append(Issue("unknown_frame", msg, f, cam, tuple(ids)))
        return issues

    @staticmethod
    def _point_gaps(frames, ids, rec, mask, cameras) -> list[Issue]:
        issues = []
        bad = np.flatnonzero(rec.status != "ok")
        if bad.size == 0:
            return issues
        uf, index = group(frames[bad])
        for f, line in zip(uf, index):
            sel = bad[line[line >= 0]]
            single = sel[rec.status[sel] == "single_camera"]
            seen = single[rec.n_cameras[single] == 1]
            if seen.size:
                by_cam: dict[str, list[str]] = {}
                for i in seen:
                    by_cam.setdefault(cameras[int(np.flatnonzero(mask[i])[0])], []).append(str(ids[i]))
                for cam, names in by_cam.items():
                    issues.append(Issue("single_camera", f"frame {int(f)}: {id_list(sorted(names))} seen by one "
                                        f"calibrated camera only ({cam}); not reconstructed", int(f), cam,
                                        tuple(sorted(names))))
            none = single[rec.n_cameras[single] == 0]
            if none.size:
                names = sorted(str(ids[i]) for i in none)
                issues.append(Issue("not_reconstructed", f"frame {int(f)}: {id_list(names)} seen by no "
                                    "calibrated camera; not reconstructed", int(f), None, tuple(names)))
            deg = sel[rec.status[sel] == "degenerate"]
            if deg.size:
                names = sorted(str(ids[i]) for i in deg)
                issues.append(Issue("degenerate", f"frame {int(f)}: {id_list(names)}: the optical axes are "
                                    "(nearly) parallel, Eq. 1.4 is singular; not reconstructed", int(f), None,
                                    tuple(names)))
        return issues

    @staticmethod
    def _check_errors(obs, result) -> list[dict]:
        out = []
        P = result.points
        ok = P["status"] == "ok"
        for code in np.flatnonzero(obs.role == CHECK):
            name = obs.ids[code]
            sel = P["id"].astype(str) == name
            if not sel.any():
                continue
            result.surveyed[name] = obs.XYZ[code].copy()
            good = sel & ok
            d = np.stack([P["X"][good], P["Y"][good], P["Z"][good]], axis=1) - obs.XYZ[code]
            dist = np.linalg.norm(d, axis=1)
            entry = {"id": name, "n_frames": int(good.sum()), "n_seen": int(sel.sum()),
                     "error": float(np.sqrt(np.mean(dist ** 2))) if dist.size else None,
                     "mean_abs_xyz": np.mean(np.abs(d), axis=0).tolist() if dist.size else None,
                     "rms_xyz": np.sqrt(np.mean(d ** 2, axis=0)).tolist() if dist.size else None,
                     "max": float(dist.max()) if dist.size else None}
            out.append(entry)
        return out

    def _smooth(self, obs, result) -> None:
        P = result.points
        n = len(result)
        names = ["Xs", "Ys", "Zs", "vX", "vY", "vZ", "aX", "aY", "aZ"]
        extra = {k: np.full(n, np.nan) for k in names}
        rate = self.frame_rate or 1.0
        landmark = ~np.isin(P["id"].astype(str), [obs.ids[c] for c in np.flatnonzero(obs.role == CHECK)])
        for pid in np.unique(P["id"][landmark].astype(str)):
            sel = np.flatnonzero(P["id"].astype(str) == pid)
            sel = sel[np.argsort(P["frame"][sel])]
            t = P["frame"][sel] / rate
            XYZ = np.stack([P["X"][sel], P["Y"][sel], P["Z"][sel]], axis=1)
            out = self.trajectory.smooth(t, XYZ)
            if out is None:
                result.issues.append(Issue("not_reconstructed", f"id {pid}: fewer than "
                                           f"{self.trajectory.min_frames} reconstructed frames; not smoothed",
                                           ids=(pid,)))
                continue
            for a in range(3):
                extra[names[a]][sel] = out["position"][:, a]
                extra[names[3 + a]][sel] = out["velocity"][:, a]
                extra[names[6 + a]][sel] = out["acceleration"][:, a]
            result.trajectory[pid] = {"lam": out["lam"].tolist(), "edf": out["edf"].tolist()}
        P.update(extra)
