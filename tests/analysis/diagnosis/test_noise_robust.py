"""Noise that is not as declared must not make a discovery (a handful of null cases per kind of noise;
the false-positive rates over >= 50 cases per kind are in benchmarks/bench_diagnosis.py --noise-study).

The linear toy experiment (tests/analysis/diagnosis/toy.py: 4 series of 25 points, sigma 0.1) with the
effects `curve` (beta x^2) and `shift` (gamma cos 3x); its fits are closed-form fast.  Then turn tracks,
and traverses and straight runs from the plain point-mass ODE (analysis/pointmass/independent.py), one
case per kind of noise."""
import re

import numpy as np
import pytest

from analysis.diagnosis import diagnose
from analysis.diagnosis.whiteness import check_declared_noise
from analysis.track.synthetic import DESIGNS, write_turn_case

from .toy import CURVE, SHIFT, ToyExperiment, toy_data

CANDIDATES = [CURVE, SHIFT]
SEEDS = range(5)


def with_outliers(exp, k=3, size=10.0, seed=0):
    """``k`` components ``size`` sigma off (signs at random), away from the series' ends."""
    rng = np.random.default_rng(seed + 100)
    y = exp.y.copy()
    inner = [i for i in range(y.size) if 2 <= i % 25 <= 22]
    for i in rng.choice(inner, size=k, replace=False):
        y[i] += size * exp.sigma * rng.choice([-1.0, 1.0])
    return ToyExperiment(exp.x, y, exp.groups, exp.sigma)


@pytest.mark.parametrize("seed", SEEDS)
def test_noise_declared_two_times_too_low_is_reported_not_an_effect(seed):
    exp = toy_data(seed=seed, sigma=0.1)
    exp.sigma = 0.05                                    # the case says half the true noise
    d = diagnose(exp, candidates=CANDIDATES)
    assert d.verdict == "noise_misdeclared" and d.missing_effect is None and not d.unexplained
    assert d.noise_check.misdeclared and d.noise_check.declared == 0.05
    assert d.noise_rms == pytest.approx(0.1, rel=0.2) and not d.noise_known
    text = d.verdict_text()
    assert "probably misdeclared" in text and f"estimated sigma = {d.noise_rms:.4g}" in text
    doc = d.to_json()
    assert doc["noise_check"]["misdeclared"] and doc["missing_effect"] is None
    assert doc["noise_rms"] == pytest.approx(d.noise_rms)


def test_an_effect_is_still_found_against_the_estimated_noise():
    exp = toy_data(seed=7, sigma=0.1, beta=0.4)
    exp.sigma = 0.05
    d = diagnose(exp, candidates=CANDIDATES)
    assert d.verdict == "curve" and d.noise_check.misdeclared
    lo, hi = d.final.global_estimates()["beta"].ci95
    assert lo <= 0.4 <= hi
    assert any("probably too low" in n for n in d.notes)


@pytest.mark.parametrize("seed", SEEDS)
def test_declared_noise_that_is_right_is_not_questioned_even_when_correlated(seed):
    for rho in (0.0, 0.6):
        exp = toy_data(seed=seed, sigma=0.1, rho=rho)
        c = check_declared_noise(exp.residuals({"c0": 0.3, "c1": 0.7}, []), exp.groups, 0.1)
        assert not c.misdeclared and c.used == 92


@pytest.mark.parametrize("seed", SEEDS)
def test_no_false_discovery_under_ar1_noise(seed):
    d = diagnose(toy_data(seed=seed, sigma=0.1, rho=0.6), candidates=CANDIDATES)
    assert d.missing_effect is None and d.verdict == "none"


@pytest.mark.parametrize("seed", SEEDS)
def test_no_false_discovery_with_three_outliers_at_ten_sigma(seed):
    exp = with_outliers(toy_data(seed=seed, sigma=0.1), seed=seed)
    d = diagnose(exp, candidates=CANDIDATES)
    assert d.missing_effect is None and d.verdict == "none"
    assert len(d.outliers) == 3 and not d.noise_check.misdeclared


def test_turn_tracks_with_the_noise_declared_too_low(tmp_path):
    """A real kind: five surveyed turns with 40 mm survey noise declared as 20 mm."""
    folder = tmp_path / "case"
    write_turn_case(folder, None, design=DESIGNS["sweep"], sigma=0.04, seed=3)
    toml = folder / "case.toml"
    toml.write_text(re.sub(r"sigma_xy = [0-9.e-]+", "sigma_xy = 0.02", toml.read_text()))
    d = diagnose(folder)
    assert d.verdict == "noise_misdeclared" and d.missing_effect is None and not d.outliers
    assert d.noise_rms == pytest.approx(0.04, rel=0.15)



