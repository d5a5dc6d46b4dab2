"""Planar motion with one camera (abstract 6.4): 2-D DLT, lifting onto a slope, ray-surface cuts."""
import numpy as np
import pytest

from analysis.dlt import planar, rig


@pytest.fixture(scope="module")
def slope():
    """The carpet stripes of the course field lie on the 27 deg slope; one camera 40 m off."""
    f = rig.course_field()
    stripes = f.XYZ[[i for i, n in enumerate(f.ids) if n.startswith("S")]]
    cam = rig.aim(np.array([30.0, 40.0, 10.0]), np.array([[30.0, 0.0, -15.0], [20.0, 0.0, -10.0]]),
                  field_width=30.0)
    return f, stripes, cam


def test_noise_free_homography_is_exact(slope):
    f, stripes, cam = slope
    frame = planar.PlaneFrame.fit(stripes)
    assert np.max(np.abs(frame.to_plane(stripes)[:, 2])) < 1e-12
    assert np.allclose(frame.from_plane(frame.to_plane(stripes)), stripes)
    uv = frame.to_plane(stripes)[:, :2]
    xy, _ = cam.project(stripes)
    c = planar.calibrate_planar(np.broadcast_to(uv, (2,) + uv.shape), xy)
    assert list(c.status) == ["ok", "ok"]
    assert np.nanmax(np.abs(c.residuals)) < 1e-9
    pts = np.array([[10.0, 1.0, 0.0], [22.0, -2.5, 0.0], [35.0, 3.0, 0.0]])
    pts[:, 2] = f.surface(pts[:, 0], pts[:, 1])
    xp, _ = cam.project(pts)
    back = planar.lift(planar.map_to_plane(c.c, xp)[0], frame, planar.PlaneSurface(frame))
    assert np.max(np.abs(back - pts)) < 1e-9


def test_lifting_onto_a_curved_slope_model():
    """Points on z = plane + bump: their orthogonal projections onto the plane lifted back onto
    the surface model (a height grid, cubic) return the points."""
    f = rig.course_field()
    bump = lambda x, y: f.surface(x, y) + 0.4 * np.sin(np.asarray(x) / 6.0) * np.cos(np.asarray(y) / 8.0)
    xg, yg = np.linspace(-5, 65, 141), np.linspace(-12, 12, 49)
    grid = planar.HeightGrid(xg, yg, bump(xg[:, None], yg[None, :]))
    frame = planar.PlaneFrame.fit(f.XYZ)
    rng = np.random.default_rng(0)
    P = np.stack([rng.uniform(5, 55, 30), rng.uniform(-6, 6, 30), np.zeros(30)], axis=1)
    P[:, 2] = bump(P[:, 0], P[:, 1])
    uv = frame.to_plane(P)[:, :2]
    assert np.max(np.abs(planar.lift(uv, frame, bump) - P)) < 1e-9
    assert np.max(np.abs(planar.lift(uv, frame, grid) - P)) < 2e-3       # the interpolated grid
    outside = planar.lift(np.array([[500.0, 0.0]]), frame, grid)
    assert np.all(np.isnan(outside))


def test_one_calibrated_camera_and_the_surface(slope):
    f, stripes, cam = slope
    bump = lambda x, y: f.surface(x, y) + 0.5 * np.sin(np.asarray(x) / 5.0)
    P = np.array([[10.0, 1.0, 0.0], [20.0, -2.0, 0.0], [33.0, 2.0, 0.0]])
    P[:, 2] = bump(P[:, 0], P[:, 1])
    xy, _ = cam.project(P[None])
    s = planar.intersect_surface(np.broadcast_to(cam.dlt()[0], (3, 11)), xy[0], bump)
    assert np.max(np.abs(s - P)) < 1e-9


def test_degenerate_planar_calibration():
    uv = np.stack([np.linspace(0, 5, 6), 2 * np.linspace(0, 5, 6)], axis=1)[None]    # collinear
    xy = np.random.default_rng(1).uniform(0, 500, (1, 6, 2))
    assert planar.calibrate_planar(uv, xy).status[0] == "degenerate"
    assert planar.calibrate_planar(uv[:, :3], xy[:, :3]).status[0] == "too_few_points"
    with pytest.raises(ValueError, match="line"):
        planar.PlaneFrame.fit(np.outer(np.arange(5.0), [1, 1, 1]))


def test_one_camera_recording_on_the_slope():
    """Skis on the snow of the 27 deg course, the carpet stripes as control points, one camera
    40 m to the side and 20 m up, following: noise-free exact; with 0.5 image units of noise the
    RMS error stays within three times the first-order precision noise * distance / f / sin(e)
    (e the elevation of the line of sight over the snow across the slope)."""
    from analysis.dlt.observations import Observations
    course = rig.course_field()
    keep = [i for i, n in enumerate(course.ids) if n.startswith("S")]
    stripes = rig.Field([course.ids[i] for i in keep], course.XYZ[keep], course.slope_deg)
    skis = {"tip": (0.9, 0.1, 0.0), "tail": (-0.8, 0.1, 0.0)}            # on the snow
    spec = rig.CameraSpec("side", 90.0, 40.0, height=20.0, field_width=20.0)
    for noise in (0.0, 0.5):
        rec = rig.make_recording(stripes, cameras=[spec], n_frames=30, speed=15.0, x0=10.0, n_control=8,
                                 landmark_offsets=skis, noise_px=noise, seed=1)
        out = planar.PlanarReconstructor("side").reconstruct(Observations.from_recording(rec))
        ok = out["status"] == "ok"
        assert ok.mean() > 0.9 and not out["notes"]
        truth = np.array([rec.landmark_XYZ[f, rec.landmark_ids.index(i)] for f, i in zip(out["frame"][ok], out["id"][ok])])
        got = np.stack([out["X"][ok], out["Y"][ok], out["Z"][ok]], axis=1)
        rms = np.sqrt(np.mean(np.sum((got - truth) ** 2, axis=1)))
        if noise == 0.0:
            assert np.max(np.abs(got - truth)) < 1e-8
        else:
            cam = rec.cameras["side"]
            dist = np.linalg.norm(cam.centre - truth.mean(axis=0), axis=1).mean()
            elev = np.arctan2(spec.height, spec.distance)
            sigma = noise * dist / cam.fx.mean() / np.sin(elev)
            assert rms < 3 * sigma, (rms, sigma)
    with pytest.raises(ValueError, match="not in the recording"):
        planar.PlanarReconstructor("nope").reconstruct(Observations.from_recording(rec))
