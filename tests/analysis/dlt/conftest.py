"""Shared synthetic rigs for the DLT tests (analysis.dlt.rig; geometry stated per fixture)."""
import numpy as np
import pytest

from analysis.dlt import rig
from analysis.dlt.observations import CONTROL, Observations, gather, group


def control_batches(obs: Observations):
    """(keys, XYZ, xy, mask) of the control points per (frame, camera), as the Calibrator builds them."""
    sel = obs.role[obs.point] == CONTROL
    o = obs.select(sel)
    keys, index = group(o.frame.astype(np.int64) * len(o.cameras) + o.camera)
    return keys, gather(o.XYZ[o.point], index), gather(o.xy, index), index >= 0


def true_dlt_of(recording, obs, keys):
    C = len(obs.cameras)
    truth = recording.true_dlt()
    return np.array([truth[obs.cameras[k % C]][k // C] for k in keys])


@pytest.fixture(scope="session")
def clean_grid():
    """Grid field (Sec. 1.3.1), two following cameras 35 m away, 80 deg between the axes, no noise."""
    return rig.make_recording(rig.grid_field(), n_frames=40, noise_px=0.0, check_ids=["G23"])


@pytest.fixture(scope="session")
def noisy_grid():
    """As clean_grid with 0.5 image units of digitization noise (image 1000 x 750, field width 10 m)."""
    return rig.make_recording(rig.grid_field(), n_frames=60, noise_px=0.5, check_ids=["G23", "G28"], seed=3)
