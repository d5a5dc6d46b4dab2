"""Landmark residuals in the dlt diagnosis and the camera_sync effect (analysis/dlt/landmarks.py,
diagnosis.py, effects.py, hidden_effects.py).

References: the chi-square law of the whitened reprojection residuals under image noise (Monte
Carlo over recordings), the rig's closed-form skier path (the late camera of the hidden-effect
recording sees the landmarks where the path puts them dt later), and the rig's true landmark
positions for the reconstruction error.
"""
import numpy as np
import pytest

from analysis.diagnosis import diagnose
from analysis.diagnosis.model_fit import evaluate_model
from analysis.diagnosis.ranking import rank_effects
from analysis.dlt.experiment import DLTExperiment
from analysis.dlt.effects import EFFECTS
from analysis.dlt.hidden_effects import DESIGNS, _exact, landmark_error, noise_free, noisy_experiment, recording
from analysis.dlt.observations import Observations

SYNC = EFFECTS["camera_sync"]
FAST = ["lens_distortion", "control_point_error", "camera_sync"]   # camera_motion's AIC search is the slow one


def _experiment(effect=None, value=0.0, seed=0, design="standard"):
    return noisy_experiment(DESIGNS[design], effect, value, seed=seed)


def test_whitened_landmark_residuals_are_chi_square_with_the_image_noise():
    # sum z^2 / sigma^2 over 8 noise draws on one synchronized recording: mean 1 per component, sd
    # sqrt(2 / n).  The raw reprojection residuals (the calibrations' errors left out of the
    # covariance) are too large by the calibrations' share: the same test rejects them
    d = DESIGNS["standard"]
    rec, x, y, control = _exact(d, None, 0.0, 40)
    ctrl = {i: (a, b, c) for i, a, b, c in zip(control["id"], control["X"], control["Y"], control["Z"])}
    chk = {i: (a, b, c) for i, a, b, c in zip(*(rec.check_table()[k] for k in ("id", "X", "Y", "Z")))}
    im = rec.images
    rng = np.random.default_rng(41)
    white, naive, n = 0.0, 0.0, 0
    for _ in range(8):
        obs = Observations.from_arrays(im["frame"], im["camera"], im["id"], x + d.sigma * rng.standard_normal(x.size),
                                       y + d.sigma * rng.standard_normal(y.size), ctrl, chk)
        exp = DLTExperiment(obs, sigma_px=d.sigma, frame_rate=d.fps)
        z = exp.fit([]).residuals[exp.blocks == "landmarks"]
        _, rep = exp.reprojection([])
        raw = rep.residuals[np.isfinite(rep.residuals)]
        white += float(z @ z) / d.sigma ** 2
        naive += float(raw @ raw) / d.sigma ** 2
        n += z.size
    se = np.sqrt(2.0 / n)
    assert abs(white / n - 1.0) < 3.0 * se
    assert naive / n > 1.0 + 3.0 * se


def test_the_late_camera_of_the_hidden_recording_follows_the_rigs_path():
    # dt = 0: exactly the rig's recording (landmark block 0 without noise); dt = 8 ms recovered to 1 %
    exp0 = noise_free(DESIGNS["standard"], "camera_sync", 0.0)
    assert np.max(np.abs(exp0.fit([]).residuals)) < 1e-6
    exp = noise_free(DESIGNS["standard"], "camera_sync", 0.008)
    base, fit = exp.fit([]), exp.fit([SYNC])
    lm = exp.blocks == "landmarks"
    assert np.sqrt(np.mean(base.residuals[lm] ** 2)) > 0.3               # 0.6 x the noise level
    assert np.max(np.abs(base.residuals[~lm])) < 1e-6                     # the control points do not see it
    assert fit.parameters["dt[cam2]"].value == pytest.approx(0.008, rel=0.01)
    assert np.sqrt(np.mean(fit.residuals[lm] ** 2)) < 0.01


def test_an_8_ms_offset_is_found_with_its_interval_and_the_landmarks_improve():
    exp, rec = _experiment("camera_sync", 0.008, seed=5)
    d = diagnose(exp, candidates=FAST)
    assert d.verdict == "camera_sync" and not d.unexplained
    # the control points pass; the landmarks fail their variance test (and, along their tracks, Ljung-Box)
    failed = d.base.whiteness.failed()
    assert not d.base.consistent and "variance[landmarks]" in failed and "variance" not in failed
    lo, hi = d.final.global_estimates()["dt[cam2]"].ci95
    assert lo <= 0.008 <= hi and hi - lo < 0.004
    before, after = landmark_error(exp, rec, []), landmark_error(exp, rec, [SYNC])
    assert after < 0.5 * before                                           # 7.3 cm -> 1.5 cm
    rows = {r["check"]: r for r in d.checks["final"]}
    assert rows["landmarks: reprojection rms"]["rms_px"] < {r["check"]: r for r in d.checks["base"]}[
        "landmarks: reprojection rms"]["rms_px"]


def test_no_camera_sync_on_synchronized_recordings():
    threshold = 0.01 / 4
    for seed in (11, 12, 13):
        exp, _ = _experiment(seed=seed)
        base = evaluate_model(exp, [])
        assert "variance[landmarks]" not in base.whiteness.failed()
        row = rank_effects(exp, base, [], [SYNC]).rows[0]
        assert row.id == "camera_sync" and not row.p_value < threshold
        lo, hi = row.model.global_estimates()["dt[cam2]"].ci95
        assert lo < 0.0 < hi


def test_landmark_misfit_no_effect_explains_is_unexplained():
    # cam2's frame clock jitters by 4 ms (mean 0): the control points fit, the landmarks do not
    exp, _ = _experiment("timing_jitter", 0.004, seed=5)
    d = diagnose(exp, candidates=FAST)
    assert d.verdict == "unexplained" and d.unexplained and d.missing_effect is None
    assert d.final.whiteness.failed() == ["variance[landmarks]"]


def test_camera_sync_needs_a_frame_rate_and_moving_landmarks():
    exp, _ = _experiment(seed=1)
    assert exp.applicable(SYNC) is None
    images, control, check, _ = recording(DESIGNS["standard"], None, 0.0, seed=1)
    ctrl = {i: (a, b, c) for i, a, b, c in zip(control["id"], control["X"], control["Y"], control["Z"])}
    chk = {i: (a, b, c) for i, a, b, c in zip(check["id"], check["X"], check["Y"], check["Z"])}
    obs = Observations.from_arrays(images["frame"], images["camera"], images["id"], images["x"], images["y"], ctrl,
                                   chk)
    no_rate = DLTExperiment(obs, sigma_px=0.5)
    assert "frame rate" in no_rate.applicable(SYNC)
    keep = np.isin(np.asarray(images["id"]), list(ctrl) + list(check["id"]))
    static = DLTExperiment(obs.select(keep), sigma_px=0.5, frame_rate=50.0)
    assert "landmarks" in static.applicable(SYNC)
