"""The diagnosis loop end to end on turn_track cases (cheap): user effects, bad effects, adding by
hand, the JSON contract of shared/CASES.md, the HTML report, the bootstrap option."""
import json
import math
from dataclasses import dataclass

import numpy as np
import pytest

from analysis.cases import write_case
from analysis.diagnosis import Effect, diagnose, register_effect, unregister_effect
from analysis.fitting import Parameter
from analysis.track.effects import TrackEffect
from analysis.track.synthetic import DESIGNS, true_track, write_turn_case


# -- the user's own effect of docs/diagnosis.md ----------------------------------------------
@dataclass(frozen=True)
class SpeedRadius(TrackEffect):
    """Faster runs carve wider turns: r = R cos(phi) (1 + c (v - 10 m/s))."""

    def radius_factor(self, values, run, s):
        return 1.0 + values["c_speed"] * (run.speed - 10.0)

    def needs(self, experiment):
        return None if experiment.has_speed else "speed_radius needs the runs' speed column"


SPEED_RADIUS = SpeedRadius(
    id="speed_radius", experiments=("turn_track",),
    parameters=(Parameter("c_speed", 0.01, -0.2, 0.2, "s/m", "radius change per m/s"),),
    null_values=(0.0,), signature="speed", explanation="the ski bends more at speed (made up for the docs)")


def speed_case(folder, c_speed=0.02, sigma=0.02, seed=0):
    """Four runs at 20 deg and 8-14 m/s whose radius follows SpeedRadius (exact circles)."""
    rng = np.random.default_rng(seed)
    R, speeds = 15.8, [8.0, 10.0, 12.0, 14.0]
    runs = {"run": [1, 2, 3, 4], "edge_deg": [20.0] * 4, "speed": speeds}
    tracks = {"run": [], "x": [], "y": []}
    for run, v in zip(runs["run"], speeds):
        r = R * math.cos(math.radians(20.0)) * (1 + c_speed * (v - 10.0))
        s = np.linspace(0, 30, 30)
        x, y, _ = true_track(lambda q: np.full_like(q, r), s, 1.0 if run % 2 else -1.0, rng.uniform(-3, 3))
        tracks["run"] += [run] * s.size
        tracks["x"] += list(x + sigma * rng.standard_normal(s.size))
        tracks["y"] += list(y + sigma * rng.standard_normal(s.size))
    write_case(folder, "turn_track", {"runs": runs, "tracks": tracks},
               known={"sidecut_radius": R, "sidecut_depth": 0.02}, noise={"sigma_xy": sigma})
    return folder


@pytest.fixture
def user_effect():
    register_effect(SPEED_RADIUS, replace=True)
    yield SPEED_RADIUS
    unregister_effect("speed_radius")


def test_user_effect_from_the_docs_is_ranked_and_found(tmp_path, user_effect):
    d = diagnose(speed_case(tmp_path / "speed"))
    assert "speed_radius" in d.ranking.ids()
    assert d.ranking.rows[0].id == "speed_radius"
    assert d.verdict == "speed_radius"
    est = d.final.global_estimates()["c_speed"]
    assert est.ci95[0] <= 0.02 <= est.ci95[1]
    assert d.final.rms < 1.2 * 0.02 < d.base.rms


def test_user_effect_that_does_not_apply_is_reported_by_name(tmp_path, user_effect):
    folder = tmp_path / "nospeed"
    write_turn_case(folder, "penetration", 0.002, design=DESIGNS["sparse"], seed=1)
    plain = Effect(id="plain_effect", experiments=("turn_track",), parameters=(Parameter("p", 0.1, 0, 1),))
    d = diagnose(folder, candidates=["penetration", "sideslip", user_effect, plain])
    skipped = {s.effect: s for s in d.ranking.skipped}
    assert skipped["speed_radius"].kind == "not applicable" and "speed column" in skipped["speed_radius"].reason
    assert skipped["plain_effect"].kind == "not applicable" and "no hook" in skipped["plain_effect"].reason
    assert d.ranking.ids()[0] == "penetration"                      # the rest of the ranking went on
    doc = d.to_json()
    assert {s["effect"] for s in doc["skipped"]} == {"speed_radius", "plain_effect"}


