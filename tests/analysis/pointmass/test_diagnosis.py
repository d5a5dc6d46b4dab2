"""The straight_run / traverse experiment of the diagnosis (analysis/pointmass/experiment.py).

References: the friction package's own fit (PointMassExperiment.fit, its own least squares on
the same ODE) for the optimum; central finite differences of the adapter's residuals for its
analytic Jacobian (the variational equations); synthetic cases with a hidden effect computed by
the DAE at 1e-12 on a 0.2 m profile (analysis/pointmass/hidden_effects.py) for the diagnosis.
"""
import json

import numpy as np
import pytest

from analysis.cases import CaseError, load_case
from analysis.diagnosis import diagnose, experiment_factory, get_effect
from analysis.diagnosis.model_fit import ModelFitError
from analysis.pointmass import StraightRun, experiment_from_case
from analysis.pointmass.experiment import FrictionExperiment
from analysis.pointmass.hidden_effects import DESIGNS, value_for_strength, write_friction_case
from skisnow.cli import main

RUN = "analysis/pointmass/data/straight_run_synthetic"
TRAVERSE = "analysis/pointmass/data/traverse_synthetic"
CONTRACT_KEYS = ["experiment", "base", "ranking", "missing_effect", "final", "noise_rms", "unexplained"]


@pytest.mark.parametrize("folder, effect", [(RUN, None), (TRAVERSE, None), (TRAVERSE, "reynolds_drag")])
def test_same_optimum_as_the_friction_packages_own_fit(folder, effect):
    pm = experiment_from_case(load_case(folder))
    own = pm.fit(effects=[effect] if effect else [])
    exp = FrictionExperiment(pm)
    effects = [get_effect(effect)] if effect else []
    ours = exp.fit(effects, start=own.values)
    for name, est in own.parameters.items():
        assert abs(ours.values[name] - est.value) <= 0.02 * est.stderr, name
        assert ours.parameters[name].stderr == pytest.approx(est.stderr, rel=0.01)
    # residuals at the package's optimum: measured minus model, the same numbers (ODE 1e-8 vs 1e-9)
    r = exp.residuals(own.values, effects)
    assert np.max(np.abs(r - pm.residuals(own.model, own.values))) <= 1e-3 * pm.sigma
    assert ours.rss <= own.rss * (1 + 1e-6)


def test_analytic_jacobian_equals_central_differences():
    exp = FrictionExperiment(experiment_from_case(load_case(TRAVERSE)))
    effects = [get_effect("reynolds_drag"), get_effect("velocity_friction")]
    values = {"mu": 0.06, "mu1": 0.001, "cda": 0.6, "drag_drop": 0.5, "v_crit": 10.0, "v0": 0.7}
    names = list(values)
    analytic = exp.analytic_jacobian(values, effects, names)
    for name in names:
        h = 1e-5 * max(abs(values[name]), 1e-2)
        up = exp.residuals({**values, name: values[name] + h}, effects)
        down = exp.residuals({**values, name: values[name] - h}, effects)
        fd = (up - down) / (2 * h)
        assert np.max(np.abs(analytic[name] - fd)) <= 1e-4 * np.max(np.abs(fd)), name


def test_registered_through_the_entry_points_and_load_friction_not_applicable_on_a_plane():
    assert experiment_factory("straight_run") == FrictionExperiment.from_case
    assert experiment_factory("traverse") == FrictionExperiment.from_case
    exp = experiment_factory("traverse")(load_case(TRAVERSE))
    assert "constant" in exp.applicable(get_effect("load_friction"))
    run = experiment_factory("straight_run")(load_case(RUN))
    assert run.applicable(get_effect("load_friction")) is None
    lo, hi = run.speed_span()
    assert 3.0 < lo < hi < 40.0
    for effect in ("velocity_friction", "reynolds_drag", "load_friction"):
        e = get_effect(effect)
        assert e.null_values and e.distinguish and "Eq." in e.explanation
    assert get_effect("reynolds_drag").undefined_at_null == ("v_crit",)


@pytest.mark.parametrize("effect, design, strength, seed", [
    ("velocity_friction", "dense", 4.0, 11), ("load_friction", "dense", 4.0, 12),
    ("reynolds_drag", "upright", 1.5, 13)])
def test_each_effect_is_found_on_its_hidden_effect_case(tmp_path, effect, design, strength, seed):
    d = DESIGNS[design]
    value = value_for_strength(effect, strength, design=d)
    write_friction_case(tmp_path / "case", effect, value, design=d, seed=seed)
    dg = diagnose(tmp_path / "case")
    assert dg.verdict == effect and dg.missing_effect == effect
    name = {"velocity_friction": "mu1", "reynolds_drag": "drag_drop", "load_friction": "load_n"}[effect]
    lo, hi = dg.final.global_estimates()[name].ci95
    assert lo <= value <= hi
    assert dg.final.rms <= 1.2 * d.sigma
    if effect == "reynolds_drag":
        row = dg.ranking.rows[0]
        assert "bootstrap" in row.p_method and row.bootstrap["draws"] >= 1000


