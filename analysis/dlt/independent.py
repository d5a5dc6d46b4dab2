"""DLT recordings from a second, plain implementation of the cameras, for the diagnosis studies:
no import of the model it tests (numpy only; the files through :func:`analysis.cases.write_case`,
the noise from :mod:`analysis.diagnosis.benchmark_noise`).

The fitted model (Mössner Eq. 1.1, 1.3, 1.4 and :mod:`.distortion`) works with 11 DLT parameters per
frame and camera and a radial distortion about a centre in image units.  Here instead every camera is
a pinhole P = K R [I | -C] with its own centre C, rotation R (rows: image right, image down, optical
axis) and K = [[f, 0, u0], [0, f, v0], [0, 0, 1]], and the lens acts on the normalized camera-frame
coordinates (x, y) = (X_c / Z_c, Y_c / Z_c) by Brown-Conrady (the order of OpenCV's
``projectPoints``, against which the tests check it):

    r^2 = x^2 + y^2,  x_d = x (1 + k1 r^2 + k2 r^4) + 2 p1 x y + p2 (r^2 + 2 x^2),
                      y_d = y (1 + k1 r^2 + k2 r^4) + p1 (r^2 + 2 y^2) + 2 p2 x y,
    u = f x_d + u0,  v = f y_d + v0.

The scene (Sec. 1.3.1): 50 control points on a 7 x 22 m grid on a 10 deg slope, tennis balls on
posts alternating between 0.1 and 1.5 m; a skier runs down the fall line at 10 m/s with turns
(1.5 m amplitude, 20 m wavelength), five landmarks at body-fixed offsets; two hand-held cameras 30 m
from the field centre, 80 deg between their axes, pan and tilt to follow the skier (with a random
jitter per frame: smooth camera motion is not the truth here) and zoom so that the image is 16 m wide
at the skier.  Per frame and camera the ``n_control`` visible control points nearest to the skier's
image are digitized, every visible checkpoint and every visible landmark.

Hidden truths (:class:`Truth`): the lens (k1, k2, p1, p2, the same in both cameras); a control point
whose survey is off (the control table lists it ``survey_offset`` metres from where it stands); camera
2 exposed ``dt`` seconds late (it sees the landmarks where they are then; the control points stand
still); a leaning post (a control point that moves ``lean`` metres along X over the recording, its
survey holding for the first frame).

Noise (:func:`write_independent_case`): one series per image coordinate, x and y, over the images
table in the order (camera, id, frame), so that the AR(1) kind runs along each point's track and the
outlier kind puts 3 gross errors into x and 3 into y.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..diagnosis.benchmark_noise import series_noise, true_sigma

LANDMARK_OFFSETS = {"toe_L": (0.15, 0.12, 0.08), "toe_R": (0.15, -0.12, 0.08), "knee_L": (0.1, 0.15, 0.5),
                    "hip": (0.0, 0.0, 0.95), "head": (0.1, 0.0, 1.6)}   # (forward, left, up) [m]


@dataclass(frozen=True)
class Scene:
    """The field, the run and the cameras of a recording (SI; angles in degrees)."""

    n_frames: int = 40
    fps: float = 50.0                   # frames per second
    slope_deg: float = 10.0
    grid_length: float = 22.0           # m along the fall line (x), 10 rows
    grid_width: float = 7.0             # m across (y), 5 columns
    posts: tuple[float, float] = (0.1, 1.5)
    speed: float = 10.0                 # m/s
    x0: float = 2.0                     # m, the skier's start on the grid
    amplitude: float = 1.5              # m
    wavelength: float = 20.0            # m
    distance: float = 30.0              # m, cameras from the field centre (horizontally)
    camera_height: float = 5.0          # m above the field centre
    axis_angle_deg: float = 80.0
    field_width: float = 16.0           # m of image width at the skier (zoom)
    width: float = 1000.0               # image units
    height: float = 750.0
    margin: float = 0.02                # share of the image border where nothing is digitized
    shake_deg: float = 0.3              # hand-held: random pan and tilt per frame (standard deviation)
    n_control: int = 14
    sigma: float = 0.5                  # image units, declared in case.toml
    check_ids: tuple[str, ...] = ("G19",)
    cameras: tuple[str, str] = ("cam1", "cam2")


@dataclass(frozen=True)
class Truth:
    """What is hidden in a recording (all zero: nothing)."""

    k1: float = 0.0
    k2: float = 0.0
    p1: float = 0.0
    p2: float = 0.0
    dt: float = 0.0                               # s, camera 2 late
    survey_point: str | None = None
    survey_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)   # m, survey minus truth
    lean_point: str | None = None
    lean: float = 0.0                             # m along X from the first frame to the last

    @property
    def distortion(self) -> np.ndarray:
        """OpenCV's order (k1, k2, p1, p2)."""
        return np.array([self.k1, self.k2, self.p1, self.p2], dtype=float)


