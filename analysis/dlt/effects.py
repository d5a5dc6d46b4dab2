"""The effect library of DLT recordings (docs/cases.md: lens_distortion, camera_motion,
control_point_error, camera_sync).

The base model calibrates the 11 DLT parameters of every frame and camera on its own
(Eq. 1.1, 1.3, total least squares with scaling).  Each effect switches a submodel of
the :class:`~analysis.dlt.calibrator.Calibrator` on through the one hook of every effect,
``apply(values, model) -> model`` on a :class:`DLTModel` (the Calibrator's options;
``values`` is None: the Calibrator solves the parameters):

- ``lens_distortion``: radial distortion k1 (optionally k2) per camera, shared by its
  frames (Mössner, Sec. 1.2; the refinement of :mod:`.refine`); off at k = 0; signature:
  the image radius;
- ``camera_motion``: the DLT parameters of each camera smoothed over time (seed
  abstract 6.2, :class:`~analysis.dlt.smoothing.ParameterSmoothing`): a *restriction*
  of the base model (fewer effective parameters when the cameras pan, tilt and zoom
  smoothly); signature: the frame;
- ``control_point_error``: a control point with wrong coordinates or a wrong label,
  named by id; its position is estimated from its images instead of taken from the
  survey (3 parameters: the offset from the survey); the likelihood ratio is a maximum
  over the control points, so its p-value is Bonferroni-corrected over them; signature:
  the control point;
- ``camera_sync``: a time offset per camera (sub-frame) against the first camera: a camera
  exposed dt late sees every moving point where it is dt later, X + dt V + dt^2 A / 2 with V,
  A from smoothing splines of the reconstructed tracks (:mod:`.landmarks`); the control points
  do not move, so only the landmarks' reprojection residuals show it; signature: the
  landmarks' speed.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Mapping

from ..diagnosis import Effect
from ..fitting import Parameter
from .smoothing import ParameterSmoothing

EXPERIMENTS = ("dlt",)


@dataclass(frozen=True)
class DLTModel:
    """The DLT model an effect changes: the keyword arguments of the
    :class:`~analysis.dlt.calibrator.Calibrator` (``options``) and the distortion terms the
    recording's experiment allows (``"k1"`` or ``"k1k2"``)."""

    options: Mapping[str, Any] = field(default_factory=dict)
    distortion_terms: str = "k1"

    def with_options(self, **changes) -> "DLTModel":
        """This model with Calibrator options changed."""
        return replace(self, options={**self.options, **changes})


@dataclass(frozen=True)
class DLTEffect(Effect):
    """An effect of the DLT model: ``apply(values, model)`` returns the :class:`DLTModel` with the
    Calibrator's options it needs (``values`` is None)."""


@dataclass(frozen=True)
class LensDistortion(DLTEffect):
    def apply(self, values, model):
        return model.with_options(distortion=model.distortion_terms)


@dataclass(frozen=True)
class CameraMotion(DLTEffect):
    def apply(self, values, model):
        return model.with_options(smoothing=ParameterSmoothing())

    def needs(self, experiment):
        few = [c for c, n in experiment.frames_per_camera().items() if n < ParameterSmoothing.min_frames]
        if few:
            return (f"camera_motion needs at least {ParameterSmoothing.min_frames} calibrated frames per camera; "
                    f"camera(s) {few} have fewer")
        return None


@dataclass(frozen=True)
class ControlPointError(DLTEffect):
    """The point to estimate is chosen by the experiment's fit, which leaves it out of the
    calibration (``apply`` leaves the Calibrator's options alone)."""

    def apply(self, values, model):
        return model

    def needs(self, experiment):
        if not experiment.candidate_points():
            return ("control_point_error needs control points whose images can be left out of the calibration "
                    "(every calibrated frame keeps at least 6 others); there are none")
        return None


@dataclass(frozen=True)
class CameraSync(DLTEffect):
    """The calibrations are those of the current model; the experiment's fit solves the offsets
    (``apply`` leaves the Calibrator's options alone)."""

    def apply(self, values, model):
        return model

    def needs(self, experiment):
        return experiment.sync_needs()


