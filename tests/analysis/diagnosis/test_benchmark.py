"""The fast subset of the hidden-effect benchmark (17 cases of all five kinds; benchmarks/bench_diagnosis.py
runs 90).

Cases are generated with finer numerics than the fitted models (closed-form circles and
solve_ivp tracks; a 64-element ski against the fitted 12-element one; the DAE at 1e-12 on a
0.2 m profile against the fitted ODE on the case's 2 m table; a camera-frame projection through
a distorting lens against the DLT), written as case folders,
diagnosed from their folders through analysis.studies.run_points, and held to the issue's
targets: the right effect first in >= 90 % of the detectable cases, no effect named in >= 90 %
of the no-effect cases, effects outside the library "unexplained", the error after adding the
effect within 1.2 x the noise, the effect's parameter inside its 95 % interval.
"""
import pytest

from analysis.diagnosis.benchmark import confusion_text, format_summary, run_benchmark, summarize
from analysis.dlt.benchmark_cases import dlt_points, run_dlt_case
from analysis.pointmass.benchmark_cases import friction_points, run_friction_case
from analysis.track.benchmark_cases import run_turn_case, turn_points
from exudyn_models.ski_load.benchmark_cases import run_ski_load_case, ski_load_points


def untimed(points):
    """The points without the benchmark's timing of one more base fit per case (not checked here)."""
    return [{**p, "time_base_fit": False} for p in points]


@pytest.fixture(scope="module")
def records():
    turn, fails_t, _ = run_benchmark(run_turn_case, untimed(turn_points(full=False)), workers=0, progress=False)
    ski, fails_s, _ = run_benchmark(run_ski_load_case, untimed(ski_load_points(full=False)), workers=0,
                                    progress=False)
    fric, fails_f, _ = run_benchmark(run_friction_case, untimed(friction_points(full=False)), workers=0,
                                     progress=False)
    dlt, fails_d, _ = run_benchmark(run_dlt_case, untimed(dlt_points(full=False)), workers=0, progress=False)
    assert fails_t == [] and fails_s == [] and fails_f == [] and fails_d == []
    return turn + ski + fric + dlt


def fraction(pair):
    hit, n = pair
    return hit / n


def test_subset_has_at_least_ten_cases_of_every_kind_of_truth(records):
    assert len(records) >= 10
    kinds = {(r["kind"], r["truth"] == "none", r["in_library"]) for r in records}
    assert ("turn_track", True, True) in kinds and ("turn_track", False, False) in kinds
    assert {r["kind"] for r in records} == {"turn_track", "ski_load", "straight_run", "traverse", "dlt"}


def test_issue_targets_on_the_subset(records):
    s = summarize(records)
    print(format_summary(s))
    assert s["right_effect_first"][1] >= 7 and fraction(s["right_effect_first"]) >= 0.9
    assert fraction(s["no_effect_named_in_no_effect_cases"]) >= 0.9
    assert s["outside_library_unexplained"][1] == 2 and fraction(s["outside_library_unexplained"]) == 1.0
    assert fraction(s["final_rms_within_1.2_noise"]) == 1.0
    hit, n = s["parameter_covered"]
    assert n >= 7 and hit >= n - 1          # 95 % intervals: at most one miss in 7 (P(2+) = 4 %)


def test_confusion_matrix_counts_every_case(records):
    table = summarize(records)["confusion"]
    assert sum(sum(row.values()) for row in table.values()) == len(records)
    assert "truth \\ verdict" in confusion_text(table)
