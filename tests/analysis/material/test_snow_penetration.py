"""Force-penetration laws of snow (seed abstract 6.5) recovered from data with known coefficients."""
import json
import math

import numpy as np
import pytest
from scipy.optimize import lsq_linear

from analysis.cases import write_table
from analysis.material.snow_penetration import (PROPORTIONAL_TERMS, SEED_TERMS, PenetrationData,
                                                PenetrationLaw, proportional_constant, select_terms,
                                                _columns)
from analysis.material.synthetic import seed_law_si, synthetic_penetration_tests

SPREAD = 0.3        # 30 % lognormal scatter of the snow's resistance


def test_seed_units_give_plausible_pressures_in_SI():
    """p(e = 1 mm, beta = 45 deg, H = 1 N/mm^3) from the seed's formula by hand, in N/mm^2."""
    law = PenetrationLaw().fit(synthetic_penetration_tests(np.random.default_rng(0), spread=1e-6))
    beta = math.pi / 4
    by_hand = (0.45 * beta + 0.06 * 1.0 + 0.20 * beta ** 2 * 1.0) + 0.45 * 1.0 * 1.0     # N/mm^2
    assert law.pressure(1e-3, beta, 1e9) == pytest.approx(by_hand * 1e6, rel=1e-4)
    assert law.pressure(-1e-3, beta, 1e9) == 0.0
    assert law.seed_units()["a_beta"] == pytest.approx(0.45, rel=1e-4)


def test_proportional_law_recovers_c():
    data = synthetic_penetration_tests(np.random.default_rng(1), spread=SPREAD, coefficients={"b_H": 1.21})
    c, (lo, hi) = proportional_constant(PenetrationLaw(PROPORTIONAL_TERMS).fit(data))
    assert lo <= 1.21 <= hi
    assert hi - lo < 0.2


def test_seed_coefficients_recovered_within_their_intervals():
    law = PenetrationLaw().fit(synthetic_penetration_tests(np.random.default_rng(2), spread=SPREAD))
    for term, true in seed_law_si().items():
        lo, hi = law.linear[term].ci95
        assert lo <= true <= hi, term
    assert law.linear.active == []


def test_interval_coverage_over_replicates_is_nominal():
    """95 % intervals must contain the truth in about 95 % of 200 data sets (binomial: > 0.89)."""
    truth = seed_law_si()
    hits = {t: 0 for t in SEED_TERMS}
    n = 200
    for seed in range(n):
        law = PenetrationLaw().fit(synthetic_penetration_tests(np.random.default_rng(1000 + seed), spread=SPREAD))
        for t in SEED_TERMS:
            lo, hi = law.linear[t].ci95
            hits[t] += lo <= truth[t] <= hi
    for t, k in hits.items():
        assert 0.89 <= k / n <= 0.995, (t, k / n)


@pytest.mark.parametrize("seed", range(3))
def test_term_selection_finds_the_seed_terms(seed):
    sel = select_terms(synthetic_penetration_tests(np.random.default_rng(seed), spread=SPREAD))
    assert set(sel.law.terms) == set(SEED_TERMS)
    F, p = sel.versus_proportional
    assert p < 1e-6          # the higher-order law is needed over p = c H e


def test_active_constraint_matches_a_bounded_solver():
    """True c4 = 0 (no rise with e): unconstrained c4 < 0, constrained c4 = 0 and equal to lsq_linear."""
    truth = {"a_beta": 0.45e6, "a_H": 0.06e-3, "a_beta2H": 0.2e-3, "b_H": 0.0}
    for seed in range(20):
        data = synthetic_penetration_tests(np.random.default_rng(seed), spread=SPREAD, coefficients=truth)
        law = PenetrationLaw(weighting="absolute").fit(data)
        if law.linear.unconstrained_coef[3] < 0:
            break
    else:
        pytest.fail("no data set with a negative unconstrained c4")
    assert law.linear.active
    assert law.linear["b_H"].at_bound and law.coefficients["b_H"] == pytest.approx(0.0, abs=1e-9)
    X = _columns(SEED_TERMS, data.e, data.edge, data.H, data.L)
    ref = lsq_linear(X, data.F, bounds=([-np.inf] * 3 + [0.0], [np.inf] * 4), tol=1e-14)
    assert np.allclose(law.linear.coef[:3], ref.x[:3], rtol=1e-6)
    # the law stays physical: p >= 0 and rising (b >= 0) everywhere on the domain
    betas = np.radians(np.linspace(0, 60, 13))
    for H in law.domain["hardness"]:
        assert np.all(law.a(betas, H) >= -1e-6) and np.all(law.b(betas, H) >= -1e-9)


