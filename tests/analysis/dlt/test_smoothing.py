"""Smoothing over time: DLT parameters (abstract 6.2), image coordinates, trajectories."""
import numpy as np
import pytest

from analysis.dlt import rig
from analysis.dlt.calibrator import Calibrator
from analysis.dlt.observations import CONTROL, Observations
from analysis.dlt.report import analyse
from analysis.dlt.smoothing import ImageSmoothing, ParameterSmoothing, TrajectorySmoothing


@pytest.fixture(scope="module")
def moving():
    """Grid field, cameras following the skier, 100 frames at 50 fps, 1 image unit of noise."""
    return rig.make_recording(rig.grid_field(), n_frames=100, noise_px=1.0, seed=4)


def image_error(rec, cal, obs):
    """RMS distance between the true and the predicted images of all control points (image units)."""
    from analysis.dlt.model import project
    truth = rec.true_dlt()
    err = []
    for j, c in enumerate(obs.cameras):
        s = cal.camera_codes == j
        X = rec.field.XYZ[None]
        err.append(project(cal.b[s], X) - project(truth[c][cal.frames[s]], X))
    return float(np.sqrt(np.nanmean(np.concatenate(err) ** 2)))


def test_smoothed_parameters_are_closer_to_the_truth(moving):
    obs = Observations.from_recording(moving)
    raw = Calibrator().fit(obs)
    sm = Calibrator(smoothing=ParameterSmoothing(), frame_rate=50.0).fit(obs)
    assert image_error(moving, sm, obs) < 0.8 * image_error(moving, raw, obs)
    # heavy oversmoothing drifts away from the truth (the seed's warning)
    over = Calibrator(smoothing=ParameterSmoothing(lam=1e6), frame_rate=50.0).fit(obs)
    assert image_error(moving, over, obs) > image_error(moving, sm, obs)


def test_wrong_frames_are_dropped_and_interpolated(moving):
    obs = Observations.from_recording(moving)
    xy = obs.xy.copy()
    bad = (obs.frame == 40) & (obs.camera == 0) & (obs.role[obs.point] == CONTROL)
    xy[np.flatnonzero(bad)[:3]] += 25.0                           # three points digitized far off
    obs_bad = obs.with_xy(xy)
    sm = Calibrator(smoothing=ParameterSmoothing(outlier_threshold=6.0), frame_rate=50.0).fit(obs_bad)
    assert sm.smoothing["cam1"]["outlier_frames"] == [40]
    assert any(i.kind == "outlier_frame" and i.frame == 40 and i.camera == "cam1" for i in sm.issues)


def test_no_extrapolation_beyond_the_calibrated_frames(moving):
    obs = Observations.from_recording(moving)
    late = (obs.frame >= 90) & (obs.camera == 1) & (obs.role[obs.point] == CONTROL)
    sm = Calibrator(smoothing=ParameterSmoothing(), frame_rate=50.0).fit(obs.select(~late))
    cam2 = sm.camera_codes == 1
    assert np.all(np.isnan(sm.b[cam2 & (sm.frames >= 90)]))
    assert sum(i.kind == "outside_smoothing" for i in sm.issues) == 10


def test_image_smoothing_reduces_the_noise(moving):
    obs = Observations.from_recording(moving)
    t = obs.frame / 50.0
    xy, info = ImageSmoothing().apply(obs, t)
    clean = rig.make_recording(rig.grid_field(), n_frames=100, noise_px=0.0, seed=4)
    obs0 = Observations.from_recording(clean)
    key = lambda o: list(zip(o.frame, o.camera, o.point))
    assert key(obs0) == key(obs)                                    # the same points digitized
    assert np.sqrt(np.mean((xy - obs0.xy) ** 2)) < 0.6 * np.sqrt(np.mean((obs.xy - obs0.xy) ** 2))
    assert info["series_smoothed"] > 0
    with pytest.raises(ValueError, match="which"):
        ImageSmoothing(which="some")


def test_trajectory_velocities_and_accelerations(moving):
    """The skier's toe moves at 10 m/s down the fall line with 20 m turns (rig.skier_path)."""
    obs = Observations.from_recording(moving)
    from analysis.dlt.reconstructor import Reconstructor
    for degree in (3, 5):
        rep = analyse(obs, reconstructor=Reconstructor(trajectory=TrajectorySmoothing(degree), frame_rate=50.0),
                      frame_rate=50.0)
        d = rep.reconstruction.point("hip")
        ok = d["status"] == "ok"
        f = d["frame"][ok]
        inner = (f > 10) & (f < 90)
        t = f[inner] / 50.0
        vx_true = 10.0
        vy_true = 1.5 * 2 * np.pi / 20.0 * 10.0 * np.cos(2 * np.pi * 10.0 * t / 20.0)
        assert np.sqrt(np.mean((d["vX"][ok][inner] - vx_true) ** 2)) < 0.3
        assert np.sqrt(np.mean((d["vY"][ok][inner] - vy_true) ** 2)) < 0.3
        ay_true = -1.5 * (2 * np.pi / 20.0 * 10.0) ** 2 * np.sin(2 * np.pi * 10.0 * t / 20.0)
        assert np.sqrt(np.mean((d["aY"][ok][inner] - ay_true) ** 2)) < 0.5 * np.std(ay_true)
