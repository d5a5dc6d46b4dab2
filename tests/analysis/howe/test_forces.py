"""Carved-turn forces against the seed's Tab. 5.2 (Eq. 5.10, 5.11, 5.13), cell by cell.

From the model radius r printed in Tab. 5.2 (to 0.01 m) the lateral force L, the
total force Fz = T and the edging angle phi follow from Eq. 5.10/5.11/5.13 with
m = 80 kg, alpha = 20 deg, g = 9.806 m/s^2.  A cell is *consistent* when the printed
value, widened by half a unit of its last digit, meets the range of the computed
value over r +- 0.005 m (the rounding of r).  Computed minus printed:

    cell       L [N]    Fz [N]   phi [deg]
    A/9/45     +0.86    +0.84    +0.021
    A/9/90     +0.57    -0.08    +0.002
    A/9/135    +1.28    +0.42    +0.026
    A/10/45   +10.96    +0.52    +0.024
    A/10/90    +2.72    +3.37    +0.067
    A/10/135   +1.54    +1.20    +0.032
    B/9/45     -0.04    +0.40    +0.023
    B/9/90     +0.88    +0.51    +0.004
    B/9/135    +0.99    +1.36    +0.034
    B/10/45    +0.97    +0.69    +0.026
    B/10/90    +0.73    +0.03    +0.027
    B/10/135   +1.96    +1.57    +0.031
"""
import math

import numpy as np
import pytest

from analysis.howe import (lateral_to_normal_ratio, normal_force, sideslips, turn_forces)
from analysis.seed_tables import cell_id, seed_table

M, ALPHA = 80.0, math.radians(20.0)
ROWS = {cell_id(row): row for row in seed_table("5.2")}


def _computed(row, r):
    f = turn_forces(M, row["speed_m_s"], r, ALPHA, math.radians(row["traverse_deg"]))
    return {"L_N": f.lateral, "Fz_N": f.total, "phi_deg": f.edge_angle_deg}


HALF_UNIT = {"L_N": 0.5, "Fz_N": 0.5, "phi_deg": 0.005}


def _consistent(row, column):
    lo, hi = sorted(_computed(row, row["r_m"] + s)[column] for s in (-0.005, 0.005))
    h = HALF_UNIT[column]
    return lo - h <= row[column] <= hi + h


def test_normal_force_is_737_N():
    assert normal_force(M, ALPHA) == pytest.approx(737.17, abs=0.005)
    assert round(normal_force(M, ALPHA)) == 737


def test_tab_5_2_cells_consistent_with_r_to_table_precision():
    """Finding, exactly: 15 of the 36 cells (L, Fz, phi in 12 load cases) are consistent
    with the printed r to table precision, these 21 are not.  The computed phi exceeds
    the printed one in all 12 cases, L and Fz in 11 of 12: L, Fz and phi belong to a
    slightly larger radius than the printed r (phi gives r0/r = 1.0001-1.003), as if the
    loads were those of the previous iterate r0 of the seed's fixed-point iteration
    (Sec. 5.2).  This is a reading, not something the seed states."""
    inconsistent = {(cell, col) for cell, row in ROWS.items() for col in HALF_UNIT if not _consistent(row, col)}
    assert inconsistent == {
        ("A/9/45", "L_N"), ("A/9/45", "Fz_N"), ("A/9/45", "phi_deg"), ("A/9/135", "phi_deg"),
        ("A/10/45", "L_N"), ("A/10/90", "L_N"), ("A/10/90", "Fz_N"), ("A/10/90", "phi_deg"),
        ("A/10/135", "phi_deg"),
        ("B/9/45", "phi_deg"), ("B/9/90", "L_N"), ("B/9/135", "L_N"), ("B/9/135", "Fz_N"),
        ("B/9/135", "phi_deg"), ("B/10/45", "L_N"), ("B/10/45", "Fz_N"), ("B/10/45", "phi_deg"),
        ("B/10/90", "phi_deg"), ("B/10/135", "L_N"), ("B/10/135", "Fz_N"), ("B/10/135", "phi_deg"),
    }, sorted(inconsistent)
    diff = {col: [_computed(row, row["r_m"])[col] - row[col] for row in ROWS.values()] for col in HALF_UNIT}
    assert all(d > 0 for d in diff["phi_deg"])
    assert sum(d > 0 for d in diff["L_N"]) == 11 and sum(d > 0 for d in diff["Fz_N"]) == 11


def test_tab_5_2_largest_differences():
    """Apart from the misprinted L of A/10/45 the largest differences computed - printed are
    all in A/10/90: L +2.72 N, Fz +3.37 N, phi +0.067 deg (0.18 %, 0.20 %, 0.10 %)."""
    worst = {}
    for cell, row in ROWS.items():
        c = _computed(row, row["r_m"])
        for col in HALF_UNIT:
            if (cell, col) != ("A/10/45", "L_N"):
                d = c[col] - row[col]
                if col not in worst or abs(d) > abs(worst[col][1]):
                    worst[col] = (cell, d)
    assert {col: cell for col, (cell, _) in worst.items()} == {col: "A/10/90" for col in HALF_UNIT}
    assert worst["L_N"][1] == pytest.approx(2.72, abs=0.005)
    assert worst["Fz_N"][1] == pytest.approx(3.37, abs=0.005)
    assert worst["phi_deg"][1] == pytest.approx(0.067, abs=5e-4)


