"""Two effects at once: both found, in order, with intervals covering the truth.

- turn_track: penetration (e = 2 mm) and sideslip (g = 1.5e-3 1/m) in the same five runs, from the
  closed-form / solve_ivp tracks of analysis.track.synthetic (combined_radius): penetration, the
  stronger, comes first;
- traverse: a friction growing with speed (mu1 = 0.004 s/m, Eq. 2.3) and a drag crisis (the drag area
  20 % lower above 13 m/s) in one 10 s traverse from 0.6 to 22 m/s, from the plain ODE of
  analysis.pointmass.independent: the speed range separates them (long below and long above the
  crisis); of similar strength, either may come first.

More seeds: benchmarks/bench_diagnosis.py --two-effects."""
import pytest

from analysis.diagnosis import diagnose
from analysis.pointmass.independent import RUNS, write_plain_case
from analysis.track.synthetic import DESIGNS, write_turn_case

TURN = {"penetration": 2e-3, "sideslip": 1.5e-3}
TURN_PARAMETER = {"penetration": "e", "sideslip": "radius_growth"}
TRAVERSE = {"mu1": 0.004, "drag_drop": 0.2, "v_crit": 13.0}


def covered(d, truth):
    est = d.final.global_estimates()
    return {k: est[k].ci95[0] <= v <= est[k].ci95[1] for k, v in truth.items()}


def test_penetration_and_sideslip_in_one_turn_track(tmp_path):
    write_turn_case(tmp_path / "case", None, design=DESIGNS["sweep"], sigma=0.02, seed=1, combined=TURN)
    d = diagnose(tmp_path / "case")
    assert list(d.final.effects) == ["penetration", "sideslip"]
    assert all(covered(d, {TURN_PARAMETER[k]: v for k, v in TURN.items()}).values())
    assert d.final.consistent and d.final.rms / 0.02 <= 1.2
    assert d.verdict == "penetration"


@pytest.mark.parametrize("seed", [1, 3])
def test_velocity_friction_and_drag_crisis_in_one_traverse(tmp_path, seed):
    write_plain_case(tmp_path / "case", RUNS["long_traverse"], TRAVERSE, seed=seed)
    d = diagnose(tmp_path / "case")
    assert sorted(d.final.effects) == ["reynolds_drag", "velocity_friction"]
    assert all(covered(d, TRAVERSE).values()), covered(d, TRAVERSE)
    assert d.final.consistent and d.final.rms / 0.02 <= 1.2