def test_a_user_effect_that_raises_is_reported_and_the_ranking_goes_on(tmp_path):
    @dataclass(frozen=True)
    class Broken(TrackEffect):
        def radius_factor(self, values, run, s):
            raise RuntimeError("my effect has a bug")

    broken = Broken(id="broken_effect", experiments=("turn_track",), parameters=(Parameter("q", 0.1, 0, 1),),
                    null_values=(0.0,))
    folder = tmp_path / "case"
    write_turn_case(folder, "sideslip", 0.004, design=DESIGNS["sparse"], seed=2)
    d = diagnose(folder, candidates=["penetration", broken, "sideslip", "effective_radius"])
    failed = {s.effect: s.reason for s in d.ranking.skipped if s.kind == "failed"}
    assert "broken_effect" in failed and "my effect has a bug" in failed["broken_effect"]
    assert d.ranking.ids()[0] == "sideslip" and len(d.ranking.rows) == 3


def test_add_by_hand_and_bad_add(tmp_path):
    folder = tmp_path / "case"
    write_turn_case(folder, "penetration", 0.003, design=DESIGNS["sparse"], seed=4)
    d = diagnose(folder, auto=False)
    assert [r.how for r in d.rungs] == ["base"] and d.verdict in ("none", "unexplained")
    d2 = d.add("penetration")
    assert [(r.added, r.how) for r in d2.rungs] == [(None, "base"), ("penetration", "user")]
    assert d2.final.rms < d.base.rms
    with pytest.raises(KeyError, match="unknown effect 'no_such_effect'"):
        diagnose(folder, add=["no_such_effect"])
    other = Effect(id="lens_thing", experiments=("dlt",))
    with pytest.raises(ValueError, match="--add lens_thing: effect 'lens_thing' is for \\['dlt'\\]"):
        diagnose(folder, add=[other])


def test_json_follows_shared_cases_md_and_the_report_embeds_its_plots(tmp_path):
    folder = tmp_path / "case"
    write_turn_case(folder, "penetration", 0.003, design=DESIGNS["sparse"], seed=5)
    d = diagnose(folder)
    doc = json.loads(json.dumps(d.to_json()))
    assert list(doc)[:7] == ["experiment", "base", "ranking", "missing_effect", "final", "noise_rms", "unexplained"]
    assert doc["experiment"] == "turn_track" and doc["missing_effect"] == "penetration"
    assert doc["base"]["effects"] == [] and doc["final"]["effects"] == ["penetration"]
    assert doc["noise_rms"] == 0.02 and doc["unexplained"] is False
    assert {r["effect"] for r in doc["ranking"]} == {"penetration", "effective_radius", "sideslip"}
    for row in doc["ranking"]:
        assert set(row) >= {"effect", "rms", "delta_aic", "p_value", "parameters"}
        for est in row["parameters"].values():
            assert set(est) >= {"value", "ci95"} and len(est["ci95"]) == 2
    assert doc["ranking"][0]["delta_aic"] <= doc["ranking"][1]["delta_aic"]
    e = doc["final"]["parameters"]["e"]
    assert e["ci95"][0] <= 0.003 <= e["ci95"][1]
    report = d.report(tmp_path / "out" / "report.html")
    text = report.read_text()
    assert text.count("data:image/png;base64,") >= 4 and "skisnow diagnose" in text
    d.report(report)                                   # ours: replaced without asking
    foreign = tmp_path / "mine.html"
    foreign.write_text("<html>my own notes</html>")
    with pytest.raises(FileExistsError, match="not written by skisnow diagnose"):
        d.report(foreign)
    with pytest.raises(FileExistsError):
        d.write_json(foreign)


def test_bootstrap_p_values_through_the_engine(tmp_path):
    folder = tmp_path / "case"
    write_turn_case(folder, None, 0.0, design=DESIGNS["sparse"], seed=6)
    d = diagnose(folder, p_value="bootstrap", bootstrap=19, profiles="none")
    assert d.verdict == "none"
    for row in d.ranking.rows:
        assert row.p_method.startswith("parametric bootstrap") and 1 / 20 <= row.p_value <= 1.0
        assert row.bootstrap["mixture_p_value"] >= 0