def test_positivity_constraint_on_a_is_active_and_optimal():
    """A constant term a_1 that wants to go negative: the fit keeps a >= 0 and no feasible point does better."""
    truth = {"a_H": 0.06e-3, "b_H": 0.45}
    data = synthetic_penetration_tests(np.random.default_rng(5), spread=SPREAD, coefficients=truth)
    data.F[data.H < 3e8] *= 0.5      # soft snows weaker than the law: pushes a_1 below zero
    free = PenetrationLaw(("a_1", "a_H", "b_H"), constrained=False, weighting="absolute").fit(data)
    law = PenetrationLaw(("a_1", "a_H", "b_H"), weighting="absolute").fit(data)
    assert free.a(0.0, data.H.min()) < 0
    assert law.linear.active and law.a(0.0, data.H.min()) == pytest.approx(0.0, abs=1.0)   # Pa, a ~ 1e4 Pa
    X = _columns(("a_1", "a_H", "b_H"), data.e, data.edge, data.H, data.L)
    rss = lambda c: float(np.sum((X @ c - data.F) ** 2))
    rng = np.random.default_rng(0)
    best = rss(law.linear.coef)
    for _ in range(200):   # random feasible perturbations never improve the constrained optimum
        c = law.linear.coef * (1 + 0.01 * rng.standard_normal(3))
        if c[0] + c[1] * data.H.min() >= 0 and c[2] >= 0:
            assert rss(c) >= best * (1 - 1e-12)


def test_law_json_has_the_contract_keys(tmp_path):
    law = PenetrationLaw().fit(synthetic_penetration_tests(np.random.default_rng(3), spread=SPREAD))
    path = law.write_json(tmp_path / "law.json")
    doc = json.loads(path.read_text())
    assert doc["law"] == "nonlinear"
    assert {"c1", "c2", "c3", "c4", "units"} <= set(doc)
    assert doc["units"] == {"c1": "Pa/rad", "c2": "m", "c3": "m/rad^2", "c4": "1", "e": "m",
                            "edge_angle": "rad", "hardness": "N/m^3", "p": "Pa"}
    assert doc["c1"] == pytest.approx(law.coefficients["a_beta"])
    with pytest.raises(FileExistsError):
        law.write_json(path)


def test_inverse_regression_bias_when_the_scatter_is_in_the_depth():
    """Stated limitation: with fixed loads and scatter in e, regressing F on e underestimates c4.

    The seed's linear least squares treats e as exact.  With 30 % scatter of the
    snow at controlled loads (what a real test does) c4 comes out well below its
    true 0.45, outside its own 95 % interval.  docs/material.md gives the numbers.
    """
    law = PenetrationLaw().fit(synthetic_penetration_tests(np.random.default_rng(4), spread=SPREAD, scatter="depth"))
    assert law.linear["b_H"].ci95[1] < 0.45


def test_bad_penetration_rows_are_named(tmp_path):
    path = write_table(tmp_path / "pen.csv", {"F": [10.0, 20.0, 30.0], "e": [0.001, 0.0, 0.002],
                                              "edge_deg": [30.0, 30.0, 30.0], "H": [1e9, 1e9, 1e9]})
    with pytest.raises(ValueError, match=r"pen.csv, line 3, column 'e': zero or negative penetration depth"):
        PenetrationData.read(path, length=0.2)
    path2 = write_table(tmp_path / "pen2.csv", {"F": [10.0, 20.0], "e": [0.001, 0.002],
                                                "edge_deg": [0.0, 30.0], "H": [1e9, 1e9]})
    with pytest.raises(ValueError, match="column 'edge_deg'.*strictly between 0 and 90"):
        PenetrationData.read(path2, length=0.2)
    with pytest.raises(ValueError, match="tool length L"):
        PenetrationData.read(path2)
