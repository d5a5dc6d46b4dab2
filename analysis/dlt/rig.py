"""Synthetic recordings: pan/tilt/zoom pinhole cameras that follow a skier (Mössner ch. 1, 3).

Control point fields as in the thesis:
- :func:`grid_field`: the Rettenbachferner field (Sec. 1.3.1): 50 points on a
  7 x 22 m grid, tennis balls on posts alternating between 0.1 and 1.5 m;
- :func:`course_field`: Lillehammer (Sec. 3.2.1): poles of different lengths
  along both sides of a race course every ~2 m, carpet stripes on the snow
  close to the skiers' line.

:func:`make_recording` films a skier moving along the field with cameras
that pan, tilt and zoom to keep the skier in the image (or stand still),
digitizes the control points nearest to the skier, the landmarks and the
checkpoints with Gaussian noise, optionally through a radially distorting
lens.  The result knows the truth (DLT parameters, landmark positions) and
writes itself as a ``dlt`` case.  Coordinates: z vertical, x down the fall
line, y across (Mössner Sec. 1.4); image u to the right, v down.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from .distortion import distort
from .model import dlt_from_matrix


# -- cameras -------------------------------------------------------------------------------

def look_rotation(direction: np.ndarray, roll: np.ndarray | float = 0.0) -> np.ndarray:
    """World-to-camera rotations (..., 3, 3) looking along ``direction`` (..., 3), z up.

    Rows: image right, image down, optical axis.
    """
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d, axis=-1, keepdims=True)
    up = np.array([0.0, 0.0, 1.0])
    right = np.cross(d, up)
    right /= np.linalg.norm(right, axis=-1, keepdims=True)
    down = np.cross(d, right)
    roll = np.asarray(roll, dtype=float)[..., None]
    r1 = np.cos(roll) * right + np.sin(roll) * down
    r2 = -np.sin(roll) * right + np.cos(roll) * down
    return np.stack([r1, r2, d], axis=-2)


@dataclass
class PinholeCamera:
    """A pinhole camera per frame: centre (F, 3), rotation (F, 3, 3), intrinsics (F,)."""

    centre: np.ndarray
    rotation: np.ndarray
    fx: np.ndarray
    fy: np.ndarray
    u0: np.ndarray
    v0: np.ndarray
    skew: np.ndarray | float = 0.0
    width: float = 1000.0
    height: float = 750.0

    def K(self) -> np.ndarray:
        F = self.rotation.shape[0]
        K = np.zeros((F, 3, 3))
        K[:, 0, 0] = self.fx
        K[:, 0, 1] = self.skew
        K[:, 0, 2] = self.u0
        K[:, 1, 1] = self.fy
        K[:, 1, 2] = self.v0
        K[:, 2, 2] = 1.0
        return K

    def matrix(self) -> np.ndarray:
        """P = K R [I | -C] (F, 3, 4)."""
        Rt = np.concatenate([self.rotation,
                             -np.einsum("fij,fj->fi", self.rotation, self.centre)[..., None]], axis=-1)
        return self.K() @ Rt

    def dlt(self) -> np.ndarray:
        """The 11 DLT parameters of every frame (F, 11)."""
        return dlt_from_matrix(self.matrix())

    def project(self, XYZ: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Image points (F, n, 2) and depths (F, n) of object points (F, n, 3) or (n, 3)."""
        XYZ = np.broadcast_to(XYZ, (self.rotation.shape[0],) + np.shape(XYZ)[-2:])
        Xc = np.einsum("fij,fnj->fni", self.rotation, XYZ - self.centre[:, None])
        K = self.K()
        uvw = np.einsum("fij,fnj->fni", K, Xc)
        return uvw[..., :2] / uvw[..., 2:3], Xc[..., 2]


def aim(centre: np.ndarray, targets: np.ndarray, *, field_width: float, width: float = 1000.0,
        height: float = 750.0, aspect: float = 1.0, skew: float = 0.0,
        roll: np.ndarray | float = 0.0) -> PinholeCamera:
    """A camera at ``centre`` (3,) panned and tilted onto ``targets`` (F, 3) and zoomed
    so that the image is ``field_width`` metres wide at the target's distance."""
    targets = np.atleast_2d(targets)
    F = targets.shape[0]
    centre = np.broadcast_to(np.asarray(centre, dtype=float), (F, 3)).copy()
    d = targets - centre
    dist = np.linalg.norm(d, axis=-1)
    fx = width * dist / field_width
    return PinholeCamera(centre=centre, rotation=look_rotation(d, roll), fx=fx, fy=fx * aspect,
                         u0=np.full(F, width / 2), v0=np.full(F, height / 2), skew=skew,
                         width=width, height=height)