#: the recordings of the studies: ``standard`` (the defaults); ``wide`` (a wide-angle lens close to the
#: field: 18 m away, 30 m of image width at the skier, about 80 deg across the image diagonal, and every
#: visible control point digitized, out to the image corners, where distortion shows)
SCENES = {"standard": Scene(), "wide": Scene(distance=18.0, field_width=30.0, n_control=50)}


def surface(scene: Scene, x, y):
    """Snow height z [m] of the slope at (x, y): down the fall line x."""
    return -math.tan(math.radians(scene.slope_deg)) * np.asarray(x, dtype=float) + 0.0 * np.asarray(y)


def control_field(scene: Scene) -> tuple[list[str], np.ndarray]:
    """(ids, XYZ (50, 3)) of the grid: row by row down the slope, posts alternating in height."""
    ids, pts = [], []
    for i, x in enumerate(np.linspace(0.0, scene.grid_length, 10)):
        for j, y in enumerate(np.linspace(-scene.grid_width / 2, scene.grid_width / 2, 5)):
            ids.append(f"G{len(ids) + 1:02d}")
            pts.append((x, y, float(surface(scene, x, y)) + scene.posts[(i + j) % 2]))
    return ids, np.array(pts)


def skier(scene: Scene, t) -> tuple[list[str], np.ndarray]:
    """(landmark names, positions (len(t), L, 3)) at times ``t`` [s]: a sine path on the slope,
    the body turned to the path's heading, each landmark's height measured from the snow under it."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    k = 2 * math.pi / scene.wavelength
    x = scene.x0 + scene.speed * t
    y = scene.amplitude * np.sin(k * (x - scene.x0))
    heading = np.arctan(scene.amplitude * k * np.cos(k * (x - scene.x0)))     # dy/dx
    fwd = np.stack([np.cos(heading), np.sin(heading)], axis=-1)
    left = np.stack([-np.sin(heading), np.cos(heading)], axis=-1)
    names = list(LANDMARK_OFFSETS)
    out = np.zeros((t.size, len(names), 3))
    for n, name in enumerate(names):
        a, b, up = LANDMARK_OFFSETS[name]
        xy = np.stack([x, y], axis=-1) + a * fwd + b * left
        out[:, n, :2] = xy
        out[:, n, 2] = surface(scene, xy[:, 0], xy[:, 1]) + up
    return names, out


def _rotation_x(a):
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2)


def _rotation_y(a):
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


@dataclass
class Camera:
    """One camera over the frames: intrinsics K (F, 3, 3), world-to-camera R (F, 3, 3), centre C (3,)."""

    name: str
    K: np.ndarray
    R: np.ndarray
    C: np.ndarray

    def project(self, XYZ: np.ndarray, distortion=(0.0, 0.0, 0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
        """(image points (F, n, 2), depths Z_c (F, n)) of object points (F, n, 3) through the lens."""
        Xc = np.einsum("fij,fnj->fni", self.R, np.asarray(XYZ, dtype=float) - self.C)
        uv = brown_conrady(Xc, self.K[:, None], distortion)
        return uv, Xc[..., 2]


def brown_conrady(Xc: np.ndarray, K: np.ndarray, distortion) -> np.ndarray:
    """Image points (..., 2) of camera-frame points Xc (..., 3) with intrinsics K (..., 3, 3) through
    Brown-Conrady distortion (k1, k2, p1, p2) of the normalized coordinates (module docstring)."""
    k1, k2, p1, p2 = (float(v) for v in distortion)
    x, y = Xc[..., 0] / Xc[..., 2], Xc[..., 1] / Xc[..., 2]
    r2 = x * x + y * y
    radial = 1.0 + k1 * r2 + k2 * r2 * r2
    xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x)
    yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y
    u = K[..., 0, 0] * xd + K[..., 0, 1] * yd + K[..., 0, 2]
    v = K[..., 1, 1] * yd + K[..., 1, 2]
    return np.stack([u, v], axis=-1)


def cameras(scene: Scene, seed: int = 0) -> dict[str, Camera]:
    """The two hand-held cameras following the skier (aimed 0.8 m above its path point, jitter drawn
    from ``seed``), zoomed to ``field_width`` at the aim point."""
    rng = np.random.default_rng(seed)
    ids, XYZ = control_field(scene)
    centre = XYZ.mean(axis=0)
    t = np.arange(scene.n_frames) / scene.fps
    x = scene.x0 + scene.speed * t
    y = scene.amplitude * np.sin(2 * math.pi * (x - scene.x0) / scene.wavelength)
    target = np.stack([x, y, surface(scene, x, y) + 0.8], axis=-1)
    out = {}
    for name, az in zip(scene.cameras, (90.0 - scene.axis_angle_deg / 2, 90.0 + scene.axis_angle_deg / 2)):
        a = math.radians(az)
        C = centre + np.array([scene.distance * math.cos(a), scene.distance * math.sin(a), scene.camera_height])
        d = target - C
        dist = np.linalg.norm(d, axis=1)
        axis = d / dist[:, None]
        right = np.cross(axis, [0.0, 0.0, 1.0])
        right /= np.linalg.norm(right, axis=1, keepdims=True)
        down = np.cross(axis, right)
        R = np.stack([right, down, axis], axis=1)
        shake = np.radians(scene.shake_deg) * rng.standard_normal((scene.n_frames, 2))
        R = _rotation_y(shake[:, 0]) @ _rotation_x(shake[:, 1]) @ R        # pan, then tilt, in the camera
        f = scene.width * dist / scene.field_width
        K = np.zeros((scene.n_frames, 3, 3))
        K[:, 0, 0] = K[:, 1, 1] = f
        K[:, 0, 2], K[:, 1, 2], K[:, 2, 2] = scene.width / 2, scene.height / 2, 1.0
        out[name] = Camera(name, K, R, C)
    return out


@dataclass
class Recording:
    """The exact (noise-free) tables of one recording and its truth; ``images`` ordered by
    (camera, id, frame)."""

    scene: Scene
    truth: Truth
    control: dict
    check: dict
    images: dict
    positions: np.ndarray = field(repr=False)   # true object point of every image row (n, 3)


def record(scene: Scene = Scene(), truth: Truth = Truth(), seed: int = 0) -> Recording:
    """Film the run without noise (module docstring)."""
    ids, XYZ = control_field(scene)
    for pid in (truth.survey_point, truth.lean_point, *scene.check_ids):
        if pid is not None and pid not in ids:
            raise ValueError(f"point {pid!r} is not in the control field (G01..G50)")
    F = scene.n_frames
    frames = np.arange(F)
    ctrl = [i for i, pid in enumerate(ids) if pid not in scene.check_ids]
    chk = [ids.index(pid) for pid in scene.check_ids]
    fixed = np.broadcast_to(XYZ, (F,) + XYZ.shape).copy()
    if truth.lean_point is not None:
        fixed[:, ids.index(truth.lean_point), 0] += truth.lean * frames / max(F - 1, 1)
    names, marks = skier(scene, frames / scene.fps)
    rows: list[tuple[str, str, int, np.ndarray]] = []      # (camera, id, frame, XYZ)
    cams = cameras(scene, seed)
    for cname, cam in cams.items():
        late = truth.dt if cname == scene.cameras[1] else 0.0
        lm = skier(scene, frames / scene.fps + late)[1] if late else marks
        lo = np.array([scene.margin * scene.width, scene.margin * scene.height])
        hi = np.array([scene.width, scene.height]) - lo

        def seen(P):
            uv, depth = cam.project(P, truth.distortion)
            return uv, (depth > 0) & np.all((uv > lo) & (uv < hi), axis=-1)

        uv_c, vis_c = seen(fixed[:, ctrl])
        aim, _ = cam.project(np.broadcast_to(np.array([0.0, 0.0, 0.8]), (F, 1, 3))
                             + skier_point(scene, frames / scene.fps)[:, None])
        dist = np.where(vis_c, np.linalg.norm(uv_c - aim, axis=-1), np.inf)
        for f in frames:
            order = [j for j in np.argsort(dist[f], kind="stable") if np.isfinite(dist[f, j])]
            rows += [(cname, ids[ctrl[j]], int(f), fixed[f, ctrl[j]]) for j in order[:scene.n_control]]
        if chk:
            _, vis_k = seen(fixed[:, chk])
            rows += [(cname, ids[chk[j]], int(f), fixed[f, chk[j]]) for f, j in zip(*np.nonzero(vis_k))]
        _, vis_l = seen(lm)
        rows += [(cname, names[j], int(f), lm[f, j]) for f, j in zip(*np.nonzero(vis_l))]
    rows.sort(key=lambda r: (r[0], r[1], r[2]))
    P = np.array([r[3] for r in rows])
    x, y = np.zeros(len(rows)), np.zeros(len(rows))
    cam_of = np.array([r[0] for r in rows])
    frame_of = np.array([r[2] for r in rows])
    for cname, cam in cams.items():
        sel = cam_of == cname
        Xc = np.einsum("nij,nj->ni", cam.R[frame_of[sel]], P[sel] - cam.C)
        uv = brown_conrady(Xc, cam.K[frame_of[sel]], truth.distortion)
        x[sel], y[sel] = uv[:, 0], uv[:, 1]
    survey = XYZ.copy()
    if truth.survey_point is not None:
        survey[ids.index(truth.survey_point)] += np.asarray(truth.survey_offset, dtype=float)
    control = {"id": [ids[i] for i in ctrl], "X": survey[ctrl, 0].tolist(), "Y": survey[ctrl, 1].tolist(),
               "Z": survey[ctrl, 2].tolist()}
    check = {"id": [ids[i] for i in chk], "X": XYZ[chk, 0].tolist(), "Y": XYZ[chk, 1].tolist(),
             "Z": XYZ[chk, 2].tolist()}
    images = {"frame": frame_of.tolist(), "camera": cam_of.tolist(), "id": [r[1] for r in rows],
              "x": x.tolist(), "y": y.tolist()}
    return Recording(scene, truth, control, check, images, P)


def skier_point(scene: Scene, t) -> np.ndarray:
    """The skier's point on the snow (len(t), 3) at times ``t`` [s]."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    x = scene.x0 + scene.speed * t
    y = scene.amplitude * np.sin(2 * math.pi * (x - scene.x0) / scene.wavelength)
    return np.stack([x, y, surface(scene, x, y)], axis=-1)


