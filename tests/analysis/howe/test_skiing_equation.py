"""The skiing equation (Eq. 5.12 = 4.12, 4.11) and the r_seq column of Tab. 5.3.

Finding on r_seq (Tab. 5.3), per ski, fitting the ski radius R to the r_seq cells
(each printed to 0.01 m, so reproduced when within 0.005 m):

    cell      r_seq   R reproducing the cell [m]   with R = 15.8 / 20.9
    A/9/45    15.58   [16.2926, 16.3014]           15.012
    A/9/90    13.72   [16.2902, 16.2987]           13.129
    A/9/135   11.33   [16.2869, 16.2957]           10.769
    A/10/45   14.68   [16.2917, 16.2995]           14.045
    A/10/90   12.16   [16.2947, 16.3021]           11.483
    A/10/135   9.44   [16.2909, 16.2988]            8.806
    B/9/45    21.30   [21.5507, 21.5602]           20.607
    B/9/90    19.68   [21.5494, 21.5585]           18.962
    B/9/135   17.06   [21.5541, 21.5636]           16.363
    B/10/45   20.85   [21.5552, 21.5642]           20.115
    B/10/90   18.12   [21.1170, 21.1255]           17.862
    B/10/135  15.61   [21.5543, 21.5633]           14.876

All six A cells hold for R_A in [16.2947, 16.2957] m; five B cells for R_B in
[21.5552, 21.5585] m; B/10/90 fits neither Tab. 5.1's 20.9 nor that range (with
R_B = 21.557 it is 18.63 m, 0.51 m above the printed 18.12).  Over Tab. 5.1's R the
factors are [1.03131, 1.03137] (A) and [1.03135, 1.03151] (B): one common factor
in [1.03135, 1.03137] reproduces all 11 cells.  R = 16.30 and 21.56 m (a factor
1.0316) reproduce them only to 0.01 m: 16.30 misses A/9/90, A/9/135, A/10/45,
A/10/135 by 0.006-0.010 m, 21.56 misses B/9/90 by 0.007 m.  Joint fits leave
alpha = 20.0 deg and g = 9.81 m/s^2 unchanged: only R differs.

A reading that explains this and Tab. 5.3's r_hard column together (see
test_howe.py): r_hard needs R_A in [15.7912, 15.7987], R_B in [20.8868, 20.8956];
R / sqrt(cos 20 deg) (factor 1.031588) maps these onto intervals that contain the
r_seq ranges above.  So r_seq is what Eq. 5.12 gives with R^2 cos(alpha) in
place of R^2 cos^2(alpha) in its last term, with the unrounded radii
R_A ~ 15.796 m, R_B ~ 20.8955 m that Tab. 5.1 prints as 15.8 and 20.9.
"""
import math

import numpy as np
import pytest
from scipy.optimize import brentq, least_squares

from analysis.howe import (G_SEED, NoCarvedTurnError, carving_speed_range, solve_skiing_equation,
                            solve_skiing_equation_angulation, turn_forces, sideslips)
from analysis.seed_tables import cell_id, seed_table

ALPHA = math.radians(20.0)
TAB_5_1 = {row["ski"]: row["R_m"] for row in seed_table("5.1")}
CELLS = {cell_id(row): row for row in seed_table("5.3")}
COS_FACTOR = 1.0 / math.sqrt(math.cos(ALPHA))      # 1.031588


def r_seq(cell, R):
    row = CELLS[cell]
    return solve_skiing_equation(row["speed_m_s"], R, ALPHA, math.radians(row["traverse_deg"])).require()


def reproducing_interval(cell):
    """The R for which r_seq rounds to the printed cell (monotone in R)."""
    target = CELLS[cell]["r_seq_m"]
    f = lambda R, off: r_seq(cell, R) - (target + off)
    return brentq(f, 12.0, 30.0, args=(-0.005,), xtol=1e-9), brentq(f, 12.0, 30.0, args=(0.005,), xtol=1e-9)


