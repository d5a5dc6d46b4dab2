"""The stopping rule on ski_load data we did not generate with our model
(exudyn_models/ski_load/independent.py: a finite-difference beam on snow whose unloading branch is
curved, here p ~ (e - e_p)^1.5, the plastic end of the indentation tests' range, where the library's
hypoplastic_snow unloads on a straight line).

- The generator is checked against the Exudyn ski where both laws agree (first loading, elastic):
  within the ski's declared mesh error, and closer with more elements, so the two implementations
  differ in the unloading branch's shape, not in the beam.
- A loading-unloading cycle (300, 900, 600, 300 N, 12 stations, 0.02 mm noise) fitted with the
  12-element ski: hypoplastic_snow is decisive; after it the shape of the branch leaves a misfit a
  second effect can soak up (significant against the noise alone), and the rule of
  analysis/diagnosis/decision.py refuses it: its gain does not exceed the law-shape budget plus the
  mesh error measured for this case against 24 elements.
"""
import numpy as np
import pytest

from analysis.cases import load_case
from analysis.diagnosis.decision import beyond_model_error, next_step
from analysis.diagnosis.model_fit import evaluate_model
from analysis.diagnosis.ranking import rank_effects
from exudyn_models.ski_load.experiment import HYPOPLASTIC_SNOW, NONLINEAR_SNOW, STIFFNESS_SCALE, SkiLoadExperiment
from exudyn_models.ski_load.independent import Design, write_case

LOADS = (300.0, 900.0, 600.0, 300.0)
SIGMA = 1e-5


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    folder, profiles, _, _ = write_case(tmp_path_factory.mktemp("fd") / "cycle", effects={"hypoplastic_snow": 4.0},
                                        design=Design(loads=LOADS, stations=12), sigma=SIGMA, seed=3, exponent=1.5)
    return folder, profiles


def test_the_generator_agrees_with_the_exudyn_ski_on_first_loading(case):
    """Where both laws are p = k e (300 N and 900 N, first loading) the Exudyn ski is within its declared
    mesh error of the beam (0.02 mm rms at 24 elements, docs/diagnosis.md) and closer on 64 elements
    than on 24: it converges to the independent solution (the beam's own mesh error, 241 against 481
    nodes: 5 um)."""
    folder, profiles = case
    n = profiles[0].size
    rms = {}
    for elements in (24, 64):
        e = SkiLoadExperiment.from_case(load_case(folder), elements=elements).predict({"k": 1.0e7}, [])
        d = np.concatenate([e[i * n:(i + 1) * n] - profiles[i] for i in (0, 1)])
        rms[elements] = float(np.sqrt(np.mean(d ** 2)))
    assert rms[24] < 2e-5 and rms[64] < rms[24]


def test_a_second_effect_that_only_absorbs_the_unloading_shape_is_refused(case):
    folder, _ = case
    exp = SkiLoadExperiment.from_case(load_case(folder), elements=12)
    base = evaluate_model(exp, [])
    first = rank_effects(exp, base, [], [HYPOPLASTIC_SNOW], profiles="none")
    assert next_step(first).add == "hypoplastic_snow"
    current = first.rows[0].model
    assert current.rms < 2.0 * SIGMA and base.rms > 10.0 * SIGMA
    second = rank_effects(exp, current, [HYPOPLASTIC_SNOW], [NONLINEAR_SNOW, STIFFNESS_SCALE], profiles="none")
    row = second.rows[0]
    print(second.current.rms, [(r.id, r.rms, r.p_value, r.delta_aic) for r in second.rows])
    assert second.significant(row)                     # against the noise alone it would be added ...
    why = beyond_model_error(exp, base, current, row, [HYPOPLASTIC_SNOW])
    print(why)
    assert why and "does not exceed what the model's own error" in why      # ... the rule refuses it
    eps = exp.numerical_error(current.values, [HYPOPLASTIC_SNOW])
    assert 0.0 < eps < exp.model_error     # measured for this flat ski: below the declared 0.1 mm (15 deg edged)


def test_a_real_second_effect_passes_the_rule(tmp_path):
    """The same cycle on a ski 25 % softer than its table (EI x 0.75): after hypoplastic_snow,
    stiffness_scale gains far more than the budget and is added (the rule is not a blanket stop)."""
    folder, _, _, _ = write_case(tmp_path / "soft", effects={"hypoplastic_snow": 4.0, "stiffness_scale": 0.75},
                                 design=Design(loads=LOADS, stations=12), sigma=SIGMA, seed=4, exponent=1.5)
    exp = SkiLoadExperiment.from_case(load_case(folder), elements=12)
    base = evaluate_model(exp, [])
    current = evaluate_model(exp, [HYPOPLASTIC_SNOW], starts=[{**base.values, "unloading_ratio": 4.0}])
    second = rank_effects(exp, current, [HYPOPLASTIC_SNOW], [STIFFNESS_SCALE], profiles="none")
    row = second.rows[0]
    assert second.significant(row)
    assert beyond_model_error(exp, base, current, row, [HYPOPLASTIC_SNOW]) is None
    # within the law-shape uncertainty u = 10 % of the truth: the straight unloading branch of the library
    # biases it (0.772, interval [0.756, 0.788] at seed 4: the interval is noise-only and does not cover 0.75)
    assert abs(row.model.values["stiffness_scale"] / 0.75 - 1.0) < HYPOPLASTIC_SNOW.shape_uncertainty