def test_tab_5_2_lateral_force_A_10_45_is_a_misprint():
    """Finding: L = 667 N for ski A at 10 m/s, 45 deg disagrees with r = 9.22 m by 11 N
    (678 N computed), while the printed Fz = 1001 N and phi = 42.58 deg both belong to
    L ~ 678 N: sqrt(N^2 + 667^2) = 994 N and atan(667/N) = 42.14 deg would not."""
    row = ROWS["A/10/45"]
    N = normal_force(M, ALPHA)
    assert _computed(row, row["r_m"])["L_N"] - row["L_N"] == pytest.approx(10.96, abs=0.01)
    assert abs(math.hypot(N, row["L_N"]) - row["Fz_N"]) > 6
    assert abs(math.degrees(math.atan(row["L_N"] / N)) - row["phi_deg"]) > 0.4
    L_from_phi = N * math.tan(math.radians(row["phi_deg"]))
    assert L_from_phi == pytest.approx(677.4, abs=0.1)
    assert math.hypot(N, L_from_phi) == pytest.approx(row["Fz_N"], abs=0.5)


def test_forces_are_a_right_triangle_and_lean_complements_edge():
    f = turn_forces(M, np.array([9.0, 10.0]), np.array([12.4, 5.24]), ALPHA, math.radians(90))
    assert np.allclose(f.total ** 2, f.normal ** 2 + f.lateral ** 2)
    assert np.allclose(np.tan(f.edge_angle), f.lateral / f.normal)
    assert np.allclose(f.inner_lean + f.edge_angle, np.pi / 2)


def test_gravity_adds_to_centrifugal_force_in_the_downhill_quadrant():
    up = turn_forces(M, 9.0, 10.0, ALPHA, math.radians(45))
    down = turn_forces(M, 9.0, 10.0, ALPHA, math.radians(135))
    fall = turn_forces(M, 9.0, 10.0, ALPHA, math.radians(90))
    assert fall.lateral == pytest.approx(M * 81 / 10)
    assert down.lateral - fall.lateral == pytest.approx(fall.lateral - up.lateral)
    assert down.lateral - fall.lateral == pytest.approx(M * 9.806 * math.sin(ALPHA) * math.sin(math.radians(45)))


def test_sideslip_condition_eq_4_4_is_L_cos_theta_greater_N_sin_theta():
    v, r, beta = 11.0, 6.0, math.pi
    f = turn_forces(92.0, v, r, math.radians(16), beta)
    for theta in np.radians([40, 60, 67.5, 67.7, 80]):
        expected = f.lateral * math.cos(theta) > f.normal * math.sin(theta)
        assert sideslips(v, r, math.radians(16), beta, theta) == expected


def test_sec_4_4_2_end_of_turn_angles():
    """Sec. 4.4.2: v = 11 m/s, r = 6 m, beta = 180 deg on a 16 deg slope give "an inward
    lean of 23 deg and an edge angle of 67 deg".  Finding: Eq. 4.1/4.2 as printed give
    atan(L/N) = 67.6 deg and a lean of 22.4 deg; the printed pair is matched when N = m g
    (no cos(alpha)): 66.8 / 23.2 deg."""
    alpha = math.radians(16)
    theta = math.degrees(math.atan(lateral_to_normal_ratio(11.0, 6.0, alpha, math.pi)))
    assert theta == pytest.approx(67.60, abs=0.01)
    assert round(90 - theta) == 22
    g = 9.806
    theta_mg = math.degrees(math.atan((11.0 ** 2 / 6.0 - g * math.sin(alpha) * math.cos(math.pi)) / g))
    assert round(theta_mg) == 67 and round(90 - theta_mg) == 23


@pytest.mark.parametrize("kwargs, words", [
    (dict(mass=80, speed=9, radius=12, slope=20, traverse=0.5), "slope = 20 rad"),
    (dict(mass=0, speed=9, radius=12, slope=0.3, traverse=0.5), "mass must be > 0"),
    (dict(mass=80, speed=-1, radius=12, slope=0.3, traverse=0.5), "speed must be >= 0"),
    (dict(mass=80, speed=9, radius=0, slope=0.3, traverse=0.5), "radius must be > 0"),
    (dict(mass=80, speed=9, radius=12, slope=0.3, traverse=4.0), "traverse"),
])
def test_bad_input_names_the_parameter(kwargs, words):
    with pytest.raises(ValueError, match=words):
        turn_forces(**kwargs)
