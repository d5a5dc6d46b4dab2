"""Radial lens distortion (OpenCV's k1, k2 in focal lengths) and its fit per camera."""
import numpy as np
import pytest

from analysis.dlt import rig
from analysis.dlt.calibrator import Calibrator
from analysis.dlt.distortion import RadialDistortion, distort, pinhole, undistort
from analysis.dlt.observations import Observations

cv2 = pytest.importorskip("cv2")


def camera():
    return rig.aim(np.array([3.0, 25.0, 6.0]), np.array([[0.0, 0.0, 0.0]]), field_width=25.0, aspect=1.05)


def test_matches_opencv_project_points():
    cam = camera()
    X = np.random.default_rng(0).uniform([-8, -4, -1], [8, 4, 2], size=(40, 3))
    uv, _ = cam.project(X[None])
    k = np.array([[-0.21, 0.07]])
    centre = np.array([[cam.u0[0], cam.v0[0]]])
    ours = distort(uv, cam.dlt(), k, centre)[0]
    K = cam.K()[0]
    R = cam.rotation[0]
    rvec, _ = cv2.Rodrigues(R)
    tvec = -R @ cam.centre[0]
    ref, _ = cv2.projectPoints(X, rvec, tvec, K, np.array([k[0, 0], k[0, 1], 0.0, 0.0]))
    assert np.max(np.abs(ours - ref[:, 0])) < 1e-9 * 1000
    # with the principal point of the parameters as centre: the same here (a real pinhole)
    assert np.max(np.abs(distort(uv, cam.dlt(), k)[0] - ref[:, 0])) < 1e-6


def test_pinhole_from_parameters_and_undistort():
    cam = camera()
    u0, v0, fx, fy, s = pinhole(cam.dlt())
    assert np.allclose([u0[0], v0[0], fx[0], fy[0], s[0]], [cam.u0[0], cam.v0[0], cam.fx[0], cam.fy[0], 0.0],
                       atol=1e-8)
    uv = np.random.default_rng(1).uniform(0, [1000, 750], size=(1, 30, 2))
    k = np.array([[0.15, -0.05]])
    back = undistort(distort(uv, cam.dlt(), k), cam.dlt(), k)
    assert np.max(np.abs(back - uv)) < 1e-8


def wide_recording(k, noise=0.3, seed=0):
    """Wide angle (25 m field at 25 m, fx ~ 1000 on a 1000 x 750 image), 30 control points per frame."""
    cams = rig.two_cameras(80, distance=25.0, field_width=25.0)
    dist = None if k is None else {"cam1": k[0], "cam2": k[1]}
    return rig.make_recording(rig.grid_field(), cameras=cams, n_frames=40, n_control=30, noise_px=noise,
                              distortion=dist, seed=seed)


