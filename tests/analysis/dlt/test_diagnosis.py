"""The dlt experiment of the diagnosis (analysis/dlt/experiment.py, effects.py, hidden_effects.py).

References: the Calibrator's own residual table and estimates (the adapter must give the same
numbers), an independently written camera-frame projection with a radially distorting lens
(hidden_effects: x_n = X_c / Z_c, pixel = K (x_n (1 + k1 r^2))) which the DLT + distortion model
must reproduce to rounding when it is told the true distortion centre, and Monte-Carlo frequencies
of the control_point_error p-value under the null (its Bonferroni correction over the points).
"""
import json

import numpy as np
import pytest
from scipy import stats

from analysis.cases import load_case
from analysis.diagnosis import diagnose, experiment_factory, get_effect
from analysis.diagnosis.model_fit import evaluate_model
from analysis.diagnosis.ranking import rank_effects
from analysis.dlt import Calibrator
from analysis.dlt.experiment import DLTExperiment
from analysis.dlt.hidden_effects import DESIGNS, noise_free, value_for_strength, write_dlt_hidden_case
from skisnow.cli import main

DEMO = "analysis/dlt/data/demo"
CONTRACT_KEYS = ["experiment", "base", "ranking", "missing_effect", "final", "noise_rms", "unexplained"]


def test_residuals_are_the_calibrators_in_series_order():
    exp = experiment_factory("dlt")(load_case(DEMO))
    assert isinstance(exp, DLTExperiment)
    fit = exp.fit([])
    cal = Calibrator(sigma_px=0.5, frame_rate=50.0, refine=True).fit(exp.obs)
    table = cal.residuals.control
    nc = 2 * len(table)
    control = fit.residuals[:nc]
    assert np.sqrt(np.mean(control ** 2)) == pytest.approx(table.rms(), rel=1e-12)
    # the landmark block follows: one whitened component per landmark/checkpoint and frame (two cameras)
    views, _ = exp.reprojection([])
    assert fit.n == nc + len(views) and fit.extra["n_parameters"] == cal.n_parameters
    assert list(exp.blocks[:nc]) == ["control points"] * nc and set(exp.blocks[nc:]) == {"landmarks"}
    # series along the tracks: one camera, point and component each, over consecutive frames in order;
    # the whitened landmark components: one point and component each, over consecutive frames
    from analysis.diagnosis.whiteness import series

    feats = exp.features({}, [])
    parts = series(exp.groups)
    control = [ix for ix in parts if ix[0] < nc]
    assert all(ix.max() < nc for ix in control) and sum(ix.size for ix in control) == nc
    for ix in control:
        for name in ("camera", "point", "component"):
            assert np.all(feats[name][ix] == feats[name][ix[0]])
        assert np.all(np.diff(feats["frame"][ix]) == 1)
    w = exp._whitening
    for ix in (ix for ix in parts if ix[0] >= nc):
        j = ix - nc
        for what in (w.point, w.column, w.cameras_seen):
            assert np.all(what[j] == what[j[0]])
        assert np.all(np.diff(w.frame[j]) == 1)
    assert sum(ix.size for ix in parts if ix[0] >= nc) == len(views) == len(w)
    # a track is cut where the point was not digitized (or not calibrated) in a frame
    key = np.stack([feats[n][:nc] for n in ("camera", "point", "component")], axis=1)
    pieces = 0
    for k in np.unique(key, axis=0):
        f = np.sort(feats["frame"][:nc][np.all(key == k, axis=1)])
        pieces += 1 + int(np.sum(np.diff(f) > 1))
    assert len(control) == pieces
    lens = get_effect("lens_distortion")
    k = exp.fit([lens]).parameters
    ref = Calibrator(sigma_px=0.5, frame_rate=50.0, refine=True, distortion="k1").fit(exp.obs).parameters
    assert {n: e.value for n, e in k.items()} == pytest.approx({n: ref[n].value for n in k}, abs=1e-12)


def test_the_independent_lens_truth_is_the_fitted_model_with_the_true_centre():
    exp = noise_free(DESIGNS["wide"], "lens_distortion", -0.2)
    cal = Calibrator(distortion="k1", refine=True, centres={c: (500.0, 375.0) for c in exp.obs.cameras}).fit(exp.obs)
    assert cal.rms < 1e-9
    assert all(abs(e.value + 0.2) < 1e-9 for e in cal.parameters.values())


@pytest.mark.parametrize("effect, design, strength, seed", [
    ("lens_distortion", "wide", 0.3, 3), ("control_point_error", "standard", 0.3, 4), ("camera_motion", "standard",
                                                                                      None, 5)])
