"""The seed's accuracy trends on the synthetic rig (seed Tab. 1.1, 1.2, 3.1 and abstract 6.2).

Geometry and noise (stated once, used throughout): image 1000 x 750 image units, Gaussian
digitization noise of 1 image unit on every digitized point; two cameras that pan, tilt and zoom
to follow the skier, 5 m above the field, aimed so that the image is 12 m (grid) or 14 m (course)
wide at the skier; the operator digitizes the control points that surround the skier (the ten
nearest, the chosen number spread widest over the image, the first six in general position).
The seed's numbers are in tests/data/dlt/seed_tables.json; the cell-by-cell comparison in
docs/dlt.md.  The bands asserted below are the seed's own ranges, computed from that file.
"""
import json
from pathlib import Path

import numpy as np
import pytest

from analysis.dlt import rig
from analysis.dlt.calibrator import Calibrator
from analysis.dlt.observations import CONTROL, Observations
from analysis.dlt.reconstructor import Reconstructor
from analysis.dlt.report import analyse
from analysis.dlt.smoothing import ImageSmoothing, ParameterSmoothing

SEED = json.loads((Path(__file__).parents[2] / "data" / "dlt" / "seed_tables.json").read_text())
NOISE = 1.0


def fixed_point_errors(angle_deg, n_control, seeds=(0, 1, 2)):
    """Errors (n, 3) of the checkpoints G23 and G28 (not used for calibration) over all frames."""
    out = []
    for seed in seeds:
        rec = rig.make_recording(rig.grid_field(), cameras=rig.two_cameras(angle_deg, distance=35.0, field_width=12.0),
                                 n_frames=100, n_control=n_control, noise_px=NOISE, check_ids=["G23", "G28"],
                                 seed=seed)
        obs = Observations.from_recording(rec)
        res = Reconstructor().reconstruct(obs, Calibrator().fit(obs))
        for pid in ("G23", "G28"):
            d = res.point(pid)
            ok = d["status"] == "ok"
            out.append(np.stack([d["X"][ok], d["Y"][ok], d["Z"][ok]], axis=1) - rec.point(pid))
    return np.concatenate(out), rec


def seed_ratio_range():
    """Ratios 6 points / 9 (Tab. 1.1) and 6 / 10 (Tab. 3.1), every coordinate: the seed's band."""
    t1, t3 = SEED["tab_1_1"]["rows"], SEED["tab_3_1"]["rows"]
    r = [a / b for a, b in zip(t1["6"], t1["9"])] + [a / b for a, b in zip(t3["6"], t3["10"])]
    return min(r), max(r)


def test_more_control_points_lower_the_error_as_in_tab_1_1_and_3_1():
    mean_err = {}
    for n in (6, 7, 8, 9, 10):
        e, _ = fixed_point_errors(80.0, n)
        assert len(e) > 300
        mean_err[n] = np.mean(np.abs(e))                    # the seed's "mean error", over x, y, z
    values = [mean_err[n] for n in (6, 7, 8, 9, 10)]
    assert all(a > b for a, b in zip(values, values[1:])), mean_err
    lo, hi = seed_ratio_range()                              # 1.7 .. 3.3
    assert lo <= mean_err[6] / mean_err[10] <= hi, (mean_err[6] / mean_err[10], lo, hi)


def test_small_angle_between_the_optical_axes_inflates_the_error_along_them():
    """Tab. 1.2 (15 deg) against Tab. 1.1 (80 deg), 7 control points: along the mean optical axis
    the seed's error grows 9.73 / 2.17 = 4.5 fold, across it (horizontal) it does not (0.6)."""
    t11, t12 = SEED["tab_1_1"]["rows"]["7"], SEED["tab_1_2"]["rows"]["7"]
    seed_along, seed_across = t12[0] / t11[0], t12[1] / t11[1]
    comp = {}
    for angle in (15.0, 80.0):
        e, rec = fixed_point_errors(angle, 7)
        axes = [cam.rotation[:, 2].mean(axis=0) for cam in rec.cameras.values()]
        along = axes[0] + axes[1]
        along[2] = 0.0
        along /= np.linalg.norm(along)
        across = np.cross([0.0, 0.0, 1.0], along)
        comp[angle] = (np.mean(np.abs(e @ along)), np.mean(np.abs(e @ across)), np.mean(np.abs(e[:, 2])))
    ratio_along = comp[15.0][0] / comp[80.0][0]
    ratio_across = comp[15.0][1] / comp[80.0][1]
    assert seed_along > 3 and ratio_along > 3                # "several-fold" in both
    assert seed_across < 1.5 and ratio_across < 1.5


