"""Effects that fit but stand in for something else (analysis/diagnosis/suspicion.py).

Outside-library cases made without the project's model or case code:

- a straight run with a constant head wind (test_structure.head_wind_case: Eq. 2.17-2.21 with the
  drag on the air speed v + w, integrated by scipy's solve_ivp): a drag crisis absorbs it with
  white residuals, but its critical speed is pushed to the end of the speeds the run covers;
- a turn track whose survey frame is rotated by 6 deg about an axis in the slope plane and scaled
  by 1.5 %: circle arcs of Howe's radius r = R cos(edge) (Eq. 4.9), tilted, projected back onto
  the plane and scaled, written as a turn_track case by hand.
Both must end with ``unexplained = true``, the effects found kept, the reason naming effect and check.
"""
import json
from dataclasses import dataclass
import math

import numpy as np
import pytest

from analysis.diagnosis import diagnose
from analysis.diagnosis.suspicion import Suspicion, loo_statistics, range_suspicions
from analysis.fitting import Parameter

from .test_structure import head_wind_case
from .toy import ToyEffect, ToyExperiment, toy_data

R_SIDECUT, D_SIDECUT, SIGMA_XY = 15.8, 0.02025, 0.01


def survey_frame_case(folder, *, tilt_deg=6.0, scale=1.015, seed=2):
    """Five runs at 12-40 deg edge angle, 30 points over 30 m each, on Howe's circles, seen in a survey
    frame tilted by ``tilt_deg`` about the slope plane's x axis and scaled by ``scale``."""
    rng = np.random.default_rng(seed)
    tilt = math.radians(tilt_deg)
    runs, rows = [], []
    for i, edge in enumerate((12.0, 18.0, 25.0, 32.0, 40.0)):
        r = R_SIDECUT * math.cos(math.radians(edge))
        heading = rng.uniform(-math.pi, math.pi)
        turn = 1.0 if i % 2 == 0 else -1.0
        s = np.linspace(0.0, 30.0, 30)
        th = heading + turn * s / r
        x = turn * r * (np.sin(th) - math.sin(heading))
        y = -turn * r * (np.cos(th) - math.cos(heading))
        # the survey frame: rotated about x (the track's y leaves the plane by the tilt), projected, scaled
        xs, ys = scale * x, scale * y * math.cos(tilt)
        xs = xs + SIGMA_XY * rng.standard_normal(s.size)
        ys = ys + SIGMA_XY * rng.standard_normal(s.size)
        runs.append(f"{i + 1},{edge}\n")
        rows += [f"{i + 1},{a:.6f},{b:.6f}\n" for a, b in zip(xs, ys)]
    folder.mkdir(parents=True)
    (folder / "case.toml").write_text(
        'experiment = "turn_track"\ntitle = "survey frame tilted and scaled (outside the library)"\n'
        f'[known]\nsidecut_radius = {R_SIDECUT}\nsidecut_depth = {D_SIDECUT}\nslope_deg = 13.0\n'
        '[data]\nruns = "runs.csv"\ntracks = "tracks.csv"\n'
        f'[noise]\nsigma_xy = {SIGMA_XY}\n')
    (folder / "runs.csv").write_text("run,edge_deg\n" + "".join(runs))
    (folder / "tracks.csv").write_text("run,x,y\n" + "".join(rows))
    return folder


def test_a_head_wind_absorbed_by_a_drag_crisis_is_flagged(tmp_path):
    d = diagnose(head_wind_case(tmp_path / "wind"))
    assert d.final.effects and d.final.effects[0] == "reynolds_drag"      # found, and kept
    assert d.unexplained and d.verdict == "unexplained"
    assert d.missing_effect == "reynolds_drag"
    checks = {(s.effect, s.check) for s in d.suspicions}
    assert ("reynolds_drag", "physical_range") in checks
    assert any("v_crit" in s.reason for s in d.suspicions)
    doc = json.loads(json.dumps(d.to_json()))
    assert doc["unexplained"] is True and doc["suspicious"][0]["effect"] == "reynolds_drag"
    assert "stand-in" in d.verdict_text()
    assert "Effects that look like a stand-in" in d.report(tmp_path / "r.html").read_text()


def test_a_tilted_and_scaled_survey_frame_is_flagged(tmp_path):
    """effective_radius (1.3 %) then penetration are stacked; the residuals fail the variance test and the
    stack does not predict a left-out run (chi^2 88 on 28 degrees of freedom for run 4 at seed 2)."""
    d = diagnose(survey_frame_case(tmp_path / "frame"))
    assert len(d.final.effects) >= 2                          # the stack is kept ...
    assert d.unexplained and d.verdict == "unexplained"       # ... but the diagnosis does not rest on it
    loo = [s for s in d.suspicions if s.check == "leave_one_out"]
    assert loo and loo[0].effect == d.final.effects[-1] and "does not predict run" in loo[0].reason
    assert "suspicious: the stack" in d.verdict_text()


def test_the_same_survey_without_tilt_and_scale_is_not_suspicious(tmp_path):
    """The generator's circles as they are: no effect, nothing suspicious."""
    d = diagnose(survey_frame_case(tmp_path / "plain", tilt_deg=0.0, scale=1.0))
    assert d.verdict == "none" and not d.unexplained and d.suspicions == []


# -- the checks on the toy (4 series x 25 points, sigma 0.1) ------------------------------------
@dataclass(frozen=True)
class Quadratic(ToyEffect):
    def shape(self, values, x):
        return values["q"] * x ** 2