def test_each_effect_is_found_on_its_hidden_effect_recording(tmp_path, effect, design, strength, seed):
    d = DESIGNS[design]
    value = 0.0 if strength is None else value_for_strength(effect, strength, design=d, seed=seed)
    write_dlt_hidden_case(tmp_path / "case", effect, value, design=d, seed=seed)
    dg = diagnose(tmp_path / "case")
    assert dg.verdict == effect and dg.ranking.rows[0].id == effect
    assert dg.final.rms <= 1.2 * d.sigma
    est = dg.final.global_estimates()
    if effect == "lens_distortion":
        for cam in ("cam1", "cam2"):
            lo, hi = est[f"k1[{cam}]"].ci95
            assert lo <= value <= hi
    elif effect == "control_point_error":
        assert dg.final.choices == {"control_point_error": "G23"}
        lo, hi = est["offset_X[G23]"].ci95          # the survey was moved by +0.8 value in X
        assert lo <= -0.8 * value <= hi
        assert "Bonferroni" in dg.ranking.rows[0].p_method
    else:
        # the restriction: far fewer parameters, the checkpoint reconstructed better
        assert dg.final.n_parameters < 0.5 * dg.base.n_parameters
        before, after = (next(r["error_m"] for r in dg.checks[k] if r["check"].startswith("checkpoint"))
                         for k in ("base", "final"))
        assert after < before


def test_no_effect_with_hand_held_cameras(tmp_path):
    write_dlt_hidden_case(tmp_path / "case", None, design=DESIGNS["standard"], seed=0)
    dg = diagnose(tmp_path / "case")
    assert dg.verdict == "none" and not dg.unexplained
    cm = next(r for r in dg.ranking.rows if r.id == "camera_motion")
    assert cm.delta_aic > -10      # jitter from frame to frame: smoothing saves nothing


def test_control_point_error_p_value_is_bonferroni_corrected_and_conservative():
    """Under the null (no wrong point) the likelihood ratio is the largest over the control points;
    its p-value is the chi-square(3) tail times the number of points (Bonferroni).  Over 12 null
    recordings none reaches the decision level (0.01 / 3 effects); the uncorrected tail of the best
    point would have been below 0.05 in some of them (the search over 41 points)."""
    cpe = get_effect("control_point_error")
    exp0 = noise_free(DESIGNS["standard"], None, 0.0, seed=0)
    p_corr, lrs = [], []
    for seed in range(12):
        rng = np.random.default_rng(100 + seed)
        exp = exp0.simulate({}, [], 0.5 * rng.standard_normal(exp0.groups.size))
        row = rank_effects(exp, evaluate_model(exp, []), [], [cpe]).rows[0]
        m = row.model.fit.extra["alternatives"]["control_point_error"]
        assert m == len(exp.candidate_points()) > 30 and f"Bonferroni over {m}" in row.p_method
        assert row.p_value == pytest.approx(min(1.0, m * stats.chi2.sf(row.lr, 3)) if row.lr > 0 else 1.0)
        p_corr.append(row.p_value)
        lrs.append(row.lr)
    assert min(p_corr) > 0.01 / 3
    assert max(lrs) > stats.chi2.ppf(0.95, 3)


def test_cli_on_the_bundled_demo_writes_the_json_of_cases_md(tmp_path, capsys):
    out = tmp_path / "d.json"
    assert main(["diagnose", DEMO, "--json", str(out), "--report", str(tmp_path / "r.html"), "--quiet"]) == 0
    doc = json.loads(out.read_text())
    assert list(doc)[:7] == CONTRACT_KEYS
    assert doc["experiment"] == "dlt" and doc["missing_effect"] == "camera_motion"
    assert [r["effect"] for r in doc["ranking"]][0] == "camera_motion"
    assert doc["noise_rms"] == 0.5 and doc["unexplained"] is False
    checks = [r["check"] for r in doc["checks"]["final"]]
    assert checks[:2] == ["landmarks: reprojection rms", "checkpoint G23"]
    assert "verdict: missing effect: camera_motion" in capsys.readouterr().out


