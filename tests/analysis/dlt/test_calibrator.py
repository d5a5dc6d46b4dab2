"""A whole recording: options as submodels, residual features, wrong control points named."""
import numpy as np
import pytest

from analysis.dlt import rig
from analysis.dlt.calibrator import Calibrator
from analysis.dlt.observations import Observations
from analysis.dlt.smoothing import ParameterSmoothing


def recording(moved=None, swap=None, n_frames=60, seed=2):
    """Grid field, 10 control points per frame, 0.5 image units; optionally one control point
    surveyed wrong (``moved`` = (id, offset in m)) or two ids swapped in the survey table."""
    rec = rig.make_recording(rig.grid_field(), n_frames=n_frames, noise_px=0.5, seed=seed, check_ids=["G23"])
    obs = Observations.from_recording(rec)
    XYZ = obs.XYZ.copy()
    if moved:
        XYZ[obs.ids.index(moved[0])] += moved[1]
    if swap:
        a, b = (obs.ids.index(i) for i in swap)
        XYZ[[a, b]] = XYZ[[b, a]]
    obs.XYZ = XYZ
    return rec, obs


def test_residual_table_has_the_features_of_the_diagnosis():
    rec, obs = recording()
    res = Calibrator().fit(obs)
    r = res.residuals
    n_used = int(np.sum(res.used_points >= 0))
    assert len(res.ids_of(0)) == res.n_control[0]
    assert r.used.sum() == n_used and len(r.control.vector()) == 2 * len(r.control)
    assert set(np.unique(r.role)) == {"control", "check"}               # checkpoints predicted, not used
    assert np.all(r.radius >= 0) and np.all(r.radius_norm > 0) and np.all(r.radius_norm < 1)
    assert abs(res.control_rms_px - 0.5 * np.sqrt(1 - 11 / 20)) < 0.05   # noise times sqrt(dof / n)
    assert res.n_parameters == 11 * res.usable.sum()
    cols = res.table()
    assert len(cols["b1"]) == res.frames.size and {"condition", "rho", "tls_error_bound", "rms_px"} <= set(cols)


def test_a_mis_surveyed_control_point_stands_out_and_is_fitted():
    """control_point_error: G17 surveyed 0.3 m off.  Its residuals stand out (named), excluding it
    brings the RMS down to the noise, and its position estimated from the images lands on the true
    one (within 3 standard errors) instead of the surveyed one."""
    rec, obs = recording(moved=("G17", np.array([0.3, 0.0, 0.0])))
    base = Calibrator().fit(obs)
    assert base.suspect_points()[0]["id"] == "G17"
    fixed = Calibrator(exclude=["G17"]).fit(obs)
    assert len(fixed.residuals.control) == len(base.residuals.control)       # the same observations
    assert fixed.rms < 0.7 * base.rms
    true = rec.point("G17")
    for a, axis in enumerate("XYZ"):
        est = fixed.parameters[f"{axis}[G17]"]
        assert abs(est.value - true[a]) < 3 * est.stderr + 1e-3 and est.unit == "m"
    fit = fixed.excluded_fit["G17"]
    assert abs(fit["difference_m"] - 0.3) < 0.02
    assert fixed.n_parameters == base.n_parameters + 3


def test_swapped_labels_are_recognized():
    rec, obs = recording(swap=("G17", "G22"))
    base = Calibrator().fit(obs)
    assert {s["id"] for s in base.suspect_points()[:2]} == {"G17", "G22"}
    fixed = Calibrator(exclude=["G17", "G22"]).fit(obs)
    # the fitted G17 is where the survey table puts G22: a mix-up, named
    assert fixed.excluded_fit["G17"]["nearest_control_id"] == "G22"
    assert fixed.excluded_fit["G22"]["nearest_control_id"] == "G17"


def test_options_switch_submodels():
    rec, obs = recording()
    base = Calibrator().fit(obs)
    hz = Calibrator(hatze=True).fit(obs)
    assert hz.n_parameters == 10 * hz.usable.sum()
    sm = Calibrator(smoothing=ParameterSmoothing(), frame_rate=50.0).fit(obs)
    assert sm.n_parameters < 0.5 * base.n_parameters                       # effective degrees of freedom
    assert set(sm.smoothing) == set(obs.cameras)
    assert Calibrator(method="ls").fit(obs).control_rms_px == pytest.approx(base.control_rms_px, rel=0.02)


def test_too_few_points_and_unknown_exclusion_are_reported():
    rec, obs = recording(n_frames=20)
    ctrl = obs.role[obs.point] == 1
    drop = ctrl & (obs.frame == 7) & (obs.camera == 0)
    keep_five = np.flatnonzero(drop)[:5]
    drop[keep_five] = False
    res = Calibrator(exclude=["nonsense"]).fit(obs.select(~drop))
    msgs = [i.message for i in res.issues]
    hit = [i for i in res.issues if i.kind == "too_few_control_points"]
    assert len(hit) == 1 and hit[0].frame == 7 and hit[0].camera == "cam1" and len(hit[0].ids) == 5
    assert "only 5 control points" in hit[0].message and all(i in hit[0].message for i in hit[0].ids)
    assert any("nonsense" in m and "not control points" in m for m in msgs)
    assert res.usable.sum() == res.frames.size - 1                           # the rest is calibrated


def test_constructor_checks():
    with pytest.raises(ValueError, match="min_points"):
        Calibrator(min_points=5)
    with pytest.raises(ValueError, match="method"):
        Calibrator(method="svd")