def test_range_check_outside_and_at_a_bound():
    """A curvature of 0.5 (y + 0.5 x^2) fitted where its physical range is [-0.2, 0.2]: outside; with the fit
    bounded at 0.3 the value sits on the bound: pushed to the end; with a wide range: nothing."""
    base = toy_data(seed=5, sigma=0.1)
    exp = ToyExperiment(base.x, base.y + 0.5 * base.x ** 2, base.groups, 0.1)
    from analysis.diagnosis.model_fit import evaluate_model

    narrow = Quadratic("quadratic", ("toy",), (Parameter("q", 0.1, -5.0, 5.0),), null_values=(0.0,),
                   physical=(("q", -0.2, 0.2),))
    m = evaluate_model(exp, [narrow])
    (s,) = range_suspicions(exp, m, [narrow])
    assert s.check == "physical_range" and "outside its physical range" in s.reason
    bounded = Quadratic("quadratic", ("toy",), (Parameter("q", 0.1, -5.0, 0.3),), null_values=(0.0,),
                    physical=(("q", -1.0, 1.0),))
    m = evaluate_model(exp, [bounded])
    (s,) = range_suspicions(exp, m, [bounded])
    assert "reaches the bound 0.3" in s.reason
    wide = Quadratic("quadratic", ("toy",), (Parameter("q", 0.1, -5.0, 5.0),), null_values=(0.0,),
                 physical=(("q", -1.0, 1.0),))
    assert range_suspicions(exp, evaluate_model(exp, [wide]), [wide]) == []


def test_leave_one_out_statistic_is_chi_square_for_a_right_model():
    """For the right (linear) model the per-series statistics are chi-square with 25 degrees of freedom:
    their mean over 4 series x 50 seeds is 25 within 3 standard errors (sqrt(2 * 25 / 200) = 0.5)."""
    from analysis.diagnosis.model_fit import evaluate_model

    T = []
    for seed in range(50):
        exp = toy_data(seed=100 + seed, sigma=0.1)
        T += [t for _, t, _ in loo_statistics(evaluate_model(exp, [], correlated=False), exp.groups)]
    assert len(T) == 200
    assert abs(np.mean(T) - 25.0) < 3 * 0.5


def test_a_control_point_that_drifts_during_the_recording_is_flagged_by_the_split():
    """A surveyed post that leans over during the recording (its survey right in the first frame only,
    0.5 m off at the end) is taken for a constant control_point_error (in the benchmark's "wide" design
    the constant offset even fits the whole recording to within the noise), but fitted to each half of
    the recording alone its offset differs far beyond its interval, or (since the dlt residuals lie in
    series along the points' tracks) the model with it still fails the control points' tests: here
    control_point_error takes two points and the post's drift is left in its track (variance and
    Ljung-Box).  The same point off by a constant offset passes the same checks."""
    from analysis.dlt.hidden_effects import DESIGNS, noisy_experiment

    design = DESIGNS["standard"]
    drift, _ = noisy_experiment(design, "leaning_post", 0.5, seed=833)
    d = diagnose(drift)
    assert d.final.effects[:1] == ("control_point_error",)
    assert d.unexplained and d.verdict == "unexplained"
    split = [s for s in d.suspicions if s.check == "split"]
    if split:
        assert split[0].effect == "control_point_error" and "first and the second half" in split[0].reason
    else:
        assert {"variance", "ljung_box"} & set(d.final.whiteness.failed())
    fixed, _ = noisy_experiment(design, "control_point_error", 0.25, seed=833)
    d = diagnose(fixed)
    assert d.verdict == "control_point_error" and not d.suspicions


class _HalvesToy(ToyExperiment):
    """The toy whose series 0, 1 and 2, 3 are two halves that share every parameter."""

    def split_halves(self):
        parts = []
        for keep in (self.groups < 2, self.groups >= 2):
            part = _HalvesToy(self.x[keep], self.y[keep], self.groups[keep], self.sigma)
            part.parent_index = np.flatnonzero(keep)
            parts.append(part)
        return ("series 0, 1 and series 2, 3", *parts)


def test_the_split_leaves_out_the_outliers_the_diagnosis_found():
    """shift (gamma cos 3x, gamma = 0.3) in all four series; three gross errors of 10 sigma in series 0 at
    x = -1, 0, 1, each pulling gamma up.  The diagnosis leaves them out; fitted with them, the first half's
    gamma is 0.06 (4 of its standard errors) above the second's and the split would take the effect for
    one that changes between the halves."""
    from .toy import SHIFT

    clean = toy_data(seed=5, sigma=0.1)
    y = clean.y + 0.3 * np.cos(3.0 * clean.x)
    for i, sign in ((0, -1.0), (12, 1.0), (24, -1.0)):      # x = -1, 0, 1: cos 3x = -0.99, 1, -0.99
        y[i] += sign * 1.0
    exp = _HalvesToy(clean.x, y, clean.groups, 0.1)
    d = diagnose(exp, candidates=[SHIFT])
    assert d.missing_effect == "shift" and {o["index"] for o in d.outliers} == {0, 12, 24}
    assert not [s for s in d.suspicions if s.check == "split"] and not d.unexplained
    # what the halves give with the gross errors kept
    first, second = exp.split_halves()[1:]
    from analysis.diagnosis.model_fit import evaluate_model
    g = [evaluate_model(h, [SHIFT]).estimates["gamma"] for h in (first, second)]
    assert (g[0].value - g[1].value) / np.hypot(g[0].stderr, g[1].stderr) > 3.0
