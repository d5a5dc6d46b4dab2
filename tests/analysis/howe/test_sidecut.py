"""Howe's radii against the seed's Tab. 4.1, 4.2 and 5.3 (r_hard), cell by cell.

A printed value v with n decimals stands for [v - h, v + h], h = half a unit of
its last digit; a computed value "agrees to table precision" when it rounds into
that interval.  Where inputs are themselves rounded, the check uses the interval
of the result over the inputs' intervals (stated per test).
"""
import math

import numpy as np
import pytest

from analysis.howe import (depth_difference, edge_offset, penetration_from_turn_radius,
                            sidecut_depth, ski_radius, turn_radius_hard, turn_radius_soft,
                            turn_radius_soft_snow_depth)
from analysis.seed_tables import cell_id, seed_table

TAB_4_1 = {row["ski"]: row for row in seed_table("4.1")}
TAB_4_2 = {row["ski"]: row for row in seed_table("4.2")}


def _sidecut_m(row):
    return float(sidecut_depth(row["S_mm"], row["M_mm"], row["H_mm"])) * 1e-3


# -- Tab. 4.1: T by Eq. 4.6, r_S = K^2 / (8 T) ------------------------------------
@pytest.mark.parametrize("ski", ["V", "B", "A", "H"])
def test_tab_4_1_sidecut_T_from_widths(ski):
    row = TAB_4_1[ski]
    T_mm = _sidecut_m(row) * 1e3                    # 10.25, 20.75, 11.75, 21.00 mm
    assert abs(T_mm - row["T_mm"]) <= 0.5 + 1e-9, (ski, T_mm, row["T_mm"])


@pytest.mark.parametrize("ski", ["V", "B", "A", "H"])
def test_tab_4_1_ski_radius_from_unrounded_T(ski):
    """r_S is reproduced to 0.05 m from the unrounded T (39.51, 18.87, 36.02, 15.24 m);
    from the printed, rounded T it is not (V: 1.8^2/(8*0.010) = 40.5 m)."""
    row = TAB_4_1[ski]
    r_S = float(ski_radius(row["K_m"], _sidecut_m(row)))
    assert abs(r_S - row["r_S_m"]) <= 0.05 + 1e-9, (ski, r_S)


def test_tab_4_1_radius_needs_unrounded_T():
    row = TAB_4_1["V"]
    assert abs(float(ski_radius(row["K_m"], row["T_mm"] * 1e-3)) - row["r_S_m"]) > 0.5


# -- Tab. 4.2: r_H = r_S cos(18 deg) -----------------------------------------------
def _r_H(ski, angle_deg=18.0):
    row = TAB_4_1[ski]
    return float(turn_radius_hard(ski_radius(row["K_m"], _sidecut_m(row)), math.radians(angle_deg)))


@pytest.mark.parametrize("ski", ["V", "B", "H"])
def test_tab_4_2_howe_radius_at_18_deg(ski):
    """V 37.578 -> 37.6, B 17.949 -> 17.9, H 14.492 -> 14.5 m: agree to table precision."""
    assert abs(_r_H(ski) - TAB_4_2[ski]["r_H_m"]) <= 0.05, (ski, _r_H(ski))


def test_tab_4_2_ski_A_misses_the_rounding_by_a_hair():
    """Finding: for ski A, r_S cos(18 deg) = 36.017 * 0.95106 = 34.254 m, which rounds to
    34.3, not the printed 34.2 (0.054 m off, half a unit is 0.05).  The printed 34.2
    follows from the *rounded* r_S = 36.0 (34.238), but that rule breaks ski B
    (18.9 cos 18 = 17.975 -> 18.0, printed 17.9).  An edge angle in [18.022, 18.132] deg
    would reproduce all four cells."""
    computed = _r_H("A")
    assert computed == pytest.approx(34.254, abs=5e-4)
    assert abs(computed - TAB_4_2["A"]["r_H_m"]) > 0.05
    assert round(TAB_4_1["A"]["r_S_m"] * math.cos(math.radians(18)), 1) == TAB_4_2["A"]["r_H_m"]
    assert round(TAB_4_1["B"]["r_S_m"] * math.cos(math.radians(18)), 1) != TAB_4_2["B"]["r_H_m"]
    for ski in "VBAH":
        for angle in (18.023, 18.131):
            assert abs(_r_H(ski, angle) - TAB_4_2[ski]["r_H_m"]) <= 0.05, (ski, angle)


