"""Calibration per frame and camera (Eq. 1.3, 1.6): exactness, degeneracy, TLS vs LS, scaling."""
import numpy as np
import pytest

from analysis.dlt import linear_calibration as cal
from analysis.dlt import rig
from analysis.dlt.observations import Observations
from analysis.dlt.scaling import Scaling

from .conftest import control_batches, true_dlt_of


def relative(b, b_true):
    return np.max(np.abs(b - b_true), axis=1) / np.max(np.abs(b_true), axis=1)


@pytest.mark.parametrize("method", ["tls", "ls"])
@pytest.mark.parametrize("scaling", ["seed", "isotropic"])
def test_noise_free_calibration_is_exact(clean_grid, method, scaling):
    obs = Observations.from_recording(clean_grid)
    keys, XYZ, xy, mask = control_batches(obs)
    c = cal.calibrate(XYZ, xy, mask, method=method, scaling=scaling)
    assert np.all(c.status == cal.OK)
    assert np.max(relative(c.b, true_dlt_of(clean_grid, obs, keys))) < 1e-9
    assert np.nanmax(np.abs(c.residuals)) < 1e-9


def grid_points(n=8, seed=0, plane=False):
    rng = np.random.default_rng(seed)
    X = rng.uniform([-4, -4, 0], [4, 4, 2], size=(n, 3))
    if plane:
        X[:, 2] = 0.3 * X[:, 0] - 0.1 * X[:, 1] + 1.0
    return X


def shoot(X, noise=0.0, seed=0):
    cam = rig.aim(np.array([0.0, 30.0, 5.0]), np.array([[0.0, 0.0, 1.0]]), field_width=12.0)
    uv, _ = cam.project(X[None])
    return uv + noise * np.random.default_rng(seed).standard_normal(uv.shape), cam.dlt()


@pytest.mark.parametrize("noise", [0.0, 0.5])
@pytest.mark.parametrize("case", ["coplanar", "collinear", "all_but_one_coplanar", "coincident"])
def test_degenerate_configurations_are_flagged_not_solved(case, noise):
    X = grid_points(8)
    if case == "coplanar":
        X = grid_points(8, plane=True)
    elif case == "collinear":
        X = np.outer(np.linspace(-3, 3, 8), [1.0, 0.5, 0.2]) + [0, 0, 1]
    elif case == "all_but_one_coplanar":
        X = grid_points(8, plane=True)
        X[0, 2] += 1.5
    elif case == "coincident":
        X = np.concatenate([grid_points(4, plane=True), grid_points(4, plane=True)])  # 4 distinct, each twice
    xy, _ = shoot(X, noise)
    c = cal.calibrate(X[None], xy)
    assert c.status[0] == cal.DEGENERATE
    assert np.all(np.isnan(c.b))
    hints = cal.geometry_hints(X, [f"P{i}" for i in range(len(X))])
    expected = {"coplanar": "in one plane", "collinear": "straight line",
                "all_but_one_coplanar": "except P0", "coincident": "coincident"}[case]
    assert any(expected in h for h in hints), hints


def test_general_position_is_not_flagged():
    X = grid_points(8)
    xy, b = shoot(X, 0.5)
    c = cal.calibrate(X[None], xy, sigma_px=0.5)
    assert c.status[0] == cal.OK and c.rho[0] < 1 / 6


def test_too_few_points():
    X = grid_points(5)
    xy, _ = shoot(X)
    c = cal.calibrate(X[None], xy)
    assert c.status[0] == cal.TOO_FEW and np.all(np.isnan(c.b))


def test_tls_error_bound_eq_1_6_holds(noisy_grid, clean_grid):
    """||x - y|| / ||x|| <= K eps with eps the exact Frobenius norm of the data perturbation (Eq. 1.5).

    The noise-free and the noisy system are scaled alike (the noisy one's scaling)."""
    rec = rig.make_recording(rig.grid_field(), n_frames=30, noise_px=0.0)
    obs = Observations.from_recording(rec)
    keys, XYZ, xy, mask = control_batches(obs)
    noisy = xy + 0.5 * np.random.default_rng(7).standard_normal(xy.shape)
    c = cal.calibrate(XYZ, noisy, mask)
    sc = c.scaling
    Xs = np.where(mask[..., None], sc.objects(XYZ), 0)
    A0, r0 = cal.design(Xs, np.where(mask[..., None], sc.images(xy), 0), mask)
    A1, r1 = cal.design(Xs, np.where(mask[..., None], sc.images(noisy), 0), mask)
    eps = np.sqrt(np.sum((A1 - A0) ** 2, axis=(1, 2)) + np.sum((r1 - r0) ** 2, axis=1))
    x = sc.scale_dlt(true_dlt_of(rec, obs, keys))
    err = np.linalg.norm(c.b_scaled - x, axis=1) / np.linalg.norm(x, axis=1)
    valid = eps < (c.singular_values_A[:, 10] - c.singular_values[:, 11]) / 6
    assert valid.mean() > 0.9
    assert np.all(err[valid] <= c.bound_coefficient[valid] * eps[valid])
    # the estimated eps (no noise level given) is of the size of the true one
    assert 0.5 < np.median(c.eps / eps) < 2.0