@pytest.fixture(scope="module")
def lillehammer():
    """Course field (Sec. 3.2.1), 180 frames at 180 fps, skier at 25 m/s, 10 control points, 60 deg."""
    return rig.make_recording(rig.course_field(), cameras=rig.two_cameras(60, distance=45.0, field_width=14.0),
                              n_frames=180, fps=180.0, speed=25.0, x0=5.0, n_control=10, noise_px=NOISE, seed=0)


def landmark_error(rec, report, frames=None):
    e = []
    for j, pid in enumerate(rec.landmark_ids):
        d = report.reconstruction.point(pid)
        ok = d["status"] == "ok"
        if frames is not None:
            ok &= np.isin(d["frame"], frames)
        e.append(np.abs(np.stack([d["X"][ok], d["Y"][ok], d["Z"][ok]], axis=1) - rec.landmark_XYZ[d["frame"][ok], j]))
    e = np.concatenate(e)
    return (float(np.mean(e)) if e.size else float("nan")), len(e)


def test_smoothing_lowers_the_error_in_the_order_of_abstract_6_2(lillehammer):
    """3.8 (raw) > 3.3 (DLT parameters smoothed) > 2.9 (image coordinates smoothed) > 2.0 cm (both);
    smoothing parameters by GCV."""
    obs = Observations.from_recording(lillehammer)
    smooth_b = lambda: Calibrator(smoothing=ParameterSmoothing(), frame_rate=180.0)
    runs = {"raw": analyse(obs, frame_rate=180.0),
            "dlt": analyse(obs, calibrator=smooth_b(), frame_rate=180.0),
            "images": analyse(obs, image_smoothing=ImageSmoothing(), frame_rate=180.0),
            "both": analyse(obs, calibrator=smooth_b(), image_smoothing=ImageSmoothing(), frame_rate=180.0)}
    err = {k: landmark_error(lillehammer, v)[0] for k, v in runs.items()}
    s = SEED["abstract_6_2"]
    assert s["raw"] > s["dlt_parameters_smoothed"] > s["image_coordinates_smoothed"] > s["both_smoothed"]
    assert err["raw"] > err["dlt"] > err["images"] > err["both"], err


def test_hidden_control_points_are_bridged_by_the_smoothed_parameters(lillehammer):
    """Frames 50-70 and 110-130 not calibrated (abstract 6.2: 2.3 cm against 2.0 cm): the smoothed
    parameters interpolate them; without smoothing those frames are reported and left out."""
    obs = Observations.from_recording(lillehammer)
    hidden = ((obs.frame >= 50) & (obs.frame <= 70)) | ((obs.frame >= 110) & (obs.frame <= 130))
    obs_h = obs.select(~(hidden & (obs.role[obs.point] == CONTROL)))
    gap = np.r_[50:71, 110:131]
    plain = analyse(obs_h, frame_rate=180.0)
    assert landmark_error(lillehammer, plain, gap)[1] == 0
    assert sum(i.kind == "too_few_control_points" for i in plain.issues) == 2 * gap.size
    both = analyse(obs_h, calibrator=Calibrator(smoothing=ParameterSmoothing(), frame_rate=180.0),
                   image_smoothing=ImageSmoothing(), frame_rate=180.0)
    e_gap, n_gap = landmark_error(lillehammer, both, gap)
    assert n_gap == 5 * gap.size
    assert e_gap < landmark_error(lillehammer, analyse(obs, frame_rate=180.0))[0]   # below the raw error
