"""Problems found in a recording: each names the frame, the camera and the ids.

The rest of the recording is always processed; an :class:`Issue` records the
gap.  ``kind`` is a stable keyword (for programs), ``message`` the sentence a
user reads.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Sequence

KINDS = ("too_few_control_points", "degenerate", "ill_conditioned", "not_converged",
         "single_camera", "no_calibration", "duplicate", "nan", "unknown_camera", "unknown_frame",
         "id_conflict", "outside_smoothing", "outlier_frame", "not_reconstructed", "excluded")


@dataclass(frozen=True)
class Issue:
    kind: str
    message: str
    frame: int | None = None
    camera: str | None = None
    ids: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        return {"kind": self.kind, "frame": self.frame, "camera": self.camera,
                "ids": list(self.ids), "message": self.message}


def id_list(ids: Iterable[str], limit: int = 12) -> str:
    ids = [str(i) for i in ids]
    shown = ", ".join(ids[:limit])
    return shown + (f", ... ({len(ids)} in all)" if len(ids) > limit else "")


def where(frame: int | None = None, camera: str | None = None) -> str:
    parts = []
    if frame is not None:
        parts.append(f"frame {frame}")
    if camera is not None:
        parts.append(f"camera {camera}")
    return ", ".join(parts)


def messages(issues: Sequence[Issue]) -> list[str]:
    return [i.message for i in issues]