@pytest.mark.parametrize("survey_noise", [0.0, 0.03])
def test_tls_and_ls_equally_accurate_with_noisy_images(survey_noise):
    """Seed Sec. 1.2.1 prefers TLS because A holds data errors too.  On the grid rig (200
    calibrations, 10 points, 0.5 image units, survey noise 0 or 3 cm) TLS and LS predict the
    control points' true image positions equally well: the mean errors agree within 1 %.

    Disagreement with the seed, stated: TLS is NOT more accurate here (LS is ahead by < 0.1 %,
    see docs/dlt.md); classical TLS treats the exact entries of A (ones, zeros, the same x in four
    entries) as independent noise, so its weighting is no closer to maximum likelihood than LS."""
    rec = rig.make_recording(rig.grid_field(), n_frames=100, noise_px=0.5, seed=11)
    obs = Observations.from_recording(rec)
    keys, XYZ, xy, mask = control_batches(obs)
    truth = true_dlt_of(rec, obs, keys)
    XYZn = XYZ + survey_noise * np.random.default_rng(5).standard_normal(XYZ.shape)
    from analysis.dlt.model import project
    err = {}
    for method in ("tls", "ls"):
        c = cal.calibrate(XYZn, xy, mask, method=method)
        d2 = np.where(mask[..., None], (project(c.b, XYZ) - project(truth, XYZ)) ** 2, 0.0)
        err[method] = np.sqrt(np.sum(d2, axis=(1, 2)) / (2 * mask.sum(axis=1)))
    assert abs(np.mean(err["tls"]) / np.mean(err["ls"]) - 1) < 0.01
    assert np.mean(err["tls"]) > 0.1 * 0.5          # the test sees the noise (not a noise-free pass)


def test_scaling_matters_on_an_ill_conditioned_field():
    """Survey coordinates far from the origin and image coordinates in digitizer counts: the seed's
    scaling keeps the Eq. 1.6 coefficient and the condition number small; without it they explode
    and the parameters lose digits.  Both are reported (docs/dlt.md)."""
    rec = rig.make_recording(rig.grid_field(), n_frames=20, noise_px=0.0)
    obs = Observations.from_recording(rec)
    keys, XYZ, xy, mask = control_batches(obs)
    offset = np.array([2.5e5, 5.2e6, 1800.0])          # a national grid in metres
    counts = xy * 20.0 + 10000.0                        # digitizer units
    scaled = cal.calibrate(XYZ + offset, counts, mask, scaling="seed")
    raw = cal.calibrate(XYZ + offset, counts, mask, scaling="none")
    assert np.median(raw.condition) > 1e8 * np.median(scaled.condition)
    assert np.median(scaled.bound_coefficient) < 100
    assert np.median(raw.bound_coefficient) > 1e8
    from analysis.dlt.model import project
    probe = XYZ[:, :6] + offset
    err_s = np.nanmax(np.abs(project(scaled.b, probe) - counts[:, :6]))
    err_r = np.nanmax(np.abs(np.where(raw.usable[:, None, None], project(raw.b, probe), np.inf) - counts[:, :6]))
    assert err_s < 1e-5 and err_r > 1e3 * err_s


def test_scaling_round_trip():
    rng = np.random.default_rng(2)
    XYZ = rng.normal(size=(4, 9, 3)) * 5 + 100
    xy = rng.uniform(0, 700, size=(4, 9, 2))
    mask = np.ones((4, 9), bool)
    for mode in ("seed", "isotropic"):
        sc = Scaling.fit(XYZ, xy, mask, mode)
        assert np.allclose(np.abs(sc.images(xy)).max(axis=(1, 2)), 1.0)
        b = rng.normal(size=(4, 11)) * 0.01
        assert np.allclose(sc.unscale_dlt(sc.scale_dlt(b)), b, rtol=1e-10, atol=1e-14)
    with pytest.raises(ValueError, match="scaling"):
        Scaling.fit(XYZ, xy, mask, "bogus")


