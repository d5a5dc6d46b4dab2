"""The independent DLT generator of the diagnosis studies (analysis/dlt/independent.py): its pinhole
cameras with a Brown-Conrady lens against OpenCV's projectPoints, its imports (no model code of the
dlt kind), its case files, and two cases diagnosed end to end."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import chi2

from analysis.cases import load_case
from analysis.dlt import independent as ind

ROOT = Path(__file__).resolve().parents[3]


def test_projection_matches_opencv_project_points():
    cv2 = pytest.importorskip("cv2")
    scene = ind.SCENES["wide"]
    cams = ind.cameras(scene, seed=3)
    ids, XYZ = ind.control_field(scene)
    lens = (-0.21, 0.04, 0.003, -0.002)       # k1, k2, p1, p2
    worst = 0.0
    for cam in cams.values():
        for f in (0, 17, scene.n_frames - 1):
            uv, depth = cam.project(np.broadcast_to(XYZ, (scene.n_frames,) + XYZ.shape), lens)
            R, K = cam.R[f], cam.K[f]
            rvec, _ = cv2.Rodrigues(R)
            ref, _ = cv2.projectPoints(XYZ, rvec, -R @ cam.C, K, np.array(lens))
            front = depth[f] > 0
            worst = max(worst, float(np.max(np.abs(uv[f][front] - ref[front, 0]))))
    assert worst < 1e-9


def test_imports_no_model_code_of_the_dlt_kind():
    code = ("import sys, analysis.dlt.independent, json; "
            "print(json.dumps(sorted(m for m in sys.modules if m.startswith('analysis.dlt'))))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True,
                         env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    assert json.loads(out.stdout) == ["analysis.dlt", "analysis.dlt.independent"]


def test_case_files_hold_the_truth_and_the_declared_noise(tmp_path):
    scene = ind.SCENES["standard"]
    truth = ind.Truth(survey_point="G13", survey_offset=(0.1, 0.2, 0.0))
    exact = ind.record(scene, truth, seed=4)
    folder = ind.write_independent_case(tmp_path / "case", scene, truth, noise_kind="misdeclared", seed=4)
    case = load_case(folder)
    assert case.experiment == "dlt" and case.noise["sigma_px"] == scene.sigma
    im = case.table("images")
    dx = im["x"] - np.array(exact.images["x"])
    assert np.std(dx) == pytest.approx(2 * scene.sigma, rel=0.1)          # misdeclared: 2 x the declared sigma
    control = case.table("control")
    row = list(control["id"].astype(str)).index("G13")
    ids, XYZ = ind.control_field(scene)
    assert control["X"][row] - XYZ[ids.index("G13"), 0] == pytest.approx(0.1)
    assert "G19" not in set(control["id"].astype(str)) and "G19" in set(im["id"].astype(str))   # a checkpoint
    # every landmark is seen by both cameras, and no image point lies outside the image
    assert {"hip", "head"} <= set(im["id"].astype(str))
    assert np.all((im["x"] > 0) & (im["x"] < scene.width) & (im["y"] > 0) & (im["y"] < scene.height))


def test_a_late_camera_sees_the_landmarks_where_they_are_later():
    scene = ind.SCENES["standard"]
    a, b = ind.record(scene, ind.Truth(), 2), ind.record(scene, ind.Truth(dt=0.004), 2)
    cam = np.array(a.images["camera"])
    hip = (np.array(a.images["id"]) == "hip") & (cam == "cam2")
    shift = np.linalg.norm(b.positions[hip] - a.positions[hip], axis=1)
    # the hip rides 0.95 m above the path point: speed = v_x sqrt(1 + y'(x)^2 + tan(slope)^2)
    k = 2 * np.pi / scene.wavelength
    x = scene.x0 + scene.speed * np.array(a.images["frame"])[hip] / scene.fps
    slope = np.tan(np.radians(scene.slope_deg))
    speed = scene.speed * np.sqrt(1 + (scene.amplitude * k * np.cos(k * (x - scene.x0))) ** 2 + slope ** 2)
    assert shift == pytest.approx(0.004 * speed, rel=1e-3)
    ctrl = np.array([i.startswith("G") for i in a.images["id"]])
    assert np.array_equal(a.positions[ctrl], b.positions[ctrl])


def test_the_rig_and_the_independent_lens_agree_on_the_same_camera():
    """The model-based generator (rig.py: Eq. 1.1 of the camera's DLT parameters, then distortion.distort about
    the principal point) and the pinhole + Brown-Conrady one give the same image of the same truth."""
    from analysis.dlt import rig
    from analysis.dlt.distortion import distort

    cam = rig.aim(np.array([5.0, 30.0, 6.0]), np.array([[4.0, 0.5, 0.8], [9.0, -1.0, 0.0]]), field_width=22.0)
    ids, XYZ = ind.control_field(ind.SCENES["wide"])
    uv, _ = cam.project(XYZ)
    theirs = distort(uv, cam.dlt(), np.array([[-0.2], [-0.2]]), np.stack([cam.u0, cam.v0], axis=-1))
    K = cam.K()
    mine = ind.Camera("c", K, cam.rotation, cam.centre[0]).project(np.broadcast_to(XYZ, (2,) + XYZ.shape),
                                                                     (-0.2, 0.0, 0.0, 0.0))[0]
    assert np.max(np.abs(mine - theirs)) < 1e-8


def _run(point, null=False):
    from analysis.dlt.benchmark_cases import run_independent_case, run_independent_null_case

    return run_independent_null_case(point) if null else run_independent_case(point)


def test_lens_distortion_is_named_and_a_null_case_names_nothing():
    r = _run({"effect": "lens_distortion", "value": -0.03, "noise_kind": "white", "seed": 31, "n_frames": 12})
    assert r["lambda"] > 100 and r["verdict"] == "lens_distortion" and r["final_rms_sigma"] < 1.2 and r["covered"]
    assert r["generator"] == "independent" and r["role"] == "library" and r["design"] == "wide"
    n = _run({"noise_kind": "white", "seed": 32, "n_frames": 12}, null=True)
    assert n["missing_effect"] is None and n["role"] == "none" and n["true_sigma"] == 0.5


def test_strong_lens_distortion_is_named():
    """At real strength (k1 = -0.11): the distortion moves the linear principal point by about 40 image
    units, so the centre is estimated with k (Calibrator._centre_sd)."""
    r = _run({"effect": "lens_distortion", "value": -0.11, "noise_kind": "white", "seed": 31, "n_frames": 12})
    assert r["strength"] > 2.5 and r["verdict"] == "lens_distortion" and r["covered"]


@pytest.mark.parametrize("k1", [-0.1, -0.2, -0.3])
def test_the_centre_and_k1_of_a_brown_conrady_lens_are_recovered(tmp_path, k1):
    """Without a given centre or image size the distortion centre is estimated with k1: on the independent
    lens (principal point at the image centre, (500, 375)) the centre lands inside the 99.9 % ellipse of its
    own covariance and within 25 image units (its standard error is 14 in x at k1 = -0.1 on 12 frames, 1-2 at
    -0.3), and k1 inside its 95 % interval; the median linear principal point is 40-190 image units off."""
    from dataclasses import replace

    from analysis.dlt.calibrator import Calibrator
    from analysis.dlt.case_io import read_dlt_case

    scene = replace(ind.SCENES["wide"], n_frames=12)
    folder = ind.write_independent_case(tmp_path / "case", scene, ind.Truth(k1=k1), noise_kind="white", seed=31)
    cal = Calibrator(distortion="k1", refine=True, sigma_px=scene.sigma).fit(read_dlt_case(folder).observations)
    for j, cam in enumerate(scene.cameras):
        d = cal.centres[cam] - [scene.width / 2, scene.height / 2]
        assert d @ np.linalg.solve(cal.refinement.centre_covariance[j], d) < chi2.ppf(0.999, 2)
        assert np.linalg.norm(d) < 25.0
        lo, hi = cal.parameters[f"k1[{cam}]"].ci95
        assert lo < k1 < hi
