"""The turn_track experiment: reading cases (errors name file, line, column), the base model and
its effects against Howe's formulas of analysis.howe (written separately), Jacobians, simulation."""
import math

import numpy as np
import pytest

from analysis.cases import CaseError, load_case, write_case
from analysis.track.effects import EFFECTS, PENETRATION, SIDESLIP
from analysis.track.experiment import TurnTrackExperiment
from analysis.track.synthetic import DESIGNS, turn_tracks, write_turn_case
from analysis.howe import turn_radius_hard, turn_radius_soft


def exact(effect=None, value=0.0, design=DESIGNS["sweep"], seed=0):
    runs, tracks, _ = turn_tracks(effect, value, design=design, sigma=0.0, seed=seed)
    return TurnTrackExperiment(runs, tracks, sidecut_radius=design.sidecut_radius, sidecut_depth=design.sidecut_depth)


def test_howe_circles_are_fitted_exactly_by_the_base_model():
    fit = exact().fit([])
    assert fit.converged and fit.rms < 1e-9


def test_penetration_fit_gives_back_e_and_the_radius_of_eq_5_4():
    d = DESIGNS["sweep"]
    exp = exact("penetration", 0.004)
    fit = exp.fit([PENETRATION])
    assert fit.values["e"] == pytest.approx(0.004, rel=1e-6)
    for r in exp.run_ids:
        phi = exp.info[r].edge_angle
        model = exp.radius(fit.extra["values"], [PENETRATION], r, np.array([5.0]))[0]
        assert model == pytest.approx(turn_radius_soft(d.sidecut_radius, d.sidecut_depth, 0.004, phi), rel=1e-6)
        base = exp.radius(fit.extra["values"], [], r, np.array([5.0]))[0]
        assert base == pytest.approx(turn_radius_hard(d.sidecut_radius, phi), rel=1e-12)


def test_sideslip_fit_gives_back_the_growth_of_a_track_integrated_by_solve_ivp():
    fit = exact("sideslip", 0.004).fit([SIDESLIP])
    assert fit.values["radius_growth"] == pytest.approx(0.004, rel=2e-4)
    assert fit.rms < 1e-5


def test_analytic_pose_columns_equal_finite_differences():
    exp = exact("penetration", 0.003, DESIGNS["sparse"])
    values = {p.name: p.start for p in exp.parameters([PENETRATION])}
    values["e"] = 0.002
    names = [p.name for p in exp.parameters([PENETRATION])]
    analytic = exp.analytic_jacobian(values, [PENETRATION], names)
    r0 = exp.residuals(values, [PENETRATION])
    for name, col in analytic.items():
        h = 1e-7
        fd = (exp.residuals({**values, name: values[name] + h}, [PENETRATION]) - r0) / h
        np.testing.assert_allclose(col, fd, atol=2e-5 * max(1.0, np.max(np.abs(fd))))


def test_simulated_data_have_the_given_noise_as_residuals():
    exp = exact("penetration", 0.003, DESIGNS["sparse"])
    fit = exp.fit([PENETRATION])
    values = fit.extra["values"]
    noise = np.random.default_rng(0).normal(0.0, 0.01, exp.groups.size)
    sim = exp.simulate(values, [PENETRATION], noise)
    np.testing.assert_allclose(sim.residuals(values, [PENETRATION]), noise, atol=1e-8)


