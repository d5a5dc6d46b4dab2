"""Digitized image points of a recording as flat arrays, grouped for batched solvers.

An observation is (frame, camera, id, x, y).  :class:`Observations` holds them
with integer codes for cameras and ids, and the surveyed coordinates of the
control points and checkpoints.  :func:`group` turns any integer key (frame and
camera for calibration; frame and id for reconstruction) into padded index
arrays, so that the solvers see one stacked problem and no Python loop runs
per point.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Iterable, Mapping, Sequence

import numpy as np

LANDMARK, CONTROL, CHECK = 0, 1, 2
ROLE_NAMES = {LANDMARK: "landmark", CONTROL: "control point", CHECK: "checkpoint"}


def group(keys: np.ndarray, min_width: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Group rows by integer ``keys``: (unique keys (G,), index (G, W) of rows, -1 padded)."""
    keys = np.asarray(keys)
    if keys.size == 0:
        return keys[:0], np.full((0, max(min_width, 1)), -1, dtype=int)
    order = np.argsort(keys, kind="stable")
    k = keys[order]
    uniq, start, counts = np.unique(k, return_index=True, return_counts=True)
    pos = np.arange(k.size) - np.repeat(start, counts)
    index = np.full((uniq.size, max(int(counts.max()), min_width)), -1, dtype=int)
    index[np.repeat(np.arange(uniq.size), counts), pos] = order
    return uniq, index


def gather(values: np.ndarray, index: np.ndarray, fill=np.nan) -> np.ndarray:
    """values[index] with ``fill`` where index is -1."""
    out = values[np.maximum(index, 0)]
    if out.dtype.kind == "f":
        out = np.where((index >= 0).reshape(index.shape + (1,) * (out.ndim - index.ndim)), out, fill)
    return out


@dataclass
class Observations:
    """Observations with codes: ``camera`` indexes ``cameras``, ``point`` indexes ``ids``.

    ``role[point]`` says whether an id is a control point, a checkpoint or a
    landmark; ``XYZ[point]`` holds the surveyed coordinates (NaN for landmarks).
    ``line`` is the file line of each observation (0 when not from a file).
    """

    frame: np.ndarray
    camera: np.ndarray
    point: np.ndarray
    xy: np.ndarray
    cameras: list[str]
    ids: list[str]
    role: np.ndarray
    XYZ: np.ndarray
    line: np.ndarray = field(default=None)
    source: str = ""

    def __post_init__(self):
        if self.line is None:
            self.line = np.zeros(self.frame.shape, dtype=int)

    @classmethod
    def from_arrays(cls, frame: Sequence[int], camera: Sequence[str], ids: Sequence[str],
                    x: Sequence[float], y: Sequence[float], control: Mapping[str, Sequence[float]],
                    check: Mapping[str, Sequence[float]] | None = None,
                    line: Sequence[int] | None = None, source: str = "") -> "Observations":
        """Observations from columns and surveyed points (id -> (X, Y, Z))."""
        check = dict(check or {})
        camera = np.asarray(camera, dtype=str)
        idcol = np.asarray(ids, dtype=str)
        cam_names, cam_code = np.unique(camera, return_inverse=True)
        known = list(control) + [i for i in check if i not in control]
        extra = sorted(set(idcol.tolist()) - set(known))
        names = known + extra
        code = {n: i for i, n in enumerate(names)}
        uniq, inverse = np.unique(idcol, return_inverse=True)
        point = np.array([code[str(u)] for u in uniq], dtype=int)[inverse].reshape(-1)
        role = np.full(len(names), LANDMARK, dtype=int)
        XYZ = np.full((len(names), 3), np.nan)
        for n, v in control.items():
            role[code[n]] = CONTROL
            XYZ[code[n]] = v
        for n, v in check.items():
            role[code[n]] = CHECK   # a checkpoint is never a control point
            XYZ[code[n]] = v
        return cls(frame=np.asarray(frame, dtype=int), camera=cam_code.astype(int), point=point,
                   xy=np.stack([np.asarray(x, dtype=float), np.asarray(y, dtype=float)], axis=-1),
                   cameras=[str(c) for c in cam_names], ids=names, role=role, XYZ=XYZ,
                   line=None if line is None else np.asarray(line, dtype=int), source=source)

    @classmethod
    def from_recording(cls, rec) -> "Observations":
        """From a :class:`~analysis.dlt.rig.SyntheticRecording` (no files involved)."""
        ctrl = rec.control_table()
        chk = rec.check_table()
        control = {i: (x, y, z) for i, x, y, z in zip(ctrl["id"], ctrl["X"], ctrl["Y"], ctrl["Z"])}
        check = {i: (x, y, z) for i, x, y, z in zip(chk["id"], chk["X"], chk["Y"], chk["Z"])}
        im = rec.images
        return cls.from_arrays(im["frame"], im["camera"], im["id"], im["x"], im["y"], control, check)

    def __len__(self) -> int:
        return int(self.frame.size)

    @property
    def frames(self) -> np.ndarray:
        return np.unique(self.frame)

    def id_codes(self, ids: Iterable[str]) -> np.ndarray:
        code = {n: i for i, n in enumerate(self.ids)}
        return np.array([code[i] for i in ids if i in code], dtype=int)

    def select(self, keep: np.ndarray) -> "Observations":
        """The observations where ``keep`` is true (codes and catalogue unchanged)."""
        return replace(self, frame=self.frame[keep], camera=self.camera[keep], point=self.point[keep],
                       xy=self.xy[keep], line=self.line[keep])

    def with_roles(self, role: np.ndarray) -> "Observations":
        return replace(self, role=np.asarray(role, dtype=int))

    def with_xy(self, xy: np.ndarray) -> "Observations":
        return replace(self, xy=np.asarray(xy, dtype=float))

    def where(self, rows: np.ndarray) -> str:
        """'file lines 12, 15' for messages (empty when not from a file)."""
        lines = sorted({int(v) for v in np.atleast_1d(self.line[rows]) if v > 0})
        if not lines:
            return ""
        shown = ", ".join(map(str, lines[:8])) + (", ..." if len(lines) > 8 else "")
        return f" ({self.source} line{'s' if len(lines) > 1 else ''} {shown})"
