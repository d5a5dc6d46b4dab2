"""Sobol indices through the whole sweep against the Ishigami function's closed form."""
import csv

import pytest

from analysis.studies import SensitivityError, load_spec, parse_spec, run_sweep, sobol_indices
from analysis.studies.testing import ishigami_indices

ISHIGAMI_SPEC = """
[sweep]
model = "analysis.studies.testing:ISHIGAMI"
design = "saltelli"
samples = 4096
seed = 3
batch_size = 256

[parameters]
x1 = { range = [-3.141592653589793, 3.141592653589793] }
x2 = { range = [-3.141592653589793, 3.141592653589793] }
x3 = { range = [-3.141592653589793, 3.141592653589793] }

[sensitivity]
outputs = ["y"]
"""

# Fixed before the first run: 0.05 absolute, about the widest 95 % bootstrap half-width SALib
# reports for these indices at N = 4096.  Each exact value must also lie inside SALib's own
# 95 % interval (checks that the *_conf columns mean what they say).
TOLERANCE = 0.05


def test_ishigami_indices_match_the_closed_form(tmp_path):
    path = tmp_path / "ishigami.toml"
    path.write_text(ISHIGAMI_SPEC)
    result = run_sweep(load_spec(path), out=tmp_path / "out", workers=0, progress=False)
    exact = ishigami_indices()
    (indices,) = result.sensitivity
    rows = {r["parameter"]: r for r in csv.DictReader(open(tmp_path / "out" / "sensitivity.csv"))}
    for i, name in enumerate(("x1", "x2", "x3")):
        assert abs(indices.S1[i] - exact["S1"][name]) < TOLERANCE, (name, indices.S1[i], exact["S1"][name])
        assert abs(indices.ST[i] - exact["ST"][name]) < TOLERANCE, (name, indices.ST[i], exact["ST"][name])
        assert abs(indices.S1[i] - exact["S1"][name]) < indices.S1_conf[i]
        assert abs(indices.ST[i] - exact["ST"][name]) < indices.ST_conf[i]
        assert float(rows[name]["S1"]) == indices.S1[i]
    assert (tmp_path / "out" / "plots" / "sobol_y.png").stat().st_size > 0


def test_failed_points_and_wrong_designs_are_errors_not_indices():
    spec = parse_spec({"sweep": {"model": "analysis.studies.testing:ISHIGAMI", "design": "saltelli",
                                 "samples": 4},
                       "parameters": {"x1": {"range": [-1.0, 1.0]}, "x2": {"range": [-1.0, 1.0]}}})
    values = [0.1 * i for i in range(16)]
    values[5] = None
    with pytest.raises(SensitivityError, match="1 of 16 points have no value.*index 5"):
        sobol_indices(spec, values, "y")
    with pytest.raises(SensitivityError, match="15 values for a saltelli design of 16 points"):
        sobol_indices(spec, values[:15], "y")
    lhs = parse_spec({"sweep": {"model": "analysis.studies.testing:ISHIGAMI", "design": "lhs", "samples": 4},
                      "parameters": {"x1": {"range": [-1.0, 1.0]}}})
    with pytest.raises(SensitivityError, match="need a saltelli design"):
        sobol_indices(lhs, [1.0] * 4, "y")