# -- Tab. 5.3, r_hard = R cos(phi) with R of Tab. 5.1 and phi of Tab. 5.2 -------------
TAB_5_1 = {row["ski"]: row for row in seed_table("5.1")}
PHI = {cell_id(row): row["phi_deg"] for row in seed_table("5.2")}
R_HARD = {cell_id(row): row["r_hard_m"] for row in seed_table("5.3")}


def _r_hard(cell, R=None):
    R = TAB_5_1[cell[0]]["R_m"] if R is None else R
    return float(turn_radius_hard(R, math.radians(PHI[cell])))


def test_tab_5_3_r_hard_within_1_cm_in_11_of_12_cells():
    """Cell by cell |R cos(phi) - r_hard| [m] (R = 15.8 / 20.9 m, phi of Tab. 5.2):
    A/9: 0.0024 0.0069 0.0010; A/10: 0.0041 0.0066 0.0063;
    B/9: 0.0075 0.0081 0.0045; B/10: 0.0098 0.0054 0.0261.
    All within 0.01 m except B/10/135 (9.576 computed, 9.55 printed)."""
    misses = {cell: _r_hard(cell) - R_HARD[cell] for cell in R_HARD if abs(_r_hard(cell) - R_HARD[cell]) > 0.01}
    assert set(misses) == {"B/10/135"}, misses
    assert misses["B/10/135"] == pytest.approx(0.026, abs=1e-3)


def test_tab_5_3_r_hard_was_computed_with_slightly_smaller_R():
    """Finding: every computed value exceeds the printed one (by 1-10 mm), so the R used
    was below the printed 15.8 / 20.9 m.  The cells (phi and r_hard each +- half a unit)
    admit R_A in [15.7912, 15.7987] m (all 6 cells) and R_B in [20.8868, 20.8956] m
    (5 cells; B/10/135 needs [20.829, 20.858])."""
    assert all(_r_hard(cell) > R_HARD[cell] for cell in R_HARD)

    def admissible(cell):
        phi, r = math.radians(PHI[cell]), R_HARD[cell]
        half = math.radians(0.005)
        return (r - 0.005) / math.cos(phi - half), (r + 0.005) / math.cos(phi + half)

    for ski, (lo, hi) in {"A": (15.7912, 15.7987), "B": (20.8868, 20.8956)}.items():
        cells = [c for c in R_HARD if c[0] == ski and c != "B/10/135"]
        common = (max(admissible(c)[0] for c in cells), min(admissible(c)[1] for c in cells))
        assert common == pytest.approx((lo, hi), abs=1e-4), (ski, common)
        assert not lo <= TAB_5_1[ski]["R_m"] <= hi      # the printed R is outside
    lo, hi = admissible("B/10/135")
    assert hi < 20.8868


def test_tab_5_3_model_radius_is_tab_5_2s():
    r52 = {cell_id(row): row["r_m"] for row in seed_table("5.2")}
    r53 = {cell_id(row): row["r_m"] for row in seed_table("5.3")}
    assert r52 == r53


def test_tab_5_3_r_soft_implies_penetration_growing_with_edge_angle():
    """Eq. 5.4 solved for e with R, D of Tab. 5.1 and phi of Tab. 5.2 gives the penetration
    difference behind each r_soft (mm): A/9: 11.2 18.7 29.2, A/10: 17.6 34.9 51.4,
    B/9: 7.3 13.1 20.5, B/10: 10.1 18.8 32.3.  Positive and rising with beta."""
    rows = seed_table("5.3")
    for ski in "AB":
        D = TAB_5_1[ski]["D_mm"] * 1e-3
        for v in (9, 10):
            cells = [r for r in rows if r["ski"] == ski and r["speed_m_s"] == v]
            e = [float(penetration_from_turn_radius(TAB_5_1[ski]["R_m"], D, r["r_soft_m"],
                                                    math.radians(PHI[cell_id(r)]))) for r in cells]
            assert all(x > 0 for x in e) and e == sorted(e), (ski, v, e)
            # and Eq. 5.4 with that e returns r_soft
            for r, x in zip(cells, e):
                back = turn_radius_soft(TAB_5_1[ski]["R_m"], D, x, math.radians(PHI[cell_id(r)]))
                assert back == pytest.approx(r["r_soft_m"], rel=1e-12)