def test_load_and_falling_speed_friction_are_confounded_where_speed_and_load_rise_together(tmp_path):
    """The issue's warning: on a run that flattens all along (the bowl: N/(m g) 0.96 -> 1.03 while the
    speed rises 10 -> 25 m/s) friction falling with the load (n = 0.5) and friction falling with speed
    (mu1 < 0) fit within 1 AIC unit: reported as a confounded pair with what would separate them, the
    lower-AIC member added (docs/cases.md)."""
    write_friction_case(tmp_path / "case", "load_friction", 0.5, design=DESIGNS["bowl"], seed=40)
    dg = diagnose(tmp_path / "case")
    rows = {r.id: r for r in dg.ranking.rows}
    assert dg.verdict == "confounded"
    assert dg.missing_effect == min(("load_friction", "velocity_friction"), key=lambda e: rows[e].delta_aic)
    assert abs(rows["load_friction"].delta_aic - rows["velocity_friction"].delta_aic) <= 1.0
    assert rows["velocity_friction"].parameters["mu1"].value < 0 < 1 - rows["load_friction"].parameters["load_n"].value
    pair = next(p for p in dg.ranking.pairs if set(p.effects) == {"load_friction", "velocity_friction"})
    assert pair.cosine > 0.9 and "do not rise together" in pair.suggestion
    assert "do not rise together" in dg.verdict_text()


def test_no_effect_on_the_clean_bundled_run():
    dg = diagnose(RUN)
    assert dg.verdict == "none" and dg.missing_effect is None and not dg.unexplained


def test_cli_on_the_bundled_traverse_writes_the_json_of_cases_md(tmp_path, capsys):
    out = tmp_path / "d.json"
    assert main(["diagnose", TRAVERSE, "--json", str(out), "--report", str(tmp_path / "r.html"), "--quiet"]) == 0
    doc = json.loads(out.read_text())
    assert list(doc)[:7] == CONTRACT_KEYS
    assert doc["experiment"] == "traverse" and doc["missing_effect"] == "reynolds_drag"
    assert doc["ranking"][0]["effect"] == "reynolds_drag" and set(doc["ranking"][0]["parameters"]) == {
        "drag_drop", "v_crit"}
    assert doc["noise_rms"] == 0.05 and doc["unexplained"] is False
    assert any(s["effect"] == "load_friction" and s["kind"] == "not applicable" for s in doc["skipped"])
    assert "verdict: missing effect: reynolds_drag" in capsys.readouterr().out


def test_bad_input_is_reported_by_name(tmp_path, capsys):
    case = tmp_path / "case"
    write_friction_case(case, None, design=DESIGNS["seed"], seed=3)
    times = case / "times.csv"
    lines = times.read_text().splitlines()
    head = [i for i, ln in enumerate(lines) if ln.startswith("x,")][0]
    x, t = lines[head + 3].split(",")
    lines[head + 3] = f"{x},0.5"               # a photocell passed before the previous one
    times.write_text("\n".join(lines) + "\n")
    with pytest.raises(CaseError, match=r"times\.csv, line \d+, column 't': must be strictly increasing"):
        FrictionExperiment.from_case(load_case(case))
    assert main(["diagnose", str(case), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "times.csv" in err and len(err.strip().splitlines()) == 1
    # the profile turned uphill: from its start values the skier stops before the photocells; the base
    # fit fails with the photocell and the line of times.csv named (one line, exit code 1)
    case2 = tmp_path / "uphill"
    write_friction_case(case2, None, design=DESIGNS["seed"], seed=4)
    prof = case2 / "profile.csv"
    rows = prof.read_text().splitlines()
    head = [i for i, ln in enumerate(rows) if ln.startswith("x,")][0]
    body = [ln.split(",") for ln in rows[head + 1:]]
    rows[head + 1:] = [f"{x},{-float(z):.6f}" for x, z in body]
    prof.write_text("\n".join(rows) + "\n")
    with pytest.raises(ModelFitError, match=r"never reaches the photocell at x = .*times\.csv, line"):
        diagnose(case2)
    assert main(["diagnose", str(case2), "--quiet"]) == 1
    assert "photocell" in capsys.readouterr().err


def test_starts_from_the_base_fit_agree_and_a_start_outside_the_model_domain_fails_by_name(tmp_path):
    """Effect fits start from the base fit (and the effect's further starts); a start with which the
    skier stops before a photocell fails with that reason and the other starts go on."""
    from analysis.diagnosis.model_fit import evaluate_model

    d = DESIGNS["hollow"]
    write_friction_case(tmp_path / "case", "load_friction", 1.17, design=d, seed=3)
    exp = FrictionExperiment.from_case(load_case(tmp_path / "case"))
    base = evaluate_model(exp, [])
    e = get_effect("load_friction")
    starts = [{**base.values, **s} for s in exp.effect_starts(e, base.values)]
    good = evaluate_model(exp, [e], starts=starts)
    assert not any("disagree" in n for n in good.notes)
    assert good.fit.extra["values"]["load_n"] == pytest.approx(1.17, abs=0.05)
    poor = {**base.values, "mu": 0.2, "load_n": 0.3, "cda": 0.5}
    mixed = evaluate_model(exp, [e], starts=[poor] + starts)
    assert mixed.rms == pytest.approx(good.rms, rel=1e-6)
    assert any("1 of 4 starts failed" in n and "never reaches the photocell" in n for n in mixed.notes)


def test_with_data_copies_the_experiment():
    pm = experiment_from_case(load_case(RUN))
    new = pm.with_data(pm.data + 1e-3)
    assert isinstance(new, StraightRun) and np.allclose(new.data - pm.data, 1e-3)
    with pytest.raises(ValueError, match="measurements"):
        pm.with_data(pm.data[:3])
