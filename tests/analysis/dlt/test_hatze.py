"""The Hatze relation (Eq. 1.2 = 6.3) and the constrained calibration (abstract 6.2)."""
import numpy as np
import pytest

from analysis.dlt import linear_calibration as cal
from analysis.dlt import hatze, rig
from analysis.dlt.observations import Observations
from analysis.dlt.refine import calibrate_constrained, refine

from .conftest import control_batches, true_dlt_of


def cameras(skew=0.0, aspect=1.0):
    t = np.array([[10.0, 0.0, -1.0], [14.0, 2.0, -2.0], [18.0, -1.0, -3.0], [5.0, 1.0, 0.0]])
    return rig.aim(np.array([0.0, 40.0, 8.0]), t, field_width=9.0, skew=skew, aspect=aspect)


def test_real_pinhole_satisfies_eq_1_2():
    b = cameras(aspect=1.1).dlt()
    lhs = np.sum(b[:, 8:11] ** 2, 1) * (b[:, 0] * b[:, 4] + b[:, 1] * b[:, 5] + b[:, 2] * b[:, 6])
    rhs = (np.sum(b[:, 0:3] * b[:, 8:11], 1)) * (np.sum(b[:, 4:7] * b[:, 8:11], 1))
    assert np.all(np.abs(lhs - rhs) <= 1e-10 * np.abs(lhs))     # the seed's equation, written out
    assert np.all(np.abs(hatze.cosine(b)) < 1e-10)


def test_skewed_camera_violates_it():
    b = cameras(skew=30.0).dlt()          # 30 image units of skew on fx ~ 4000: about 0.4 deg
    assert np.all(np.abs(hatze.skew_deg(b)) > 0.3)
    assert np.all(np.abs(hatze.relation(b)) > 1e-6 * np.abs(np.sum(b[:, 8:11] ** 2, 1) * np.sum(b[:, 0:3] * b[:, 4:7], 1)))


def test_noise_free_calibration_satisfies_it(clean_grid):
    obs = Observations.from_recording(clean_grid)
    _, XYZ, xy, mask = control_batches(obs)
    c = cal.calibrate(XYZ, xy, mask)
    assert np.max(np.abs(hatze.cosine(c.b))) < 1e-10


def test_gradient_and_hessian_against_finite_differences():
    b = cameras().dlt()[0] + np.random.default_rng(1).normal(scale=0.01, size=11)
    h = 1e-6
    g_fd = np.array([(hatze.relation(b + h * e) - hatze.relation(b - h * e)) / (2 * h) for e in np.eye(11)])
    assert np.allclose(hatze.gradient(b), g_fd, rtol=1e-6, atol=1e-9 * np.abs(g_fd).max())
    H_fd = np.array([(hatze.gradient(b + h * e) - hatze.gradient(b - h * e)) / (2 * h) for e in np.eye(11)])
    assert np.allclose(hatze.hessian(b), H_fd, rtol=1e-6, atol=1e-8 * np.abs(H_fd).max())


def test_constrained_calibration_newton(noisy_grid):
    """From the linear solution, Newton satisfies Eq. 6.3 to rounding; the image residual may only
    rise a little (one constraint on 20 equations); noise-free data are left unchanged."""
    obs = Observations.from_recording(noisy_grid)
    keys, XYZ, xy, mask = control_batches(obs)
    ref, lin = calibrate_constrained(XYZ, xy, mask)
    assert np.all(ref.converged[lin.usable]) and ref.iterations < 30
    assert np.nanmax(np.abs(hatze.cosine(ref.b))) < 1e-12
    assert np.nanmax(np.abs(hatze.cosine(lin.b))) > 1e-4               # the linear one does not
    rms = lambda r: np.sqrt(np.nanmean(np.where(mask[..., None], r, np.nan) ** 2))
    free = refine(lin, XYZ, xy)                                         # the same Newton, unconstrained
    assert rms(free.residuals) <= rms(ref.residuals) <= 1.1 * rms(free.residuals)
    # closer to the truth than the linear solution on average (the constraint is true)
    truth = true_dlt_of(noisy_grid, obs, keys)
    from analysis.dlt.model import project
    err = lambda b: np.nanmean(np.abs(project(b, XYZ) - project(truth, XYZ)))
    assert err(ref.b) < err(lin.b)


def test_not_converged_is_reported_and_empty(noisy_grid):
    obs = Observations.from_recording(noisy_grid)
    _, XYZ, xy, mask = control_batches(obs)
    lin = cal.calibrate(XYZ, xy, mask)
    ref = refine(lin, XYZ, xy, constraint=True, max_iter=1)
    assert not ref.converged.all()
    assert np.all(np.isnan(ref.b[~ref.converged]))
    assert any("did not converge" in n for n in ref.notes)


def test_the_free_refinement_reaches_the_minimum_scipy_least_squares_finds(noisy_grid):
    """Without the constraint and without distortion, every frame's image residuals (Eq. 6.2) are
    minimized: the cost scipy.optimize.least_squares reaches from the same linear start, and below
    the linear solution's."""
    from scipy.optimize import least_squares

    from analysis.dlt.model import project
    obs = Observations.from_recording(noisy_grid)
    _, XYZ, xy, mask = control_batches(obs)
    lin = cal.calibrate(XYZ, xy, mask)
    free = refine(lin, XYZ, xy)
    for f in np.flatnonzero(lin.usable)[:4]:
        m = mask[f]
        ref = least_squares(lambda b: (xy[f, m] - project(b, XYZ[f, m])).ravel(), lin.b[f], x_scale="jac",
                            ftol=1e-14, xtol=1e-14, gtol=1e-14)
        ours = float(np.sum(free.residuals[f, m] ** 2))
        assert ours == pytest.approx(2 * ref.cost, rel=1e-8)
        assert ours < float(np.sum((xy[f, m] - project(lin.b[f], XYZ[f, m])) ** 2)) * (1 - 1e-6)
