"""One effect interface for every kind: each effect changes the model through Effect.apply.

An effect written only in this module (docs/contributing.md, "Add a diagnosis effect"),
registered by a fixture and removed after it, is offered for its kind, passes the
experiment's checks and changes the model through the one hook; the built-in effects of
all five kinds have that hook and no other.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from analysis.cases import load_case
from analysis.diagnosis import (Effect, apply_effects, diagnose, effects_for, experiment_factory,
                                register_effect, registered_effects, unregister_effect)
from analysis.fitting import Parameter
from analysis.track.effects import TrackEffect

DEMO = Path(__file__).resolve().parents[3] / "analysis/track/data/turn_track_demo"


@dataclass(frozen=True)
class WiderTurns(TrackEffect):
    """Every turn wider by one factor, r = (1 + w) R cos(phi): the hook itself, not radius_factor."""

    def apply(self, values, model):
        return model.times(lambda run, s: np.full_like(s, 1.0 + values["widen"]))


WIDER_TURNS = WiderTurns(
    id="wider_turns", experiments=("turn_track",),
    parameters=(Parameter("widen", 0.0, -0.5, 0.5, "", "relative change of the turn radius"),),
    null_values=(0.0,), starts=((-0.05,),), signature="howe_radius",
    explanation="made up for the test: effective_radius written as a relative change")


def exp_effect(effect_id):
    return next(e for e in effects_for("turn_track") if e.id == effect_id)


@pytest.fixture
def own_effect():
    register_effect(WIDER_TURNS)
    yield WIDER_TURNS
    unregister_effect(WIDER_TURNS.id)


def test_an_effect_of_a_test_module_is_offered_and_removed(own_effect):
    assert own_effect in effects_for("turn_track")
    assert own_effect not in effects_for("straight_run")


def test_it_is_gone_without_the_fixture():
    assert "wider_turns" not in [e.id for e in effects_for("turn_track")]


def test_the_hook_changes_the_model_and_its_fit_runs(own_effect):
    exp = experiment_factory("turn_track")(load_case(DEMO))
    assert exp.applicable(own_effect) is None
    base = exp.fit()
    values = {**base.values, "widen": 0.1}
    run = exp.run_ids[0]
    s = np.linspace(0.0, exp.info[run].length, 7)
    np.testing.assert_allclose(exp.radius(values, [own_effect], run, s), 1.1 * exp.info[run].howe_radius,
                               rtol=1e-14)
    np.testing.assert_allclose(exp.radius(values, [], run, s), exp.info[run].howe_radius, rtol=0)
    own = exp.fit([own_effect], start=base.values)
    # the same physics as the built-in effective_radius, f R cos(phi) with f = 1 + w: one optimum
    scale = exp.fit([exp_effect("effective_radius")], start=base.values)
    assert own.rss <= base.rss
    assert 1.0 + own.values["widen"] == pytest.approx(scale.values["radius_scale"], rel=1e-6)
    assert own.rss == pytest.approx(scale.rss, rel=1e-8)


def test_the_diagnosis_ranks_it_with_the_built_in_effects(own_effect):
    d = diagnose(DEMO)
    ids = d.ranking.ids()
    assert "wider_turns" in ids and {"penetration", "effective_radius"} <= set(ids)


def test_every_built_in_effect_changes_its_model_through_apply():
    effects = registered_effects()          # all five kinds
    kinds = {k for e in effects for k in e.experiments}
    assert {"straight_run", "traverse", "turn_track", "dlt", "ski_load"} <= kinds
    for effect in effects:
        assert type(effect).apply is not Effect.apply, f"{effect.id} has no apply"
        for old in ("configure", "modify", "laws"):       # the hook styles apply replaced
            assert not hasattr(effect, old), f"{effect.id} still has {old}()"


def test_point_mass_laws_come_from_the_hook_in_the_order_given():
    from analysis.pointmass.effects import EFFECTS, ForceLaws
    from analysis.pointmass.forces import (CrisisDrag, LoadFriction, PiecewiseFriction, VelocityFriction,
                                          make_drag, make_friction)

    laws = apply_effects([EFFECTS["load_friction"], EFFECTS["velocity_friction"], EFFECTS["reynolds_drag"]],
                         ForceLaws(make_friction(None), make_drag(None)))
    assert isinstance(laws.friction, LoadFriction) and isinstance(laws.friction.base, VelocityFriction)
    assert isinstance(laws.drag, CrisisDrag)
    assert [p.name for p in laws.friction.parameters + laws.drag.parameters] == [
        "mu", "mu1", "load_n", "cda", "drag_drop", "v_crit"]
    with pytest.raises(ValueError, match="give friction by name"):   # a coefficient it cannot swap
        EFFECTS["velocity_friction"].apply(None, ForceLaws(PiecewiseFriction([0.5]), make_drag(None)))


def test_a_plain_effect_without_the_hook_is_not_applicable():
    exp = experiment_factory("turn_track")(load_case(DEMO))
    plain = Effect(id="plain", experiments=("turn_track",))
    assert "no hook" in exp.applicable(plain)
    with pytest.raises(NotImplementedError, match="apply"):
        plain.apply({}, None)
