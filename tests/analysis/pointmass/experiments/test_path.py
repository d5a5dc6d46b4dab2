"""A 3-D turn with the piecewise-constant mu and CdA of Tab. 6.2 (issue 4, test 5; abstract 6.6).

Truth: Tab. 6.2 (t < 0.2 s: mu 0.2, CdA 0.7; 0.2-0.75 s: 0.45, 0.95; > 0.75 s: 0.05, 0.3),
90 kg, 25 m/s at the start, a left turn on a 28 deg slope; positions at 50 Hz for 1.92 s
with 1 cm noise per coordinate, the truth from the DAE at 1e-12 with N = ||G^T lambda||
(Eq. 6.6).  The fit recovers the path with a position rms under 2 cm (the seed's figure), and
every identifiable parameter's 95 % interval holds its true value.  The first segment
(0.2 s, 11 frames) fixes only the deceleration, not mu and CdA apart: both are named as not
identifiable - a finding the seed's abstract does not report.
"""
import numpy as np
import pytest

from analysis.pointmass import PathRun
from analysis.pointmass.forces import PiecewiseDrag, PiecewiseFriction
from analysis.pointmass.synthetic import TURN_BREAKS, TURN_TRUTH, turn_data


def test_piecewise_mu_and_cda_of_tab_6_2_are_recovered_within_2_cm():
    track, times, noisy, exact = turn_data(seed=0)
    exp = PathRun(track, times, noisy, mass=90.0, air_density=1.1, sigma=0.01)
    model = exp.model(friction=PiecewiseFriction(TURN_BREAKS), drag=PiecewiseDrag(TURN_BREAKS))
    fit = exp.fit(model)
    assert fit.converged
    assert fit.rms < 0.02
    predicted = fit.predicted().reshape(-1, 3)
    assert np.sqrt(np.mean(np.sum((predicted - exact) ** 2, axis=1))) < 0.02   # against the noise-free path
    assert fit.features["normal_force"].max() > 2.0 * 90.0 * 9.806          # the turn loads the skier
    for name in ("mu_2", "mu_3", "cda_2", "cda_3", "v0"):
        assert fit.identifiable[name], fit.summary()
        lo, hi = fit.parameters[name].ci95
        assert lo <= TURN_TRUTH[name] <= hi, (name, TURN_TRUTH[name], lo, hi)
    assert not fit.identifiable["mu_1"] and not fit.identifiable["cda_1"]


def test_bad_path_input():
    track, times, noisy, _ = turn_data(seed=0)
    with pytest.raises(ValueError, match="shape"):
        PathRun(track, times, noisy[:, :2], mass=90.0, air_density=1.1)
    bad = times.copy()
    bad[5] = bad[4]
    with pytest.raises(ValueError, match="path frame 6: times must increase"):
        PathRun(track, bad, noisy, mass=90.0, air_density=1.1)
