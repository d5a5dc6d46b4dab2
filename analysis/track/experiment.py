"""The turn_track experiment of the diagnosis (docs/cases.md; Mössner Sec. 4.3.1, 4.4.1, 5.1).

Surveyed tracks of carved turns, each run at a prescribed edge angle phi.  The
base model is Howe's radius r = R cos(phi) (Eq. 4.10 = 5.3) for every run; each
run's track is the curve of :mod:`.turn_curve` with that radius, placed by two
nuisance parameters of its own (the offset of its first point and its heading
there).  The residual of a surveyed point is its signed normal distance from
the model track (m, positive outside the turn): fitted in the space of the
measured positions, never on a curvature computed from them.  The pose is
measured from an anchor, the run's first surveyed point (kept when data are
simulated, so that a parameter vector means the same track for every data set).

Effects (:mod:`.effects`) multiply the radius; their signature features are
the edge angle (penetration, Eq. 5.4), Howe's radius (effective_radius) and the
arc length along the track (sideslip).
"""
from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np

from ..cases import Case, CaseError
from ..diagnosis import apply_effects, register_effect, register_experiment
from ..diagnosis.experiment import Experiment
from ..fitting import Parameter
from .circle_fit import CircleFitError, fit_circle_geometric
from .effects import EFFECTS, RunInfo, TrackEffect, TrackModel
from .turn_curve import pose_derivatives, turn_curve, turning_direction

MIN_POINTS = 5


