"""DLT recordings with a hidden effect, for the diagnosis benchmark.

The recordings come from :func:`~analysis.dlt.rig.make_recording` (pinhole cameras
P = K R [I | -C] that pan, tilt and zoom to follow a skier over the thesis's control
field), filmed without noise; the hidden effect and the noise are added here.  The
image of a point through a distorting lens is computed in the camera frame, from
the normalized coordinates (X_c / Z_c, Y_c / Z_c) of the pinhole, not from DLT
parameters: an independent formulation of what the fitted model (Eq. 1.1 plus
:mod:`.distortion`) describes.

Hidden effects: the library's ``lens_distortion`` (k1), ``camera_sync`` (camera 2 exposes
every frame ``value`` seconds after camera 1: its images show the skier's landmarks where the
skier is then, from the rig's own closed-form path; the control points stand still),
``camera_motion`` (the
cameras follow the skier smoothly; in every other case they are hand-held and
jitter from frame to frame by ``shake_deg``, so that smooth motion is present only
where it is the truth) and ``control_point_error`` (one control point surveyed
``value`` metres off, horizontally); outside the library ``tangential`` (decentring
distortion p1 = p2 = value, Brown's model: the library has only radial terms) and
``leaning_post`` (a control point moves by ``value`` metres over the recording, its
survey holding for the first frame) and ``timing_jitter`` (camera 2 exposes each frame at its own
random offset, standard deviation ``value`` seconds, mean 0: an unsteady frame clock that no
constant offset describes).  Noise: ``white`` or ``outliers`` (white plus
two image points 8-15 sigma off).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .case_io import write_dlt_case
from .observations import Observations
from .rig import LANDMARKS, CameraSpec, grid_field, landmarks, make_recording, skier_path

LIBRARY = ("lens_distortion", "camera_motion", "control_point_error", "camera_sync")
OUTSIDE = ("tangential", "leaning_post", "timing_jitter")
NOISE_TYPES = ("white", "outliers")
PARAMETER_OF = {"lens_distortion": "k1[cam1]", "control_point_error": "offset_X", "camera_sync": "dt[cam2]"}
NULL_OF = {"lens_distortion": 0.0, "camera_motion": 0.0, "control_point_error": 0.0, "tangential": 0.0,
           "leaning_post": 0.0, "camera_sync": 0.0, "timing_jitter": 0.0}
LATE_CAMERA = "cam2"      # the camera exposed late in camera_sync cases
SHAKE_DEG = 0.3           # hand-held cameras: random pan/tilt per frame (about 18 image units at 35 m)
WRONG_POINT = "G23"       # the control point whose survey is off (seen in most frames of the default run)


@dataclass(frozen=True)
class CameraDesign:
    """Cameras and field of a recording."""

    name: str
    distance: float = 30.0
    field_width: float = 16.0           # m of image width at the skier (zoom)
    axis_angle_deg: float = 80.0
    n_frames: int = 40
    fps: float = 50.0
    n_control: int = 14
    sigma: float = 0.5                  # image units
    check_ids: tuple[str, ...] = ("G28",)

    def cameras(self) -> list[CameraSpec]:
        half = self.axis_angle_deg / 2
        return [CameraSpec("cam1", 90.0 - half, self.distance, field_width=self.field_width),
                CameraSpec("cam2", 90.0 + half, self.distance, field_width=self.field_width)]


DESIGNS = {
    "standard": CameraDesign("standard"),
    "wide": CameraDesign("wide", distance=22.0, field_width=22.0, n_control=20),
    "long": CameraDesign("long", n_frames=80, n_control=10),
}


def _exact(design: CameraDesign, effect: str | None, value: float, seed: int):
    """(recording, exact image x, y per observation, control table) of the truth."""
    smooth = effect == "camera_motion"
    rec = make_recording(grid_field(), cameras=design.cameras(), n_frames=design.n_frames, fps=design.fps,
                         n_control=design.n_control, check_ids=design.check_ids, noise_px=0.0,
                         shake_deg=0.0 if smooth else SHAKE_DEG, seed=seed)
    im = rec.images
    field_ = rec.field
    ids = im["id"].astype(str)
    frames = im["frame"].astype(int)
    names = list(rec.landmark_ids)
    XYZ = np.zeros((ids.size, 3))
    for i, (pid, f) in enumerate(zip(ids, frames)):
        XYZ[i] = rec.landmark_XYZ[f, names.index(pid)] if pid in names else field_.XYZ[field_.ids.index(pid)]
    if effect in ("camera_sync", "timing_jitter"):
        # the late camera sees each landmark where it is `value` seconds later (same path as the rig's)
        t = np.arange(design.n_frames) / design.fps
        if effect == "camera_sync":
            t = t + value
        else:
            jitter = value * np.random.default_rng(seed + 7).standard_normal(t.size)
            t = t + jitter - jitter.mean()
        _, late = landmarks(skier_path(field_, t), LANDMARKS, field_.surface)
        sel = (im["camera"].astype(str) == LATE_CAMERA) & np.isin(ids, names)
        XYZ[sel] = late[frames[sel], [names.index(p) for p in ids[sel]]]
    if effect == "leaning_post":
        sel = ids == WRONG_POINT
        span = max(design.n_frames - 1, 1)
        XYZ[sel, 0] += value * frames[sel] / span
    x, y = np.array(im["x"], dtype=float), np.array(im["y"], dtype=float)
    for name, cam in rec.cameras.items():
        sel = im["camera"].astype(str) == name
        f = frames[sel]
        Xc = np.einsum("nij,nj->ni", cam.rotation[f], XYZ[sel] - cam.centre[f])
        xn, yn = Xc[:, 0] / Xc[:, 2], Xc[:, 1] / Xc[:, 2]
        if effect == "lens_distortion":
            r2 = xn * xn + yn * yn
            xn, yn = xn * (1.0 + value * r2), yn * (1.0 + value * r2)
        elif effect == "tangential":
            r2 = xn * xn + yn * yn
            xn, yn = (xn + 2 * value * xn * yn + value * (r2 + 2 * xn * xn),
                      yn + value * (r2 + 2 * yn * yn) + 2 * value * xn * yn)
        skew = np.broadcast_to(cam.skew, cam.fx.shape)[f]
        x[sel] = cam.fx[f] * xn + skew * yn + cam.u0[f]
        y[sel] = cam.fy[f] * yn + cam.v0[f]
    control = rec.control_table()
    if effect == "control_point_error":
        j = control["id"].index(WRONG_POINT)
        control["X"][j] += value * 0.8
        control["Y"][j] += value * 0.6
    return rec, x, y, control


def recording(design: CameraDesign, effect: str | None = None, value: float = 0.0, *, noise: str = "white",
              seed: int = 0):
    """(images table, control table, check table) of one case, noise added."""
    if effect is not None and effect not in LIBRARY + OUTSIDE:
        raise ValueError(f"unknown hidden effect '{effect}'; known: {LIBRARY + OUTSIDE}")
    if noise not in NOISE_TYPES:
        raise ValueError(f"unknown noise type '{noise}'; known: {NOISE_TYPES}")
    rec, x, y, control = _exact(design, effect, value, seed)
    rng = np.random.default_rng(seed + 1)
    x = x + design.sigma * rng.standard_normal(x.size)
    y = y + design.sigma * rng.standard_normal(y.size)
    if noise == "outliers":
        ctrl = np.flatnonzero(np.isin(rec.images["id"].astype(str), control["id"]))
        for k in rng.choice(ctrl, size=2, replace=False):
            angle = rng.uniform(0, 2 * np.pi)
            size = rng.uniform(8.0, 15.0) * design.sigma
            x[k] += size * np.cos(angle)
            y[k] += size * np.sin(angle)
    images = {k: list(v) for k, v in rec.images.items()}
    images["x"], images["y"] = x.tolist(), y.tolist()
    return images, control, rec.check_table(), rec


def write_dlt_hidden_case(folder, effect: str | None = None, value: float = 0.0, *,
                          design: CameraDesign = DESIGNS["standard"], noise: str = "white", seed: int = 0,
                          known_sigma: bool = True, overwrite: bool = False) -> Path:
    """Write a dlt case with a hidden effect (docs/cases.md)."""
    images, control, check, _ = recording(design, effect, value, noise=noise, seed=seed)
    motion = "smooth pan/tilt/zoom" if effect == "camera_motion" else f"hand-held, {SHAKE_DEG} deg jitter"
    return write_dlt_case(folder, control, images, check=check, sigma_px=design.sigma if known_sigma else None,
                          frame_rate=design.fps,
                          title=f"SYNTHETIC dlt ({design.name}): hidden {effect or 'none'} = {value:g}, {noise} noise",
                          comments=[f"SYNTHETIC DATA with a hidden effect (analysis.dlt.hidden_effects, seed {seed}); "
                                    f"cameras {motion}; noise {design.sigma} image units"], overwrite=overwrite)


def noise_free(design: CameraDesign, effect: str | None, value: float, seed: int = 0):
    """The diagnosis experiment of the noise-free recording (sigma known: the design's)."""
    from .experiment import DLTExperiment

    rec, x, y, control = _exact(design, effect, value, seed)
    ctrl = {i: (a, b, c) for i, a, b, c in zip(control["id"], control["X"], control["Y"], control["Z"])}
    chk = rec.check_table()
    check = {i: (a, b, c) for i, a, b, c in zip(chk["id"], chk["X"], chk["Y"], chk["Z"])}
    im = rec.images
    obs = Observations.from_arrays(im["frame"], im["camera"], im["id"], x, y, ctrl, check)
    return DLTExperiment(obs, sigma_px=design.sigma, frame_rate=design.fps, title="noise-free")


def noisy_experiment(design: CameraDesign, effect: str | None = None, value: float = 0.0, *, seed: int = 0,
                     title: str = ""):
    """(diagnosis experiment, recording) of one noisy recording of :func:`recording` (sigma known)."""
    from .experiment import DLTExperiment

    images, control, check, rec = recording(design, effect, value, seed=seed)
    ctrl = {i: (a, b, c) for i, a, b, c in zip(control["id"], control["X"], control["Y"], control["Z"])}
    chk = {i: (a, b, c) for i, a, b, c in zip(check["id"], check["X"], check["Y"], check["Z"])}
    obs = Observations.from_arrays(images["frame"], images["camera"], images["id"], images["x"], images["y"],
                                   ctrl, chk)
    return DLTExperiment(obs, sigma_px=design.sigma, frame_rate=design.fps, title=title), rec


def landmark_error(experiment, rec, effects) -> float:
    """RMS 3-D error [m] of the landmarks reconstructed with ``effects`` against the rig's truth
    (at the first camera's times)."""
    from .observations import LANDMARK

    views, rep = experiment.reprojection(effects)
    sel = views.role == LANDMARK
    names = list(rec.landmark_ids)
    truth = rec.landmark_XYZ[views.frame[sel], [names.index(views.ids[p]) for p in views.point[sel]]]
    return float(np.sqrt(np.mean(np.sum((rep.XYZ[sel] - truth) ** 2, axis=1))))


def base_misfit(design: CameraDesign, effect: str | None, value: float, seed: int = 0) -> tuple[float, int]:
    """(rms, n) of the base model fitted to the noise-free recording."""
    exp = noise_free(design, effect, value, seed)
    fit = exp.fit([])
    return fit.rms, fit.n


PROBES = {"lens_distortion": 0.05, "control_point_error": 0.05, "tangential": 0.002, "leaning_post": 0.05,
          "camera_sync": 0.002, "timing_jitter": 0.002}
LIMITS = {"lens_distortion": (-0.5, 0.5), "control_point_error": (-2.0, 2.0), "tangential": (-0.05, 0.05),
          "leaning_post": (-2.0, 2.0), "camera_sync": (-0.019, 0.019), "timing_jitter": (0.0, 0.019)}


def value_for_strength(effect: str, strength: float, *, design: CameraDesign, seed: int = 0,
                       sign: float = 1.0) -> float:
    """The effect's parameter whose noise-free base misfit is ``strength`` x sigma (secant), capped."""
    lo, hi = LIMITS[effect]
    target = strength * design.sigma
    delta = (1.0 if sign >= 0 else -1.0) * PROBES[effect]
    for _ in range(4):
        value = min(max(delta, lo), hi)
        m, _ = base_misfit(design, effect, value, seed)
        if m <= 0 or abs(m - target) < 0.03 * target:
            break
        delta = value * target / m
    return min(max(delta, lo), hi)
