"""The model's variational equations against finite differences (issue 4, test 1), and its options.

Every submodel on every geometry: the analytic d(prediction)/dp from the forward
sensitivities (Eq. 2.26-2.28 generalized) equals a Richardson-extrapolated
central difference of the prediction to 1e-6 relative (largest deviation over the
predictions of a column divided by the column's largest entry).  Both at
integrator tolerance 1e-13.  The difference step is chosen the standard way:
steps h0, h0/2, h0/4, h0/8 with h0 = 5 % of the parameter (at least 1e-3), the
Richardson estimate of the pair of consecutive steps that agree best.
"""
import numpy as np
import pytest

from analysis.fitting import Parameter
from analysis.pointmass import PathRun, PointMassModel, StraightRun, Traverse
from analysis.pointmass.forces import (CrisisDrag, LoadFriction, PiecewiseDrag, PiecewiseFriction, PostureDrag,
                                       RobertsDrag, SchenauDrag, VelocityFriction)
from analysis.pointmass.geometry import InclinedPlane, QuadraticSurface, Track3D
from analysis.pointmass.synthetic import PHOTOCELLS, run_profile

RTOL = 1e-13


def finite_difference(exp, model, p, j):
    def central(step):
        pp, pm = p.copy(), p.copy()
        pp[j] += step
        pm[j] -= step
        return (exp.predict(model, pp, False, RTOL)[0] - exp.predict(model, pm, False, RTOL)[0]) / (2 * step)
    h0 = 5e-2 * max(abs(p[j]), 2e-2)
    d = [central(h0 / 2 ** k) for k in range(4)]
    rich = [(4 * d[k + 1] - d[k]) / 3 for k in range(3)]
    k = min(range(2), key=lambda i: np.max(np.abs(rich[i + 1] - rich[i])))
    return rich[k + 1]


def assert_sensitivities(exp, model, values, rel=1e-6):
    p = model.vector(values)
    _, J, _ = exp.predict(model, p, True, RTOL)
    for j, name in enumerate(model.names):
        fd = finite_difference(exp, model, p, j)
        err = np.max(np.abs(fd - J[:, j])) / np.max(np.abs(J[:, j]))
        assert err < rel, f"{model.describe()}: d/d{name} differs from finite differences by {err:.2e}"


def straight_run():
    return StraightRun(run_profile(2.0), PHOTOCELLS, np.linspace(2.5, 16, 9), mass=88, air_density=1.05)


BASE = {"mu": 0.0085, "cda": 0.22, "v0": 3.4}


@pytest.mark.parametrize("friction, drag, extra", [
    ("constant", "constant", {}),
    (VelocityFriction(), CrisisDrag(), {"mu1": 4e-4, "drag_drop": 0.3, "v_crit": 15.0}),
    (LoadFriction(VelocityFriction()), RobertsDrag(), {"mu1": -3e-4, "load_n": 0.8, "frontal_area": 0.3}),
    ("constant", SchenauDrag(), {}),
    ("constant", PostureDrag(trunk_deg=lambda t: 15 + 5 * np.sin(t)), {}),
    (PiecewiseFriction([5.0, 9.0]), PiecewiseDrag([7.0]), {"mu_1": 0.01, "mu_2": 0.02, "mu_3": 0.005}),
])
def test_straight_run_sensitivities_equal_finite_differences(friction, drag, extra):
    exp = straight_run()
    model = exp.model(friction=friction, drag=drag)
    values = {k: v for k, v in {**BASE, **extra}.items() if k in model.names}
    assert_sensitivities(exp, model, values)


def test_traverse_and_path_sensitivities_equal_finite_differences():
    plane = InclinedPlane.from_degrees(25, 30)
    t = np.linspace(0, 5, 26)
    trav = Traverse(plane, t, 1.2 * t ** 2, mass=88, air_density=1.05)
    model = trav.model(drag="crisis", effects=["load_friction"])
    assert_sensitivities(trav, model, {"mu": 0.06, "cda": 0.6, "drag_drop": 0.6, "v_crit": 9.0,
                                       "load_n": 1.0, "v0": 0.8})
    x = np.linspace(0, 70, 351)
    track = Track3D(QuadraticSurface(0, -0.53, 0.05, -0.002, 0, -0.004), x, 12 * np.tanh((x - 25) / 12))
    tt = np.linspace(0, 1.9, 20)
    path = PathRun(track, tt, track.position(25 * tt + 1.0), mass=90, air_density=1.1)
    model = path.model(friction=LoadFriction(PiecewiseFriction([0.2, 0.75])), drag=PiecewiseDrag([0.75]))
    assert_sensitivities(path, model, {"mu_1": 0.2, "mu_2": 0.45, "mu_3": 0.05, "load_n": 1.2,
                                       "cda_1": 0.8, "cda_2": 0.3, "v0": 25.0})


def test_options_effects_and_bad_constants():
    geom = run_profile(2.0)
    model = PointMassModel(geom, mass=88, air_density=1.0, effects=["velocity_friction", "reynolds_drag"])
    assert model.names == ["mu", "mu1", "cda", "drag_drop", "v_crit", "v0"]
    both = PointMassModel(geom, mass=88, air_density=1.0, effects=["load_friction", "velocity_friction"])
    assert both.names == ["mu", "mu1", "load_n", "cda", "v0"]
    assert all(isinstance(p, Parameter) and p.lower <= p.start <= p.upper for p in both.parameters)
    with pytest.raises(ValueError, match="unknown effect"):
        PointMassModel(geom, mass=88, air_density=1.0, effects=["wind"])
    with pytest.raises(ValueError, match="mass must be a finite number > 0"):
        PointMassModel(geom, mass=-80, air_density=1.0)
    with pytest.raises(ValueError, match="air_density must be a finite number > 0"):
        PointMassModel(geom, mass=80, air_density=0.0)
    with pytest.raises(ValueError, match="unknown parameter"):
        model.vector({"mu": 0.1, "Cd": 0.3})