def test_r_seq_with_tab_5_1_radii_is_far_off():
    """With the printed R = 15.8 / 20.9 m every r_seq cell is missed by 0.26-0.73 m."""
    for cell, row in CELLS.items():
        miss = row["r_seq_m"] - r_seq(cell, TAB_5_1[cell[0]])
        assert 0.25 < miss < 0.75, (cell, miss)


def test_r_seq_reproduced_with_one_R_per_ski_except_B_10_90():
    intervals = {cell: reproducing_interval(cell) for cell in CELLS}
    expected = {"A": (16.2947, 16.2957), "B": (21.5552, 21.5585)}
    for ski, (lo, hi) in expected.items():
        cells = [c for c in CELLS if c[0] == ski and c != "B/10/90"]
        common = (max(intervals[c][0] for c in cells), min(intervals[c][1] for c in cells))
        assert common == pytest.approx((lo, hi), abs=1e-4), (ski, common)
    lo, hi = intervals["B/10/90"]
    assert (lo, hi) == pytest.approx((21.117, 21.1255), abs=1e-3)
    assert hi < expected["B"][0] and lo > TAB_5_1["B"]          # fits neither
    assert r_seq("B/10/90", 21.557) - CELLS["B/10/90"]["r_seq_m"] == pytest.approx(0.51, abs=0.005)


def test_r_seq_one_common_factor_over_tab_5_1():
    """Factors over Tab. 5.1's R: A in [1.03131, 1.03137], B in [1.03135, 1.03151]; the
    issue's 16.30 / 21.56 m (1.0316) reproduce the cells to 0.01 m but not to 0.005 m."""
    factors = {}
    for ski in "AB":
        cells = [c for c in CELLS if c[0] == ski and c != "B/10/90"]
        iv = [reproducing_interval(c) for c in cells]
        factors[ski] = (max(i[0] for i in iv) / TAB_5_1[ski], min(i[1] for i in iv) / TAB_5_1[ski])
        best = least_squares(lambda p: [r_seq(c, p[0]) - CELLS[c]["r_seq_m"] for c in cells], [TAB_5_1[ski]])
        assert np.max(np.abs(best.fun)) < 0.005
    assert factors["A"] == pytest.approx((1.03131, 1.03137), abs=1e-5)
    assert factors["B"] == pytest.approx((1.03135, 1.03151), abs=1e-5)
    assert max(factors["A"][0], factors["B"][0]) < min(factors["A"][1], factors["B"][1])
    for ski, R in {"A": 16.30, "B": 21.56}.items():
        cells = [c for c in CELLS if c[0] == ski and c != "B/10/90"]
        misses = {c: r_seq(c, R) - CELLS[c]["r_seq_m"] for c in cells}
        assert max(abs(m) for m in misses.values()) < 0.01
        off = {c for c, m in misses.items() if abs(m) > 0.005}
        assert off == ({"A/9/90", "A/9/135", "A/10/45", "A/10/135"} if ski == "A" else {"B/9/90"}), misses


def test_r_seq_matches_cos_alpha_last_term_with_the_r_hard_radii():
    """R ranges from the r_hard column (test_howe.py) times 1/sqrt(cos alpha) contain the
    r_seq ranges: a single hypothesis covers both columns (see module docstring)."""
    r_hard_ranges = {"A": (15.7912, 15.7987), "B": (20.8868, 20.8956)}
    r_seq_ranges = {"A": (16.2947, 16.2957), "B": (21.5552, 21.5585)}
    for ski in "AB":
        lo, hi = (COS_FACTOR * x for x in r_hard_ranges[ski])
        overlap = (max(lo, r_seq_ranges[ski][0]), min(hi, r_seq_ranges[ski][1]))
        assert overlap[0] < overlap[1], (ski, overlap)
    # and with the misprinted term the equation really is Eq. 5.12 with R / sqrt(cos alpha)
    v, beta, R = 9.0, math.radians(45), 15.796
    ca, sa, cb = math.cos(ALPHA), math.sin(ALPHA), math.cos(beta)
    a, b, c = ca ** 2 + sa ** 2 * cb ** 2, -2 * v ** 2 / G_SEED * sa * cb, v ** 4 / G_SEED ** 2 - R ** 2 * ca
    r_typo = (-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)
    assert r_typo == pytest.approx(solve_skiing_equation(v, R * COS_FACTOR, ALPHA, beta).radius, rel=1e-12)
    assert round(r_typo, 2) == CELLS["A/9/45"]["r_seq_m"]