LENS_DISTORTION = LensDistortion(
    id="lens_distortion", experiments=EXPERIMENTS,
    parameters=(Parameter("k1", 0.0, -1.0, 1.0, "", "radial distortion coefficient per camera (focal lengths^-2)"),
                Parameter("k2", 0.0, -10.0, 10.0, "", "fourth-order radial coefficient per camera (k1k2 only)")),
    null_values=(0.0, 0.0), signature="image_radius",
    explanation="The lens bends straight lines: x_d = c + (x - c)(1 + k1 r^2 + k2 r^4), r the distance from "
                "the distortion centre in focal lengths (radial part of the models the thesis mentions in "
                "Sec. 1.2, OpenCV's k1, k2), on top of Eq. 1.1; one set per camera for all its frames.  Off at "
                "k = 0.  The residuals of the plain DLT grow with the image radius.",
    distinguish="control points spread over the whole image, out to its corners: distortion grows as r^2, "
                "a wrong control point shows wherever that point is")

CAMERA_MOTION = CameraMotion(
    id="camera_motion", experiments=EXPERIMENTS,
    parameters=(Parameter("edf", 11.0, 0.0, 11.0, "", "effective DLT parameters per calibrated frame after smoothing"),),
    null_values=(11.0,), constrains=True, signature="frame",
    explanation="Panning, tilting and zooming cameras move smoothly: the eleven DLT parameters of each camera "
                "are smooth functions of time (Mössner, abstract 6.2), smoothed by one spline per camera with the "
                "smoothing parameter chosen by generalized cross-validation on the image residuals.  A "
                "restriction of the base model (far fewer effective parameters than 11 per frame); frames "
                "without calibration get interpolated parameters.",
    distinguish="checkpoints reconstructed with and without smoothing, or frames with fewer control points: "
                "smooth camera motion predicts them, independent calibrations cannot")

CONTROL_POINT_ERROR = ControlPointError(
    id="control_point_error", experiments=EXPERIMENTS,
    parameters=(Parameter("offset_X", 0.0, -100.0, 100.0, "m", "position from the images minus the survey, X"),
                Parameter("offset_Y", 0.0, -100.0, 100.0, "m", "position from the images minus the survey, Y"),
                Parameter("offset_Z", 0.0, -100.0, 100.0, "m", "position from the images minus the survey, Z")),
    null_values=(0.0, 0.0, 0.0), signature="point",
    explanation="A control point was surveyed wrongly, or its images were given another point's label "
                "(Sec. 1.2.3, 3.2.2: the operator picks the points): Eq. 1.3 then fits the wrong object "
                "coordinates and spreads the error over the frame.  The point (named by id) is left out of the "
                "calibration and its position estimated from its images (Eq. 1.4); its offset from the survey "
                "is the parameter, 0 when the survey is right.  The likelihood ratio is the largest over the "
                "control points: Bonferroni over them.",
    distinguish="a re-survey of the named point, or a check of its label in the images; lens distortion "
                "would show at every point near the image border instead")

CAMERA_SYNC = CameraSync(
    id="camera_sync", experiments=EXPERIMENTS,
    parameters=(Parameter("dt", 0.0, -1.0, 1.0, "s", "exposure time of a camera's frames minus the first "
                          "camera's (fitted within one frame interval)"),),
    null_values=(0.0,), signature="speed",
    explanation="The cameras are not synchronized: camera j exposes frame f at t_f + dt_j, so it sees a moving "
                "point where the point is dt_j later, X + dt_j V + dt_j^2 A / 2 (V, A from quintic smoothing "
                "splines of the reconstructed track, Sec. 3.2.2), while the reconstruction of Eq. 1.4 assumes "
                "one instant.  The control points stand still and calibrate every frame as well as before; "
                "the landmarks' reprojection residuals grow with their speed.  One offset per camera after "
                "the first (the reference), off at dt = 0.",
    distinguish="a synchronization signal seen by all cameras (a flash, a clapper, a light barrier), or points "
                "moving at different speeds: a time offset moves each point along its own velocity")

EFFECTS = {e.id: e for e in (LENS_DISTORTION, CAMERA_MOTION, CONTROL_POINT_ERROR, CAMERA_SYNC)}