# -- control point fields ------------------------------------------------------------------

@dataclass
class Field:
    """Surveyed points: ids (n,) and coordinates (n, 3); ``surface(x, y)`` the snow height."""

    ids: list[str]
    XYZ: np.ndarray
    slope_deg: float

    def surface(self, x, y):
        return -np.tan(np.radians(self.slope_deg)) * np.asarray(x) + 0.0 * np.asarray(y)

    @property
    def centre(self) -> np.ndarray:
        return self.XYZ.mean(axis=0)


def grid_field(*, width: float = 7.0, length: float = 22.0, n_across: int = 5, n_along: int = 10,
               heights: Sequence[float] = (0.1, 1.5), slope_deg: float = 10.0, prefix: str = "G") -> Field:
    """The Rettenbachferner field: a grid on a slope, posts alternating in height (Sec. 1.3.1)."""
    xs = np.linspace(0.0, length, n_along)
    ys = np.linspace(-width / 2, width / 2, n_across)
    pts, ids = [], []
    field_ = Field([], np.zeros((0, 3)), slope_deg)
    for i, x in enumerate(xs):
        for j, y in enumerate(ys):
            h = heights[(i + j) % len(heights)]
            pts.append((x, y, field_.surface(x, y) + h))
            ids.append(f"{prefix}{len(ids) + 1:02d}")
    return Field(ids, np.array(pts), slope_deg)


def course_field(*, length: float = 60.0, width: float = 16.0, spacing: float = 2.0,
                 heights: Sequence[float] = (0.4, 0.9, 1.4, 1.9, 1.1), slope_deg: float = 27.0,
                 stripe_spacing: float = 4.0, stripe_offset: float = 3.0, shift: float = 0.3,
                 seed: int = 1) -> Field:
    """Lillehammer: poles along both course sides, carpet stripes near the skiers' line (Sec. 3.2.1)."""
    rng = np.random.default_rng(seed)
    field_ = Field([], np.zeros((0, 3)), slope_deg)
    pts, ids = [], []
    xs = np.arange(0.0, length + 1e-9, spacing)
    for side in (-1, 1):
        for i, x in enumerate(xs):
            y = side * (width / 2 + shift * rng.uniform(-1, 1))
            h = heights[(i + (side > 0)) % len(heights)]
            pts.append((x, y, field_.surface(x, y) + h))
            ids.append(f"{'L' if side < 0 else 'R'}{i + 1:02d}")
    for side in (-1, 1):
        for i, x in enumerate(np.arange(stripe_spacing / 2, length, stripe_spacing)):
            y = side * (width / 2 - stripe_offset)
            pts.append((x, y, field_.surface(x, y)))
            ids.append(f"{'SL' if side < 0 else 'SR'}{i + 1:02d}")
    return Field(ids, np.array(pts), slope_deg)


# -- the skier -----------------------------------------------------------------------------

LANDMARKS = {"toe_L": (0.15, 0.12, 0.08), "toe_R": (0.15, -0.12, 0.08), "knee_L": (0.1, 0.15, 0.5),
             "hip": (0.0, 0.0, 0.95), "head": (0.1, 0.0, 1.6)}


def skier_path(field_: Field, t: np.ndarray, *, x0: float = 2.0, speed: float = 10.0,
               amplitude: float = 1.5, wavelength: float = 20.0, y0: float = 0.0) -> np.ndarray:
    """Reference point of the skier on the snow (F, 3): down the fall line with turns."""
    x = x0 + speed * t
    y = y0 + amplitude * np.sin(2 * np.pi * (x - x0) / wavelength)
    return np.stack([x, y, field_.surface(x, y)], axis=-1)


def landmarks(path: np.ndarray, offsets: dict[str, tuple[float, float, float]] = LANDMARKS,
              surface=None) -> tuple[list[str], np.ndarray]:
    """Landmark positions (F, L, 3) at body-fixed offsets (forward, left, up) from the path;
    with ``surface`` the height is measured from the snow under each landmark."""
    fwd = np.gradient(path, axis=0)
    fwd[:, 2] = 0.0
    fwd /= np.linalg.norm(fwd, axis=-1, keepdims=True)
    left = np.cross([0.0, 0.0, 1.0], fwd)
    names = list(offsets)
    off = np.array([offsets[n] for n in names])
    pos = (path[:, None] + off[None, :, 0:1] * fwd[:, None] + off[None, :, 1:2] * left[:, None]
           + off[None, :, 2:3] * np.array([0.0, 0.0, 1.0]))
    if surface is not None:
        pos[..., 2] = surface(pos[..., 0], pos[..., 1]) + off[None, :, 2]
    return names, pos