# -- the formulas themselves ---------------------------------------------------------
def test_soft_snow_radius_chapter_4_equals_chapter_5_with_d_equal_e_cos_phi():
    """Eq. 4.9 (d normal to the snow surface) and Eq. 5.4 (e normal to the running
    surface) are one formula with d = e cos(phi)."""
    K, D = 1.6, 0.0205
    for phi in np.radians([5, 18, 45, 70]):
        for e in (0.0, 0.004, 0.02):
            r4 = turn_radius_soft_snow_depth(K, D, e * np.cos(phi), phi)
            r5 = turn_radius_soft(ski_radius(K, D), D, e, phi)
            assert r4 == pytest.approx(r5, rel=1e-12)


def test_zero_penetration_gives_howes_hard_radius():
    R, D = 15.8, 0.0205
    for phi in np.radians([0, 30, 60]):
        assert turn_radius_soft(R, D, 0.0, phi) == pytest.approx(turn_radius_hard(R, phi), rel=1e-15)


def test_chapter_4_penetration_claim():
    """Sec. 4.5.1: 10 mm penetration on a 10 mm sidecut at 18 deg 'reduces the radius by
    23 %'.  Eq. 4.9 (d = 10 mm normal to the snow) gives 23.6 %, Eq. 5.4 (e = 10 mm
    normal to the running surface) 22.7 %: the printed 23 % is the latter rounded (or
    the former truncated)."""
    K, T, theta = 1.8, 0.010, math.radians(18)
    hard = turn_radius_hard(ski_radius(K, T), theta)
    by_4_9 = 1 - turn_radius_soft_snow_depth(K, T, 0.010, theta) / hard
    by_5_4 = 1 - turn_radius_soft(ski_radius(K, T), T, 0.010, theta) / hard
    assert by_4_9 == pytest.approx(0.2360, abs=5e-4)
    assert by_5_4 == pytest.approx(0.2272, abs=5e-4)
    assert round(100 * by_5_4) == 23 and math.floor(100 * by_4_9) == 23


def test_edge_offset_and_exact_ski_radius_geometry():
    """b of Eq. 4.7 and the un-neglected circle: the circle through (+-L/2, D) touching the
    waist has radius (L^2/4 + D^2)/(2 D), and K^2/(8 b) is Eq. 4.9."""
    L, D = 1.6, 0.02
    R = ski_radius(L, D, exact=True)
    assert (L / 2) ** 2 + (D - R) ** 2 == pytest.approx(R ** 2, rel=1e-14)
    assert ski_radius(L, D) < R
    theta, d = 0.5, 0.01
    assert edge_offset(D, d, theta) == pytest.approx(D / math.cos(theta) + d * math.tan(theta))
    assert turn_radius_soft_snow_depth(L, D, d, theta) == pytest.approx(L ** 2 / (8 * edge_offset(D, d, theta)))


def test_depth_difference_eq_4_8():
    assert depth_difference(0.002, 0.010, 0.004) == pytest.approx(0.007)
    assert depth_difference(0.005, 0.005, 0.005) == 0.0


@pytest.mark.parametrize("call, words", [
    (lambda: turn_radius_hard(15.8, 24.0), "radians"),
    (lambda: turn_radius_hard(-1.0, 0.3), "ski_radius must be > 0"),
    (lambda: ski_radius(1.6, 0.0), "sidecut must be > 0"),
    (lambda: turn_radius_soft(15.8, 0.02, float("nan"), 0.3), None),
    (lambda: sidecut_depth(0.1, float("nan"), 0.1), "waist_width must be finite"),
])
def test_bad_input_names_the_parameter(call, words):
    with pytest.raises(ValueError) as info:
        call()
    if words:
        assert words in str(info.value)