def test_a_smooth_misfit_is_not_hidden_in_the_estimated_noise():
    """With sigma estimated (a misdeclared noise level) the final rms is also judged against the white
    part found without a model: white residuals at that level pass, a smooth misfit of 1 sigma on top
    of them does not (the rms is then sqrt(2) x the white part, about 4 standard errors at m = 140)."""
    from analysis.diagnosis.whiteness import NoiseCheck, above_white_part

    rng = np.random.default_rng(4)
    check = NoiseCheck(declared=0.5, robust=1.0, used=140, misdeclared=True)
    white = rng.standard_normal(150)
    assert above_white_part(white, None, check) is None
    smooth = white + np.sqrt(2.0) * np.sin(np.linspace(0.0, 6.0 * np.pi, 150))
    why = above_white_part(smooth, None, check)
    assert why and "white part of the noise" in why
    # a known numerical error of that size is no misfit
    assert above_white_part(smooth, None, check, model_error=1.0) is None


def test_an_outside_effect_under_misdeclared_noise_stays_unexplained(tmp_path):
    """Runs whose radii are each off by their own factor (outside the library), 40 mm noise declared as
    20 mm: the diagnosis estimates sigma, and the spread of the radii must not vanish into that
    estimate (before the check: noise_misdeclared, nothing left over)."""
    from analysis.track.benchmark_cases import run_independent_case

    rec = run_independent_case({"effect": "radius_scatter", "strength": 3.0, "noise_kind": "misdeclared",
                                "design": "sweep", "seed": 9087, "sign": -1})
    assert rec["unexplained"] and rec["missing_effect"] is None
    assert rec["verdict"] == "unexplained"


# -- straight runs and traverses from the plain point-mass ODE (analysis/pointmass/independent.py) --
@pytest.mark.parametrize("noise_kind", ["white", "ar", "outliers", "misdeclared"])
def test_plain_traverse_under_each_kind_of_noise_names_no_effect(tmp_path, noise_kind):
    from analysis.pointmass.independent import RUNS, write_plain_case

    d = diagnose(write_plain_case(tmp_path / "case", RUNS["traverse"], noise_kind=noise_kind, seed=11))
    assert d.missing_effect is None
    if noise_kind == "misdeclared":
        assert d.verdict == "noise_misdeclared" and d.noise_rms == pytest.approx(0.04, rel=0.2)
    else:
        assert d.verdict == "none"
    assert len(d.outliers) == (3 if noise_kind == "outliers" else 0)
    limits = {x.effect: x for x in d.detection_limits}      # load_friction: not applicable on a plane
    assert set(limits) == {"velocity_friction", "reynolds_drag"}
    crisis = limits["reynolds_drag"].parameters[0]
    assert crisis.name == "drag_drop" and crisis.side == "above" and set(crisis.at) == {"v_crit"}
    assert 0 < crisis.limit < 0.95 and "m/s" in limits["reynolds_drag"].text()


@pytest.mark.parametrize("noise_kind", ["ar", "outliers"])
def test_plain_straight_run_with_correlated_timing_or_three_gross_errors_names_no_effect(tmp_path, noise_kind):
    """24 photocells: three gross errors are more than the 5 % the engine leaves out as outliers (they may
    leave the residuals 'unexplained'), but no effect is named for them."""
    from analysis.pointmass.independent import RUNS, write_plain_case

    d = diagnose(write_plain_case(tmp_path / "case", RUNS["straight_run"], noise_kind=noise_kind, seed=11))
    assert d.missing_effect is None and d.verdict in ("none", "unexplained")


def test_a_rough_base_misfit_does_not_set_the_declared_noise_aside_for_good():
    """An effect that alternates from point to point (a zigzag of 1.5 sigma) raises the base residuals'
    second differences as noise 3.6 x the declared would, so the check sets the declared sigma aside; once
    the zigzag is found, the residuals agree with it again and the diagnosis is repeated with the declared
    sigma, at which the three gross errors of 10 sigma are left out."""
    from analysis.fitting import Parameter

    from .toy import ToyEffect

    class Zigzag(ToyEffect):
        def shape(self, values, x):
            return values["zig"] * np.cos(12.0 * np.pi * (x + 1.0))     # (-1)^i on the toy's 25 points

    zigzag = Zigzag("zigzag", ("toy",), (Parameter("zig", 0.1, -1.0, 1.0),), null_values=(0.0,), signature="x")
    clean = toy_data(seed=3, sigma=0.1)
    exp = with_outliers(ToyExperiment(clean.x, clean.y + 0.15 * np.cos(12.0 * np.pi * (clean.x + 1.0)), clean.groups,
                                      0.1), seed=3)
    d = diagnose(exp, candidates=CANDIDATES + [zigzag])
    assert d.missing_effect == "zigzag" and not d.unexplained
    assert d.noise_known and d.final.noise.sigma == 0.1
    assert not d.noise_check.misdeclared and d.noise_check.ratio == pytest.approx(1.0, abs=0.3)
    planted = np.flatnonzero(np.abs(exp.y - clean.y - 0.15 * np.cos(12.0 * np.pi * (clean.x + 1.0))) > 0.5)
    assert planted.size == 3 and set(planted) <= {o["index"] for o in d.outliers}
    assert d.final.rms < 1.2 * 0.1
    assert any("run again with the declared sigma" in n for n in d.notes)


