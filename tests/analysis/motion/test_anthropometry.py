"""Hanavan solids against closed forms, and the example skier against Dempster's mass fractions."""
import math

import numpy as np
import pytest

from analysis.cases import write_table
from analysis.motion.anthropometry import (EXAMPLE_MEASURES, Anthropometry, Part, composite, ellipsoid,
                                           elliptic_cylinder, frustum, sphere)


def test_frustum_reduces_to_cylinder_and_cone():
    rho, h, R = 1000.0, 0.4, 0.05
    cyl = frustum(h, R, R, rho)
    m = rho * math.pi * R ** 2 * h
    assert cyl.mass == pytest.approx(m) and cyl.w == pytest.approx(-h / 2)
    assert cyl.inertia == pytest.approx(m * (3 * R ** 2 + h ** 2) / 12)
    cone = frustum(h, R, 0.0, rho)                     # base at the top, apex at the bottom
    mc = rho * math.pi * R ** 2 * h / 3
    assert cone.mass == pytest.approx(mc)
    assert cone.w == pytest.approx(-h / 4)             # COM a quarter of the height from the base
    assert cone.inertia == pytest.approx(mc * (3 * R ** 2 / 20 + 3 * h ** 2 / 80))


def test_frustum_equals_big_cone_minus_small_cone():
    rho, h, R1, R2 = 1050.0, 0.42, 0.09, 0.06
    H = h * R1 / (R1 - R2)                            # height of the full cone
    big, small = frustum(H, R1, 0.0, rho), frustum(H - h, R2, 0.0, rho).moved(dw=-h)
    m = big.mass - small.mass
    w = (big.mass * big.w - small.mass * small.w) / m
    inertia = big.inertia + big.mass * (big.w - w) ** 2 - small.inertia - small.mass * (small.w - w) ** 2
    f = frustum(h, R1, R2, rho)
    assert f.mass == pytest.approx(m) and f.w == pytest.approx(w) and f.inertia == pytest.approx(inertia)


def test_other_solids():
    e = ellipsoid(0.28, 0.09, 1110.0)
    m = 1110.0 * 4 / 3 * math.pi * 0.09 ** 2 * 0.14
    assert e.mass == pytest.approx(m) and e.inertia == pytest.approx(m * (0.09 ** 2 + 0.14 ** 2) / 5)
    s = sphere(0.04, 1160.0)
    assert s.inertia == pytest.approx(0.4 * s.mass * 0.04 ** 2)
    c = elliptic_cylinder(0.3, 0.32, 0.22, 1030.0)
    assert c.mass == pytest.approx(1030.0 * math.pi * 0.16 * 0.11 * 0.3)
    assert c.inertia == pytest.approx(c.mass * (0.11 ** 2 / 4 + 0.3 ** 2 / 12))


def test_composite_is_the_parallel_axis_theorem():
    a, b = Part(2.0, 0.0, 0.0, 0.1), Part(1.0, 0.3, -0.4, 0.05)
    c = composite([a, b])
    assert c.mass == 3.0 and c.u == pytest.approx(0.1) and c.w == pytest.approx(-0.4 / 3)
    direct = sum(p.inertia + p.mass * ((p.u - c.u) ** 2 + (p.w - c.w) ** 2) for p in (a, b))
    assert c.inertia == pytest.approx(direct)


def test_example_skier_mass_fractions_are_dempsters():
    """Body segment masses of the example within 35 % of Dempster's fractions of 75 kg (one side)."""
    dempster = {"head": 0.081, "thigh": 0.100, "shank": 0.0465, "foot": 0.0145, "upper_arm": 0.028,
                "forearm": 0.016, "hand": 0.006, "trunk": 0.497}
    parts = Anthropometry(EXAMPLE_MEASURES).body_parts()
    total = parts["head"].mass + parts["upper_trunk"].mass + parts["lower_trunk"].mass + 2 * sum(
        parts[k].mass for k in ("upper_arm", "forearm", "hand", "thigh", "shank", "foot"))
    assert total == pytest.approx(75.0)                # scaled to body_mass
    for seg, frac in dempster.items():
        m = parts["upper_trunk"].mass + parts["lower_trunk"].mass if seg == "trunk" else parts[seg].mass
        assert abs(m / 75.0 / frac - 1) < 0.35, seg


def test_skier_model_totals():
    a = Anthropometry(EXAMPLE_MEASURES)
    model = a.skier()
    equipment = 2 * (2.0 + 4.0 + 0.25)
    assert model.total_mass == pytest.approx(75.0 + equipment)
    assert model.segment("shank").length == pytest.approx(0.42)


def test_bad_measurements_are_named(tmp_path):
    bad = {k: dict(v) for k, v in EXAMPLE_MEASURES.items()}
    bad["thigh"]["length"] = 0.0
    with pytest.raises(ValueError, match="segment 'thigh' has zero length"):
        Anthropometry(bad)
    del bad["thigh"]["length"]
    with pytest.raises(ValueError, match="segment 'thigh' needs the measure 'length'"):
        Anthropometry(bad)
    rows = [(s, m, v) for s, d in EXAMPLE_MEASURES.items() for m, v in d.items()]
    rows[0] = ("head", "length", 0.0)
    path = write_table(tmp_path / "anthro.csv", {"segment": [r[0] for r in rows], "measure": [r[1] for r in rows],
                                                 "value": [r[2] for r in rows]})
    with pytest.raises(ValueError, match=r"anthro.csv, line 2, column 'value': segment 'head' has zero length"):
        Anthropometry.read(path)