# -- the equation itself ---------------------------------------------------------------
@pytest.mark.parametrize("v, beta_deg", [(9, 45), (10, 90), (10, 135), (12, 20), (3, 170)])
def test_root_satisfies_the_quadratic_and_the_unsquared_system(v, beta_deg):
    R, beta = 15.8, math.radians(beta_deg)
    sol = solve_skiing_equation(v, R, ALPHA, beta)
    assert sol.exists
    r = sol.radius
    quad = (r ** 2 * (math.cos(ALPHA) ** 2 + math.sin(ALPHA) ** 2 * math.cos(beta) ** 2)
            - 2 * r * v ** 2 / G_SEED * math.sin(ALPHA) * math.cos(beta)
            + v ** 4 / G_SEED ** 2 - R ** 2 * math.cos(ALPHA) ** 2)
    assert abs(quad) < 1e-9 * R ** 2
    f = turn_forces(80.0, v, r, ALPHA, beta)           # Eq. 5.11: the edge angle of the loads
    assert f.edge_angle == pytest.approx(sol.edge_angle, abs=1e-12)
    assert r == pytest.approx(R * math.cos(f.edge_angle), rel=1e-12)      # Eq. 5.3


def test_the_other_root_lies_on_the_falling_branch():
    """Uphill quadrant above sqrt(g R cos alpha): both roots positive; the smaller one has
    dv/dphi < 0 (more speed, less edge) and is rejected."""
    R, beta = 15.8, math.radians(20)
    v_lo, v_hi = carving_speed_range(R, ALPHA, beta)
    v = 0.5 * (math.sqrt(G_SEED * R * math.cos(ALPHA)) + v_hi)
    sol = solve_skiing_equation(v, R, ALPHA, beta)
    big, small = sol.roots
    assert big > small > 0 and sol.radius == big
    A, B = math.sin(ALPHA) * math.cos(beta), math.cos(ALPHA)

    def dv2_dphi(r):
        phi = math.acos(r / R)
        return G_SEED * R * (-A * math.sin(phi) + B * math.cos(phi))

    assert dv2_dphi(big) > 0 > dv2_dphi(small)


def test_limiting_speed_discriminant_vanishes_in_the_uphill_quadrant():
    R, beta = 15.8, math.radians(45)
    v_min, v_max = carving_speed_range(R, ALPHA, beta)
    at = solve_skiing_equation(v_max * (1 - 1e-9), R, ALPHA, beta)
    assert at.exists and at.roots[0] == pytest.approx(at.roots[1], rel=1e-3)
    above = solve_skiing_equation(v_max * 1.001, R, ALPHA, beta)
    assert not above.exists and above.radius is None and above.roots is None
    assert f"{v_max:.4g}" in above.reason and "limiting speed" in above.reason
    with pytest.raises(NoCarvedTurnError, match="v_max"):
        above.require()


def test_downhill_quadrant_limit_is_edge_angle_90_deg():
    R, beta = 15.8, math.radians(135)
    v_min, v_max = carving_speed_range(R, ALPHA, beta)
    assert v_min == 0.0
    assert v_max == pytest.approx(math.sqrt(G_SEED * R * math.cos(ALPHA)))
    near = solve_skiing_equation(v_max * (1 - 1e-6), R, ALPHA, beta)
    assert near.exists and near.edge_angle_deg > 89.0 and near.radius < 0.3
    above = solve_skiing_equation(v_max * 1.0001, R, ALPHA, beta)
    assert not above.exists and above.roots is not None and max(above.roots) < 0


