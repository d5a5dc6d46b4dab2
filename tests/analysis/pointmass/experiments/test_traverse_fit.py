"""Traverses of an upright skier whose drag area falls with speed (issue 4, test 4; seed Tab. 2.2).

Truth: mu = 0.064 (Tab. 2.2, slow run), an upright drag area of 0.65 m^2 (Sec. 2.4) that falls by
75 % around 10.5 m/s (drag crisis, Eq. 2.9/2.10; the trunk's critical speed is 9.8 m/s), mass
88 kg, on a 25 deg plane at 30 deg to the fall line; positions at 100 Hz with 2 cm noise, the
truth from the DAE at 1e-12.

1. Traverses through the crisis (8 -> 13 m/s): the constant-CdA fit identifies mu and flags CdA as
   not identifiable, CdA lands on 0 - the seed's Tab. 2.2 failure - in each of 5 noise draws.  The
   same design with a constant-CdA skier identifies CdA every time: the failure comes from the
   Reynolds dependence, not from too few data.
2. A traverse from 0.6 to 17 m/s: the constant-CdA model misfits (rms above the noise, mu biased
   beyond its interval); with the Reynolds drag (``reynolds_drag``) every parameter is identified
   and the rms falls to the noise level.  Over 40 noise draws the fit is calibrated: the
   likelihood-ratio statistic at the truth averages 5 (chi-square, 5 dof; bounds +-4 standard
   errors of the mean), the z-scores have mean 0 and standard deviation 1 (bounds +-0.5 and
   0.7-1.3, about 4 standard errors for 40 draws).
"""
import numpy as np
import pytest
from scipy import stats

from analysis.cases import load_case
from analysis.pointmass import experiment_from_case
from analysis.pointmass.coverage import traverse_coverage
from analysis.pointmass.synthetic import TRAVERSE_TRUTH, traverse_case

SIGMA = 0.02


def traverse(tmp_path, name, seed, **kwargs):
    folder = traverse_case(tmp_path / name, rate=100.0, sigma_s=SIGMA, seed=seed, **kwargs)
    return experiment_from_case(load_case(folder))


def test_constant_drag_fit_through_the_crisis_flags_cda(tmp_path):
    for seed in range(5):
        crisis = traverse(tmp_path, f"crisis{seed}", seed, values={"v0": 8.0}, duration=1.8)
        fit = crisis.fit()
        assert fit.features["speed"].max() > 12.5
        assert fit.identifiable["mu"] and not fit.identifiable["cda"]
        assert "cda is not identifiable from this data" in fit.notes
        assert fit.values["cda"] < 0.05
        control = traverse(tmp_path, f"control{seed}", seed, drag="constant", values={"v0": 8.0}, duration=1.8)
        ok = control.fit()
        assert ok.identifiable["cda"] and ok.identifiable["mu"]
        lo, hi = ok.parameters["cda"].ci95
        assert lo <= 0.65 <= hi


def test_reynolds_drag_fixes_the_fit_over_0_to_17_m_per_s(tmp_path):
    exp = traverse(tmp_path, "full", 0)
    base = exp.fit()
    assert base.features["speed"].max() == pytest.approx(17.0, abs=1.0)
    lo, hi = base.parameters["mu"].ci95
    assert not lo <= TRAVERSE_TRUTH["mu"] <= hi            # the wrong model biases mu
    fixed = exp.fit(effects=["reynolds_drag"], start=base)
    assert (base.rss - fixed.rss) / SIGMA ** 2 > 30.0      # chi-square, 2 dof: p < 1e-6
    assert fixed.rms < 1.05 * SIGMA < base.rms

    cov = traverse_coverage(40, seed=2, sigma_s=SIGMA, warm_start=True)
    assert cov.failed == 0
    assert 3.0 < np.mean(cov.lr) < 7.0, cov.summary()
    for name in TRAVERSE_TRUTH:
        assert abs(np.mean(cov.z[name])) < 0.5 and 0.7 < np.std(cov.z[name], ddof=1) < 1.3, cov.summary()


def test_squared_parameters_reproduce_the_seeds_infinite_interval(tmp_path):
    """With p1^2 = CdA (Eq. 2.25) the Jacobian column vanishes as CdA -> 0: 'the value 0 was obtained.
    The confidence interval was infinitely large' (Sec. 2.6.2)."""
    crisis = traverse(tmp_path, "crisis", 0, values={"v0": 8.0}, duration=1.8)
    fit = crisis.fit(positivity="square")
    assert fit.values["cda"] < 0.05 and not fit.identifiable["cda"] and fit.identifiable["mu"]
    assert fit.parameters["cda"].ci95[1] > 1.0
