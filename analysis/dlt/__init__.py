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
from .linear_calibration import Calibrations
from .linear_calibration import calibrate as calibrate_batch
from .calibrator import CalibrationResult, Calibrator, ResidualTable
from .case_io import DLTCase, read_calibration_table, read_dlt_case, write_calibration_table, write_dlt_case
from .distortion import RadialDistortion
from .issues import Issue
from .model import camera_centre, optical_axis, project
from .observations import Observations
from .linear_reconstruction import Reconstruction
from .linear_reconstruction import reconstruct as reconstruct_batch
from .reconstructor import ReconstructionResult, Reconstructor
from .report import DLTReport, analyse
from .smoothing import ImageSmoothing, ParameterSmoothing, TrajectorySmoothing
from .splines import SmoothingSpline

__all__ = ["CalibrationResult", "Calibrations", "Calibrator", "DLTCase", "DLTReport", "ImageSmoothing",
           "Issue", "Observations", "ParameterSmoothing", "RadialDistortion", "Reconstruction",
           "ReconstructionResult", "Reconstructor", "ResidualTable", "SmoothingSpline", "TrajectorySmoothing",
           "analyse", "calibrate_batch", "camera_centre", "optical_axis", "project", "read_calibration_table",
           "read_dlt_case", "reconstruct_batch", "write_calibration_table", "write_dlt_case"]
