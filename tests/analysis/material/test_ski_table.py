"""The ski CSV for the flexible ski: ski_load columns of shared/CASES.md."""
import numpy as np
import pytest

from analysis.cases import KINDS, write_table
from analysis.material.bending import BendingTest, deflection_from_stiffness
from analysis.material.ski_table import SkiGeometry, build_ski_table, write_ski_table
from analysis.material.synthetic import REFERENCE_SETUP, reference_EI, reference_GJ
from analysis.material.torsion import TorsionSetup, TorsionTest, twist_from_stiffness


def _profiles():
    x = np.arange(-0.74, 0.845, 0.02)
    bend = BendingTest(REFERENCE_SETUP, lam=1e-6).fit(
        x, deflection_from_stiffness(x, reference_EI, 200.0, REFERENCE_SETUP), 200.0)
    tors = []
    for setup in (TorsionSetup(0.0, -0.75), TorsionSetup(0.0, 0.85)):
        lo, hi = setup.interval
        xs = np.arange(lo + 0.02, hi - 1e-9, 0.02)
        tors.append(TorsionTest(setup, lam=1e-6).fit(xs, twist_from_stiffness(xs, reference_GJ, 20.0, setup), 20.0))
    return bend, tors


def test_geometry_file_fills_what_the_tests_do_not_measure(tmp_path):
    x = np.linspace(-0.85, 0.95, 37)
    geo_path = write_table(tmp_path / "geometry.csv", {
        "x": x, "half_width": 0.035 + 0.01 * x ** 2, "thickness": np.full_like(x, 0.015),
        "camber": 0.004 * np.cos(np.pi * x / 1.8), "line_density": np.full_like(x, 0.9),
        "EI": np.full_like(x, 20.0)})
    geo = SkiGeometry.read(geo_path)
    bend, tors = _profiles()
    columns, sources, comments = build_ski_table(geo, bending=[bend], torsion=tors)
    measured = sources["EI"] == "test1"
    assert np.allclose(columns["EI"][measured], reference_EI(x[measured]), rtol=0.01)
    assert np.all(columns["EI"][sources["EI"] == "geometry"] == 20.0)
    assert set(sources["GJ"]) == {"test1", "test2", "held"}
    assert any("geometry file" in c for c in comments)
    out = write_ski_table(tmp_path / "ski.csv", columns, comments)
    table = KINDS["ski_load"].data["ski"].read(out)          # the case reader accepts it
    assert np.allclose(table["half_width"], geo.half_width)
    with pytest.raises(FileExistsError):
        write_ski_table(out, columns, comments)


def test_without_geometry_stiffness_is_held_and_said_so():
    geo = SkiGeometry.uniform(-0.85, 0.95, n=19, half_width=0.035, thickness=0.015, line_density=0.9)
    bend, _ = _profiles()
    columns, sources, comments = build_ski_table(geo, bending=[bend], GJ_default=60.0)
    held = sources["EI"] == "held"
    assert held.any() and np.all(columns["GJ"] == 60.0)
    assert any("held at the nearest measured value" in c for c in comments)
    with pytest.raises(ValueError, match="GJ: no test measures it"):
        build_ski_table(geo, bending=[bend])
