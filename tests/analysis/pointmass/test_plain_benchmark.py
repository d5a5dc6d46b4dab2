"""The benchmark points on the plain point-mass ODE (analysis/pointmass/benchmark_cases.py): the cells of the
contract (every effect of a kind at 3 and 10 x the noise under the four noise kinds) and one record with the
fields the benchmark table is built from.  The study itself: benchmarks/bench_diagnosis.py --independent."""
from collections import Counter

import pytest

from analysis.diagnosis.benchmark_noise import NOISE_KINDS
from analysis.pointmass.benchmark_cases import (INDEPENDENT_EFFECTS, independent_calibration, independent_points,
                                                plain_two_points, run_independent_case)
from analysis.pointmass.hidden_effects import LIBRARY


def test_points_cover_every_cell_once_per_seed():
    pts = independent_points(per_cell=2)
    cells = Counter((p["kind"], p["effect"], p["strength"], p["noise_kind"]) for p in pts)
    expected = {(k, e, s, n) for k, effects in INDEPENDENT_EFFECTS.items() for e in effects for s in (3.0, 10.0)
                for n in NOISE_KINDS}
    assert set(cells) == expected and set(cells.values()) == {2}
    assert len({p["seed"] for p in pts}) == len(pts)
    assert set(LIBRARY) <= set(INDEPENDENT_EFFECTS["straight_run"])
    assert {"head_wind", "snow_patch", "gust"} <= set(INDEPENDENT_EFFECTS["traverse"])
    # the noise kinds take turns: the first quarter of the points has every cell of one kind of noise
    assert {p["noise_kind"] for p in pts[: len(pts) // 8]} == {"white"}
    assert Counter(p["noise_kind"] for p in plain_two_points(per_kind=3)) == {k: 3 for k in NOISE_KINDS}


def test_strength_is_the_base_misfit_to_the_noise_free_data():
    """The secant lands within 3 % of 3 sigma for a drag crisis in the traverse; a limit caps what cannot be
    reached (mu1 <= 0.01 s/m in a traverse: its N is constant, a speed-linear friction hides in mu and CdA)."""
    value, strength, sep, n = independent_calibration("traverse", "reynolds_drag", 3.0, 0.02)
    assert strength == pytest.approx(3.0, rel=0.03) and 0 < value < 0.8 and sep and n == 251
    value, strength, _, _ = independent_calibration("traverse", "velocity_friction", 10.0, 0.02)
    assert value == 0.01 and strength < 10.0


def test_a_record_carries_the_table_fields():
    rec = run_independent_case({"kind": "traverse", "effect": "reynolds_drag", "strength": 3.0,
                                "noise_kind": "misdeclared", "seed": 9014})
    assert rec["generator"] == "independent" and rec["role"] == "library" and rec["noise_kind"] == "misdeclared"
    assert rec["true_sigma"] == pytest.approx(0.04) and rec["strength"] == pytest.approx(3.0, rel=0.03)
    for key in ("kind", "design", "seed", "setup_seconds", "base_fit_seconds", "estimated_sigma", "reported_limit",
                "first", "verdict", "final_rms_sigma", "distinguishable", "detectable"):
        assert key in rec
    assert rec["first"] == "reynolds_drag"


def test_two_effect_records_carry_their_noise_kind():
    from analysis.pointmass.benchmark_cases import run_plain_two_case

    rec = run_plain_two_case({"noise_kind": "ar", "seed": 8003})
    assert (rec["kind"], rec["noise_kind"], rec["generator"]) == ("traverse", "ar", "independent")
    assert rec["true_sigma"] == pytest.approx(0.02) and rec["final_rms_true_sigma"] < 1.2
    with pytest.raises(ValueError, match="unknown noise kind"):
        run_plain_two_case({"noise_kind": "pink", "seed": 1})