def most_seen_point(scene: Scene = Scene(), seed: int = 0) -> str:
    """The control point digitized in the most images of a recording without effects (the one a
    survey error or a leaning post is put on: it matters in most frames)."""
    rec = record(scene, Truth(), seed)
    ctrl = set(rec.control["id"])
    counts: dict[str, int] = {}
    for pid in rec.images["id"]:
        if pid in ctrl:
            counts[pid] = counts.get(pid, 0) + 1
    return max(sorted(counts), key=lambda p: counts[p])


def write_independent_case(folder, scene: Scene = Scene(), truth: Truth = Truth(), *,
                           noise_kind: str | None = "white", seed: int = 0, overwrite: bool = False) -> Path:
    """Write a ``dlt`` case (docs/cases.md) of the recording plus noise of ``noise_kind`` (None: none,
    for the noise-free reference); case.toml declares ``scene.sigma`` whatever the noise kind."""
    from ..cases import write_case

    rec = record(scene, truth, seed)
    images = dict(rec.images)
    note = "no noise"
    if noise_kind is not None:
        rng = np.random.default_rng(seed + 1)
        n = len(images["x"])
        ex, ox = series_noise(noise_kind, n, scene.sigma, rng)
        ey, oy = series_noise(noise_kind, n, scene.sigma, rng)
        images["x"] = (np.asarray(images["x"]) + ex).tolist()
        images["y"] = (np.asarray(images["y"]) + ey).tolist()
        note = (f"{noise_kind} noise, {true_sigma(noise_kind, scene.sigma):g} image units"
                + (f", outliers in x at rows {[k + 1 for k in ox]}, in y at rows {[k + 1 for k in oy]}"
                   if ox or oy else ""))
    hidden = ", ".join(f"{k} = {v}" for k, v in vars(truth).items()
                       if v not in (0.0, None, (0.0, 0.0, 0.0))) or "none"
    tables = {"control": rec.control, "images": images}
    if rec.check["id"]:
        tables["check"] = rec.check
    return write_case(folder, "dlt", tables, known={"frame_rate": scene.fps},
                      noise={"sigma_px": scene.sigma}, title=f"SYNTHETIC dlt (pinhole + Brown lens): hidden {hidden}",
                      comments=[f"SYNTHETIC DATA (analysis.dlt.independent, seed {seed}): pinhole cameras "
                                f"P = K R [I | -C], Brown-Conrady lens; hidden: {hidden}; {note}"],
                      overwrite=overwrite)
