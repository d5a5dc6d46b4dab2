"""The 11-parameter DLT (Eq. 1.1) against an independently written pinhole camera P = K R [I | -C]."""
import numpy as np

from analysis.dlt import model, rig


def camera(skew=0.0, aspect=1.0):
    targets = np.array([[10.0, 0.0, -1.0], [12.0, 1.0, -1.5], [15.0, -1.0, -2.0]])
    return rig.aim(np.array([5.0, 30.0, 6.0]), targets, field_width=12.0, aspect=aspect, skew=skew)


def test_projection_equals_pinhole():
    cam = camera(aspect=1.07)
    X = np.random.default_rng(0).uniform([-5, -5, -3], [25, 5, 2], size=(3, 30, 3))
    uv, _ = cam.project(X)
    xy = model.project(cam.dlt(), X)
    assert np.max(np.abs(xy - uv)) < 1e-9 * 1000


def test_camera_centre_axis_and_intrinsics_recovered():
    cam = camera(aspect=1.07)
    b = cam.dlt()
    assert np.allclose(model.camera_centre(b), cam.centre, rtol=0, atol=1e-9)
    assert np.allclose(model.optical_axis(b), cam.rotation[:, 2], atol=1e-12)
    k = model.intrinsics(b)
    assert np.allclose(k["fx"], cam.fx, rtol=1e-12) and np.allclose(k["fy"], cam.fy, rtol=1e-12)
    assert np.allclose(k["u0"], cam.u0) and np.allclose(k["v0"], cam.v0)
    assert np.max(np.abs(k["skew_deg"])) < 1e-9


def test_matrix_round_trip_and_translation():
    b = camera().dlt()
    assert np.allclose(model.dlt_from_matrix(model.matrix_from_dlt(b)), b, rtol=1e-15)
    origin = np.array([12.0, -3.0, 1.5])
    bt = model.translate(b, origin)
    X = np.random.default_rng(1).normal(size=(3, 8, 3)) * 4
    assert np.allclose(model.project(bt, X - origin), model.project(b, X), atol=1e-9)
    assert np.allclose(model.denominator(bt, np.zeros((3, 1, 3))), 1.0)


def test_the_closed_form_jacobian_of_eq_1_1_is_the_complex_step_derivative():
    rng = np.random.default_rng(3)
    b = np.array([900.0, 15.0, -400.0, 500.0, 30.0, -880.0, -350.0, 380.0, 0.05, 0.02, -0.8])[None] \
        * (1.0 + 0.05 * rng.standard_normal((4, 11)))
    XYZ = rng.uniform(-1.0, 1.0, (4, 9, 3))
    J = model.project_jacobian(b, XYZ)
    assert J.shape == (4, 9, 2, 11)
    for j in range(11):
        bc = b.astype(complex)
        bc[:, j] += 1e-30j
        assert np.allclose(J[..., j], model.project(bc, XYZ).imag / 1e-30, rtol=1e-12, atol=0.0)
