"""Plots: the hold/skid switch is found where the test double puts it; figures are written."""
import pytest

from analysis.studies import load_spec, run_sweep
from analysis.studies.plots import check_plot, switch_points

BOUNDARY_SPEC = """
[sweep]
model = "analysis.studies.testing:SKIING_EQUATION_STANDIN"
design = "grid"

[parameters]
speed = { range = [4.0, 13.0], steps = 10 }
grip_deg = [30.0, 45.0, 60.0]
ski = ["A", "B"]

[fixed]
traverse_deg = 135.0

[[plots]]
kind = "boundary"
x = "phi_deg"
y = "grip_deg"
flag = "skid"
band = [40.0, 70.0]
band_label = "Brown: switch between 40 and 70 deg"

[[plots]]
kind = "scatter"
x = "phi_deg"
y = "r"
by = "ski"
reference = "howe_hard"
name = "radius_vs_edge_angle"
"""


def test_switch_points_bracket_the_threshold_of_the_double(tmp_path):
    path = tmp_path / "spec.toml"
    path.write_text(BOUNDARY_SPEC)
    result = run_sweep(load_spec(path), out=tmp_path / "out", workers=0, progress=False)
    c = result.columns
    switch = switch_points(c["phi_deg"], c["grip_deg"], c["skid"])
    # the double skids exactly when phi_deg > grip_deg: every switch brackets its grip value
    assert [y for y, _, _ in switch] == [30.0, 45.0, 60.0]
    for grip, below, above in switch:
        assert below <= grip < above
    names = sorted(p.name for p in result.plots)
    assert names == ["boundary_grip_deg_vs_phi_deg.png", "radius_vs_edge_angle.png"]
    assert all(p.stat().st_size > 10_000 for p in result.plots)


def test_switch_points_bin_a_continuous_y_and_skip_groups_without_a_single_switch():
    x = [float(k) for j in range(100) for k in range(10)]
    y = [j / 100 for j in range(100) for k in range(10)]  # 100 distinct values: binned into 12 groups
    flag = [xi > 4.5 for xi in x]
    switch = switch_points(x, y, flag)
    assert len(switch) == 12 and all((lo, hi) == (4.0, 5.0) for _, lo, hi in switch)
    assert switch_points([1.0, 2.0, 3.0], [0, 0, 0], [True, False, True]) == []


@pytest.mark.parametrize("desc, words", [
    ({"kind": "pie"}, "kind must be one of"),
    ({"kind": "scatter", "x": "a"}, "needs ['y']"),
    ({"kind": "scatter", "x": "a", "y": "b", "colour": "c"}, "unknown key(s) ['colour']"),
    ({"kind": "scatter", "x": "a", "y": "zz"}, "y = 'zz' is not a column"),
    ({"kind": "scatter", "x": "a", "y": "b", "reference": "howe"}, "reference 'howe' is not offered"),
    ({"kind": "boundary", "x": "a", "y": "b", "flag": "b", "band": [70, 40]}, "band must be"),
])
def test_bad_plot_descriptions(desc, words):
    assert words in check_plot(desc, ["a", "b"], {})