class TurnTrackExperiment(Experiment):
    """Tracks of carved turns; ``tracks`` maps a run id to its (x, y) points [m] in run order."""

    kind = "turn_track"
    measured = "normal distance of the surveyed track points from the model track"
    unit = "m"
    series_name = "run"
    order_feature = "arc_length"
    effect_class = TrackEffect
    diff_step = 1e-6

    def __init__(self, runs: Sequence[Mapping], tracks: Mapping[int, tuple], *, sidecut_radius: float,
                 sidecut_depth: float | None = None, slope_deg: float = 0.0, sigma: float | None = None,
                 title: str = "", source: str = "", anchors: Mapping[int, np.ndarray] | None = None,
                 lengths: Mapping[int, float] | None = None, start_headings: Mapping[int, float] | None = None):
        super().__init__(sigma=sigma, title=title, source=source)
        if not (sidecut_radius > 0 and math.isfinite(sidecut_radius)):
            raise ValueError(f"{source or 'turn_track'}: the sidecut radius must be > 0, got {sidecut_radius}")
        self.sidecut_radius = float(sidecut_radius)
        self.sidecut_depth = None if sidecut_depth is None else float(sidecut_depth)
        self.slope = math.radians(slope_deg)
        self.run_ids: list[int] = []
        self.anchors: dict[int, np.ndarray] = {}
        self.info: dict[int, RunInfo] = {}
        self.points: dict[int, np.ndarray] = {}
        self.direction: dict[int, float] = {}
        self.start_heading: dict[int, float] = {}
        for row in runs:
            run = int(row["run"])
            x, y = (np.asarray(a, dtype=float) for a in tracks[run])
            pts = np.column_stack([x, y])
            length = float(lengths[run]) if lengths else float(np.sum(np.hypot(np.diff(x), np.diff(y))))
            self.run_ids.append(run)
            self.points[run] = pts
            self.anchors[run] = np.asarray(anchors[run], dtype=float) if anchors else pts[0].copy()
            self.direction[run] = turning_direction(x, y)
            self.info[run] = RunInfo(run=run, edge_angle=math.radians(float(row["edge_deg"])),
                                     speed=None if row.get("speed") is None else float(row["speed"]),
                                     sidecut_radius=self.sidecut_radius, sidecut_depth=self.sidecut_depth,
                                     slope=self.slope, length=length)
            self.start_heading[run] = (float(start_headings[run]) if start_headings else
                                       _start_heading(pts, self.direction[run], source, run))
        self._groups = np.concatenate([np.full(len(self.points[r]), r) for r in self.run_ids])
        self._grids = {r: _grid(self.info[r].length) for r in self.run_ids}
        self.has_speed = all(self.info[r].speed is not None for r in self.run_ids)

    # -- construction from a case ----------------------------------------------------
    @classmethod
    def from_case(cls, case: Case) -> "TurnTrackExperiment":
        toml = case.toml_path
        R = case.known.get("sidecut_radius")
        D = case.known.get("sidecut_depth")
        L = case.known.get("contact_length")
        if R is None:
            if L is None or D is None:
                raise CaseError("[known] needs sidecut_radius, or contact_length and sidecut_depth "
                                "(R = L^2 / (8 D))", path=toml)
            R = L ** 2 / (8.0 * D)
        runs_t, tracks_t = case.table("runs"), case.table("tracks")
        runs, seen = [], {}
        for i, run in enumerate(runs_t["run"]):
            run = int(run)
            if run in seen:
                raise runs_t.error(f"run {run} appears twice (first in line {runs_t.line_of(seen[run])})", i, "run")
            seen[run] = i
            edge = float(runs_t["edge_deg"][i])
            if not 0.0 < edge < 90.0:
                raise runs_t.error(f"edge angle must lie between 0 and 90 deg, got {edge}", i, "edge_deg")
            row = {"run": run, "edge_deg": edge}
            if "speed" in runs_t:
                v = float(runs_t["speed"][i])
                if not v > 0:
                    raise runs_t.error(f"speed must be > 0, got {v}", i, "speed")
                row["speed"] = v
            runs.append(row)
        tracks: dict[int, tuple[list, list]] = {}
        for i, run in enumerate(tracks_t["run"]):
            run = int(run)
            if run not in seen:
                raise tracks_t.error(f"run {run} is not in the runs table {runs_t.path.name}", i, "run")
            xs, ys = tracks.setdefault(run, ([], []))
            x, y = float(tracks_t["x"][i]), float(tracks_t["y"][i])
            if xs and x == xs[-1] and y == ys[-1]:
                raise tracks_t.error(f"point repeats the previous point of run {run}", i, "x")
            xs.append(x)
            ys.append(y)
        for row in runs:
            n = len(tracks.get(row["run"], ([], []))[0])
            if n < MIN_POINTS:
                raise CaseError(f"run {row['run']} has {n} track point(s); at least {MIN_POINTS} are needed",
                                path=tracks_t.path)
        sigma = case.noise.get("sigma_xy")
        return cls(runs, tracks, sidecut_radius=float(R), sidecut_depth=None if D is None else float(D),
                   slope_deg=float(case.known.get("slope_deg") or 0.0), sigma=sigma, title=case.title,
                   source=str(case.folder))

    # -- the protocol --------------------------------------------------------------------
    @property
    def groups(self) -> np.ndarray:
        return self._groups

    def base_parameters(self) -> list[Parameter]:
        params = []
        for r in self.run_ids:
            params.append(Parameter(f"offset_{r}", 0.0, -50.0, 50.0, "m", f"offset of run {r}'s first point"))
            params.append(Parameter(f"heading_{r}", self.start_heading[r], unit="rad",
                                    description=f"heading of run {r} at its first point"))
        return params

    def local_parameters(self, effects) -> dict:
        out = {}
        for r in self.run_ids:
            out[f"offset_{r}"] = r
            out[f"heading_{r}"] = r
        return out

    def model(self, values, effects) -> TrackModel:
        """The base model (Howe's radius) with ``effects`` applied at ``values``."""
        return apply_effects(effects, TrackModel(), values)

    def radius(self, values, effects, run: int, s: np.ndarray) -> np.ndarray:
        """r(s) [m] of one run under the base model plus ``effects``."""
        return self.model(values, effects).radius(self.info[run], s)

    def curve(self, values, effects, run: int):
        s = self._grids[run]
        return turn_curve(self.anchors[run], values[f"offset_{run}"], values[f"heading_{run}"], s,
                          self.radius(values, effects, run, s), self.direction[run])

    def _distances(self, values, effects):
        """{run: (curve, distances)}; the last call's answer is kept, since the residuals and the
        analytic Jacobian of a least-squares step ask for the same values."""
        key = tuple(values.items())
        last = getattr(self, "_last_distances", None)
        if last is not None and last[0] == key and len(last[1]) == len(effects) and all(
                a is b for a, b in zip(last[1], effects)):
            return last[2]
        out = {r: (c := self.curve(values, effects, r), c.distances(self.points[r])) for r in self.run_ids}
        self._last_distances = (key, tuple(effects), out)
        return out

    def residuals(self, values, effects) -> np.ndarray:
        return np.concatenate([d.d for _, d in self._distances(values, effects).values()])

    def analytic_jacobian(self, values, effects, names) -> dict[str, np.ndarray]:
        wanted = set(names)
        out = {}
        n = self._groups.size
        for r, (curve, dist) in self._distances(values, effects).items():
            rows = self._groups == r
            da, dth = pose_derivatives(curve, dist)
            for name, col in ((f"offset_{r}", da), (f"heading_{r}", dth)):
                if name in wanted:
                    full = np.zeros(n)
                    full[rows] = col
                    out[name] = full
        return out

    def features(self, values, effects) -> dict[str, np.ndarray]:
        """Per track point: arc length, relative position, edge angle, Howe's radius, run, speed, and the
        survey frame's two strains (:func:`survey_strains`)."""
        arc, pos, stretch, shear = [], [], [], []
        for r, (curve, dist) in self._distances(values, effects).items():
            arc.append(dist.s)
            pos.append(dist.s / max(self.info[r].length, 1e-9))
            a, b = survey_strains(self.points[r], curve, dist)
            stretch.append(a)
            shear.append(b)
        g = self._groups
        out = {"arc_length": np.concatenate(arc), "position": np.concatenate(pos),
               "edge_angle": np.array([math.degrees(self.info[r].edge_angle) for r in g]),
               "howe_radius": np.array([self.info[r].howe_radius for r in g]),
               "run": g.astype(float), "survey_stretch": np.concatenate(stretch),
               "survey_shear": np.concatenate(shear)}
        if self.has_speed:
            out["speed"] = np.array([self.info[r].speed for r in g])
        return out

    FEATURE_UNITS = {"arc_length": "m", "position": "-", "edge_angle": "deg", "howe_radius": "m",
                     "run": "", "speed": "m/s", "survey_stretch": "m per unit strain",
                     "survey_shear": "m per unit strain"}

    def simulate(self, values, effects, noise) -> "TurnTrackExperiment":
        """The model tracks at ``values`` with ``noise`` [m] added along the outward normal."""
        noise = np.asarray(noise, dtype=float)
        tracks = {}
        for r, (_, dist) in self._distances(values, effects).items():
            rows = self._groups == r
            foot = self.points[r] - dist.d[:, None] * dist.normal
            new = foot + noise[rows][:, None] * dist.normal
            tracks[r] = (new[:, 0], new[:, 1])
        runs = [{"run": r, "edge_deg": math.degrees(self.info[r].edge_angle), "speed": self.info[r].speed}
                for r in self.run_ids]
        return TurnTrackExperiment(runs, tracks, sidecut_radius=self.sidecut_radius,
                                   sidecut_depth=self.sidecut_depth, slope_deg=math.degrees(self.slope),
                                   sigma=self.sigma, title=f"{self.title} (simulated)", source=self.source,
                                   anchors=self.anchors)

    def split_halves(self):
        """The first and the second half of every run by arc length, each its own experiment on the same
        curves (the run's first point, length and arc length from it kept): a ski's effective radius, a
        penetration and a sideslip's growth along the track are the same in both (the ``split`` check)."""
        parts = []
        starts = np.cumsum([0] + [len(self.points[r]) for r in self.run_ids])
        for name, first in (("first", True), ("second", False)):
            tracks, index = {}, []
            for r, start in zip(self.run_ids, starts):
                pts = self.points[r]
                s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
                keep = (s < 0.5 * s[-1]) if first else (s >= 0.5 * s[-1])
                if keep.sum() < 3:
                    return None
                tracks[r] = (pts[keep, 0], pts[keep, 1])
                index.append(start + np.flatnonzero(keep))
            runs = [{"run": r, "edge_deg": math.degrees(self.info[r].edge_angle), "speed": self.info[r].speed}
                    for r in self.run_ids]
            part = TurnTrackExperiment(runs, tracks, sidecut_radius=self.sidecut_radius,
                                       sidecut_depth=self.sidecut_depth, slope_deg=math.degrees(self.slope),
                                       sigma=self.sigma, title=f"{self.title} ({name} half)", source=self.source,
                                       anchors=self.anchors, lengths={r: self.info[r].length for r in self.run_ids},
                                       start_headings=self.start_heading)
            part.parent_index = np.concatenate(index)
            parts.append(part)
        return ("the first and the second half of every run (by arc length)", *parts)

    def group_label(self, group) -> str:
        return f"run {group}"

    # -- pictures ---------------------------------------------------------------------------
    def plot_data(self, fig, fits) -> bool:
        """Three views: the tracks with the model tracks; each run's least-squares circle radius
        (Eq. 4.13/4.14, the r_A of Tab. 4.2) against its edge angle with the models' radii; and
        circles through sliding windows of points along each track with the models' r(s)."""
        ax0, ax1, ax2 = fig.subplots(1, 3, width_ratios=[1.0, 1.2, 1.2])
        styles = ["--", "-", ":", "-."]
        for r in self.run_ids:
            p = self.points[r]
            ax0.plot(p[:, 0], p[:, 1], ".", ms=2, color="k")
        for j, fit in enumerate(fits):
            for i, r in enumerate(self.run_ids):
                c = self.curve(fit.values, fit.effect_objects, r)
                inside = (c.s >= -0.5) & (c.s <= self.info[r].length + 0.5)
                ax0.plot(c.xy[inside, 0], c.xy[inside, 1], styles[j % 4], lw=0.8, color=f"C{j}",
                         label=fit.label if i == 0 else None)
        ax0.set_aspect("equal", "datalim")
        ax0.set_xlabel("x [m]")
        ax0.set_ylabel("y [m]")
        ax0.set_title("tracks", fontsize=9)
        ax0.legend(fontsize=6)
        edges = np.array([math.degrees(self.info[r].edge_angle) for r in self.run_ids])
        measured, err = [], []
        for r in self.run_ids:
            try:
                c = fit_circle_geometric(self.points[r][:, 0], self.points[r][:, 1])
                measured.append(c.radius)
                err.append(2 * c.estimates["r"].stderr)
            except CircleFitError:
                measured.append(np.nan)
                err.append(np.nan)
        ax1.errorbar(edges, measured, yerr=err, fmt="ko", ms=4, capsize=2, label="circle fit of the track")
        for j, fit in enumerate(fits):
            mid = [float(self.radius(fit.values, fit.effect_objects, r, np.array([0.5 * self.info[r].length]))[0])
                   for r in self.run_ids]
            order = np.argsort(edges, kind="stable")
            ax1.plot(edges[order], np.array(mid)[order], styles[j % 4] + "s", ms=3, color=f"C{j}", label=fit.label)
        ax1.set_xlabel("edge angle [deg]")
        ax1.set_ylabel("turn radius [m]")
        ax1.set_title("radius against edge angle (Tab. 4.2)", fontsize=9)
        ax1.legend(fontsize=6)
        for i, r in enumerate(self.run_ids):
            colour = f"C{(i + 2) % 10}"
            s_mid, r_loc = _windowed_radius(self.points[r])
            ax2.plot(s_mid, r_loc, "o", ms=3, color=colour)
            for j, fit in enumerate(fits):
                s = np.linspace(0, self.info[r].length, 60)
                ax2.plot(s, self.radius(fit.values, fit.effect_objects, r, s), styles[j % 4], lw=1, color=colour)
        ax2.set_xlabel("arc length along the track [m]")
        ax2.set_ylabel("turn radius [m]")
        ax2.set_title("radius along the track (dots: window circles)", fontsize=9)
        return True


