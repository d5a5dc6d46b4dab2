"""Unexplained -> where, for turn tracks: a mis-surveyed frame (scaled and tilted against the slope plane)
turns Howe's circles into ellipses that no library effect describes; the structure report must name
the survey frame's strains (TurnTrackExperiment.features: survey_stretch, survey_shear) first.

Two generators without the model's code: the hand-written survey of tests/analysis/diagnosis/test_suspicion.py
(6 deg tilt about the frame's x axis, 1.5 % scale) and analysis.track.synthetic's ``rotated_survey`` at 3 x
the noise (tilt about an axis at a random azimuth, turned about the vertical)."""
import numpy as np

from analysis.diagnosis import diagnose
from analysis.track.benchmark_cases import SIGMA
from analysis.track.synthetic import DESIGNS, value_for_strength, write_turn_case

from .test_suspicion import survey_frame_case

SURVEY = ("survey_stretch", "survey_shear")


def test_a_tilted_and_scaled_survey_is_pointed_at_the_survey_frame(tmp_path):
    d = diagnose(survey_frame_case(tmp_path / "frame"))
    assert d.unexplained and d.structure
    assert d.structure[0].feature in SURVEY
    assert d.structure[0].unit == "m per unit strain"
    others = [s.share for s in d.structure if s.feature not in SURVEY]
    assert d.structure[0].share > 3 * max(others)
    assert f"with {d.structure[0].feature} (" in d.verdict_text()


def test_a_rotated_survey_of_the_benchmark_is_pointed_at_the_survey_frame(tmp_path):
    design = DESIGNS["sweep"]
    value = value_for_strength("rotated_survey", 3.0, design=design, sigma=SIGMA, seed=9003)
    write_turn_case(tmp_path / "case", "rotated_survey", value, design=design, sigma=SIGMA, seed=9003)
    d = diagnose(tmp_path / "case")
    assert d.unexplained and d.structure[0].feature in SURVEY
    others = [s.share for s in d.structure if s.feature not in SURVEY]
    assert d.structure[0].share > 3 * max(others)


def test_survey_strains_of_plain_circles_leave_nothing_to_explain(tmp_path):
    """Howe's circles without a survey error: the residuals carry no structure along the strains (the shares
    of noise-only residuals are about 2 columns / 150 points)."""
    from analysis.diagnosis.model_fit import evaluate_model
    from analysis.diagnosis.structure import feature_shares
    from analysis.diagnosis.engine import load_experiment

    write_turn_case(tmp_path / "plain", None, design=DESIGNS["sweep"], sigma=SIGMA, seed=9003)
    exp = load_experiment(tmp_path / "plain")
    shares = {s.feature: s.share for s in feature_shares(exp, evaluate_model(exp, []))}
    assert set(SURVEY) <= set(shares) and max(shares[f] for f in SURVEY) < 0.1
    feats = exp.features(evaluate_model(exp, []).values, [])
    assert all(np.all(np.isfinite(feats[f])) for f in SURVEY)
