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


# -- the effects of the library and outside it, against closed forms ---------------------------------
from dataclasses import replace  # noqa: E402

from scipy.optimize import brentq  # noqa: E402

from analysis.pointmass.independent import GUST, PATCHES, V_CRIT, drag_force, effect_truth  # noqa: E402


def _riccati_by_hand(a, b, v0, t):
    """s(t) of s'' = a + b s'^2 below the terminal speed (the ln cosh of Eq. 2.22), written again here."""
    c, v_inf = math.sqrt(-a * b), math.sqrt(a / -b)
    phi = math.atanh(v0 / v_inf)
    return (np.log(np.cosh(c * t + phi)) - math.log(math.cosh(phi))) / -b


def test_head_wind_traverse_is_the_ln_cosh_of_the_air_speed():
    """s'' = A - k (s' + w)^2: the air speed u = s' + w obeys Eq. 2.22 with u0 = v0 + w, s = S_u(t) - w t."""
    run, w = RUNS["traverse"], 4.0
    t, s = traverse_positions(run, {"wind": w})
    slope, trav = math.radians(run.slope_deg), math.radians(run.traverse_deg)
    a = G * (math.sin(slope) * math.cos(trav) - run.mu * math.cos(slope))
    b = -0.5 * run.air_density * run.cda / run.mass
    assert np.max(np.abs(s - (_riccati_by_hand(a, b, run.v0 + w, t) - w * t))) < 1e-8
    assert np.max(np.abs(s - traverse_closed_form(run, t, {"wind": w}))) < 1e-8
    assert s[-1] < traverse_positions(run)[1][-1] - 2.0      # the wind costs metres


@pytest.mark.parametrize("truth", [{"mu1": 0.003}, {"mu1": -0.001, "load_n": 1.6}, {"load_n": 0.6, "wind": 2.0}])
def test_traverse_with_speed_and_load_friction_matches_the_closed_form(truth):
    run = RUNS["traverse"]
    t, s = traverse_positions(run, truth)
    ref = traverse_closed_form(run, t, truth)
    assert np.max(np.abs(s - ref)) < 1e-8
    assert np.max(np.abs(s - traverse_positions(run)[1])) > 0.1      # the effect is there


@pytest.mark.parametrize("effect, value", [("snow_patch", 0.5), ("gust", 1.5), ("gust", -0.5)])
def test_traverse_stretches_match_the_closed_form_restarted_at_each_jump(effect, value):
    """A gust of 1.5 x more drag area slows the skier above the stretch's terminal speed (the coth branch)."""
    run = RUNS["traverse"]
    truth = effect_truth(run, effect, value)
    windows = truth.get("patch_windows", truth.get("gust_window"))
    fractions = PATCHES if effect == "snow_patch" else GUST
    assert np.ravel(windows) == pytest.approx(np.ravel(fractions) * run.duration)
    t, s = traverse_positions(run, truth)
    assert np.max(np.abs(s - traverse_closed_form(run, t, truth))) < 1e-8
    before = t < windows[0][0]
    assert np.max(np.abs(s - traverse_positions(run)[1])[before]) < 1e-9 < np.abs(s - traverse_positions(run)[1])[-1]


def test_straight_run_on_a_constant_slope_with_every_quadratic_effect():
    """On a constant slope N = m g cos(slope): mu1, load_n and a head wind keep s'' quadratic in s'; the
    photocell times invert the closed form (a traverse straight down the fall line)."""
    truth = {"mu1": 0.002, "load_n": 1.4, "wind": 3.0}
    run = PlainRun("straight_run", sigma=1e-4, mu=0.03, cda=0.3, v0=2.0, slope_start_deg=18.0, slope_end_deg=18.0,
                   photocells=(10.0, 60.0, 150.0, 300.0))
    times = straight_run_times(run, truth)
    line = PlainRun("traverse", sigma=0.02, mu=0.03, cda=0.3, v0=2.0, slope_deg=18.0, traverse_deg=0.0)
    s = np.array(run.photocells) / math.cos(math.radians(18.0))
    exact = [brentq(lambda tt: traverse_closed_form(line, np.array([0.0, tt]), truth)[1] - si, 1e-6, 100.0,
                    xtol=1e-14) for si in s]
    assert times == pytest.approx(exact, abs=1e-9)


