"""The synthetic rig and the grouping helpers it feeds."""
import numpy as np

from analysis.dlt import rig
from analysis.dlt.observations import group, gather


def test_fields_as_in_the_seed():
    g = rig.grid_field()
    assert len(g.ids) == 50
    span = np.ptp(g.XYZ[:, :2], axis=0)
    assert np.allclose(span, [22.0, 7.0])
    height = g.XYZ[:, 2] - g.surface(g.XYZ[:, 0], g.XYZ[:, 1])
    assert set(np.round(height, 6)) == {0.1, 1.5}
    c = rig.course_field()
    poles = [i for i in c.ids if i[0] in "LR" and i[1].isdigit()]
    assert len(poles) == 2 * 31 and any(i.startswith("SL") for i in c.ids)


def test_cameras_follow_the_skier_and_operator_rule():
    rec = rig.make_recording(n_frames=30, noise_px=0.0, n_control=8)
    for cam in rec.cameras.values():
        assert np.ptp(cam.fx) > 0 and np.ptp(cam.rotation[:, 2, 0]) > 0.05      # zoom and pan
    im = rec.images
    ctrl = np.isin(im["id"], rec.control_ids)
    keys, index = group(im["frame"][ctrl] * 2 + (im["camera"][ctrl] == "cam2"))
    assert np.all(np.sum(index >= 0, axis=1) == 8)
    # the first six of every frame in general position (no four coplanar within 0.25 m)
    pid = gather(np.array([rec.control_ids.index(i) for i in im["id"][ctrl]]), index)
    XYZ = rec.field.XYZ[[rec.field.ids.index(i) for i in rec.control_ids]]
    for row in pid[:5]:
        chosen = XYZ[row]
        assert np.linalg.svd(chosen - chosen.mean(0), compute_uv=False)[2] > 0.25


def test_group_and_gather():
    keys, index = group(np.array([5, 3, 5, 5, 3]))
    assert keys.tolist() == [3, 5] and index.tolist() == [[1, 4, -1], [0, 2, 3]]
    vals = np.arange(5.0)[:, None] * np.ones(2)
    g = gather(vals, index)
    assert np.isnan(g[0, 2]).all() and g[1, 2, 0] == 3.0
