"""snow/groove.py: the snow's memory on a grid fixed to the snow.

References: bilinear interpolation is exact for fields linear in X and Y; the
law's own updated_state at single points; save/restore must give the same
arrays; the foundation's commit must write, at every node it touches, the
penetration the running surface has above that node (computed here by brute
force: the nearest of many points on the surface).
"""
import math

import numpy as np
import pytest

from exudyn_models.snow import ElasticSnow, HypoplasticSnow, SnowGroove


def test_reading_is_bilinear_and_writing_uses_the_law():
    law = HypoplasticSnow(6.25e6)
    g = SnowGroove(law, cell=0.01, tile=8)
    i, j = np.meshgrid(np.arange(-30, 31), np.arange(-12, 13), indexing="ij")
    e = 0.01 + 0.01 * i * 0.01 - 0.02 * j * 0.01            # a plane of penetrations, > 0 here
    g.update(i.ravel(), j.ravel(), e.ravel())
    assert g.n_slots - 1 == len({(a // 8, b // 8) for a, b in zip(i.ravel(), j.ravel())})
    rng = np.random.default_rng(0)
    X, Y = rng.uniform(-0.29, 0.29, 200), rng.uniform(-0.11, 0.11, 200)
    s = g.sample(X, Y)
    assert np.allclose(s.e_max, 0.01 + 0.01 * X - 0.02 * Y, rtol=0, atol=1e-15)
    assert np.allclose(s.p_max, law.virgin.pressure(s.e_max)[0], rtol=1e-12)      # linear virgin law
    # a shallower penetration leaves the memory; a deeper one replaces it (the law's rule)
    g.update([0, 1], [0, 0], [0.001, 0.0101])
    node = g.node_state([0, 1], [0, 0])
    assert node.e_max[0] == pytest.approx(0.01) and node.e_max[1] == pytest.approx(0.0101)
    # untouched snow is undisturbed
    far = g.sample(np.array([5.0]), np.array([5.0]))
    assert far.e_max[0] == 0.0 and far.p_max[0] == 0.0


def test_save_and_restore_give_the_same_memory():
    g = SnowGroove(HypoplasticSnow(6.25e6), cell=0.02, tile=4)
    g.update(np.arange(-9, 9), np.arange(-9, 9) * 2, np.linspace(0.001, 0.01, 18))
    h = SnowGroove(HypoplasticSnow(6.25e6), cell=0.02, tile=4)
    h.set_arrays(g.get_arrays())
    X, Y = np.linspace(-0.2, 0.2, 77), np.linspace(-0.4, 0.3, 77)
    assert np.array_equal(g.sample(X, Y).e_max, h.sample(X, Y).e_max)
    assert np.array_equal(g.get_arrays()["groove_data"], h.get_arrays()["groove_data"])
    # tiles created out of their sorted order come back in the order they were made
    g.update([40], [0], [0.004])
    g.update([-80], [0], [0.005])
    assert [tuple(k) for k in g.get_arrays()["groove_keys"][-2:]] == [(10.0, 0.0), (-20.0, 0.0)]
    h.set_arrays(g.get_arrays())
    for key, value in g.get_arrays().items():
        assert np.array_equal(value, h.get_arrays()[key]), key
    with pytest.raises(ValueError, match="cell"):
        SnowGroove(HypoplasticSnow(6.25e6), cell=0.01, tile=4).set_arrays(g.get_arrays())
    with pytest.raises(ValueError, match="has no memory"):
        SnowGroove(ElasticSnow(6.25e6))


def test_a_rollback_returns_to_the_checkpoint_bit_for_bit():
    law = HypoplasticSnow(6.25e6)
    g = SnowGroove(law, cell=0.02, tile=4)
    with pytest.raises(RuntimeError, match="no checkpoint"):
        g.rollback()
    g.update(np.arange(-9, 9), np.arange(-9, 9) * 2, np.linspace(0.001, 0.01, 18))
    g.checkpoint()
    before = {k: v.copy() for k, v in g.get_arrays().items()}
    reference = SnowGroove(law, cell=0.02, tile=4)
    reference.set_arrays(before)
    # writes into tiles that exist (deeper: they change) and into new tiles on both sides
    for i, j, e in (([0, 1, 5], [0, 2, 10], [0.02, 0.03, 0.04]), ([60], [-30], [0.005]), ([-70], [3], [0.006])):
        g.update(i, j, e)
    assert not np.array_equal(g.get_arrays()["groove_data"][:before["groove_data"].shape[0]],
                              before["groove_data"])
    g.rollback()
    for key, value in before.items():
        assert np.array_equal(g.get_arrays()[key], value), key
    X, Y = np.linspace(-1.5, 1.3, 301), np.linspace(-0.7, 0.4, 301)
    assert np.array_equal(g.sample(X, Y).e_max, reference.sample(X, Y).e_max)
    # and it continues as the groove saved at the checkpoint does: new tiles in the same order
    for h in (g, reference):
        h.update([60, -70, 3], [-30, 3, 4], [0.005, 0.006, 0.03])
    for key, value in reference.get_arrays().items():
        assert np.array_equal(g.get_arrays()[key], value), key
    # a second rollback to the same checkpoint works as well; a restore forgets the checkpoint
    g.rollback()
    assert np.array_equal(g.get_arrays()["groove_keys"], before["groove_keys"])
    g.set_arrays(before)
    with pytest.raises(RuntimeError, match="no checkpoint"):
        g.rollback()


def settled_groove():
    """A driven ski settled at 700 N on hypoplastic snow (which commits its groove) and a brute-force
    reference of its running surface: for points (m, 2) on the snow, the nearest of 20001 cross-sections
    (its index, the point's lateral coordinate on it, e = e0 - t y there, Eq. 5.7), |de/dx| and |d2e/dx2|
    anywhere on |y| <= w, and the stations' spacing."""
    from scipy.spatial import cKDTree

    from exudyn_models.dynamics import DrivenSki
    from exudyn_models.ski import preset
    ski = DrivenSki(preset("A"), HypoplasticSnow(6.25e6), speed=0.0, edge_angle=math.radians(15.0), elements=8)
    ski.settle(700.0)
    f = ski.flex
    x = np.linspace(f.ski.x_tail, f.ski.x_shovel, 20001)
    maps = f.point_maps(x)
    q, _ = ski.ski_coordinates()
    u = maps.evaluate(q)
    n = u[:, 6:9] / np.linalg.norm(u[:, 6:9], axis=1)[:, None]
    c = f.ski.interpolate("camber", x)
    e0, t = -u[:, 2] / n[:, 2] - c, u[:, 5] / n[:, 2]
    base = (u[:, 0:3] + c[:, None] * n)[:, 0:2]
    lat = u[:, 3:5]
    w = f.ski.interpolate("half_width", x)
    de = np.abs(np.gradient(e0, x)) + w * np.abs(np.gradient(t, x))
    dde = np.abs(np.gradient(np.gradient(e0, x), x)) + w * np.abs(np.gradient(np.gradient(t, x), x))
    tree = cKDTree(base)

    def nearest(points):
        _, idx = tree.query(points, k=16)
        rel = points[:, None, :] - base[idx]
        la = lat[idx]
        y = np.einsum("nki,nki->nk", rel, la) / np.einsum("nki,nki->nk", la, la)
        along = np.linalg.norm(rel - y[..., None] * la, axis=2)
        k = np.argmin(along, axis=1)
        rows = np.arange(len(points))
        s_, ys = idx[rows, k], y[rows, k]
        return s_, ys, e0[s_] - t[s_] * ys

    return ski, nearest, de, dde, w, x[1] - x[0]


@pytest.fixture(scope="module")
def settled():
    return settled_groove()


def test_the_commit_writes_the_penetration_above_each_node(settled):
    ski, nearest, de, dde, w, spacing = settled
    X, Y, state = ski.groove.pressed_nodes()
    assert X.size > 2000
    h = ski.groove.cell
    s_, _, e_node = nearest(np.stack([X, Y], axis=1))
    err = np.abs(state.e_max - e_node)

    def within(d):
        # Taylor's bound over the distance d along the ski: |e'| d + |e''| d^2 / 2 (the second term
        # matters where the penetration peaks, under the boot); across the ski the commit is exact
        d = d + 0.5 * spacing                      # the reference's own nearest station
        return err <= de[s_] * d + 0.5 * dde[s_] * d ** 2 + 1e-9

    # every node: the commit interpolates e0 and t along the ski from a station whose sample rounded
    # to the node, at most h / sqrt(2) from it along the ski, so within the error of taking that
    # station's values there
    assert within(0.75 * h).all()
    # and the interpolation to the node makes nearly all of them as close as a quarter cell would
    # (the first station's values, as the commit took before: 98.1 %; the nearest station's: 99.8 %)
    assert within(0.25 * h).mean() >= 0.995


def test_the_commit_misses_no_node_under_the_running_surface(settled):
    ski, nearest, de, _, w, _ = settled
    X, Y, _ = ski.groove.pressed_nodes()
    h = ski.groove.cell
    I = np.arange(np.floor(X.min() / h) - 5, np.ceil(X.max() / h) + 6)
    J = np.arange(np.floor(Y.min() / h) - 5, np.ceil(Y.max() / h) + 6)
    GI, GJ = np.meshgrid(I, J, indexing="ij")
    s_, y, e = nearest(np.stack([GI.ravel() * h, GJ.ravel() * h], axis=1))
    under = (np.abs(y) <= w[s_] - h) & (e > de[s_] * h)        # a cell inside the edge and the contact
    assert under.sum() > 2000
    written = set(zip(np.rint(X / h).astype(int).tolist(), np.rint(Y / h).astype(int).tolist()))
    missed = [(i, j) for i, j in zip(GI.ravel()[under].astype(int).tolist(), GJ.ravel()[under].astype(int).tolist())
              if (i, j) not in written]
    assert missed == []


def test_the_commit_writes_the_same_by_raster_and_by_sort(monkeypatch, settled):
    import exudyn_models.foundation.foundation as foundation
    ski = settled[0]
    q, _ = ski.ski_coordinates()
    t = float(ski.mbs.systemData.GetTime())
    grooves = []
    for cells_per_sample in (foundation.RASTER_CELLS_PER_SAMPLE, -1e12):     # the raster; the sort
        monkeypatch.setattr(foundation, "RASTER_CELLS_PER_SAMPLE", cells_per_sample)
        g = ski.groove.copy()
        g.clear()
        ski.foundation.groove = g
        ski.foundation.commit_groove(q, t)
        grooves.append(g.get_arrays())
    ski.foundation.groove = ski.groove
    assert grooves[0]["groove_data"].size > 0
    for key in grooves[0]:
        assert np.array_equal(grooves[0][key], grooves[1][key]), key
