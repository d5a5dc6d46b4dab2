"""The feature-trend check (analysis/diagnosis/structure.py feature_trends, suspicion.py trend_suspicions).

On the linear toy (tests/analysis/diagnosis/toy.py: y = c0 + c1 x, series of 25 points) everything has a
closed form: for the right model the F test's p-values are uniform whatever the AR(1) noise and the
declared sigma; a quadratic left in x is found.  On turn tracks from the closed-form circles of
analysis.track.synthetic (Howe's radius, Eq. 4.10, no model code): a turn whose radius shrinks along the
track (outside the library) is taken up by effective_radius with residuals the whiteness tests accept,
and only the trend in arc length is left; a turn without any effect leaves none.
"""
import numpy as np
import pytest

from analysis.diagnosis import diagnose
from analysis.diagnosis.model_fit import evaluate_model
from analysis.diagnosis.structure import feature_trends
from analysis.diagnosis.suspicion import trend_suspicions

from .toy import ToyExperiment, toy_data


class IntegratedToy(ToyExperiment):
    """The toy whose residuals' second differences are judged (as photocell times, ``local_order`` 2)."""

    local_order = 2


def _p_values(seeds, *, rho, declared=0.1, experiment=ToyExperiment):
    out = []
    for seed in seeds:
        exp = toy_data(seed=seed, sigma=0.1, rho=rho)
        exp = experiment(exp.x, exp.y, exp.groups, declared)
        (t,) = feature_trends(exp, evaluate_model(exp, []))
        out.append(t.p)
    return np.array(out)


@pytest.mark.parametrize("rho, experiment", [(0.0, ToyExperiment), (0.6, ToyExperiment), (0.6, IntegratedToy)])
def test_the_f_test_holds_its_level_for_the_right_model(rho, experiment):
    """120 seeds: the share of p < 0.1 is 0.1 within 3 binomial standard errors (0.027), white or AR(1)
    noise (rho 0.6, the model's estimate whitening), residuals or their second differences."""
    p = _p_values(range(300, 420), rho=rho, experiment=experiment)
    assert abs(np.mean(p < 0.1) - 0.1) < 3 * np.sqrt(0.1 * 0.9 / p.size)


def test_a_declared_sigma_that_is_wrong_does_not_change_the_test():
    exp = toy_data(seed=7, sigma=0.1)
    p = [feature_trends(e, evaluate_model(e, []))[0].p
         for e in (exp, ToyExperiment(exp.x, exp.y, exp.groups, 0.02), ToyExperiment(exp.x, exp.y, exp.groups, None))]
    assert p[1] == pytest.approx(p[0], rel=1e-9) and p[2] == pytest.approx(p[0], rel=1e-9)


def test_a_quadratic_left_in_x_is_a_trend():
    """y + 0.15 x^2 with sigma 0.1 (a noncentrality of about 15 for the quadratic beyond the line)."""
    exp = toy_data(seed=3, sigma=0.1, beta=0.15)
    (s,) = trend_suspicions(exp, evaluate_model(exp, []), alpha=0.01)
    assert s.check == "feature_trend" and "the remaining error" in s.reason and " x " in s.reason
    assert trend_suspicions(toy_data(seed=3, sigma=0.1), evaluate_model(toy_data(seed=3, sigma=0.1), []),
                            alpha=0.01) == []


def _turn(folder, effect, strength, seed):
    from analysis.track.benchmark_cases import SIGMA, write_noisy_case
    from analysis.track.synthetic import DESIGNS, value_for_strength

    design = DESIGNS["sweep"]
    value = value_for_strength(effect, strength, design=design, sigma=SIGMA, seed=seed) if effect else 0.0
    write_noisy_case(folder, effect, value, design=design, kind="white", seed=seed)
    return folder


def test_a_shrinking_turn_taken_for_effective_radius_is_flagged_by_the_trend(tmp_path):
    """Radius shrinking at 3 x the noise (seed 9025): effective_radius takes up all but a misfit of
    lambda ~ 36 that follows arc length.  Without the trend check the split (first and second half of
    every run) flags it too: the halves' radius scales differ."""
    case = _turn(tmp_path / "shrinking", "shrinking", 3.0, 9025)
    d = diagnose(case, feature_trend=True)
    assert d.final.effects == ("effective_radius",) and d.final.consistent
    assert d.verdict == "unexplained" and d.unexplained
    (s,) = [s for s in d.suspicions if s.check == "feature_trend"]
    assert "arc_length" in s.reason or "position" in s.reason
    plain = diagnose(case)                                     # the trend check is off by default
    assert plain.verdict == "unexplained" and [s.check for s in plain.suspicions] == ["split"]


def test_a_turn_without_effect_leaves_no_trend(tmp_path):
    d = diagnose(_turn(tmp_path / "none", None, 0.0, 5000), feature_trend=True)
    assert d.verdict == "none" and not d.unexplained and d.suspicions == []
