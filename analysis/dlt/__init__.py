"""DLT camera calibration and 3-D reconstruction for panned, tilted and zoomed cameras.

Seed chapters 1 and 3 and abstract 6.2: the 11-parameter direct linear
transformation (Eq. 1.1) calibrated per frame and camera by total least
squares with scaling (Eq. 1.3, 1.6), reconstruction from two or more cameras
(Eq. 1.4), the Hatze relation (Eq. 1.2), smoothing of the parameters and image
coordinates over time, the planar 2-D DLT with a slope model (abstract 6.4)
and radial lens distortion as an option.

Batched building blocks: :func:`calibrate_batch` (module ``calibrate``),
:func:`reconstruct_batch` (module ``reconstruct``), :func:`project`.
A whole recording: :class:`Calibrator`, :class:`Reconstructor`, :func:`analyse`
on :class:`Observations` read by :func:`read_dlt_case` or made by :mod:`.rig`.
"""
from __future__ import annotations

import importlib

# the names below are imported when first used (PEP 562), so that a module of this package that
# needs none of the model code (:mod:`.independent`, the independent benchmark generator) can be
# imported without it
_EXPORTS = {
    "Calibrations": (".linear_calibration", "Calibrations"),
    "calibrate_batch": (".linear_calibration", "calibrate"),
    "CalibrationResult": (".calibrator", "CalibrationResult"),
    "Calibrator": (".calibrator", "Calibrator"),
    "ResidualTable": (".calibrator", "ResidualTable"),
    "DLTCase": (".case_io", "DLTCase"),
    "read_calibration_table": (".case_io", "read_calibration_table"),
    "read_dlt_case": (".case_io", "read_dlt_case"),
    "write_calibration_table": (".case_io", "write_calibration_table"),
    "write_dlt_case": (".case_io", "write_dlt_case"),
    "RadialDistortion": (".distortion", "RadialDistortion"),
    "Issue": (".issues", "Issue"),
    "camera_centre": (".model", "camera_centre"),
    "optical_axis": (".model", "optical_axis"),
    "project": (".model", "project"),
    "Observations": (".observations", "Observations"),
    "Reconstruction": (".linear_reconstruction", "Reconstruction"),
    "reconstruct_batch": (".linear_reconstruction", "reconstruct"),
    "ReconstructionResult": (".reconstructor", "ReconstructionResult"),
    "Reconstructor": (".reconstructor", "Reconstructor"),
    "DLTReport": (".report", "DLTReport"),
    "analyse": (".report", "analyse"),
    "ImageSmoothing": (".smoothing", "ImageSmoothing"),
    "ParameterSmoothing": (".smoothing", "ParameterSmoothing"),
    "TrajectorySmoothing": (".smoothing", "TrajectorySmoothing"),
    "SmoothingSpline": (".splines", "SmoothingSpline"),
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name in _EXPORTS:
        module, attr = _EXPORTS[name]
        value = getattr(importlib.import_module(module, __name__), attr)
        globals()[name] = value
        return value
    try:
        return importlib.import_module(f".{name}", __name__)
    except ModuleNotFoundError as exc:
        if exc.name != f"{__name__}.{name}":
            raise
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None


def __dir__():
    return sorted(set(globals()) | set(_EXPORTS))
