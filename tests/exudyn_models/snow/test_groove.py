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
    with pytest.raises(ValueError, match="cell"):
        SnowGroove(HypoplasticSnow(6.25e6), cell=0.01, tile=4).set_arrays(g.get_arrays())
    with pytest.raises(ValueError, match="has no memory"):
        SnowGroove(ElasticSnow(6.25e6))


def test_the_commit_writes_the_penetration_above_each_node():
    from exudyn_models.dynamics import DrivenSki
    from exudyn_models.ski import preset
    ski = DrivenSki(preset("A"), HypoplasticSnow(6.25e6), speed=0.0, edge_angle=math.radians(15.0), elements=8)
    ski.settle(700.0)                                   # commits the groove of the settled ski
    X, Y, state = ski.groove.pressed_nodes()
    assert X.size > 200
    # reference: the running surface at 4001 stations; for each node its lateral coordinate on the
    # cross-section through the station nearest to it, and e = e0 - t y there (Eq. 5.7)
    f = ski.flex
    x = np.linspace(f.ski.x_tail, f.ski.x_shovel, 4001)
    maps = f.point_maps(x)
    q, _ = ski.ski_coordinates()
    u = maps.evaluate(q)
    n = u[:, 6:9] / np.linalg.norm(u[:, 6:9], axis=1)[:, None]
    c = f.ski.interpolate("camber", x)
    e0, t = -u[:, 2] / n[:, 2] - c, u[:, 5] / n[:, 2]
    base = (u[:, 0:3] + c[:, None] * n)[:, 0:2]
    lat = u[:, 3:5]
    w = f.ski.interpolate("half_width", x)
    de0 = np.abs(np.gradient(e0, x)) + w * np.abs(np.gradient(t, x))       # |de/dx| anywhere on |y| <= w
    dde0 = np.abs(np.gradient(np.gradient(e0, x), x)) + w * np.abs(np.gradient(np.gradient(t, x), x))
    pick = np.random.default_rng(1).choice(X.size, 200, replace=False)
    for k in pick:
        rel = np.array([X[k], Y[k]]) - base
        y = np.einsum("ni,ni->n", rel, lat) / np.einsum("ni,ni->n", lat, lat)
        along = np.linalg.norm(rel - y[:, None] * lat, axis=1)
        s_ = np.argmin(along)
        e_node = e0[s_] - t[s_] * y[s_]
        # the commit uses the station of the sample that hit the node: up to half a cell (5 mm)
        # plus half a station spacing (2.5 mm) away along the ski; across the ski it is exact.
        # Taylor's bound over that distance d: |e'| d + |e''| d^2 / 2 (the second term matters
        # where the penetration peaks, under the boot)
        d = 7.5e-3
        assert state.e_max[k] == pytest.approx(e_node, abs=de0[s_] * d + 0.5 * dde0[s_] * d ** 2 + 1e-7)
