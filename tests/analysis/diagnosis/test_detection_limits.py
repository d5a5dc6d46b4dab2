"""Detection limits ("absent or too weak to see", analysis/diagnosis/detection.py): the smallest
strength of every effect left out that the data would detect.

Checked against the closed form on the linear toy (tests/analysis/diagnosis/toy.py) and against
Monte-Carlo frequencies (found about half the time at the limit), and on turn tracks (closed-form
circles of analysis.track.synthetic): below the limit not found, at twice the limit found.
The rates over more seeds and effects: benchmarks/bench_diagnosis.py --detection."""
import json

import numpy as np
import pytest

from analysis.diagnosis import diagnose
from analysis.diagnosis.detection import lr_threshold
from analysis.fitting.distributions import chi2_ppf
from analysis.track.synthetic import DESIGNS, write_turn_case

from .toy import CURVE, SHIFT, ToyExperiment, toy_data


def test_threshold_is_the_engines_level_and_aic_rule():
    assert lr_threshold(0.01, 1, 0, 1) == pytest.approx(chi2_ppf(0.99, 1), rel=1e-8)        # 6.63
    assert lr_threshold(0.01, 0, 1, 1) == pytest.approx(chi2_ppf(0.98, 1), rel=1e-8)        # 0.5 chi2(0) + 0.5 chi2(1)
    assert lr_threshold(0.5, 1, 0, 2) == 4.0                                                 # ΔAIC < 0 binds


def _toy_limit(exp, sigma, level):
    """Closed form: sqrt(c / |(I - P_X) cos 3x|^2 / sigma^2) for the shift effect."""
    X = np.column_stack([np.ones_like(exp.x), exp.x])
    j = -np.cos(3.0 * exp.x)
    r = j - X @ np.linalg.lstsq(X, j, rcond=None)[0]
    return np.sqrt(lr_threshold(level, 1, 0, 1) / (r @ r / sigma ** 2))


def test_toy_limit_matches_the_closed_form_and_is_reached_about_half_the_time():
    exp = toy_data(seed=0, sigma=0.1)
    d = diagnose(exp, candidates=[SHIFT], profiles="none", correlated_noise=False)   # white: rho = 0
    (lim,) = [x for x in d.detection_limits if x.effect == "shift"]
    L = _toy_limit(exp, 0.1, 0.01)
    assert lim.parameters[0].limit == pytest.approx(L, rel=1e-4) and lim.parameters[0].side == "both"
    found = []
    for seed in range(1, 21):
        e = toy_data(seed=seed, sigma=0.1)
        y = e.y + L * np.cos(3.0 * e.x)
        found.append(diagnose(ToyExperiment(e.x, y, e.groups, 0.1), candidates=[SHIFT],
                              profiles="none", correlated_noise=False).missing_effect == "shift")
    assert 0.25 <= np.mean(found) <= 0.75      # P(|Z + sqrt(c)| > sqrt(c)) = 0.50 at the limit


def test_a_bound_effect_limit_uses_the_mixture_and_an_added_effect_has_none(tmp_path):
    exp = toy_data(seed=2, sigma=0.1, beta=0.5)
    d = diagnose(exp, candidates=[CURVE, SHIFT], profiles="none")
    assert d.missing_effect == "curve"
    ids = [x.effect for x in d.detection_limits]
    assert ids == ["shift"]                    # curve is in the model: no limit
    doc = d.to_json()
    assert set(doc["detection_limits"]) == {"shift"} and doc["detection_limits"]["shift"]["parameters"]["gamma"]
    json.dumps(doc)
    nothing = diagnose(toy_data(seed=3, sigma=0.1), candidates=[CURVE], profiles="none")
    (c,) = nothing.detection_limits
    assert c.parameters[0].side == "above" and c.lr_threshold == pytest.approx(chi2_ppf(0.98, 1), rel=1e-8)
    assert "curve: not found; detectable from beta >= " in nothing.summary()
    assert "curve: not found; detectable from beta &gt;= " in nothing.report(tmp_path / "r.html").read_text()


def _turn(tmp_path, name, e, seed):
    folder = tmp_path / name
    write_turn_case(folder, "penetration" if e else None, e, design=DESIGNS["sweep"], sigma=0.02, seed=seed)
    return diagnose(folder, candidates=["penetration"])


