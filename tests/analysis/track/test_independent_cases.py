"""The turn_track side of the benchmark's independent generator (analysis/track/benchmark_cases.py): its
cells, and the records' fields (the contract of the benchmark table of docs/diagnosis.md)."""
from collections import Counter

import pytest

from analysis.diagnosis.benchmark_noise import NOISE_KINDS
from analysis.track.benchmark_cases import (SIGMA, independent_points, run_independent_case, run_turn_null_case,
                                            run_turn_two_case)
from analysis.track.synthetic import LIBRARY, OUTSIDE


def test_every_effect_at_3_and_10_x_under_every_noise_kind():
    pts = independent_points(per_cell=2)
    cells = Counter((p["effect"], p["strength"], p["noise_kind"]) for p in pts)
    assert set(cells) == {(e, s, k) for e in LIBRARY + OUTSIDE for s in (3.0, 10.0) for k in NOISE_KINDS}
    assert set(cells.values()) == {2} and len({p["seed"] for p in pts}) == len(pts) == 112


def test_a_library_case_record_carries_the_contract_fields():
    rec = run_independent_case({"effect": "penetration", "strength": 10.0, "noise_kind": "misdeclared", "seed": 9001})
    assert (rec["kind"], rec["generator"], rec["noise_kind"], rec["role"]) == (
        "turn_track", "independent", "misdeclared", "library")
    assert rec["true_sigma"] == pytest.approx(2 * SIGMA) and rec["strength"] == pytest.approx(10.0, rel=0.05)
    assert rec["estimated_sigma"] > 0 and "reported_limit" in rec and rec["design"] == "sweep"
    assert rec["truth"] == "penetration" and rec["in_library"] and isinstance(rec["suspicious"], bool)


def test_null_and_two_effect_records_say_independent():
    rec = run_turn_null_case({"noise_kind": "ar", "seed": 5001})
    assert (rec["generator"], rec["role"], rec["noise_kind"], rec["truth"]) == ("independent", "none", "ar", "none")
    two = run_turn_two_case({"seed": 5000, "noise_kind": "outliers"})
    assert (two["generator"], two["noise_kind"], two["kind"]) == ("independent", "outliers", "turn_track")
    assert two["effects"] == ["penetration", "sideslip"]
