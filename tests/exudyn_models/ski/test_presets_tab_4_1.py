"""The four skis V, B, A, H of Tab. 4.1 as presets: geometry to table precision."""
import numpy as np
import pytest

from exudyn_models.ski import PRESETS, preset
from analysis.seed_tables import seed_table

ROWS = {row["ski"]: row for row in seed_table("4.1")}


@pytest.mark.parametrize("letter", ["V", "B", "A", "H"])
def test_geometry_matches_tab_4_1(letter):
    row = ROWS[letter]
    ski = preset(f"4.1-{letter}")
    assert ski.contact_length == pytest.approx(row["K_m"], abs=1e-9)
    assert ski.length == pytest.approx(row["L_m"], abs=1e-9)       # ski length used as projected length
    T, W, S = ski.widths
    assert (S * 1e3, W * 1e3, T * 1e3) == pytest.approx((row["S_mm"], row["M_mm"], row["H_mm"]), abs=0.01)
    assert abs(ski.sidecut_depth * 1e3 - row["T_mm"]) <= 0.5           # Eq. 4.6, printed to 1 mm
    assert abs(ski.sidecut_radius - row["r_S_m"]) <= 0.05              # Eq. 4.10 / 5.2, to 0.1 m


@pytest.mark.parametrize("letter", ["V", "B", "A", "H"])
def test_generic_stiffness_is_declared(letter):
    ski = preset(f"4.1-{letter}")
    assert ski.EI.max() == pytest.approx(697.0)
    assert np.trapezoid(ski.EI, ski.x) / ski.length == pytest.approx(240.5, rel=1e-6)
    assert np.allclose(ski.GJ, 1.2 * ski.EI)
    assert ski.mass == pytest.approx(3.75)
    assert any("generic" in note for note in ski.notes)


def test_keys_do_not_clash_with_tab_5_1():
    assert {"A", "B", "4.1-V", "4.1-B", "4.1-A", "4.1-H"} <= set(PRESETS)
    assert preset("B").sidecut_radius == pytest.approx(20.9, abs=0.01)            # Tab. 5.1's B
    assert preset("4.1-b").sidecut_depth == pytest.approx(0.02075, abs=1e-4)      # Tab. 4.1's B
    with pytest.raises(ValueError, match="unknown ski preset"):
        preset("4.1-X")