def test_turn_track_penetration_below_the_limit_is_not_found_at_twice_it_is(tmp_path):
    null = _turn(tmp_path, "null", 0.0, 0)
    (lim,) = null.detection_limits
    L = lim.parameters[0].limit
    assert lim.effect == "penetration" and lim.parameters[0].side == "above" and 1e-5 < L < 1e-3
    assert f"penetration: not found; detectable from e >= {L:.3g} m" in null.summary()
    weak = _turn(tmp_path, "weak", 0.5 * L, 1)
    assert weak.missing_effect is None
    (wl,) = weak.detection_limits
    assert 0.5 * L < wl.parameters[0].limit        # the true strength lies below the reported limit
    found = 0
    for seed in (2, 3, 4):
        d = _turn(tmp_path, f"strong{seed}", 2.0 * L, seed)
        if d.missing_effect == "penetration":
            found += 1
            lo, hi = d.final.global_estimates()["e"].ci95
            assert lo <= 2.0 * L <= hi
            assert not d.detection_limits
    assert found >= 2


def test_straight_run_limits_are_where_the_noise_free_likelihood_ratio_reaches_the_threshold(tmp_path):
    """Each library effect of the plain straight run (the plain ODE of analysis.pointmass.independent, no model
    code) at the limit its no-effect case reports: the base model's misfit to the noise-free run, lambda =
    rss / sigma^2 (the likelihood ratio of noise-free data), is the engine's threshold c; lambda / c within
    0.8-1.25 puts the rate found at the limit between about 40 and 60 %, "about half the time" (a drag crisis
    at the critical speed the limit was computed at)."""
    from analysis.diagnosis.engine import load_experiment
    from analysis.pointmass.hidden_effects import NULL_OF
    from analysis.pointmass.independent import RUNS, effect_truth, write_plain_case

    run = RUNS["straight_run"]
    d = diagnose(write_plain_case(tmp_path / "null", run, seed=5000))
    limits = {x.effect: x for x in d.detection_limits}
    assert set(limits) == {"velocity_friction", "reynolds_drag", "load_friction"}
    for effect, x in limits.items():
        p = x.parameters[0]
        truth = effect_truth(run, effect, NULL_OF[effect] + p.limit, v_crit=p.at.get("v_crit"))
        clean = load_experiment(write_plain_case(tmp_path / effect, run, truth, noise_kind=None))
        lam = clean.fit([]).rss / run.sigma ** 2
        assert 0.8 <= lam / x.lr_threshold <= 1.25, (effect, lam, x.lr_threshold)
    # a drag crisis's v_crit means nothing at f = 0: its threshold is the engine's own test, the bootstrap of
    # the maximum LR over v_crit (Davies), above the mixture's; the draws are the ranking's (same p-value)
    from analysis.diagnosis.detection import davies_threshold
    from analysis.diagnosis.nuisance import null_draws
    from analysis.pointmass.effects import EFFECTS

    crisis = limits["reynolds_drag"]
    level = d.rankings[-1].threshold
    assert crisis.lr_threshold > 1.2 * lr_threshold(level, 0, 1, 2)
    assert crisis.lr_threshold == davies_threshold(d.experiment, d.final, [], EFFECTS["reynolds_drag"], level)
    row = next(r for r in d.rankings[-1].rows if r.id == "reynolds_drag")
    draws = null_draws(d.experiment, d.final, [], EFFECTS["reynolds_drag"], rng=np.random.default_rng(0))
    assert row.p_value == (1 + np.sum(draws >= row.lr)) / (1 + draws.size)
    assert (1 + np.sum(draws >= crisis.lr_threshold * 1.0001)) / (1 + draws.size) < level
    assert (1 + np.sum(draws >= crisis.lr_threshold * 0.9999)) / (1 + draws.size) >= level


def test_detection_table_counts_by_hand_and_gives_a_per_case_limit_as_median_and_range(capsys):
    from analysis.diagnosis.benchmark import detection_table

    def rec(limit, significant, in_final, reported, value=1.0):
        return {"kind": "dlt", "effect": "camera_sync", "factor": 1.0, "limit": limit, "value": value, "null": 0.0,
                "significant": significant, "named": in_final, "anything_named": significant, "in_final": in_final,
                "reported_limit": reported}

    text = detection_table([rec(1e-3, True, True, None), rec(2e-3, False, False, 3.0), rec(3e-3, True, False, 0.5)])
    row = next(line for line in text.splitlines() if "camera_sync" in line).split()
    # significant 2 of 3, named 1, anything 2; of the 2 not found with a limit, 1 had its truth below it
    assert row[3:9] == ["0.002", "(0.001-0.003)", "2/3", "1/3", "2/3", "1/2"]
    same = detection_table([rec(1e-3, True, True, None)] * 2)
    assert "0.001 " in same and "(" not in same.splitlines()[-1]


def test_the_bench_refuses_an_unknown_effect_in_one_line(capsys):
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[3] / "benchmarks" / "bench_diagnosis.py"
    spec = importlib.util.spec_from_file_location("bench_diagnosis_for_detection_test", path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    assert bench.main(["--detection", "1", "--effects", "velocity_friction", "drag_crisis"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "drag_crisis" in err and "reynolds_drag" in err
