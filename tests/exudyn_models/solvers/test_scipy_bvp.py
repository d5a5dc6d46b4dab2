"""The Exudyn path against the independent scipy solution of the seed's BVP (Eq. 5.8/5.9).

The two share only the ski table and the snow constant: the scipy solver uses
linear beam theory and the seed's closed forms for f3 and m3, the Exudyn path a
geometrically exact ANCF beam and a Gauss-integrated foundation.  They must
agree where the seed's linear kinematics hold (a flat ski and moderate edge
angles).  At large edge angles the linear theory turns each cross-section
about the foot of its normal on the snow surface, not about the ski's axis;
the last test states how the two part there, and why.
"""
import math

import numpy as np
import pytest

from analysis.seed_tables import seed_table
from exudyn_models.beam import BootLoad, SkiSystem
from exudyn_models.ski import Ski, ski_A
from exudyn_models.snow import ElasticSnow
from exudyn_models.solvers import SeedBVP, solve_static

K = 6.25e6


def test_scipy_bvp_matches_hetenyi():
    # independent check of the scipy solver itself: free-free beam, central point load, Winkler foundation
    L, EI, w, P = 1.6, 250.0, 0.035, 700.0
    x = np.linspace(-L / 2, L / 2, 11)
    one = np.ones_like(x)
    ski = Ski(x=x, half_width=w * one, thickness=0.02 * one, camber=0 * one, EI=EI * one, GJ=300 * one,
              line_density=1e-9 * one)
    kl = K * 2 * w
    lam = (kl / (4 * EI)) ** 0.25
    lL = lam * L
    yc = P * lam / (2 * kl) * (np.cosh(lL) + np.cos(lL) + 2) / (np.sinh(lL) + np.sin(lL))
    sol = SeedBVP(ski, ElasticSnow(K, two_sided=True), boot_half_length=0.0, dead_load=False, tol=1e-6).solve(P, 0.0)
    assert -np.interp(0.0, sol.x, sol.h) == pytest.approx(yc, rel=1e-3)


def tab_5_2_loads(ski):
    rows = [r for r in seed_table("5.2") if r["ski"] == ski]
    return [(r["Fz_N"], r["phi_deg"]) for r in rows]


@pytest.fixture(scope="module")
def both():
    ski = ski_A()
    return SkiSystem(ski, ElasticSnow(K), elements=32), SeedBVP(ski, ElasticSnow(K))


def compare(both, Fz, phi_deg):
    system, bvp = both
    b = bvp.solve(Fz, math.radians(phi_deg))
    e = solve_static(system, BootLoad(Fz), math.radians(phi_deg))
    x = b.x
    he = np.interp(x, e.x, e.deflection)
    pe = np.interp(x, e.running.x, e.running.edge_pressure())
    pb = b.running.edge_pressure()
    return {
        "deflection": np.abs(he - b.h).max() / np.abs(b.h).max(),
        "twist": np.abs(np.interp(x, e.x, e.twist) - b.phi).max() / max(math.radians(phi_deg), 1.0),
        "peak pressure": abs(e.running.max_pressure / b.running.max_pressure - 1),
        "edge pressure rms": np.sqrt(np.mean((pe - pb) ** 2)) / pb.max(),
        "Mx": abs(e.Mx - b.Mx) / max(b.Mx, 1.0),
        "contact": abs(e.running.contact_ratio - b.running.contact_ratio),
        "radius": None if phi_deg == 0 else e.running.turn_radius().radius / b.running.turn_radius().radius - 1,
    }


@pytest.mark.parametrize("Fz, phi_deg", [(737.17, 0.0)] + [c for c in tab_5_2_loads("A") if c[1] <= 45.5],
                         ids=lambda v: f"{v:g}")
def test_exudyn_and_seed_theory_agree_within_one_percent(both, Fz, phi_deg):
    d = compare(both, Fz, phi_deg)
    for key in ("deflection", "twist", "peak pressure", "edge pressure rms", "Mx"):
        assert d[key] < 0.01, (key, d[key])
    assert d["contact"] < 0.01


def test_at_large_edge_angles_the_seed_kinematics_part_from_the_exact_ones(both):
    # Tab. 5.2's A/10/90 load (phi = 64.16 deg): deflection, twist and edging torque still agree
    # within 1 %, but the exact model gives a smaller turn radius, because the linear theory moves
    # each cross-section's axis sideways when it twists (it turns about the snow-surface point
    # below it).  Suppressing the torsion (GJ x 1000) removes most of the gap.
    d = compare(both, 1692.0, 64.16)
    assert d["deflection"] < 0.01 and d["twist"] < 0.01 and d["Mx"] < 0.01
    assert d["radius"] < -0.03
    stiff = ski_A().scaled(GJ=1000.0)
    d_stiff = compare((SkiSystem(stiff, ElasticSnow(K), elements=32), SeedBVP(stiff, ElasticSnow(K))), 1692.0, 64.16)
    assert abs(d_stiff["radius"]) < abs(d["radius"]) / 3


def test_the_linear_theory_takes_any_law_linear_on_first_loading():
    from exudyn_models.beam import BOOT_HALF_LENGTH
    from exudyn_models.snow import HypoplasticSnow, NonlinearSnow, ScaledSnow

    ski = ski_A()
    assert SeedBVP(ski, HypoplasticSnow(K)).k == K                # first loading is p = k e (Eq. 5.6)
    assert SeedBVP(ski, ScaledSnow(ElasticSnow(K), 2.0)).k == 2 * K
    assert SeedBVP(ski, ElasticSnow(K)).a == BOOT_HALF_LENGTH       # the boot of Sec. 5.2
    with pytest.raises(ValueError, match="linear on first loading"):
        SeedBVP(ski, NonlinearSnow(2e4, K))