# -- a whole recording ---------------------------------------------------------------------

@dataclass(frozen=True)
class CameraSpec:
    """Where a camera stands (azimuth from the field centre, counter-clockwise from +x) and
    how it films: ``follow`` the skier (pan, tilt, zoom) or stand still on the field centre."""

    name: str
    azimuth_deg: float
    distance: float
    height: float = 5.0
    field_width: float = 10.0
    follow: bool = True
    aspect: float = 1.0
    skew: float = 0.0


def two_cameras(axis_angle_deg: float = 80.0, distance: float = 35.0, **kw) -> list[CameraSpec]:
    """Two cameras on the +y side whose optical axes meet at ``axis_angle_deg`` at the field centre."""
    half = axis_angle_deg / 2
    return [CameraSpec("cam1", 90.0 - half, distance, **kw), CameraSpec("cam2", 90.0 + half, distance, **kw)]


@dataclass
class SyntheticRecording:
    """A filmed run with its truth.  ``images`` is the table of docs/cases.md (frame, camera, id, x, y)."""

    field: Field
    control_ids: list[str]
    check_ids: list[str]
    landmark_ids: list[str]
    frames: np.ndarray
    fps: float
    cameras: dict[str, PinholeCamera]
    landmark_XYZ: np.ndarray           # (F, L, 3)
    images: dict[str, np.ndarray]
    distortion: dict[str, np.ndarray]
    noise_px: float
    notes: list[str] = field(default_factory=list)

    @property
    def camera_names(self) -> list[str]:
        return list(self.cameras)

    def true_dlt(self) -> dict[str, np.ndarray]:
        return {name: cam.dlt() for name, cam in self.cameras.items()}

    def point(self, pid: str) -> np.ndarray:
        return self.field.XYZ[self.field.ids.index(pid)]

    def control_table(self) -> dict[str, list]:
        idx = [self.field.ids.index(i) for i in self.control_ids]
        return {"id": list(self.control_ids), "X": self.field.XYZ[idx, 0].tolist(),
                "Y": self.field.XYZ[idx, 1].tolist(), "Z": self.field.XYZ[idx, 2].tolist()}

    def check_table(self) -> dict[str, list]:
        idx = [self.field.ids.index(i) for i in self.check_ids]
        return {"id": list(self.check_ids), "X": self.field.XYZ[idx, 0].tolist(),
                "Y": self.field.XYZ[idx, 1].tolist(), "Z": self.field.XYZ[idx, 2].tolist()}

    def to_case(self, folder: str | Path, *, overwrite: bool = False, decimals: int | None = 4,
                title: str = "synthetic DLT recording") -> Path:
        """Write the recording as a ``dlt`` case folder (docs/cases.md)."""
        from .case_io import write_dlt_case

        images = {k: list(v) for k, v in self.images.items()}
        if decimals is not None:
            images["x"] = np.round(self.images["x"], decimals).tolist()
            images["y"] = np.round(self.images["y"], decimals).tolist()
        return write_dlt_case(folder, self.control_table(), images, check=self.check_table(),
                              sigma_px=self.noise_px or None, frame_rate=self.fps, title=title,
                              comments=["synthetic recording made by analysis.dlt.rig"] + self.notes,
                              overwrite=overwrite)