@pytest.mark.parametrize("terms", ["k1", "k1k2"])
def test_fit_recovers_the_lens_within_its_interval(terms):
    truth = {"cam1": (-0.2, 0.05), "cam2": (0.12, -0.03)}
    rec = wide_recording((truth["cam1"][:len(terms) // 2], truth["cam2"][:len(terms) // 2]))
    obs = Observations.from_recording(rec)
    base = Calibrator().fit(obs)
    fit = Calibrator(distortion=terms, image_size=(1000.0, 750.0)).fit(obs)     # centre: the image centre
    spec = RadialDistortion(terms)
    for cam in obs.cameras:
        for q, name in enumerate(spec.names):
            est = fit.parameters[f"{name}[{cam}]"]
            assert est.ci95[0] <= truth[cam][q] <= est.ci95[1], (cam, name, est)
            assert est.identifiable
    assert fit.control_rms_px < base.control_rms_px
    dof = fit.refinement.n_observations - fit.refinement.n_parameters
    assert abs(fit.refinement.sigma / 0.3 - 1) < 0.1 and dof > 1000


def test_given_centre_is_used():
    rec = wide_recording(((-0.2,), (0.12,)))
    obs = Observations.from_recording(rec)
    fit = Calibrator(distortion="k1", centres={"cam1": (500.0, 375.0)}).fit(obs)
    assert np.allclose(fit.centres["cam1"], (500.0, 375.0))
    assert not np.allclose(fit.centres["cam2"], (500.0, 375.0))


def test_no_distortion_in_the_data_gives_k_near_zero():
    rec = wide_recording(None)
    obs = Observations.from_recording(rec)
    fit = Calibrator(distortion="k1", image_size=(1000.0, 750.0)).fit(obs)
    for cam in obs.cameras:
        est = fit.parameters[f"k1[{cam}]"]
        assert abs(est.value) < 4 * est.stderr and est.stderr < 0.02


def test_terms_are_checked():
    with pytest.raises(ValueError, match="distortion terms"):
        RadialDistortion("k3")


# -- a strong wide-angle lens (k1 = -0.30 / -0.25) against an OpenCV pipeline -------------------

IMAGE = (1000.0, 750.0)


def action_camera_recording(seed=1, n_frames=40, n_control=20):
    """Wide angle (25 m field at 25 m, fx ~ 1000 on a 1000 x 750 image), 20 control points per frame
    around the skier, 0.5 image units; k1 = -0.30 (cam1) and -0.25 (cam2) about the image centre.
    (With 10 points per frame k1 is determined to +-0.02 only: 5 % is out of reach of any estimator.)"""
    cams = rig.two_cameras(80, distance=25.0, field_width=25.0)
    return rig.make_recording(rig.grid_field(), cameras=cams, n_frames=n_frames, n_control=n_control, noise_px=0.5,
                              distortion={"cam1": (-0.30,), "cam2": (-0.25,)}, seed=seed)


def landmark_rms(rec, points):
    """RMS 3-D landmark error [m] of reconstructed points {(frame, id): X}."""
    e = [X - rec.landmark_XYZ[f, rec.landmark_ids.index(i)] for (f, i), X in points.items()]
    return float(np.sqrt(np.mean(np.sum(np.square(e), axis=1))))


def opencv_landmarks(rec):
    """Per frame and camera cv2.calibrateCamera (principal point fixed at the image centre, zero
    tangential distortion, k1 free, k2 = k3 = 0), then cv2.undistortPoints and cv2.triangulatePoints."""
    im, ctrl = rec.images, set(rec.control_ids)
    w, h = IMAGE
    flags = (cv2.CALIB_USE_INTRINSIC_GUESS | cv2.CALIB_FIX_PRINCIPAL_POINT | cv2.CALIB_ZERO_TANGENT_DIST
             | cv2.CALIB_FIX_K2 | cv2.CALIB_FIX_K3)
    crit = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 200, 1e-12)
    out, ks = {}, {c: [] for c in rec.camera_names}
    for f in rec.frames:
        P, seen = {}, {}
        for cam in rec.camera_names:
            s = (im["frame"] == f) & (im["camera"] == cam)
            ids, xy = im["id"][s], np.stack([im["x"][s], im["y"][s]], 1)
            c = np.array([i in ctrl for i in ids])
            obj = np.array([rec.point(i) for i in ids[c]], np.float32)
            K0 = np.array([[w, 0, w / 2], [0, w, h / 2], [0, 0, 1]])
            _, K, D, rv, tv = cv2.calibrateCamera([obj], [xy[c].astype(np.float32)], (int(w), int(h)), K0,
                                                  np.zeros(5), flags=flags, criteria=crit)
            ks[cam].append(D.ravel()[0])
            R, _ = cv2.Rodrigues(rv[0])
            P[cam] = K @ np.hstack([R, tv[0]])
            und = cv2.undistortPoints(xy[~c].reshape(-1, 1, 2), K, D, P=K).reshape(-1, 2)
            seen[cam] = dict(zip(ids[~c], und))
        a, b = rec.camera_names
        common = [i for i in seen[a] if i in seen[b] and i in rec.landmark_ids]
        if common:
            Xh = cv2.triangulatePoints(P[a], P[b], np.array([seen[a][i] for i in common]).T,
                                       np.array([seen[b][i] for i in common]).T)
            for i, X in zip(common, (Xh[:3] / Xh[3]).T):
                out[(int(f), i)] = X
    return out, {c: float(np.median(v)) for c, v in ks.items()}


def test_strong_distortion_recovered_from_the_image_centre():
    """k1 = -0.30 / -0.25 shared by each camera's frames, fitted jointly with every frame's DLT about
    the image centre: every frame converges, k1 within 5 %."""
    rec = action_camera_recording()
    obs = Observations.from_recording(rec)
    fit = Calibrator(distortion="k1", image_size=IMAGE).fit(obs)
    assert fit.usable.all() and not [i for i in fit.issues if i.kind == "not_converged"]
    for cam, k in (("cam1", -0.30), ("cam2", -0.25)):
        assert abs(fit.distortion[cam][0] / k - 1) < 0.05, (cam, fit.distortion[cam])
        assert np.allclose(fit.centres[cam], (500.0, 375.0))


def test_estimated_centre_stays_near_the_image_centre():
    rec = action_camera_recording()
    obs = Observations.from_recording(rec)
    fit = Calibrator(distortion="k1", image_size=IMAGE, centre_sd=20.0).fit(obs)
    for cam, k in (("cam1", -0.30), ("cam2", -0.25)):
        assert np.linalg.norm(fit.centres[cam] - (500.0, 375.0)) < 3 * 20.0
        assert abs(fit.distortion[cam][0] / k - 1) < 0.1
    assert fit.refinement.centre_covariance is not None and np.all(np.isfinite(fit.refinement.centre_covariance))


@pytest.mark.parametrize("n_control, hatze", [(10, False), (20, False), (10, True)])
def test_landmarks_as_good_as_an_opencv_pipeline(n_control, hatze):
    """Landmark error at most 1.1 x that of per-frame cv2.calibrateCamera with k1 free and the principal
    point fixed at the image centre, triangulated by cv2.triangulatePoints, on the same data; also with
    the Hatze constraint (damped KKT steps with the shared k1), which satisfies Eq. 6.3 to rounding."""
    from analysis.dlt import hatze as hz
    from analysis.dlt.reconstructor import Reconstructor

    rec = action_camera_recording(n_control=n_control)
    obs = Observations.from_recording(rec)
    fit = Calibrator(distortion="k1", image_size=IMAGE, hatze=hatze).fit(obs)
    assert fit.usable.all()
    if hatze:
        assert np.max(np.abs(hz.cosine(fit.b))) < 1e-12
    rr = Reconstructor().reconstruct(obs, fit)
    P = rr.points
    ok = P["status"] == "ok"
    ours = {(int(f), str(i)): np.array([x, y, z]) for f, i, x, y, z, o in
            zip(P["frame"], P["id"], P["X"], P["Y"], P["Z"], ok) if o and str(i) in rec.landmark_ids}
    ref, _ = opencv_landmarks(rec)
    assert landmark_rms(rec, ours) <= 1.1 * landmark_rms(rec, ref)


def test_a_frame_that_does_not_converge_is_named_and_dropped_not_its_camera():
    """Frame 5 of cam1 (10 control points per frame) started from the mirror image of its linear
    solution (-b): left in, it drags the shared k1 of its camera toward 0.  Its camera does not converge
    in max_iter; that frame moves by far the most, is named and dropped, and the camera is fitted again
    without it: every other frame converges, to the fit of the recording without that frame's points."""
    from analysis.dlt import linear_calibration as cal
    from analysis.dlt.refine import refine
    from .conftest import control_batches

    rec = action_camera_recording(n_frames=30, n_control=10)
    obs = Observations.from_recording(rec)
    keys, XYZ, xy, mask = control_batches(obs)
    lin = cal.calibrate(XYZ, xy, mask)
    groups, frames = (keys % 2).astype(int), keys // 2
    g5 = np.flatnonzero((frames == 5) & (groups == 0))[0]
    start = np.full_like(lin.b_scaled, np.nan)
    start[g5] = -lin.b_scaled[g5]
    centres = np.array([[500.0, 375.0], [500.0, 375.0]])
    ref = refine(lin, XYZ, xy, n_distortion=1, groups=groups, centres=centres, b_start=start)
    bad = np.flatnonzero(lin.usable & ~ref.converged)
    assert bad.tolist() == [g5] and ref.dropped[g5] and np.all(np.isnan(ref.b[g5]))
    assert any("did not converge" in n for n in ref.notes)
    without = mask.copy()
    without[g5] = False
    clean = refine(cal.calibrate(XYZ, xy, without), XYZ, xy, n_distortion=1, groups=groups, centres=centres)
    assert np.allclose(ref.k, clean.k, rtol=1e-6)
    keep = ref.converged
    assert np.allclose(ref.b[keep], clean.b[keep], rtol=1e-6, atol=1e-9)


def test_the_calibrator_names_the_dropped_frame(monkeypatch):
    """The same frame through the Calibrator: one not_converged issue naming frame 5 and camera cam1,
    every other slot calibrated (the mirror start injected into the refinement)."""
    import analysis.dlt.calibrator as calibrator_module
    from analysis.dlt.refine import refine

    def mirrored(lin, XYZ, xy, **kw):
        start = np.full_like(lin.b_scaled, np.nan)
        start[g5] = -lin.b_scaled[g5]
        return refine(lin, XYZ, xy, b_start=start, **kw)

    rec = action_camera_recording(n_frames=30, n_control=10)
    obs = Observations.from_recording(rec)
    base = Calibrator(distortion="k1", image_size=IMAGE).fit(obs)
    g5 = int(np.flatnonzero((base.frames == 5) & (base.camera == "cam1"))[0])
    monkeypatch.setattr(calibrator_module, "refine", mirrored)
    fit = Calibrator(distortion="k1", image_size=IMAGE).fit(obs)
    hit = [i for i in fit.issues if i.kind == "not_converged"]
    assert [(i.frame, i.camera) for i in hit] == [(5, "cam1")]
    assert "frame 5, camera cam1" in hit[0].message and "left out" in hit[0].message
    assert fit.usable.sum() == fit.usable.size - 1 and fit.status[g5] == "not_converged"


def test_joint_fit_reaches_the_minimum_scipy_least_squares_finds():
    """The joint fit of one camera (8 frames, k1 shared) against scipy.optimize.least_squares on the
    same residuals in image units (all 8 x 11 + 1 parameters at once, from the same start): the same
    k1 and the same cost."""
    from scipy.optimize import least_squares

    from analysis.dlt import linear_calibration as cal
    from analysis.dlt.model import project
    from analysis.dlt.refine import refine
    from .conftest import control_batches

    rec = action_camera_recording(n_frames=8)
    obs = Observations.from_recording(rec)
    keys, XYZ, xy, mask = control_batches(obs)
    one = keys % 2 == 0
    XYZ, xy, mask = XYZ[one], xy[one], mask[one]
    lin = cal.calibrate(XYZ, xy, mask)
    centre = np.array([500.0, 375.0])
    ours = refine(lin, XYZ, xy, n_distortion=1, centres=centre[None])
    assert ours.converged.all()

    def res(p):
        b, k = p[:-1].reshape(-1, 11), p[-1:]
        pred = distort(project(b, XYZ), b, np.broadcast_to(k, (b.shape[0], 1)), np.broadcast_to(centre, (b.shape[0], 2)))
        return np.where(mask[..., None], xy - pred, 0.0).ravel()

    ref = least_squares(res, np.concatenate([lin.b.ravel(), [0.0]]), x_scale="jac", ftol=1e-14, xtol=1e-14,
                        gtol=1e-14, method="trf")
    cost_ours = float(np.sum(np.where(mask[..., None], ours.residuals, 0.0) ** 2))
    assert abs(ours.k[0, 0] - ref.x[-1]) < 1e-6
    assert abs(cost_ours / (2 * ref.cost) - 1) < 1e-8
