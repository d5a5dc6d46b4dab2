"""Straight runs timed by photocells (issue 4, test 3) and bad input.

Synthetic runs: the seed's 342 m profile with a 73 m drop and 9 photocells, times
from the DAE at tolerance 1e-12 on a profile sampled every 0.2 m, the fitted ODE
at 1e-9 on the case's 2 m table; timing noise 0.1 ms, rounded to 0.1 ms.
The truth is Tab. 2.1: mu = 0.0085 (chapter 2; abstract 6.1 prints 0.00085,
see docs/friction.md), CdA = 0.22 m^2, v0 = 3.4 m/s.
"""
import numpy as np
import pytest

from analysis.cases import CaseError, load_case, write_case
from analysis.pointmass import LeftSurfaceError, NotReachedError, Profile, StraightRun, experiment_from_case
from analysis.pointmass.coverage import straight_run_coverage
from analysis.pointmass.synthetic import STRAIGHT_RUN_TRUTH, straight_run_case


def test_noisy_run_recovers_mu_and_cda_within_their_intervals(tmp_path):
    fit = experiment_from_case(load_case(straight_run_case(tmp_path / "run", seed=0))).fit()
    assert fit.converged and all(fit.identifiable.values())
    for name, truth in STRAIGHT_RUN_TRUTH.items():
        lo, hi = fit.parameters[name].ci95
        assert lo <= truth <= hi, (name, truth, lo, hi)
    assert fit.parameters["mu"].stderr < 1e-4 and fit.parameters["cda"].stderr < 1e-3
    assert fit.rms < 2e-4                                  # consistent with 0.1 ms timing
    assert set(fit.features) == {"time", "position", "speed", "normal_force"}
    assert fit.features["speed"].max() > 25.0


def test_90_percent_intervals_cover_the_truth_in_200_repetitions():
    """Full nonlinear fits of 200 noisy runs, started at the noise-free optimum (same minimum, fewer
    iterations; the benchmark repeats this from the default starts)."""
    cov = straight_run_coverage(200, seed=1, warm_start=True)
    assert cov.failed == 0
    for name in STRAIGHT_RUN_TRUTH:
        assert cov.ci90[name] >= 0.85, cov.summary()
        assert abs(np.mean(cov.estimates[name]) - STRAIGHT_RUN_TRUTH[name]) < 0.5 * np.std(cov.estimates[name])


def test_positivity_by_squares_gives_the_same_optimum(tmp_path):
    exp = experiment_from_case(load_case(straight_run_case(tmp_path / "run", seed=3)))
    a, b = exp.fit(), exp.fit(positivity="square")
    for name in a.names:
        assert b.values[name] == pytest.approx(a.values[name], rel=1e-6)
        assert b.parameters[name].ci95[1] == pytest.approx(a.parameters[name].ci95[1], rel=1e-3)


def case_with(tmp_path, profile=None, times=None, **known):
    profile = profile or {"x": [0.0, 50.0, 100.0, 150.0, 200.0], "z": [40.0, 28.0, 18.0, 10.0, 5.0]}
    times = times or {"x": [40.0, 90.0, 140.0], "t": [5.0, 8.0, 10.5]}
    return write_case(tmp_path / "bad", "straight_run", {"profile": profile, "times": times},
                      known={"mass": 80.0, "air_density": 1.0, **known}, overwrite=True)


def test_bad_input_gives_clear_errors(tmp_path):
    # photocells out of order: the case reader names file, line and column
    with pytest.raises(CaseError, match=r"times.csv, line 3, column 'x'.*strictly increasing"):
        load_case(case_with(tmp_path, times={"x": [90.0, 40.0], "t": [5.0, 8.0]}))
    # a photocell beyond the profile
    with pytest.raises(CaseError, match=r"times.csv, line 4, column 'x'.*outside the profile"):
        experiment_from_case(load_case(case_with(tmp_path, times={"x": [40.0, 90.0, 250.0],
                                                                  "t": [5.0, 8.0, 10.5]})))
    # a vertical step in the profile (x repeated): named by the reader
    with pytest.raises(CaseError, match=r"profile.csv, line 4, column 'x'.*strictly increasing"):
        load_case(case_with(tmp_path, profile={"x": [0.0, 50.0, 50.0, 200.0], "z": [40.0, 30.0, 10.0, 5.0]}))
    # negative mass or density
    with pytest.raises(CaseError, match="mass must be > 0"):
        load_case(case_with(tmp_path, mass=-80.0))
    with pytest.raises(CaseError, match="air_density must be > 0"):
        load_case(case_with(tmp_path, air_density=-1.0))
    with pytest.raises(ValueError, match="mass must be a finite number > 0"):
        StraightRun(Profile([0, 10, 20], [5, 3, 0]), [15.0], [2.0], mass=-1.0, air_density=1.0)


def test_a_skier_who_never_reaches_a_photocell_is_named(tmp_path):
    """A counter-slope stops the skier before the last photocell: a clear error, never a NaN."""
    profile = {"x": [0.0, 40.0, 80.0, 120.0, 160.0, 200.0], "z": [10.0, 5.0, 2.0, 2.0, 4.0, 9.0]}
    exp = experiment_from_case(load_case(case_with(tmp_path, profile=profile,
                                                   times={"x": [30.0, 100.0, 190.0], "t": [4.0, 12.0, 20.0]})))
    model = exp.model()
    with pytest.raises(NotReachedError, match=r"never reaches the photocell at x = 190.0 m \(.*times.csv, line 4\)"):
        exp.residuals(model, {"mu": 0.05, "cda": 0.3, "v0": 2.0})
    with pytest.raises(NotReachedError, match=r"at the start values: the skier never reaches the photocell "
                                              r"at x = 190.0 m .*give start values"):
        exp.fit()
    fit = exp.fit(start={"mu": 0.01, "cda": 0.1, "v0": 8.0})    # a start that reaches every photocell
    assert fit.converged and fit.trajectory.stop.q >= 190.0


def test_leaving_the_surface_is_reported_not_integrated_through():
    """A crest of radius 20 m from x = 30 m at 23 m/s: v^2/R > g, the skier flies off where it starts."""
    x = np.linspace(0.0, 60.0, 121)
    z = np.where(x < 30.0, 30.0 - 0.3 * x, 21.0 - 0.3 * (x - 30.0) - (x - 30.0) ** 2 / 40.0)
    exp = StraightRun(Profile(x, z), [20.0, 50.0], [1.0, 2.5], mass=80.0, air_density=1.0)
    with pytest.raises(LeftSurfaceError, match=r"photocell at x = 50.0 m .*left the surface at t = .*q = (29\.9|30\.0)"):
        exp.residuals(exp.model(), {"mu": 0.01, "cda": 0.2, "v0": 20.0})