def test_bad_shapes_and_method():
    with pytest.raises(ValueError, match="expected XYZ"):
        cal.calibrate(np.zeros((2, 6, 2)), np.zeros((2, 6, 2)))
    with pytest.raises(ValueError, match="method"):
        cal.calibrate(np.zeros((1, 6, 3)), np.zeros((1, 6, 2)), method="svd")


# -- the default against a Hartley-normalized linear DLT written here -----------------------------

def hartley_dlt(XYZ, xy):
    """Homogeneous linear DLT (12 unknowns, smallest right singular vector) after Hartley's
    normalization: image points to centroid 0 and mean distance sqrt(2), object points to centroid 0
    and mean distance sqrt(3).  Returns the 3 x 4 camera matrix in the user's units."""
    c_i, c_o = xy.mean(axis=0), XYZ.mean(axis=0)
    s_i = np.sqrt(2.0) / np.mean(np.linalg.norm(xy - c_i, axis=1))
    s_o = np.sqrt(3.0) / np.mean(np.linalg.norm(XYZ - c_o, axis=1))
    T = np.array([[s_i, 0, -s_i * c_i[0]], [0, s_i, -s_i * c_i[1]], [0, 0, 1]])
    U = np.diag([s_o, s_o, s_o, 1.0])
    U[:3, 3] = -s_o * c_o
    Xn = (XYZ - c_o) * s_o
    xn = (xy - c_i) * s_i
    rows = []
    for (X, Y, Z), (u, v) in zip(Xn, xn):
        rows.append([X, Y, Z, 1, 0, 0, 0, 0, -u * X, -u * Y, -u * Z, -u])
        rows.append([0, 0, 0, 0, X, Y, Z, 1, -v * X, -v * Y, -v * Z, -v])
    p = np.linalg.svd(np.array(rows))[2][-1]
    return np.linalg.inv(T) @ p.reshape(3, 4) @ U


def triangulate(Ps, uvs):
    """Homogeneous two-view triangulation; each P scaled to |P[2, :3]| = 1 (rows in image units per depth)."""
    A = []
    for P, (u, v) in zip(Ps, uvs):
        P = P / np.linalg.norm(P[2, :3])
        A += [u * P[2] - P[0], v * P[2] - P[1]]
    X = np.linalg.svd(np.array(A))[2][-1]
    return X[:3] / X[3]


def test_default_is_as_accurate_as_a_hartley_normalized_linear_dlt():
    """Three checkpoints of a clean recording (grid field, 10 control points, 1 image unit, 2 x 60
    frames), each camera pair triangulated the same way (homogeneous, written here): the default
    calibration reconstructs each checkpoint at least as well as the reference (to 0.1 %)."""
    from analysis.dlt.calibrator import Calibrator
    from analysis.dlt.model import matrix_from_dlt

    rec = rig.make_recording(rig.grid_field(), n_frames=60, noise_px=1.0, check_ids=["G18", "G23", "G28"], seed=0)
    obs = Observations.from_recording(rec)
    res = Calibrator().fit(obs)
    im = rec.images
    ctrl = set(rec.control_ids)
    err = {(w, i): [] for w in ("ours", "ref") for i in rec.check_ids}
    for f in rec.frames:
        Ps, Qs, seen = [], [], []
        for j, cam in enumerate(rec.camera_names):
            s = (im["frame"] == f) & (im["camera"] == cam)
            ids = im["id"][s]
            xy = np.stack([im["x"][s], im["y"][s]], 1)
            c = np.array([i in ctrl for i in ids])
            Ps.append(hartley_dlt(np.array([rec.point(i) for i in ids[c]]), xy[c]))
            Qs.append(matrix_from_dlt(res.lookup(np.array([f]), np.array([obs.cameras.index(cam)]))[0]))
            seen.append(dict(zip(ids, xy)))
        for pid in rec.check_ids:
            if all(pid in d for d in seen):
                for who, M in (("ref", Ps), ("ours", Qs)):
                    X = triangulate(M, [d[pid] for d in seen])
                    err[(who, pid)].append(np.linalg.norm(X - rec.point(pid)))
    rms = {k: float(np.sqrt(np.mean(np.square(v)))) for k, v in err.items()}
    for pid in rec.check_ids:
        assert len(err[("ours", pid)]) >= 30
        assert rms[("ours", pid)] <= 1.001 * rms[("ref", pid)], (pid, rms)