def make_recording(field_: Field | None = None, *, cameras: Sequence[CameraSpec] | None = None,
                   n_frames: int = 100, fps: float = 50.0, speed: float = 10.0, x0: float = 2.0,
                   amplitude: float = 1.5, wavelength: float = 20.0,
                   landmark_offsets: dict | None = None, n_control: int = 10,
                   check_ids: Sequence[str] = (), noise_px: float = 0.5,
                   control_noise_px: float | None = None,
                   distortion: dict[str, Sequence[float]] | None = None, shake_deg: float = 0.0,
                   margin: float = 0.02, selection: str = "spread", seed: int = 0) -> SyntheticRecording:
    """Film a skier on ``field_`` (default :func:`grid_field`) with ``cameras``.

    Per frame and camera the ``n_control`` visible control points nearest to the
    skier's image are digitized, plus every visible checkpoint and landmark; all
    with Gaussian noise of ``noise_px`` image units (``control_noise_px`` for the
    control points, default the same).  ``distortion`` maps camera names to
    (k1[, k2]); ``shake_deg`` adds random (non-smooth) pan/tilt jitter.
    ``selection`` "nearest": the points nearest to the skier; "spread": of the
    ten nearest, those spread widest over the image (farthest-point order).
    """
    if selection not in ("nearest", "spread"):
        raise ValueError(f"selection must be 'nearest' or 'spread', got {selection!r}")
    rng = np.random.default_rng(seed)
    field_ = field_ or grid_field()
    cameras = list(cameras or two_cameras())
    t = np.arange(n_frames) / fps
    path = skier_path(field_, t, x0=x0, speed=speed, amplitude=amplitude, wavelength=wavelength)
    lm_ids, lm_xyz = landmarks(path, landmark_offsets or LANDMARKS, field_.surface)
    target = path + np.array([0.0, 0.0, 0.8])
    centre = field_.centre
    check_ids = list(check_ids)
    unknown = [c for c in check_ids if c not in field_.ids]
    if unknown:
        raise ValueError(f"check ids {unknown} are not points of the field")
    control_ids = [i for i in field_.ids if i not in check_ids]
    ctrl_idx = np.array([field_.ids.index(i) for i in control_ids])
    chk_idx = np.array([field_.ids.index(i) for i in check_ids], dtype=int)
    sigma_c = noise_px if control_noise_px is None else control_noise_px
    distortion = {k: np.asarray(v, dtype=float) for k, v in (distortion or {}).items()}

    cams: dict[str, PinholeCamera] = {}
    rows = {"frame": [], "camera": [], "id": [], "x": [], "y": []}
    frames = np.arange(n_frames)
    for spec in cameras:
        az = np.radians(spec.azimuth_deg)
        pos = centre + np.array([spec.distance * np.cos(az), spec.distance * np.sin(az), spec.height])
        if spec.follow:
            aims = target.copy()
            width = spec.field_width
        else:
            aims = np.broadcast_to(centre, (n_frames, 3)).copy()
            width = spec.field_width
        if shake_deg > 0:
            d = aims - pos
            dist = np.linalg.norm(d, axis=-1, keepdims=True)
            aims = aims + dist * np.radians(shake_deg) * rng.standard_normal((n_frames, 3))
        cam = aim(pos, aims, field_width=width, aspect=spec.aspect, skew=spec.skew)
        cams[spec.name] = cam
        k = distortion.get(spec.name)

        def observe(XYZ, sigma):
            uv, depth = cam.project(XYZ)
            if k is not None:
                uv = distort(uv, cam.dlt(), np.broadcast_to(k, (n_frames, k.size)),
                             np.stack([cam.u0, cam.v0], axis=-1))
            inside = ((depth > 0) & (uv[..., 0] > margin * cam.width) & (uv[..., 0] < (1 - margin) * cam.width)
                      & (uv[..., 1] > margin * cam.height) & (uv[..., 1] < (1 - margin) * cam.height))
            noisy = uv + sigma * rng.standard_normal(uv.shape)
            return noisy, inside, uv

        # control points: the operator digitizes the n_control visible ones nearest to the
        # skier, the first six chosen so that no three are collinear and no four coplanar
        uv_c, vis_c, clean_c = observe(field_.XYZ[ctrl_idx], sigma_c)
        uv_t, _ = cam.project(target[:, None, :])
        dist_img = np.where(vis_c, np.linalg.norm(clean_c - uv_t, axis=-1), np.inf)
        chosen = np.zeros_like(vis_c)
        for f in range(n_frames):
            order = [j for j in np.argsort(dist_img[f]) if np.isfinite(dist_img[f, j])]
            if selection == "spread":
                order = _spread(clean_c[f], order[:max(10, n_control)]) + order[max(10, n_control):]
            chosen[f, choose_control_points(field_.XYZ[ctrl_idx], order, n_control)] = True
        f_i, p_i = np.nonzero(chosen)
        _emit(rows, frames[f_i], spec.name, [control_ids[j] for j in p_i], uv_c[f_i, p_i])
        if chk_idx.size:
            uv_k, vis_k, _ = observe(field_.XYZ[chk_idx], noise_px)
            f_i, p_i = np.nonzero(vis_k)
            _emit(rows, frames[f_i], spec.name, [check_ids[j] for j in p_i], uv_k[f_i, p_i])
        uv_l, vis_l, _ = observe(lm_xyz, noise_px)
        f_i, p_i = np.nonzero(vis_l)
        _emit(rows, frames[f_i], spec.name, [lm_ids[j] for j in p_i], uv_l[f_i, p_i])

    images = {"frame": np.array(rows["frame"], dtype=int), "camera": np.array(rows["camera"], dtype=object),
              "id": np.array(rows["id"], dtype=object), "x": np.array(rows["x"]), "y": np.array(rows["y"])}
    order = np.lexsort((images["id"].astype(str), images["camera"].astype(str), images["frame"]))
    images = {k: v[order] for k, v in images.items()}
    notes = [f"{len(cameras)} cameras, {n_frames} frames at {fps} fps, noise {noise_px} image units",
             f"control points per frame and camera: up to {n_control}"]
    return SyntheticRecording(field=field_, control_ids=control_ids, check_ids=check_ids,
                              landmark_ids=lm_ids, frames=frames, fps=fps, cameras=cams,
                              landmark_XYZ=lm_xyz, images=images, distortion=distortion,
                              noise_px=noise_px, notes=notes)


