"""The ski_load experiment: the real flexible ski through the case's load steps.

References: the static solution read off independently (solve_static + RunningSurface,
interpolated), the elastic law as the limit of the nonlinear (a = 0) and hypoplastic
(ratio 1) laws, the seed's statement that unloaded snow keeps its deformation, and
case-reading errors that name file, line and column.
"""
import numpy as np
import pytest

from analysis.cases import CaseError, load_case, write_case
from exudyn_models.beam import BootLoad, SkiSystem
from exudyn_models.ski_load.experiment import (EFFECTS, HYPOPLASTIC_SNOW, NONLINEAR_SNOW, STIFFNESS_SCALE,
                                                LoadStep, SkiLoadExperiment)
from exudyn_models.ski_load.synthetic import DESIGNS, design_stations, write_ski_load_case
from exudyn_models.ski import preset
from exudyn_models.snow import ElasticSnow
from exudyn_models.solvers import solve_static

ELEMENTS = 12


def experiment(edge_deg=15.0, loads=(300.0, 900.0, 300.0), elements=ELEMENTS):
    ski = preset("A")
    x = np.linspace(ski.x_tail, ski.x_shovel, 401)[30:-30:48]     # on StaticSolution's 401 stations
    steps = [LoadStep(i + 1, F, 0.0, 0.0) for i, F in enumerate(loads)]
    return SkiLoadExperiment(ski, steps, {s.load: (x, np.zeros_like(x)) for s in steps}, edge_deg=edge_deg,
                             elements=elements)


@pytest.mark.parametrize("edge_deg", [0.0, 15.0])
def test_penetration_equals_the_static_solution_read_off_independently(edge_deg):
    exp = experiment(edge_deg, loads=(500.0,))
    e = exp.predict({"k": 1.5e7}, [])
    system = SkiSystem(preset("A"), ElasticSnow(1.5e7), elements=ELEMENTS, planar=edge_deg == 0.0)
    sol = solve_static(system, BootLoad(500.0), np.radians(edge_deg))
    x = exp.measured_at[1][0]
    ref = np.interp(x, sol.x, sol.running.edge_penetration())   # x are among its stations
    np.testing.assert_allclose(e, ref, atol=1e-9)


def test_the_effects_at_their_null_values_are_the_elastic_base_model():
    exp = experiment()
    base = exp.predict({"k": 1.5e7}, [])
    nonlinear = exp.predict({"k": 1.5e7, "a": 0.0}, [NONLINEAR_SNOW])
    np.testing.assert_allclose(nonlinear, base, atol=1e-12)        # Newton from other starts: round-off
    scaled = exp.predict({"k": 1.5e7, "stiffness_scale": 1.0}, [STIFFNESS_SCALE])
    np.testing.assert_allclose(scaled, base, atol=1e-12)
    # the law with memory integrates across the width on 96 fixed strips, the elastic one exactly
    hyp = exp.predict({"k": 1.5e7, "unloading_ratio": 1.0}, [HYPOPLASTIC_SNOW])
    assert np.max(np.abs(hyp - base)) < 2e-5


def test_unloaded_snow_keeps_its_deformation():
    exp = experiment()
    x = exp.measured_at[1][0]
    n = x.size
    el = exp.predict({"k": 1.5e7}, [])
    hyp = exp.predict({"k": 1.5e7, "unloading_ratio": 4.0}, [HYPOPLASTIC_SNOW])
    np.testing.assert_allclose(hyp[:n], el[:n], atol=2e-5)       # first loading of virgin snow: the same
    # back at 300 N, where the 900 N step pressed the ski >= 1 mm deeper, the groove remains: deeper
    # than elastic (the stiffer unloading snow there carries more, shovel and tail carry less)
    unloaded = el[n:2 * n] > el[2 * n:] + 1e-3
    assert unloaded.sum() >= 4
    assert np.all(hyp[2 * n:][unloaded] > el[2 * n:][unloaded] + 1e-4)


