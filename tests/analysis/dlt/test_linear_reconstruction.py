"""Reconstruction (Eq. 1.4): exactness, OpenCV cross-check, optical-axis angle, degenerate input."""
import numpy as np
import pytest

from analysis.dlt import model, rig
from analysis.dlt.linear_reconstruction import reconstruct

cv2 = pytest.importorskip("cv2")


def two_views(angle_deg=80.0, n=50, noise=0.0, seed=0, k=2):
    rng = np.random.default_rng(seed)
    centre = np.array([10.0, 0.0, 0.0])
    cams = []
    for j in range(k):
        az = np.radians(90 - angle_deg / 2 + j * angle_deg / max(k - 1, 1))
        pos = centre + np.array([35 * np.cos(az), 35 * np.sin(az), 5.0])
        cams.append(rig.aim(pos, centre[None], field_width=12.0))
    X = centre + rng.uniform(-3, 3, size=(n, 3))
    b = np.stack([c.dlt()[0] for c in cams])                       # (K, 11)
    xy = np.stack([c.project(X[None])[0][0] for c in cams], axis=1)  # (n, K, 2)
    return X, b, xy + noise * rng.standard_normal(xy.shape), cams


@pytest.mark.parametrize("method", ["ls", "tls"])
@pytest.mark.parametrize("k", [2, 3])
def test_noise_free_reconstruction_is_exact(method, k):
    X, b, xy, _ = two_views(k=k)
    rec = reconstruct(b, xy, method=method)
    assert np.all(rec.ok)
    assert np.max(np.abs(rec.XYZ - X)) / np.max(np.abs(X)) < 1e-9
    assert np.nanmax(np.abs(rec.residuals)) < 1e-8


def test_same_as_opencv_triangulate_points():
    """cv2.triangulatePoints (homogeneous DLT on the same 3 x 4 matrices) against Eq. 1.4."""
    X, b, xy, _ = two_views(noise=0.0)
    P = model.matrix_from_dlt(b)
    Xh = cv2.triangulatePoints(P[0], P[1], xy[:, 0].T.copy(), xy[:, 1].T.copy())
    X_cv = (Xh[:3] / Xh[3]).T
    assert np.max(np.abs(X_cv - X)) / np.max(np.abs(X)) < 1e-9
    Xn, b, xyn, _ = two_views(noise=1.0, n=400, seed=4)
    Xh = cv2.triangulatePoints(P[0], P[1], xyn[:, 0].T.copy(), xyn[:, 1].T.copy())
    X_cv = (Xh[:3] / Xh[3]).T
    ours_tls = reconstruct(b, xyn, method="tls").XYZ
    ours_ls = reconstruct(b, xyn, method="ls").XYZ
    err = np.sqrt(np.mean(np.sum((ours_ls - Xn) ** 2, axis=1)))           # the noise-induced error
    assert np.max(np.abs(ours_tls - X_cv)) < 1e-6                           # the same homogeneous problem
    assert np.sqrt(np.mean(np.sum((ours_ls - X_cv) ** 2, axis=1))) < 0.1 * err
    assert abs(np.sqrt(np.mean(np.sum((X_cv - Xn) ** 2, axis=1))) / err - 1) < 0.05


def test_origin_shift_and_refinement_keep_exactness():
    X, b, xy, _ = two_views()
    for kw in ({"origin": np.array([10.0, 0.0, 0.0])}, {"refine": 2}):
        assert np.max(np.abs(reconstruct(b, xy, **kw).XYZ - X)) < 1e-9


@pytest.mark.parametrize("angle", [15.0, 80.0, 120.0])
def test_axis_angle_is_the_cameras_geometry(angle):
    X, b, xy, cams = two_views(angle_deg=angle)
    rec = reconstruct(b, xy)
    expected = np.degrees(np.arccos(np.dot(cams[0].rotation[0, 2], cams[1].rotation[0, 2])))
    assert np.allclose(rec.axis_angle_deg, expected, atol=1e-9)
    assert abs(expected - angle) < 5.0     # aimed at the same point from 35 m, 5 m up


def test_precision_along_the_axes_grows_at_small_angles():
    """dop (closed form (B^T B)^-1 in image units) and the scatter of noisy reconstructions agree,
    and the error along the mean optical axis grows about 1/sin(theta/2) / (1/sin(40 deg))."""
    out = {}
    for angle in (15.0, 80.0):
        X, b, xy, cams = two_views(angle_deg=angle, n=2000, noise=1.0, seed=9)
        rec = reconstruct(b, xy)
        axis = cams[0].rotation[0, 2] + cams[1].rotation[0, 2]
        axis /= np.linalg.norm(axis)
        along = (rec.XYZ - X) @ axis
        cov = rec.covariance_unit
        predicted = np.sqrt(np.einsum("i,nij,j->n", axis, cov, axis))          # per unit image noise
        assert abs(np.std(along) / np.mean(predicted) - 1) < 0.1
        out[angle] = np.std(along)
    theory = np.sin(np.radians(40)) / np.sin(np.radians(7.5))
    assert abs(out[15.0] / out[80.0] / theory - 1) < 0.15


def test_single_camera_and_parallel_axes():
    X, b, xy, _ = two_views(n=3)
    xy1 = xy.copy()
    xy1[0, 1] = np.nan
    rec = reconstruct(b, xy1)
    assert rec.status[0] == "single_camera" and np.all(np.isnan(rec.XYZ[0]))
    assert np.all(rec.ok[1:])
    same = np.stack([b[0], b[0]])
    rec = reconstruct(same, np.stack([xy[:, 0], xy[:, 0]], axis=1))
    assert np.all(rec.status == "degenerate") and np.all(np.isnan(rec.XYZ))


def test_bad_shapes():
    with pytest.raises(ValueError, match="expected b"):
        reconstruct(np.zeros((2, 10)), np.zeros((4, 2, 2)))
    with pytest.raises(ValueError, match="method"):
        reconstruct(np.zeros((2, 11)), np.zeros((4, 2, 2)), method="svd")