def _spread(uv: np.ndarray, order: list[int]) -> list[int]:
    """Farthest-point order in the image, starting from the first (nearest) point."""
    if not order:
        return order
    rest = list(order[1:])
    out = [order[0]]
    while rest:
        d = np.min(np.linalg.norm(uv[rest][:, None] - uv[out][None], axis=-1), axis=1)
        out.append(rest.pop(int(np.argmax(d))))
    return out


def choose_control_points(XYZ: np.ndarray, order: Sequence[int], n: int, *, base: int = 6,
                          min_offset: float = 0.25) -> list[int]:
    """The first ``n`` of ``order``, except that among the first ``base`` no three lie
    within ``min_offset`` [m] of a line and no four within it of a plane (Mössner Sec. 3.2.2);
    candidates that break the rule are passed over while others remain."""
    order = [int(j) for j in order]
    chosen: list[int] = []
    skipped: list[int] = []
    i = 0
    while len(chosen) < min(n, base) and i < len(order):
        # the next candidate in general position with the chosen ones; those before it are passed over
        ok = _general_position(*_lines_and_planes(XYZ[chosen]), XYZ[order[i:]], min_offset)
        if not ok.any():
            skipped.extend(order[i:])
            i = len(order)
            break
        first = int(np.argmax(ok))
        skipped.extend(order[i:i + first])
        chosen.append(order[i + first])
        i += first + 1
    for j in order[i:] + skipped:
        if len(chosen) >= n:
            break
        chosen.append(j)
    return chosen


_PAIRS = {k: np.array(list(itertools.combinations(range(k), 2)), dtype=int).reshape(-1, 2) for k in range(7)}
_TRIPLES = {k: np.array(list(itertools.combinations(range(k), 3)), dtype=int).reshape(-1, 3) for k in range(7)}


def _lines_and_planes(S: np.ndarray):
    """The lines (point, unit direction) through every two and the planes (point, unit normal)
    through every three points of S (degenerate ones left out)."""
    k = len(S)
    a, b = S[_PAIRS[k][:, 0]], S[_PAIRS[k][:, 1]]
    d = b - a
    ln = np.linalg.norm(d, axis=1)
    lines = (a, d / np.maximum(ln, 1e-12)[:, None])
    t = _TRIPLES[k]
    a, b, c = S[t[:, 0]], S[t[:, 1]], S[t[:, 2]]
    nrm = np.cross(b - a, c - a).reshape(-1, 3)
    ln = np.linalg.norm(nrm, axis=1)
    good = ln > 1e-12
    planes = (a[good], nrm[good] / ln[good][:, None])
    return lines, planes


def _general_position(lines, planes, p: np.ndarray, tol: float) -> np.ndarray:
    """(P,) False where a point of p (P, 3) lies within ``tol`` of one of the lines or planes
    (:func:`_lines_and_planes`)."""
    ok = np.ones(len(p), dtype=bool)
    a, u = lines
    if len(a):
        w = p[:, None, :] - a[None]
        along = np.einsum("pij,ij->pi", w, u)
        ok &= ~np.any(np.einsum("pij,pij->pi", w, w) - along * along < tol * tol, axis=1)
    a, nrm = planes
    if len(a):
        ok &= ~np.any(np.abs(np.einsum("pij,ij->pi", p[:, None, :] - a[None], nrm)) < tol, axis=1)
    return ok


def _emit(rows, frames, camera, ids, uv):
    rows["frame"].extend(frames.tolist())
    rows["camera"].extend([camera] * len(ids))
    rows["id"].extend(ids)
    rows["x"].extend(uv[:, 0].tolist())
    rows["y"].extend(uv[:, 1].tolist())