def test_points_left_out_on_the_base_misfit_are_taken_back_when_the_effect_fits_them():
    """A transient at the start of every series (1.5 decaying over 0.05 in x: the first point 15 sigma up,
    the second 3 sigma) puts the first point of one series farther than 5 sigma off its neighbours' local
    quadratic on the base model, so it is left out with the three gross errors of 10 sigma inside the
    series; once the transient is found that point lies within the noise of the model and is taken back,
    while the gross errors stay out."""
    from analysis.fitting import Parameter

    from .toy import ToyEffect

    class Start(ToyEffect):
        def shape(self, values, x):
            return values["a"] * np.exp(-(x + 1.0) / 0.05)

    start = Start("start", ("toy",), (Parameter("a", 0.1, -5.0, 5.0),), null_values=(0.0,), signature="x")
    clean = toy_data(seed=4, sigma=0.1)
    transient = 1.5 * np.exp(-(clean.x + 1.0) / 0.05)
    exp = with_outliers(ToyExperiment(clean.x, clean.y + transient, clean.groups, 0.1), seed=4)
    planted = set(np.flatnonzero(np.abs(exp.y - clean.y - transient) > 0.5))
    said = []
    d = diagnose(exp, candidates=CANDIDATES + [start], progress=said.append)
    assert "leaving out 4 outlier(s); refitting the base model" in said
    assert any(s.startswith("taking back 1 point(s)") for s in said)
    assert d.missing_effect == "start" and not d.unexplained
    assert len(planted) == 3 and {o["index"] for o in d.outliers} == planted
    assert d.final.values["a"] == pytest.approx(1.5, abs=3 * d.final.fit.parameters["a"].stderr)


def _line(x, y, sigma=0.1):
    return ToyExperiment(np.asarray(x, float), np.asarray(y, float), np.zeros(len(x), dtype=int), sigma)


def test_a_point_left_out_comes_back_only_close_to_the_models_prediction():
    """One series of 8 points on a line, the last left out: the line through the other 7 predicts it with
    a spread of sigma sqrt(h), h = 1/7 + (x - mean)^2 / Sxx = 0.714.  That spread is not allowed for: 4.5
    sigma off the prediction the point is taken back, 5.5 sigma off it stays out (with the spread allowed
    for, 5.5 / sqrt(1.714) = 4.2 would have brought it back)."""
    from analysis.diagnosis.engine import _model_outliers
    from analysis.diagnosis.model_fit import evaluate_model

    x = np.linspace(-1.0, 1.0, 8)
    others = x[:-1]
    h = 1 / 7 + (x[-1] - others.mean()) ** 2 / np.sum((others - others.mean()) ** 2)
    assert h == pytest.approx(0.7143, abs=1e-4)
    flagged = np.zeros(8, dtype=bool)
    flagged[-1] = True
    for off, back in ((4.5, True), (5.5, False)):
        y = 0.3 + 0.7 * x
        y[-1] += off * 0.1
        exp = _line(x, y)
        model = evaluate_model(exp, [], weights=(~flagged).astype(float))
        assert abs(model.residuals[-1]) / 0.1 == pytest.approx(off, abs=1e-6)
        judged = _model_outliers(exp, model, flagged, readmit=flagged)
        assert (not judged[-1]) is back, off


def test_a_point_that_alone_fixes_a_parameter_is_not_taken_back():
    """The transient of the start of a series seen only by its first point: left out, nothing else
    determines the transient's size, so the fit cannot judge the point (its row lies outside the others'
    row space) and it stays out, however well the fitted value happens to match."""
    from analysis.diagnosis.engine import _model_outliers
    from analysis.diagnosis.model_fit import evaluate_model
    from analysis.fitting import Parameter

    from .toy import ToyEffect

    class FirstOnly(ToyEffect):
        def shape(self, values, x):
            return values["a"] * (x <= -1.0 + 1e-12)

    first = FirstOnly("first", ("toy",), (Parameter("a", 2.0, -5.0, 5.0),), null_values=(0.0,))
    x = np.linspace(-1.0, 1.0, 25)
    exp = _line(x, 0.3 + 0.7 * x + 2.0 * (x <= -1.0 + 1e-12))
    flagged = np.zeros(25, dtype=bool)
    flagged[0] = True
    model = evaluate_model(exp, [first], weights=(~flagged).astype(float))
    assert abs(model.residuals[0]) < 0.1       # the start value stands, and matches: no evidence either way
    assert _model_outliers(exp, model, flagged, readmit=flagged)[0]


def test_a_parameter_the_data_do_not_determine_flags_no_clean_point():
    """A dead effect (a zero column in the Jacobian) on clean data: the leverages come from the fit's rank,
    so no point's allowance shrinks towards zero and nothing is flagged."""
    from analysis.diagnosis.engine import _model_outliers
    from analysis.diagnosis.model_fit import evaluate_model

    from .toy import DEAD

    for seed in range(6):
        exp = toy_data(seed=seed, sigma=0.1)
        model = evaluate_model(exp, [DEAD])
        assert not _model_outliers(exp, model, np.zeros(exp.y.size, dtype=bool)).any(), seed
