"""The Ski table: Eq. 5.1/5.2 geometry, files, bad input, the Tab. 5.1 presets."""
import numpy as np
import pytest

from analysis.cases import CaseError
from exudyn_models.ski import COLUMNS, Ski, preset, ski_A, ski_B, ski_from_summary, stiffness_profile


def simple(**over):
    x = np.array([-0.8, -0.4, 0.0, 0.4, 0.8])
    cols = dict(x=x, half_width=np.array([0.05, 0.04, 0.033, 0.04, 0.055]), thickness=np.full(5, 0.015),
                camber=np.zeros(5), EI=np.full(5, 200.0), GJ=np.full(5, 240.0), line_density=np.full(5, 2.0))
    cols.update(over)
    return Ski(**cols)


def test_sidecut_and_ski_radius_from_the_table():
    ski = simple()
    T, W, S = ski.widths
    assert (T, W, S) == pytest.approx((0.10, 0.066, 0.11))
    assert ski.sidecut_depth == pytest.approx((0.10 + 0.11 - 2 * 0.066) / 4)       # Eq. 5.1
    assert ski.sidecut_radius == pytest.approx(1.6 ** 2 / (8 * ski.sidecut_depth))  # Eq. 5.2


@pytest.mark.parametrize("change, words", [
    (dict(x=np.array([-0.8, -0.4, -0.4, 0.4, 0.8])), "x must increase"),
    (dict(EI=np.array([200.0, 200, 0, 200, 200])), "EI must be > 0"),
    (dict(GJ=np.array([240.0, np.nan, 240, 240, 240])), "GJ is not finite at row 1"),
    (dict(x=np.array([0.1, 0.4, 0.6, 0.8, 1.0])), "mounting point x = 0 must lie inside"),
])
def test_bad_tables_are_named(change, words):
    with pytest.raises(ValueError, match=words):
        simple(**change)


def test_csv_round_trip_and_file_errors(tmp_path):
    ski = ski_A()
    path = ski.to_csv(tmp_path / "a.csv")
    again = Ski.from_csv(path)
    for col in COLUMNS:
        assert np.allclose(getattr(again, col), getattr(ski, col))
    with pytest.raises(FileExistsError):
        ski.to_csv(path)
    text = path.read_text().splitlines()
    header = next(i for i, line in enumerate(text) if line.startswith("x,"))
    text[header + 3] = text[header + 3].replace(text[header + 3].split(",")[4], "-5", 1)
    (tmp_path / "bad.csv").write_text("\n".join(text) + "\n")
    with pytest.raises(CaseError, match=r"line \d+, column 'EI': must be > 0"):
        Ski.from_csv(tmp_path / "bad.csv")


def test_presets_match_tab_5_1():
    # Tab. 5.1: l = 1.79 m, L = 1.60 m, R = 15.8 / 20.9 m, m = 3.8 / 3.7 kg, EI max 763 / 631, mean 246 / 235
    for ski, R, m, top, mean in ((ski_A(), 15.8, 3.8, 763.0, 246.0), (ski_B(), 20.9, 3.7, 631.0, 235.0)):
        s = ski.key_figures()
        assert s["length"] == pytest.approx(1.79) and s["contact_length"] == pytest.approx(1.60)
        assert s["sidecut_radius"] == pytest.approx(R, abs=0.005)
        assert s["mass"] == pytest.approx(m) and s["EI_max"] == pytest.approx(top)
        assert s["EI_mean"] == pytest.approx(mean, rel=1e-6)
        assert np.allclose(ski.GJ, 1.2 * ski.EI)
    # "ski A has softer ends" and "is more waisted, with wider shovel and tail"
    a, b = ski_A(), ski_B()
    assert a.EI[0] < b.EI[0] and a.EI[-1] < b.EI[-1]
    assert a.widths[0] > b.widths[0] and a.widths[2] > b.widths[2] and a.sidecut_depth > b.sidecut_depth


def test_tab_5_1_is_not_consistent_with_eq_5_2():
    # With Tab. 5.1's L = 1.60 m and D = 20.5 / 15.0 mm, Eq. 5.2 gives R = 15.61 / 21.33 m, not the
    # printed 15.8 / 20.9 m.  The presets keep L and R (used by the seed's r_hard column) and so
    # have D = 20.25 / 15.31 mm.
    assert 1.6 ** 2 / (8 * 0.0205) == pytest.approx(15.61, abs=0.005)
    assert 1.6 ** 2 / (8 * 0.0150) == pytest.approx(21.33, abs=0.005)
    assert ski_A().sidecut_depth == pytest.approx(0.02025, abs=5e-6)
    assert ski_B().sidecut_depth == pytest.approx(0.01531, abs=5e-6)


def test_summary_builder_and_profile_errors():
    ski = ski_from_summary(contact_length=1.5, shovel_width=0.11, waist_width=0.066, tail_width=0.1,
                           mass=1.9, EI=150.0, camber_height=0.0)
    assert ski.contact_length == pytest.approx(1.5, abs=0.01)
    assert ski.mass == pytest.approx(1.9) and np.allclose(ski.GJ, 180.0)
    with pytest.raises(ValueError, match="waist .* must be narrower"):
        ski_from_summary(contact_length=1.5, shovel_width=0.06, waist_width=0.066, tail_width=0.1,
                         mass=1.9, EI=150.0)
    with pytest.raises(ValueError, match="no bell profile"):
        stiffness_profile(np.linspace(-1, 1, 11), peak=100.0, mean=150.0, tail_end=10.0, shovel_end=10.0)
    with pytest.raises(ValueError, match="unknown ski preset 'Z'"):
        preset("Z")