def test_a_drag_crisis_sets_the_terminal_speed_of_a_long_traverse():
    """After ten minutes on the plane the speed is the root of g sin cos - mu g cos = k CdA (1 - f S) v^2."""
    run = replace(RUNS["traverse"], duration=600.0, rate=1.0)
    truth = effect_truth(run, "reynolds_drag", 0.4)
    assert truth["v_crit"] == V_CRIT["traverse"]
    t, s = traverse_positions(run, truth)
    slope, trav = math.radians(run.slope_deg), math.radians(run.traverse_deg)
    pull = G * (math.sin(slope) * math.cos(trav) - run.mu * math.cos(slope))
    crisis = lambda v: 1.0 - 0.4 * 0.5 * (1.0 + math.tanh(0.5 * (v - truth["v_crit"])))  # noqa: E731
    v_inf = brentq(lambda v: pull - 0.5 * run.air_density * run.cda * crisis(v) * v * v / run.mass, 1.0, 60.0)
    assert s[-1] - s[-2] == pytest.approx(v_inf, rel=1e-6)
    assert v_inf > 1.2 * math.sqrt(pull / (0.5 * run.air_density * run.cda / run.mass))   # the crisis is passed


def test_drag_acts_on_the_air_speed():
    run = RUNS["straight_run"]
    assert drag_force(run, 10.0, {"wind": 5.0}) == pytest.approx(0.5 * run.air_density * run.cda * 225.0)
    assert drag_force(run, 2.0, {"wind": -5.0}) == pytest.approx(-0.5 * run.air_density * run.cda * 9.0)


def test_written_outside_effects_name_their_truth(tmp_path):
    run = RUNS["straight_run"]
    truth = effect_truth(run, "snow_patch", 0.3)
    case = load_case(write_plain_case(tmp_path / "patch", run, truth, seed=3))
    assert "patch_windows = [" in (tmp_path / "patch" / "case.toml").read_text()
    assert case.experiment == "straight_run"
    with pytest.raises(ValueError, match="unknown effect"):
        effect_truth(run, "ice", 0.1)


@pytest.mark.parametrize("name, effect, value", [("straight_run", "snow_patch", 0.3), ("straight_run", "load_friction", 1.3),
                                                 ("long_traverse", "reynolds_drag", 0.3)])
def test_the_library_dae_gives_the_same_data_on_the_same_truth(name, effect, value):
    """The second implementation against the first (analysis.pointmass.hidden_effects: the library's
    PointMassModel as an index-reduced DAE in Cartesian coordinates on the profile sampled every 0.2 m): the
    noise-free data of the same truth agree to far below the noise (1e-3 sigma; measured 1e-7)."""
    from analysis.pointmass import hidden_effects as he
    from analysis.pointmass.geometry import Profile

    run = RUNS[name]
    kind = run.kind

    class OnThisProfile(he.RunDesign):
        def geometry(self, fine):
            if self.kind == "traverse":
                return super().geometry(fine)
            return Profile(*replace(run, table_spacing=0.2 if fine else 2.0).profile_table())

    design = OnThisProfile("plain", kind, run.sigma, {"mu": run.mu, "cda": run.cda, "v0": run.v0},
                           photocells=run.photocells, slope_deg=run.slope_deg, traverse_deg=run.traverse_deg,
                           duration=run.duration, rate=run.rate, v_crit=V_CRIT[kind])
    dae = he.exact_data(effect, value, design)
    truth = effect_truth(run, effect, value)
    plain = straight_run_times(run, truth) if kind == "straight_run" else traverse_positions(run, truth)[1]
    without = straight_run_times(run) if kind == "straight_run" else traverse_positions(run)[1]
    assert np.max(np.abs(dae - plain)) < 1e-3 * run.sigma < 10.0 * run.sigma < np.max(np.abs(plain - without))


def test_the_generator_imports_no_model_code():
    """numpy, scipy and the standard library; of the project only the case writer and the noise kinds."""
    import ast
    from pathlib import Path

    import analysis.pointmass.independent as module

    tree = ast.parse(Path(module.__file__).read_text(encoding="utf-8"))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            names.add("." * node.level + (node.module or ""))
    allowed = {"__future__", "math", "dataclasses", "numpy", "scipy.integrate", "..cases", "..diagnosis.benchmark_noise"}
    assert names <= allowed, names - allowed