def survey_strains(points: np.ndarray, curve, dist) -> tuple[np.ndarray, np.ndarray]:
    """(stretch, shear) [m per unit strain] at one run's points: the normal displacement n . D (p - p_mean)
    that a survey frame stretched along x and shortened along y (D = diag(1, -1)), or sheared
    (D = [[0, 1], [1, 0]]), by a unit strain would give the points p, less what the run's own offset
    and heading take up (least squares on their columns, :func:`pose_derivatives`).  A frame scaled
    or tilted against the slope plane (a mis-surveyed or mis-levelled survey) turns Howe's circles
    (Eq. 4.10) into ellipses: its error follows these two; a turn about the vertical and a uniform
    scale are taken up by the runs' headings and the radius effects."""
    n = dist.normal
    rel = points - points.mean(axis=0)
    strains = np.column_stack([n[:, 0] * rel[:, 0] - n[:, 1] * rel[:, 1], n[:, 0] * rel[:, 1] + n[:, 1] * rel[:, 0]])
    pose = np.column_stack(pose_derivatives(curve, dist))
    left = strains - pose @ np.linalg.lstsq(pose, strains, rcond=None)[0]
    return left[:, 0], left[:, 1]


def _windowed_radius(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Radii of least-squares circles through sliding windows of a track's points, at the
    windows' mid arc lengths."""
    n = len(points)
    w = max(7, n // 3)
    if n < w:
        return np.zeros(0), np.zeros(0)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    s_out, r_out = [], []
    for a in range(0, n - w + 1, max(1, w // 3)):
        seg = points[a:a + w]
        try:
            c = fit_circle_geometric(seg[:, 0], seg[:, 1])
        except CircleFitError:
            continue
        s_out.append(0.5 * (arc[a] + arc[a + w - 1]))
        r_out.append(c.radius)
    return np.array(s_out), np.array(r_out)


def _grid(length: float) -> np.ndarray:
    margin = 0.1 * length + 2.0
    n = int(np.clip(length / 0.04, 200, 2000))
    grid = np.linspace(-margin, length + margin, n)
    return np.unique(np.concatenate([grid, [0.0]]))


def _start_heading(pts: np.ndarray, direction: float, source: str, run: int) -> float:
    """Heading at the first point from the geometric circle through the run's points."""
    try:
        c = fit_circle_geometric(pts[:, 0], pts[:, 1])
        rel = pts[0] - np.array(c.center)
        # the tangent is the radius turned by +-90 deg in the direction of travel
        t = np.array([-rel[1], rel[0]]) * direction
        if t @ (pts[1] - pts[0]) < 0:
            t = -t
    except CircleFitError:
        t = pts[1] - pts[0]
    return float(np.arctan2(t[1], t[0]))


def register() -> None:
    register_experiment("turn_track", TurnTrackExperiment.from_case)
    for effect in EFFECTS.values():
        register_effect(effect, replace=True)


register()
