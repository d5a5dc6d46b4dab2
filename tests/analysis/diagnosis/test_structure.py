"""Unexplained -> where: the final residuals regressed on the experiment's own features.

The outside-library case is made here without the project's model or case code: a straight run
down a profile that flattens from 20 to 6 deg, a skier with friction mu N and drag on the air speed,
0.5 rho CdA (v + w)^2 with a constant head wind w = 6 m/s (no library effect has it), integrated
by scipy's solve_ivp (the point mass on the profile: N = m (g cos theta + kappa v^2)), the case files
written by hand in the format of docs/cases.md."""
import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from analysis.diagnosis import diagnose
from analysis.diagnosis.structure import feature_shares

from .toy import CURVE, toy_data

L, G, M, RHO_AIR = 340.0, 9.806, 88.0, 1.05
MU, CDA, V0, WIND = 0.02, 0.3, 2.0, 6.0
SIGMA_T = 1e-4


def theta(x):
    return math.radians(20.0 - 14.0 * x / L)


def head_wind_case(folder, seed=1):
    """Photocell times of the head-wind run (24 photocells, 0.1 ms noise) as a straight_run case."""
    dtheta_dx = -math.radians(14.0) / L

    def rhs(t, y):
        x, v = y
        th = theta(x)
        kappa = -dtheta_dx * math.cos(th)          # concave up: the profile presses
        n = G * math.cos(th) + kappa * v * v         # normal force per mass
        drag = 0.5 * RHO_AIR * CDA * (v + WIND) ** 2 / M
        return [v * math.cos(th), G * math.sin(th) - MU * n - drag]

    cells = np.linspace(14.0, 330.0, 24)
    events = []
    for xc in cells:
        ev = (lambda xc: lambda t, y: y[0] - xc)(xc)
        events.append(ev)
    sol = solve_ivp(rhs, (0.0, 200.0), [0.0, V0], events=events, rtol=1e-11, atol=1e-11, max_step=0.5)
    times = np.array([te[0] for te in sol.t_events])
    rng = np.random.default_rng(seed)
    times = times + SIGMA_T * rng.standard_normal(times.size)
    xs = np.linspace(0.0, L, 171)
    fine = np.linspace(0.0, L, 34001)
    slope = -np.tan([theta(x) for x in fine])
    z = np.concatenate([[0.0], np.cumsum(0.5 * (slope[1:] + slope[:-1]) * np.diff(fine))])
    z = np.interp(xs, fine, z - z[-1])
    folder.mkdir(parents=True)
    (folder / "case.toml").write_text(
        'experiment = "straight_run"\ntitle = "head wind (outside the library)"\n'
        f'[known]\nmass = {M}\nair_density = {RHO_AIR}\n'
        '[data]\nprofile = "profile.csv"\ntimes = "times.csv"\n'
        f'[noise]\nsigma_t = {SIGMA_T}\n')
    (folder / "profile.csv").write_text("x,z\n" + "".join(f"{a:.6f},{b:.9f}\n" for a, b in zip(xs, z)))
    (folder / "times.csv").write_text("x,t\n" + "".join(f"{a:.6f},{b:.9f}\n" for a, b in zip(cells, times)))
    return folder


def test_a_head_wind_is_unexplained_and_pointed_at_speed(tmp_path):
    """With the effect of the normal force as the only candidate (with the whole library a drag crisis
    absorbs the wind: a limit stated in docs/diagnosis.md), the remaining error is named by speed."""
    d = diagnose(head_wind_case(tmp_path / "wind"), candidates=["load_friction"])
    assert d.verdict == "unexplained" and d.unexplained
    assert d.structure and d.structure[0].feature == "speed"
    assert d.structure[0].share > 0.5
    text = d.verdict_text()
    assert f"with {d.structure[0].feature} (" in text and "no library effect acts through speed" in text
    doc = json.loads(json.dumps(d.to_json()))
    assert doc["structure"][0]["feature"] == d.structure[0].feature and 0 < doc["structure"][0]["share"] <= 1
    html = d.report(tmp_path / "r.html").read_text()
    assert "Where the remaining error lies" in html


def test_shares_of_a_known_structure_and_of_noise():
    """Toy (4 series x 25 points, a feature u = exp(x) besides x): residuals that are 0.5 x^2 plus noise
    are carried by x, with the share a quadratic explains (by hand: the squared correlation of the
    residuals with x^2 about the series' means, the base line being orthogonal to it; expected 0.69); pure noise
    leaves small shares (2 columns / 100 points)."""
    from analysis.diagnosis.model_fit import evaluate_model

    class Two(type(toy_data())):
        FEATURE_UNITS = {"x": "1", "u": "1"}

        def features(self, values, effects):
            return {"x": self.x, "u": np.exp(2 * self.x)}

    def two(**kw):
        e = toy_data(**kw)
        return Two(e.x, e.y, e.groups, e.sigma)

    exp = two(seed=3, sigma=0.1, beta=0.5)
    model = evaluate_model(exp, [])
    shares = {s.feature: s for s in feature_shares(exp, model)}
    assert max(shares, key=lambda k: shares[k].share) == "x"
    r = model.residuals
    rc = r - np.repeat([r[exp.groups == g].mean() for g in range(4)], 25)
    z = exp.x ** 2 - np.repeat([(exp.x[exp.groups == g] ** 2).mean() for g in range(4)], 25)
    assert shares["x"].share == pytest.approx((z @ rc) ** 2 / (z @ z) / (rc @ rc), rel=1e-6)
    # expected: var(0.5 x^2) / (var(0.5 x^2) + sigma^2) = 0.25 * 4/45 / (0.25 * 4/45 + 0.01) = 0.69
    assert shares["x"].share == pytest.approx(0.69, abs=0.1) and shares["u"].share < shares["x"].share
    clean = two(seed=4, sigma=0.1)
    assert all(s.share < 0.1 for s in feature_shares(clean, evaluate_model(clean, [])))


def test_a_head_wind_with_the_whole_library_is_pointed_at_speed_through_the_stand_in(tmp_path):
    """With every library effect a drag crisis absorbs the wind (rms 1.06 ms -> 0.11 ms, noise 0.1 ms) and is
    flagged (its critical speed pushed to the end of the run's speeds): the structure is then what the
    suspicious effect absorbed, the residuals of the last model without it, and speed carries it."""
    d = diagnose(head_wind_case(tmp_path / "wind"))
    assert d.verdict == "unexplained" and d.unexplained and d.suspicions
    bad = {s.effect for s in d.suspicions}
    assert bad & set(d.final.effects)
    assert d.structure_model is not d.final and not bad & set(d.structure_model.effects)
    assert d.structure and d.structure[0].feature == "speed" and d.structure[0].share > 0.5
    text = d.verdict_text()
    assert "stand-in" in text and f"{d.structure[0].trend} with speed (" in text
    assert d.to_json()["structure_model"] == d.structure_model.label
    html = d.report(tmp_path / "r.html").read_text()
    assert "Where the remaining error lies" in html