def test_case_reading_and_its_errors(tmp_path):
    folder = tmp_path / "case"
    write_turn_case(folder, "penetration", 0.002, design=DESIGNS["sparse"], seed=3)
    exp = TurnTrackExperiment.from_case(load_case(folder))
    assert exp.sigma == 0.02 and len(exp.run_ids) == 3 and exp.sidecut_depth == pytest.approx(0.02025)

    def broken(edit_runs=None, edit_tracks=None, known=None):
        case = load_case(folder)
        runs = {k: list(case.table("runs")[k]) for k in ("run", "edge_deg")}
        tracks = {k: list(case.table("tracks")[k]) for k in ("run", "x", "y")}
        if edit_runs:
            edit_runs(runs)
        if edit_tracks:
            edit_tracks(tracks)
        out = tmp_path / f"bad{len(list(tmp_path.iterdir()))}"
        write_case(out, "turn_track", {"runs": runs, "tracks": tracks},
                   known=known or {"sidecut_radius": 15.8, "sidecut_depth": 0.02}, noise={"sigma_xy": 0.02})
        return load_case(out)

    def set_run(t):
        t["run"][5] = 9
    with pytest.raises(CaseError, match=r"tracks\.csv, line 7, column 'run': run 9 is not in the runs table"):
        TurnTrackExperiment.from_case(broken(edit_tracks=set_run))

    def set_edge(t):
        t["edge_deg"][1] = 95.0
    with pytest.raises(CaseError, match=r"runs\.csv, line 3, column 'edge_deg': edge angle must lie between 0 and 90"):
        TurnTrackExperiment.from_case(broken(edit_runs=set_edge))

    def twice(t):
        t["run"][2] = t["run"][0]
    with pytest.raises(CaseError, match=r"runs\.csv, line 4, column 'run': run 1 appears twice"):
        TurnTrackExperiment.from_case(broken(edit_runs=twice))

    def repeat(t):
        t["x"][4], t["y"][4] = t["x"][3], t["y"][3]
    with pytest.raises(CaseError, match=r"line 6, column 'x': point repeats the previous point of run 1"):
        TurnTrackExperiment.from_case(broken(edit_tracks=repeat))

    def few(t):
        keep = [i for i, r in enumerate(t["run"]) if r != 2 or i < 12 + 3]
        for k in t:
            t[k] = [t[k][i] for i in keep]
    with pytest.raises(CaseError, match="run 2 has 3 track point"):
        TurnTrackExperiment.from_case(broken(edit_tracks=few))
    with pytest.raises(CaseError, match="needs sidecut_radius, or contact_length and sidecut_depth"):
        TurnTrackExperiment.from_case(broken(known={"slope_deg": 10.0}))
    exp2 = TurnTrackExperiment.from_case(broken(known={"contact_length": 1.6, "sidecut_depth": 0.02}))
    assert exp2.sidecut_radius == pytest.approx(1.6 ** 2 / (8 * 0.02))


def test_penetration_needs_the_sidecut_depth():
    runs, tracks, _ = turn_tracks(None, design=DESIGNS["sparse"], sigma=0.0)
    exp = TurnTrackExperiment(runs, tracks, sidecut_radius=15.8)
    assert "sidecut depth" in exp.applicable(EFFECTS["penetration"])
    assert exp.applicable(EFFECTS["sideslip"]) is None
    assert exp.features({p.name: p.start for p in exp.parameters([])}, [])["edge_angle"][0] == pytest.approx(15.0)
    assert math.isclose(exp.info[1].howe_radius, 15.8 * math.cos(math.radians(15.0)))


def test_linearized_leave_one_run_out_matches_exact_refits():
    """Leave one run out: e from the other runs, the left-out run's pose refitted on its own points."""
    from analysis.diagnosis.model_fit import evaluate_model

    runs, tracks, _ = turn_tracks("penetration", 0.003, design=DESIGNS["sweep"], sigma=0.02, seed=12)
    d = DESIGNS["sweep"]
    exp = TurnTrackExperiment(runs, tracks, sidecut_radius=d.sidecut_radius, sidecut_depth=d.sidecut_depth, sigma=0.02)
    model = evaluate_model(exp, [PENETRATION], starts=[{"e": 0.003}])
    press = 0.0
    for r in exp.run_ids:
        rows = exp.groups == r
        without = exp.fit([PENETRATION], start=model.values, weights=(~rows).astype(float))
        e = without.extra["values"]["e"]
        others = {k: v for k, v in model.values.items() if not k.endswith(f"_{r}") and k != "e"}
        own = exp.fit([PENETRATION], start=model.values, fixed={"e": e, **others})
        press += float(np.sum(own.residuals[rows] ** 2))
    exact = math.sqrt(press / exp.groups.size)
    assert model.loo_rms == pytest.approx(exact, rel=1e-4)     # seen: 4e-7