def test_default_scaling_does_not_depend_on_the_survey_units():
    """The same recording surveyed in millimetres: Hartley's normalization calibrates every frame as in
    metres (checkpoint error the same to 1e-6); the seed's scaling leaves most systems degenerate."""
    from analysis.dlt.calibrator import Calibrator
    from analysis.dlt.reconstructor import Reconstructor

    rec = rig.make_recording(rig.grid_field(), n_frames=20, noise_px=1.0, check_ids=["G23"], seed=0)
    obs = Observations.from_recording(rec)
    mm = Observations.from_recording(rec)
    mm.XYZ = mm.XYZ * 1000.0
    e_m = Reconstructor().reconstruct(obs, Calibrator().fit(obs)).check[0]["error"]
    cal_mm = Calibrator().fit(mm)
    e_mm = Reconstructor().reconstruct(mm, cal_mm).check[0]["error"] / 1000.0
    assert cal_mm.usable.all() and abs(e_mm / e_m - 1) < 1e-6
    assert Calibrator(scaling="seed").fit(mm).usable.mean() < 0.5


# -- conditioning warnings that predict a worse reconstruction ------------------------------------

def test_warned_calibrations_predict_worse_and_are_grouped_per_camera():
    """Six control points nearest the skier (grid field, 1 image unit, 2 x 60 frames, three runs):
    the calibrations flagged ill-conditioned (rho >= RHO_WARN) predict the landmarks' images (true
    positions, true cameras) at least 1.5 times worse on average than the others; one warning per
    camera with the count and at most three frames named."""
    from analysis.dlt.calibrator import WORST_SHOWN, Calibrator
    from analysis.dlt.model import project

    warned, others = [], []
    for seed in range(3):
        rec = rig.make_recording(rig.grid_field(), n_frames=60, noise_px=1.0, n_control=6, selection="nearest",
                                 seed=seed)
        obs = Observations.from_recording(rec)
        res = Calibrator().fit(obs)
        truth = rec.true_dlt()
        for g in np.flatnonzero(res.linear.usable):
            f, cam = int(res.frames[g]), res.cameras[res.camera_codes[g]]
            X = rec.landmark_XYZ[f]
            e = float(np.mean(np.linalg.norm(project(res.linear.b[g], X) - project(truth[cam][f], X), axis=-1)))
            (warned if res.linear.status[g] == cal.ILL_CONDITIONED else others).append(e)
        w = [i for i in res.issues if i.kind == "ill_conditioned"]
        assert len(w) <= len(obs.cameras) and all(i.frame is None and i.camera in obs.cameras for i in w)
        for i in w:
            n = int(np.sum((res.linear.status == cal.ILL_CONDITIONED) & (res.camera == i.camera)))
            assert f"{n} of " in i.message and i.message.count("frame ") <= WORST_SHOWN
    assert len(warned) >= 10
    assert np.mean(warned) >= 1.5 * np.mean(others)


def test_a_clean_recording_gets_few_warnings():
    """Seven control points nearest the skier, 1 image unit: Eq. 1.6's rho >= 1/6 holds in about half of
    the slots (they reconstruct hardly worse); at most 5 % are flagged, in at most one warning per camera."""
    from analysis.dlt.calibrator import Calibrator

    rec = rig.make_recording(rig.grid_field(), n_frames=60, noise_px=1.0, n_control=7, selection="nearest", seed=0)
    res = Calibrator().fit(Observations.from_recording(rec))
    assert np.mean(res.linear.rho[res.linear.usable] >= 1.0 / 6.0) >= 0.3
    assert np.mean(res.linear.status == cal.ILL_CONDITIONED) <= 0.05
    assert len([i for i in res.issues if i.kind == "ill_conditioned"]) <= 2


def test_hartley_scaling_and_round_trip():
    """Image points to centroid 0 and mean distance sqrt(2), object points to centroid 0 and mean
    distance sqrt(3), masked points left out; parameters survive the round trip."""
    rng = np.random.default_rng(3)
    XYZ = rng.normal(size=(4, 9, 3)) * 5 + 100
    xy = rng.uniform(0, 700, size=(4, 9, 2))
    mask = np.ones((4, 9), bool)
    mask[:, -2:] = False
    XYZ[:, -2:] = 1e6                                      # unused: must not matter
    sc = Scaling.fit(XYZ, xy, mask, "hartley")
    x, X = sc.images(xy)[:, :-2], sc.objects(XYZ)[:, :-2]
    assert np.allclose(x.mean(axis=1), 0, atol=1e-12) and np.allclose(X.mean(axis=1), 0, atol=1e-12)
    assert np.allclose(np.linalg.norm(x, axis=-1).mean(axis=1), np.sqrt(2))
    assert np.allclose(np.linalg.norm(X, axis=-1).mean(axis=1), np.sqrt(3))
    b = rng.normal(size=(4, 11)) * 0.01
    back = sc.unscale_dlt(sc.scale_dlt(b))      # object scale 0.3, origin at 100 m: rounding ~1e-12 of |b|
    assert np.max(np.abs(back - b)) < 1e-10 * np.max(np.abs(b))
