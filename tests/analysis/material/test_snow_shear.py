"""Ultimate shear pressure p = M / (r B e) and the test of its dependency on e and beta (seed 6.5)."""
import numpy as np
import pytest

from analysis.cases import write_table
from analysis.material.snow_shear import (ShearData, dependency_test, summarize_by_snow,
                                          ultimate_shear_pressure)
from analysis.material.synthetic import synthetic_shear_tests


def test_shear_pressure_formula():
    assert ultimate_shear_pressure(30.0, 0.3, 0.1, 0.01) == pytest.approx(30.0 / (0.3 * 0.1 * 0.01))


def test_no_dependency_in_data_without_one():
    data = synthetic_shear_tests(np.random.default_rng(0))
    assert len(data) == 79
    assert 40e3 < data.pressure.min() and data.pressure.max() < 450e3
    test = dependency_test(data)
    assert not any(test.significant.values())
    assert test.verdict.startswith("no significant dependency")


def test_false_alarm_rate_is_alpha():
    """Over 300 data sets without dependency the joint F-test rejects in about 5 % (binomial: 1.5-10 %)."""
    rejections = sum(dependency_test(synthetic_shear_tests(np.random.default_rng(s))).joint_p_value < 0.05
                     for s in range(300))
    assert 0.015 <= rejections / 300 <= 0.10


def test_a_real_depth_dependency_is_found():
    data = synthetic_shear_tests(np.random.default_rng(1), depth_slope=15.0)   # +-19 % over 5-30 mm
    test = dependency_test(data)
    assert test.significant["e"] and test.slopes["e"]["value"] > 0
    assert "penetration depth" in test.verdict


def test_summaries_by_snow():
    data = synthetic_shear_tests(np.random.default_rng(2))
    rows = summarize_by_snow(data)
    assert sum(r["n"] for r in rows) == 79
    for r in rows:
        p = data.pressure[data.snow == r["snow"]]
        assert r["mean"] == pytest.approx(p.mean()) and r["max"] == pytest.approx(p.max())
        assert r["ci95_mean"][0] < r["mean"] < r["ci95_mean"][1]


def test_zero_lever_arm_and_depth_are_named(tmp_path):
    path = write_table(tmp_path / "shear.csv", {"M": [30.0, 30.0], "r": [0.3, 0.0], "B": [0.1, 0.1],
                                                "e": [0.01, 0.01], "edge_deg": [30.0, 45.0]})
    with pytest.raises(ValueError, match=r"shear.csv, line 3, column 'r': zero or negative lever arm"):
        ShearData.read(path)
    path = write_table(tmp_path / "shear2.csv", {"M": [30.0, 30.0], "r": [0.3, 0.3], "B": [0.1, 0.1],
                                                 "e": [0.0, 0.01], "edge_deg": [30.0, 45.0]})
    with pytest.raises(ValueError, match=r"line 2, column 'e': zero or negative penetration depth"):
        ShearData.read(path)