def test_fit_recovers_k_and_a_from_noise_free_model_data():
    exp = experiment(loads=(300.0, 700.0))
    truth = {"k": 2.0e7, "a": 1.0e4}
    data = exp.predict(truth, [NONLINEAR_SNOW])
    exp2 = SkiLoadExperiment(exp.ski, exp.steps, {s.load: (exp.measured_at[s.load][0], data[i * 8:(i + 1) * 8])
                                                  for i, s in enumerate(exp.steps)}, edge_deg=15.0, elements=ELEMENTS)
    fit = exp2.fit([NONLINEAR_SNOW], start={"k": 1.5e7, "a": 3e3})
    assert fit.values["k"] == pytest.approx(2.0e7, rel=1e-3)
    assert fit.values["a"] == pytest.approx(1.0e4, rel=1e-2)


def test_edging_torque_is_reported_as_a_check():
    exp = experiment(loads=(600.0,))
    rows = exp.checks({"k": 1.5e7}, [])
    assert rows[0]["load"] == 1 and rows[0]["Mx_model"] > 0 and rows[0]["Mx_case"] == 0.0
    assert experiment(0.0, loads=(600.0,)).checks({"k": 1.5e7}, []) == []


def test_hypoplastic_snow_needs_an_unloading_step():
    assert "unloading step" in experiment(loads=(300.0, 600.0)).applicable(HYPOPLASTIC_SNOW)
    assert experiment().applicable(HYPOPLASTIC_SNOW) is None
    assert set(EFFECTS) == {"nonlinear_snow", "hypoplastic_snow", "stiffness_scale"}


def test_case_errors_name_file_line_and_column(tmp_path):
    folder = tmp_path / "case"
    write_ski_load_case(folder, None, design=DESIGNS["short_cycle"], seed=1)
    exp = SkiLoadExperiment.from_case(load_case(folder), elements=ELEMENTS)
    assert exp.sigma == 1e-4 and len(exp.steps) == 3 and exp.has_unloading
    case = load_case(folder)
    ski = {c: list(case.table("ski")[c]) for c in ("x", "half_width", "thickness", "camber", "EI", "GJ", "line_density")}
    loads = {c: list(case.table("loads")[c]) for c in ("load", "Fz", "Mx", "My")}
    pen = {c: list(case.table("penetration")[c]) for c in ("load", "x", "e")}

    def write(name, loads_=loads, pen_=pen):
        out = tmp_path / name
        write_case(out, "ski_load", {"ski": ski, "loads": loads_, "penetration": pen_}, known={"edge_deg": 15.0})
        return load_case(out)

    bad = dict(pen, load=list(pen["load"]))
    bad["load"][3] = 7
    with pytest.raises(CaseError, match=r"penetration\.csv, line 5, column 'load': load step 7 is not in the loads"):
        SkiLoadExperiment.from_case(write("a", pen_=bad))
    bad = dict(pen, x=list(pen["x"]))
    bad["x"][0] = 5.0
    with pytest.raises(CaseError, match=r"penetration\.csv, line 2, column 'x': x = 5.0 m lies outside the ski"):
        SkiLoadExperiment.from_case(write("b", pen_=bad))
    bad = dict(loads, Fz=list(loads["Fz"]))
    bad["Fz"][1] = -5.0
    with pytest.raises(CaseError, match=r"loads\.csv, line 3, column 'Fz': Fz must be >= 0"):
        SkiLoadExperiment.from_case(write("c", loads_=bad))
    bad = dict(loads, load=list(loads["load"]))
    bad["load"][2] = 1
    with pytest.raises(CaseError, match=r"loads\.csv, line 4, column 'load': load step 1 appears twice"):
        SkiLoadExperiment.from_case(write("d", loads_=bad))


def test_stations_of_the_synthetic_designs_lie_on_the_ski():
    ski = preset("A")
    x = design_stations(ski, DESIGNS["cycle_edged"])
    assert ski.x_tail < x[0] < x[-1] < ski.x_shovel
