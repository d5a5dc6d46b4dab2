"""The plain point-mass generator of the diagnosis studies (analysis/pointmass/independent.py) against
closed forms: Eq. 2.22 without effects (ln cosh), and a straight run on a constant slope without
friction and drag (uniform acceleration g sin(slope) along the slope)."""
import math

import numpy as np
import pytest

from analysis.cases import load_case
from analysis.pointmass.independent import (G, NOISE_KINDS, RUNS, PlainRun, series_noise, straight_run_times,
                                            traverse_closed_form, traverse_positions, write_plain_case)


def test_traverse_matches_the_closed_form_of_eq_2_22():
    run = RUNS["traverse"]
    t, s = traverse_positions(run)
    assert np.max(np.abs(s - traverse_closed_form(run, t))) < 1e-8 and s[-1] > 40.0


def test_straight_run_on_a_constant_slope_without_resistance():
    run = PlainRun("straight_run", sigma=1e-4, mu=0.0, cda=0.0, v0=2.0, slope_start_deg=15.0, slope_end_deg=15.0,
                   photocells=(10.0, 50.0, 120.0))
    t = straight_run_times(run)
    a = G * math.sin(math.radians(15.0))
    s = np.array(run.photocells) / math.cos(math.radians(15.0))
    exact = (-run.v0 + np.sqrt(run.v0 ** 2 + 2.0 * a * s)) / a
    assert t == pytest.approx(exact, rel=1e-10)


def test_profile_table_heights_follow_the_slope():
    run = RUNS["straight_run"]
    x, z = run.profile_table()
    slope = -np.diff(z) / np.diff(x)
    mid = 0.5 * (x[1:] + x[:-1])
    assert np.degrees(np.arctan(slope)) == pytest.approx(np.degrees(run.slope_angle(mid)), abs=0.01)
    assert z[-1] == 0.0 and z[0] > 50.0


def test_noise_kinds():
    rng = np.random.default_rng(0)
    e, out = series_noise("outliers", 300, 0.02, rng)
    assert len(out) == 3 and np.all(np.abs(e[out]) > 0.1)
    e, _ = series_noise("ar", 20000, 1.0, rng)
    assert np.corrcoef(e[1:], e[:-1])[0, 1] == pytest.approx(0.6, abs=0.03)
    e, _ = series_noise("misdeclared", 20000, 1.0, rng)
    assert np.std(e) == pytest.approx(2.0, rel=0.03)
    with pytest.raises(ValueError, match="unknown noise kind"):
        series_noise("pink", 10, 1.0, rng)
    assert NOISE_KINDS == ("white", "ar", "outliers", "misdeclared")


def test_written_cases_declare_sigma_whatever_the_noise(tmp_path):
    for kind in ("straight_run", "traverse"):
        case = load_case(write_plain_case(tmp_path / kind, RUNS[kind], {"mu1": 1e-3}, noise_kind="misdeclared"))
        assert case.experiment == kind
        assert list(case.noise.values()) == [RUNS[kind].sigma]
