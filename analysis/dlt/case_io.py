"""The ``dlt`` case kind (docs/cases.md) and calibration tables on disk.

:func:`load_case` of :mod:`analysis.cases` checks the columns and types;
:func:`read_dlt_case` adds the meaning and reports, naming frame, camera, ids
and file lines, everything that would otherwise spoil the result:

- ids in data.control are control points, ids in data.check checkpoints
  (never used for calibration, even when also listed as control points),
  all others landmarks;
- an id surveyed twice with different coordinates is not used (with the same
  coordinates: a note); an image point digitized twice in one frame and
  camera is dropped (both copies: nothing is guessed);
- NaN image coordinates (not digitized) are dropped;
- with ``cameras`` given, observations of other cameras are dropped; a name in
  ``cameras`` that no row of data.images has is an error (a typo is never ignored).

The rest of the recording is always returned; the problems come back as
:class:`~analysis.dlt.issues.Issue` objects.  :func:`write_dlt_case` writes a
case, :func:`write_calibration_table` / :func:`read_calibration_table` the
per-frame parameters of ``skisnow dlt calibrate``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from ..cases import CaseError, load_case, read_table, write_case, write_table
from .issues import Issue, id_list, where
from .observations import Observations, group


@dataclass
class DLTCase:
    """A read ``dlt`` case: the observations, noise, frame rate and what was found wrong."""

    folder: Path
    title: str
    observations: Observations
    sigma_px: float | None
    frame_rate: float | None
    issues: list[Issue] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)


def _surveyed(table, label: str, issues: list[Issue]) -> dict[str, tuple[float, float, float]]:
    ids = table["id"].astype(str)
    XYZ = np.stack([table["X"], table["Y"], table["Z"]], axis=1)
    out: dict[str, tuple[float, float, float]] = {}
    bad: set[str] = set()
    uniq, inverse, counts = np.unique(ids, return_inverse=True, return_counts=True)
    for j in np.flatnonzero(counts > 1):
        rows = np.flatnonzero(inverse == j)
        lines = ", ".join(str(table.line_of(r)) for r in rows)
        spread = float(np.max(np.ptp(XYZ[rows], axis=0)))
        if spread > 1e-9 * max(1.0, float(np.max(np.abs(XYZ[rows])))):
            bad.add(uniq[j])
            issues.append(Issue("id_conflict", f"{table.path}: {label} {uniq[j]} is listed {len(rows)} times "
                                f"with different coordinates (lines {lines}, spread {spread:.4g} m); it is not "
                                "used", ids=(str(uniq[j]),)))
        else:
            issues.append(Issue("duplicate", f"{table.path}: {label} {uniq[j]} is listed {len(rows)} times "
                                f"(lines {lines}) with the same coordinates; used once", ids=(str(uniq[j]),)))
    for i, pid in enumerate(ids):
        if pid not in bad and pid not in out:
            out[pid] = tuple(float(v) for v in XYZ[i])
    return out


def read_dlt_case(folder: str | Path, *, cameras: Sequence[str] | None = None) -> DLTCase:
    """Read a ``dlt`` case folder (see the module docstring)."""
    case = load_case(folder)
    if case.experiment != "dlt":
        raise CaseError(f"expected a 'dlt' case, this one is '{case.experiment}'", path=case.toml_path)
    issues: list[Issue] = []
    control = _surveyed(case.table("control"), "control point", issues)
    check = _surveyed(case.tables["check"], "checkpoint", issues) if "check" in case.tables else {}
    both = sorted(set(control) & set(check))
    if both:
        issues.append(Issue("id_conflict", f"id(s) {id_list(both)} are both control points and checkpoints; "
                            "they are used as checkpoints only (never for calibration)", ids=tuple(both)))
        for pid in both:
            control.pop(pid)

    im = case.table("images")
    frame, camera, ids = im["frame"], im["camera"].astype(str), im["id"].astype(str)
    x, y = im["x"], im["y"]
    lines = im.lines
    keep = np.ones(len(im), dtype=bool)

    nan = ~(np.isfinite(x) & np.isfinite(y))
    if nan.any():
        rows_nan = np.flatnonzero(nan)
        for cam in np.unique(camera[nan]):
            sel = rows_nan[camera[rows_nan] == cam]
            uf, index = group(frame[sel])
            for f, line in zip(uf, index):
                r = sel[line[line >= 0]]
                issues.append(Issue("nan", f"{where(int(f), cam)}: NaN image coordinates for "
                                    f"{id_list(ids[r])} ({im.path} line{'s' if r.size > 1 else ''} "
                                    f"{', '.join(str(lines[i]) for i in r[:8])}); these points are ignored",
                                    int(f), cam, tuple(ids[r])))
        keep &= ~nan

    if cameras is not None:
        allowed = set(cameras)
        present = sorted(set(camera))
        unknown = [c for c in dict.fromkeys(str(c) for c in cameras) if c not in present]
        if unknown:
            raise CaseError(f"camera{'s' if len(unknown) > 1 else ''} {', '.join(unknown)} asked for "
                            f"{'are' if len(unknown) > 1 else 'is'} not in the recording; its cameras: "
                            f"{', '.join(present)} (check the spelling of the camera names)", path=im.path,
                            column="camera")
        for cam in sorted(set(camera[keep]) - allowed):
            sel = np.flatnonzero(keep & (camera == cam))
            issues.append(Issue("unknown_camera", f"camera {cam}: not among the cameras {sorted(allowed)}; its "
                                f"{sel.size} observation(s) ({im.path} lines {lines[sel[0]]}..{lines[sel[-1]]}) "
                                "are ignored", camera=cam))
            keep[sel] = False

    # the same id twice in one frame and camera: which copy is right cannot be told
    cam_names, cam_code = np.unique(camera, return_inverse=True)
    id_names, id_code = np.unique(ids, return_inverse=True)
    okr = np.flatnonzero(keep)
    key = (frame[okr].astype(np.int64) * len(cam_names) + cam_code[okr]) * len(id_names) + id_code[okr]
    uk, index = group(key)
    multi = np.flatnonzero(np.sum(index >= 0, axis=1) > 1)
    for g in multi:
        r = okr[index[g][index[g] >= 0]]
        f, cam, pid = int(frame[r[0]]), camera[r[0]], ids[r[0]]
        issues.append(Issue("duplicate", f"{where(f, cam)}: id {pid} digitized {r.size} times ({im.path} lines "
                            f"{', '.join(str(lines[i]) for i in r)}); all copies are ignored", f, cam, (pid,)))
        keep[r] = False

    obs = Observations.from_arrays(frame[keep], camera[keep], ids[keep], x[keep], y[keep], control, check,
                                   line=lines[keep], source=str(im.path))
    unused = sorted(set(control) - {obs.ids[p] for p in np.unique(obs.point)})
    rate = case.known.get("frame_rate")
    return DLTCase(folder=Path(folder), title=case.title, observations=obs,
                   sigma_px=case.noise.get("sigma_px"), frame_rate=None if rate is None else float(rate),
                   issues=issues, warnings=list(case.warnings)
                   + ([f"control points never digitized: {id_list(unused)}"] if unused else []))


def write_dlt_case(folder: str | Path, control: Mapping[str, Sequence], images: Mapping[str, Sequence], *,
                   check: Mapping[str, Sequence] | None = None, sigma_px: float | None = None,
                   frame_rate: float | None = None, title: str | None = None,
                   comments: Sequence[str] = (), overwrite: bool = False) -> Path:
    """Write a ``dlt`` case: control (id, X, Y, Z), images (frame, camera, id, x, y), optional check."""
    tables = {"control": control, "images": images}
    if check is not None and len(check.get("id", [])):
        tables["check"] = check
    known = {"frame_rate": float(frame_rate)} if frame_rate else None
    noise = {"sigma_px": float(sigma_px)} if sigma_px else None
    return write_case(folder, "dlt", tables, known=known, noise=noise, title=title, comments=comments,
                      overwrite=overwrite)


# -- calibration tables -----------------------------------------------------------------------

B_COLUMNS = tuple(f"b{j}" for j in range(1, 12))


def write_calibration_table(path: str | Path, result, *, overwrite: bool = False) -> Path:
    """Per-frame parameters and diagnostics of a :class:`~analysis.dlt.calibrator.CalibrationResult`."""
    cols = result.table()
    if result.distortion:
        nk = len(next(iter(result.distortion.values())))
        cam = cols["camera"]
        for q in range(nk):
            cols[f"k{q + 1}"] = [float(result.distortion[c][q]) for c in cam]
        cols["centre_x"] = [float(result.centres[c][0]) for c in cam]
        cols["centre_y"] = [float(result.centres[c][1]) for c in cam]
    return write_table(path, cols, comments=["DLT parameters per frame and camera (skisnow dlt calibrate)"],
                       overwrite=overwrite)


def read_calibration_table(path: str | Path):
    """A :class:`~analysis.dlt.calibrator.CalibrationResult` from a calibration table (for reconstruction)."""
    from .calibrator import CalibrationResult

    path = Path(path)
    optional = ("status", "k1", "k2", "centre_x", "centre_y")
    t = read_table(path, ("frame", "camera") + B_COLUMNS, optional=optional,
                   types={"frame": "int", "camera": "str", "status": "str"}, nan_ok=B_COLUMNS + optional[1:])
    cam = t["camera"].astype(str)
    names, codes = np.unique(cam, return_inverse=True)
    key = t["frame"].astype(np.int64) * len(names) + codes
    uniq, counts = np.unique(key, return_counts=True)
    if np.any(counts > 1):
        k = uniq[np.argmax(counts)]
        raise CaseError(f"frame {k // len(names)}, camera {names[k % len(names)]} appears more than once",
                        path=path)
    b = np.stack([t[c] for c in B_COLUMNS], axis=1)
    status = t["status"].astype(object) if "status" in t else np.where(np.all(np.isfinite(b), 1), "ok", "none")
    res = CalibrationResult(frames=t["frame"].astype(int), camera_codes=codes.astype(int),
                            cameras=[str(n) for n in names], b=b, status=np.asarray(status, dtype=object),
                            linear=None, n_control=np.zeros(len(t), dtype=int),
                            used_points=np.full((len(t), 1), -1), id_names=[], residuals=None, issues=[])
    if "k1" in t:
        nk = 2 if "k2" in t else 1
        for j, n in enumerate(names):
            row = np.flatnonzero(codes == j)[0]
            res.distortion[str(n)] = np.array([t[f"k{q + 1}"][row] for q in range(nk)])
            cx = t["centre_x"][row] if "centre_x" in t else 0.0
            cy = t["centre_y"][row] if "centre_y" in t else 0.0
            res.centres[str(n)] = np.array([cx, cy])
    return res