def test_too_slow_at_the_start_of_a_turn_means_negative_lateral_force():
    R, beta = 15.8, 0.0
    v_min, _ = carving_speed_range(R, ALPHA, beta)
    assert v_min == pytest.approx(math.sqrt(G_SEED * R * math.sin(ALPHA)))
    slow = solve_skiing_equation(0.9 * v_min, R, ALPHA, beta)
    assert not slow.exists and "lateral force L is negative" in slow.reason
    assert solve_skiing_equation(1.01 * v_min, R, ALPHA, beta).exists


def test_seed_remark_10_m_s_is_near_the_limit():
    """Sec. 5.3: 10 m/s "is near to the region in which Eq. 5.12 has no real solution".
    With R_A = 15.8 m the limits at 45/90/135 deg are 12.26/12.07/12.07 m/s."""
    limits = [carving_speed_range(15.8, ALPHA, math.radians(b))[1] for b in (45, 90, 135)]
    assert limits == pytest.approx([12.26, 12.07, 12.07], abs=0.01)


# -- Eq. 4.11 with angulation -------------------------------------------------------------
@pytest.mark.parametrize("cell", ["A/9/45", "A/10/135", "B/9/90", "B/10/45"])
def test_angulation_zero_reduces_to_the_closed_form(cell):
    row = CELLS[cell]
    args = (row["speed_m_s"], 16.3, ALPHA, math.radians(row["traverse_deg"]))
    closed = solve_skiing_equation(*args)
    numeric = solve_skiing_equation_angulation(*args, 0.0)
    assert numeric.radius == pytest.approx(closed.radius, rel=1e-10)
    assert numeric.max_speed == pytest.approx(closed.max_speed, rel=1e-8)


@pytest.mark.parametrize("gamma_deg", [-5.0, 3.0, 10.0])
def test_angulation_solution_satisfies_eq_4_11(gamma_deg):
    v, R, beta, gamma = 9.0, 15.8, math.radians(90), math.radians(gamma_deg)
    sol = solve_skiing_equation_angulation(v, R, ALPHA, beta, gamma)
    r = sol.radius
    lhs = v ** 2 / (G_SEED * r) - math.sin(ALPHA) * math.cos(beta)
    rhs = math.tan(math.acos(r / R) - gamma) * math.cos(ALPHA)
    assert lhs == pytest.approx(rhs, rel=1e-9)


def test_positive_angulation_tightens_the_turn_negative_sideslips():
    """Sec. 4.2.3 / 5.4: positive angulation edges more and reduces r; with gamma < 0 the
    ski slips sideways by Eq. 4.4."""
    v, R, beta = 9.0, 15.8, math.radians(90)
    radii = [solve_skiing_equation_angulation(v, R, ALPHA, beta, math.radians(g)).radius for g in (-4, 0, 4, 8)]
    assert radii == sorted(radii, reverse=True)
    neg = solve_skiing_equation_angulation(v, R, ALPHA, beta, math.radians(-4))
    assert sideslips(v, neg.radius, ALPHA, beta, neg.edge_angle)
    zero = solve_skiing_equation_angulation(v, R, ALPHA, beta, 0.0)
    assert not sideslips(v, zero.radius * (1 + 1e-9), ALPHA, beta, zero.edge_angle)


def test_angulation_above_the_limit_reports_no_turn():
    sol = solve_skiing_equation_angulation(14.0, 15.8, ALPHA, math.radians(90), math.radians(5))
    assert not sol.exists and sol.radius is None and sol.max_speed < 14.0
    with pytest.raises(NoCarvedTurnError):
        sol.require()


@pytest.mark.parametrize("args, words", [
    ((9, 15.8, 20, 0.5), "slope"),
    ((9, 15.8, 0.3, 45), "traverse"),
    ((9, 0, 0.3, 0.5), "ski_radius must be > 0"),
    ((float("nan"), 15.8, 0.3, 0.5), "speed must be finite"),
])
def test_bad_input(args, words):
    with pytest.raises(ValueError, match=words):
        solve_skiing_equation(*args)