def test_bad_input_is_reported_by_name(tmp_path, capsys):
    case = tmp_path / "case"
    write_dlt_hidden_case(case, None, design=DESIGNS["standard"], seed=1)
    images = case / "images.csv"
    lines = images.read_text().splitlines()
    head = [i for i, ln in enumerate(lines) if ln.startswith("frame,")][0]
    frame, camera, pid, x, y = lines[head + 1].split(",")
    lines.append(",".join([frame, camera, pid, x, y]))      # the same point digitized twice
    images.write_text("\n".join(lines) + "\n")
    exp = experiment_factory("dlt")(load_case(case))
    issues = [r for r in exp.checks({}, []) if r["check"].startswith("case")]
    assert any(f"id {pid} digitized 2 times" in r["message"] and "images.csv" in r["message"] for r in issues)
    # a recording where no frame has six control points
    control = case / "control.csv"
    rows = control.read_text().splitlines()
    head = [i for i, ln in enumerate(rows) if ln.startswith("id,")][0]
    control.write_text("\n".join(rows[:head + 6]) + "\n")
    assert main(["diagnose", str(case), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "no frame could be calibrated" in err and len(err.strip().splitlines()) == 1


def test_a_frame_whose_left_out_outliers_cost_its_calibration_keeps_them(tmp_path):
    """Tangential distortion (outside the library) on the wide design: the gross errors the engine finds
    lie in the image corners, and in frame 14 of camera 2 the 11 control points left give a degenerate
    linear system.  That frame is calibrated with its outliers kept instead of the whole fit failing
    ('frames the base model calibrates lost their calibration'), which ended the diagnosis of this case."""
    from analysis.dlt.benchmark_cases import DESIGNS, value_for_strength, write_dlt_hidden_case

    design = DESIGNS["wide"]
    value = value_for_strength("tangential", 2.0, design=design, seed=832, sign=1)
    folder = write_dlt_hidden_case(tmp_path / "case", "tangential", value, design=design, noise="white",
                                   seed=832, known_sigma=True)
    exp = DLTExperiment.from_case(load_case(folder))
    kept = {"G06", "G15", "G30", "G33", "G34", "G36", "G37", "G38", "G41", "G42", "G46"}
    rows = [i for i, (f, c, _) in enumerate(exp._rows) if (f, c) == (14, "cam2")]
    out = [i for i in rows if exp._rows[i][2] not in kept]
    assert len(rows) == 20 and len(out) == 9
    weights = np.ones(np.asarray(exp.groups).size)
    weights[2 * np.array(out)] = weights[2 * np.array(out) + 1] = 0.0
    skip = np.zeros(len(exp.obs), dtype=bool)
    skip[exp._obs_row[out]] = True
    alone = exp._calibrate([], (), skip)                # the premise: the 11 left give no calibration
    assert any(i.kind == "degenerate" and "frame 14, camera cam2" in str(i) for i in alone.issues)
    fit = exp.fit([], weights=weights)
    assert np.all(np.isfinite(fit.residuals))


def test_refits_with_outliers_left_out_judge_degeneracy_at_the_recordings_noise_level(tmp_path):
    """Without a declared sigma the linear DLT estimates the noise behind Eq. 1.6's data error from its
    batch; a refit with outliers left out would estimate a lower one and judge other frames degenerate
    (the whole fit then failed on a misdeclared-noise case: 'frames the base model calibrates lost
    their calibration').  The experiment fixes the level at its construction."""
    folder = write_dlt_hidden_case(tmp_path / "case", None, design=DESIGNS["standard"], seed=0)
    exp = DLTExperiment.from_case(load_case(folder)).with_sigma(None)
    level = exp._base.linear.noise_px
    assert np.isfinite(level) and level > 0
    rx = np.abs(exp._base.residuals.control.rx)
    slot = exp._slot
    # in every frame its two largest x residuals
    rows = np.concatenate([np.flatnonzero(slot == g)[np.argsort(-rx[slot == g])[:2]] for g in np.unique(slot)])
    weights = np.ones(np.asarray(exp.groups).size)
    weights[2 * rows] = weights[2 * rows + 1] = 0.0
    exp.fit([], weights=weights)
    assert exp.calibration([]).linear.noise_px == level
    # the Calibrator itself: the given level replaces the batch's estimate, a declared sigma both
    free = Calibrator(refine=True).fit(exp.obs).linear
    fixed = Calibrator(refine=True, noise_level_px=3.0 * level).fit(exp.obs).linear
    declared = Calibrator(refine=True, sigma_px=0.5, noise_level_px=3.0 * level).fit(exp.obs).linear
    assert free.noise_px == pytest.approx(level) and fixed.noise_px == 3.0 * level and declared.noise_px == 0.5
    assert np.nanmax(fixed.rho) == pytest.approx(3.0 * np.nanmax(free.rho))
